"""The phase splitter as a user meets it: `lpv_sim` on a scenario whose phase boundaries are
worked out by hand, read back from metrics.json ("phase_intervals", "phases",
"crease_arc_lengths"; docs/outputs.md "Phases"). The splitter's own unit tests are
tests/sim/test_run_phases.cpp; this checks the same rules end to end, through the scenario file
and the tool's output.

Needs the built binary: build/src/apps/lpv_sim, or the path in $LPV_SIM (skipped otherwise).
"""

import json
import math
import os
import subprocess
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
LPV_SIM = Path(os.environ.get("LPV_SIM", ROOT / "build" / "src" / "apps" / "lpv_sim"))

pytestmark = pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")


def known_scenario() -> dict:
    """Line 4 m at 0.4 m/s, 90 deg left arc of radius 1 m at 0.3 m/s, line 2 m at 0.4 m/s; speed
    ramps of 1 s centred on the joins, start and stop ramps of 2 s; under line 1 a strip from
    x = 1.5 m rising at 10 deg for 0.5 m and falling at 10 deg for 0.5 m (slope changes at
    s = 1.5, 2.0 and 2.5 m); a push at t = 12 s for 0.2 s, on the arc; 26 s run. Robot, rates and
    IMU are short_test.yaml's."""
    sc = yaml.safe_load((ROOT / "config" / "scenarios" / "short_test.yaml").read_text())
    sc["robot"] = str(ROOT / "config" / "robots" / "default.yaml")
    sc.pop("initial_offset", None)
    sc["duration"] = 26.0
    sc["terrain"] = {
        "ground_friction": 1.0,
        "strips": [
            {
                "start": [1.5, 0.0, 0.0],
                "heading_deg": 0.0,
                "width": 1.2,
                "sections": [
                    {"length": 0.5, "slope_deg": 10.0},
                    {"length": 0.5, "slope_deg": -10.0},
                ],
            }
        ],
    }
    sc["reference"] = {
        "start": {"x": 0.0, "y": 0.0, "psi_deg": 0.0},
        "speed_transition_time": 1.0,
        "start_stop_time": 2.0,
        "segments": [
            {"type": "line", "length": 4.0, "v_r0": 0.4},
            {"type": "arc", "radius": 1.0, "angle_deg": 90.0, "v_r0": 0.3},
            {"type": "line", "length": 2.0, "v_r0": 0.4},
        ],
    }
    sc["disturbances"] = [
        {"type": "force", "time": 12.0, "force": [0.0, 10.0, 0.0], "duration": 0.2, "frame": "body"}
    ]
    return sc


# Phase options lpv_sim uses (metrics.json "phase_options"; run_phases.hpp PhaseOptions).
STARTUP_SETTLE = STOP_SETTLE = PUSH_SETTLE = 3.0  # [s]
CREASE_DISTANCE = 0.2  # [m]
PATH_STEP = 0.005  # terrain sampling along the path [m]
TIME_STEP = 0.01  # boundary resolution [s]


def expected_intervals():
    """(t0, phase) of every interval, from the scenario by hand."""
    v1, v2, ramp, start_stop = 0.4, 0.3, 1.0, 2.0
    # Start ramp 0 -> 0.4 m/s over 2 s covers 0.4 m; start-up ends 3 s later, at s = 1.6 m.
    t_startup = start_stop + STARTUP_SETTLE
    s_startup = v1 * start_stop / 2 + v1 * STARTUP_SETTLE
    # Creases +-0.2 m around s = 1.5, 2.0, 2.5: [1.3, 1.7], [1.8, 2.2], [2.3, 2.7] (the first
    # begins inside start-up); slope between them.
    t_at = lambda s: t_startup + (s - s_startup) / v1  # noqa: E731 (constant 0.4 m/s)
    t_slope1, t_crease2, t_slope2, t_crease3, t_flat = (t_at(s) for s in (1.7, 1.8, 2.2, 2.3, 2.7))
    # A ramp v_a -> v_b over T centred on the join covers T (v_a / 2 + 3 dv / 32) before it
    # (dv = v_b - v_a; the ramp is the smoothstep of reference_trajectory.hpp).
    before0 = ramp * (v1 / 2 + 3 * (v2 - v1) / 32)
    after0 = ramp * (v1 + v2) / 2 - before0
    t_ramp1 = t_flat + (4.0 - before0 - 2.7) / v1
    before1 = ramp * (v2 / 2 + 3 * (v1 - v2) / 32)
    after1 = ramp * (v1 + v2) / 2 - before1
    t_turn = t_ramp1 + ramp
    t_push, t_push_end = 12.0, 12.0 + 0.2 + PUSH_SETTLE
    t_ramp2 = t_turn + (math.pi / 2 - after0 - before1) / v2
    t_line = t_ramp2 + ramp
    stop_ramp = v1 * start_stop / 2  # 0.4 m
    t_stop = t_line + (2.0 - after1 - stop_ramp) / v1
    t_end = t_stop + start_stop
    return t_end, [
        (0.0, "startup"),
        (t_startup, "crease"),
        (t_slope1, "slope"),
        (t_crease2, "crease"),
        (t_slope2, "slope"),
        (t_crease3, "crease"),
        (t_flat, "flat_straight"),
        (t_ramp1, "speed_change"),
        (t_turn, "flat_turn"),
        (t_push, "push"),
        (t_push_end, "flat_turn"),
        (t_ramp2, "speed_change"),
        (t_line, "flat_straight"),
        (t_stop, "stop"),
        (t_end + STOP_SETTLE, "after_stop"),
    ]


@pytest.fixture(scope="module")
def metrics(tmp_path_factory):
    d = tmp_path_factory.mktemp("phases")
    scenario = d / "known_phases.yaml"
    scenario.write_text(yaml.safe_dump(known_scenario(), sort_keys=False))
    r = subprocess.run(
        [str(LPV_SIM), "--scenario", str(scenario), "--out", str(d / "out"), "-q", "--no-trace"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    return json.loads((d / "out" / "metrics.json").read_text())


def test_creases_are_where_the_slope_changes(metrics):
    assert metrics["crease_arc_lengths"] == pytest.approx([1.5, 2.0, 2.5], abs=PATH_STEP)


def test_phase_boundaries_are_the_known_answers(metrics):
    options = metrics["phase_options"]
    assert (options["startup_settle"], options["stop_settle"], options["push_settle"]) == (
        STARTUP_SETTLE,
        STOP_SETTLE,
        PUSH_SETTLE,
    )
    assert options["crease_distance"] == CREASE_DISTANCE
    t_end, expected = expected_intervals()
    assert metrics["reference_end"] == pytest.approx(t_end, abs=1e-9)
    got = metrics["phase_intervals"]
    assert [p for _, _, p in got] == [p for _, p in expected]
    # One time step, plus one path step at 0.4 m/s for the crease-made boundaries.
    tol = 1.5 * TIME_STEP + PATH_STEP / 0.4
    for (t0, _, phase), (want, _) in zip(got, expected):
        assert t0 == pytest.approx(want, abs=tol), phase


def test_every_instant_is_in_exactly_one_phase(metrics):
    got = metrics["phase_intervals"]
    assert got[0][0] == 0.0
    assert got[-1][1] == pytest.approx(metrics["duration_s"], abs=1e-9)
    for (_, t1, _), (t0, _, _) in zip(got, got[1:]):
        assert t0 == t1  # contiguous, no overlap
    # "phases" gives each phase's total time: the sum of its intervals.
    for name, block in metrics["phases"].items():
        total = sum(t1 - t0 for t0, t1, p in got if p == name)
        assert block["duration_s"] == pytest.approx(total, abs=1e-9), name
