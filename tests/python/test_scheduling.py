"""The scheduling test (tools/lpv_tracker_tools/scheduling.py, report_scheduling.py): sweep
phases from the reference (known answers), the verdict rule (fixtures better, worse, tied), and
with the built lpv_sim that every sweep of config/scenarios/scheduling_sweep.yaml exists."""

import os
from pathlib import Path

import numpy as np
import pytest

from lpv_tracker_tools import scheduling
from lpv_tracker_tools.bootstrap import PairedDifference
from lpv_tracker_tools.report_scheduling import section, verdict_text

ROOT = Path(__file__).resolve().parents[2]
LPV_SIM = Path(os.environ.get("LPV_SIM", ROOT / "build" / "src" / "apps" / "lpv_sim"))


def _profile():
    """t in [0, 20) at 0.01 s; v_r0 steps 0 -> 0.2 at t = 0, ramps 0.2 -> 0.5 over [5, 8] (on a
    slope), is 0.5 to t = 12, ramps down to 0.3 over [12, 13] (flat) and stops at t = 18."""
    t = np.round(np.arange(0.0, 20.0, 0.01), 10)
    v = np.full(t.shape, 0.2)
    v = np.where((t > 5) & (t < 8), 0.2 + 0.3 * (t - 5) / 3, v)
    v = np.where(t >= 8, 0.5, v)
    v = np.where((t > 12) & (t < 13), 0.5 - 0.2 * (t - 12), v)
    v = np.where(t >= 13, 0.3, v)
    v = np.where(t >= 18, 0.0, v)
    v[0] = 0.0
    theta = np.where((t > 4) & (t < 9), np.radians(15.0), 0.0)
    return t, v, theta


def test_sweep_phases_known_answers():
    t, v, theta = _profile()
    ph = scheduling.sweep_phases(t, v, theta)
    assert len(ph) == 2  # the start (from 0) and the stop (to 0) are not sweeps
    (a0, b0, f0, t0, s0), (a1, b1, f1, t1, s1) = ph
    assert a0 == pytest.approx(5.0) and b0 == pytest.approx(8.0 + scheduling.SETTLE_S)
    assert (f0, t0, s0) == (pytest.approx(0.2), pytest.approx(0.5), True)
    assert a1 == pytest.approx(12.0) and b1 == pytest.approx(13.0 + scheduling.SETTLE_S)
    assert (f1, t1, s1) == (pytest.approx(0.5), pytest.approx(0.3), False)
    mask = scheduling.phase_mask(t, ph)
    assert mask.sum() == pytest.approx((5.0 + 3.0) * 100, abs=3)


def _diff(median, lo, hi, rel):
    return PairedDifference(6, median, lo, hi, 0.95, rel)


def test_verdict_rule_better_worse_and_ties():
    assert scheduling.verdict(_diff(-0.3, -0.35, -0.25, -0.30)) == "better"
    assert scheduling.verdict(_diff(0.3, 0.25, 0.35, 0.30)) == "worse"
    # significant but smaller than the practical threshold: a tie
    assert scheduling.verdict(_diff(-0.01, -0.012, -0.008, -0.05)) == "no practical difference"
    # large but the interval holds 0: a tie
    assert scheduling.verdict(_diff(-0.3, -0.6, 0.01, -0.30)) == "no practical difference"


def test_verdict_text_names_who_is_beaten_and_by_how_much():
    cs = [
        {
            "lpv": "lpv",
            "fixed": "linear-pmax",
            "metric": "rms_e2",
            "verdict": "better",
            "relative_median_difference": -0.4,
        },
        {
            "lpv": "lpv",
            "fixed": "linear-pmin",
            "metric": "rms_e2",
            "verdict": "worse",
            "relative_median_difference": 0.12,
        },
        {
            "lpv": "lpv",
            "fixed": "linear-mid",
            "metric": "rms_e2",
            "verdict": "no practical difference",
            "relative_median_difference": -0.02,
        },
    ]
    text = verdict_text(cs)
    assert "beats linear-pmax on rms e2 by 40%" in text
    assert "worse than linear-pmin on rms e2 by 12%" in text
    assert "no practical difference from linear-mid" in text


def test_section_without_the_stage_says_not_run(tmp_path):
    lines = section(tmp_path / "scheduling")
    assert any(line.startswith("Not run") for line in lines)


@pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")
def test_every_sweep_of_the_scenario_exists_and_crosses_the_polytope(tmp_path):
    """One run of the LPV design: six sweeps (flat up, down while turning, into and out of the
    180 deg turn, up and down on the hill), v_r over the polytope, never outside it."""
    design = scheduling.DESIGNS[0]
    spec = scheduling.RunSpec(
        scheduling.DEFAULT_SCENARIO, "lpv", "lpv", design.controller, True, "kf", design.gains
    )
    run_dir = tmp_path / "lpv"
    cmd = scheduling.command(LPV_SIM, spec, run_dir, seed=1)
    r = scheduling.execute(spec, cmd, run_dir, tmp_path / "lpv.log", 600.0)
    assert r.ok, r.error
    m = scheduling.run_metrics(run_dir)
    sweeps = [(p["v_r0"][0], p["v_r0"][1], p["on_slope"]) for p in m["per_sweep"]]
    assert sweeps == [
        (0.2, 0.49, False),
        (0.49, 0.2, False),
        (0.2, 0.3, False),
        (0.3, 0.2, False),
        (0.2, 0.47, True),
        (0.47, 0.2, True),
    ]
    assert m["p_range"][0] == pytest.approx(0.2, abs=0.005)
    assert m["p_range"][1] == pytest.approx(0.49, abs=0.01)
    assert scheduling.load_metrics(run_dir / "metrics.json")["time_outside_polytope"] == 0.0
