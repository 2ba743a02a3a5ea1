"""Tests of the report's section "Slopes" (lpv_tracker_tools.report_slopes, slope_runs): the arc
table and issue 16's target on synthetic runs with known rms e2, missing and failed runs, no
slope directory, and the pole table against tools/lpv_synth.py --check."""

from __future__ import annotations

import json
import re

import numpy as np
import report_fixtures as rf
from report_checks import png_size

from lpv_tracker_tools import report_slopes as rs
from lpv_tracker_tools import slope_runs as sl
from lpv_tracker_tools import synth_cli
from lpv_tracker_tools.project import REPO

N = 100


def _e2(amplitude_mm: float) -> np.ndarray:
    """+a, -a, +a, ...: rms and max |e2| are both a [m]."""
    return amplitude_mm / 1000.0 * np.where(np.arange(N) % 2 == 0, 1.0, -1.0)


#: rms e2 [mm] on (flat, 20 deg, 30 deg): lpv 1.25x (met), nonlinear 4x (NOT met), linear 9x
#: but below the 0.1 mm floor (met); without the conversion lpv 5x (NOT met).
ARC_E2 = {
    "lpv": (0.2, 0.22, 0.25),
    "nonlinear": (0.5, 1.0, 2.0),
    "linear": (0.01, 0.05, 0.09),
    f"lpv-{sl.NO_CONVERSION}": (0.2, 0.6, 1.0),
}


def write_slope_runs(root, skip=()) -> None:
    """Every SLOPE_RUNS run under root (but those in skip): e2 from ARC_E2 (else 0.3 mm), e1
    0.1 mm, pitch 30 deg and roll 10 deg at the last sample."""
    t = np.arange(N) * 0.01
    for r in sl.SLOPE_RUNS:
        if (r.scenario, r.name) in skip:
            continue
        i = sl.ARC_SCENARIOS.index(r.scenario) if r.scenario in sl.ARC_SCENARIOS else None
        a = ARC_E2[r.name][i] if r.name in ARC_E2 and i is not None else 0.3
        attitude = np.zeros(N)
        attitude[-1] = np.radians(1.0)
        rf.write_plain_run(
            root / r.scenario / r.name,
            {
                "t": t,
                "e1": np.full(N, 1e-4),
                "e2": _e2(a),
                "theta_true": 30 * attitude,
                "roll_true": 10 * attitude,
            },
        )


def table_row(text: str, first_cell: str) -> list:
    for ln in text.splitlines():
        cells = [c.strip() for c in ln.strip().strip("|").split(" | ")]
        if ln.startswith("| ") and cells[0] == first_cell:
            return cells
    raise AssertionError(f"no row {first_cell!r} in\n{text}")


def test_arc_target_ratio_and_floor():
    assert rs.arc_target(0.2e-3, 0.3e-3) is True  # exactly 1.5x
    assert rs.arc_target(0.2e-3, 0.31e-3) is False
    assert rs.arc_target(0.01e-3, 0.1e-3) is True  # the 0.1 mm floor
    assert rs.arc_target(0.01e-3, 0.11e-3) is False
    assert rs.arc_target(float("nan"), 0.1e-3) is None


def test_arc_and_traverse_tables_known_answers(tmp_path):
    write_slope_runs(tmp_path)
    sr = sl.load_slope_runs(tmp_path)
    assert not sr.missing and len(sr.runs) == len(sl.SLOPE_RUNS)
    text = "\n".join(rs.arc_comparison(sr))
    lpv = "lpv, body rate from yaw rate"
    assert table_row(text, lpv) == [lpv, "0.200", "0.220", "0.250", "0.25", "1.25", "met"]
    nl = "nonlinear, body rate from yaw rate"
    assert table_row(text, nl) == [nl, "0.500", "1.000", "2.000", "2.00", "4.00", "**NOT met**"]
    assert table_row(text, "linear, body rate from yaw rate")[-2:] == ["9.00", "met"]
    assert table_row(text, "lpv, no conversion")[-2:] == ["5.00", "**NOT met**"]
    slope = "lpv (slope_lpv.yaml), no conversion"
    assert table_row(text, slope)[1:4] == ["0.300", "0.300", "0.300"]
    text = "\n".join(rs.traverse_and_hills(sr))
    rows = [ln for ln in text.splitlines() if ln.startswith("| side_slope_20 | lpv |")]
    assert rows == ["| side_slope_20 | lpv | 0.100 | 0.300 | 0.300 | 0.000 | 30.0 | 10.0 |"]


def test_the_arc_figure_is_written_and_embedded(tmp_path):
    write_slope_runs(tmp_path / "slopes")
    sr, _, _ = rs.slopes_inputs(sl.load_slope_runs(tmp_path / "slopes"), tmp_path, 40)
    width, _ = png_size(tmp_path / f"{rs.ARC_FIGURE}.png")
    assert width > 200
    text = "\n".join(rs.arc_comparison(sr))
    assert f"({rs.ARC_FIGURE}.png)" in text
    # No arc run: no figure, no link.
    write_slope_runs(tmp_path / "other", skip={(r.scenario, r.name) for r in sl.SLOPE_RUNS})
    sr, _, _ = rs.slopes_inputs(sl.load_slope_runs(tmp_path / "other"), tmp_path / "x", 40)
    assert sr.figures == {} and ".png" not in "\n".join(rs.arc_comparison(sr))


def test_missing_and_failed_slope_runs_are_named_not_a_crash(tmp_path):
    write_slope_runs(tmp_path, skip={("arc_on_plane_30", "lpv")})
    entries = [
        {"scenario": r.scenario, "name": r.name, "ok": True}
        for r in sl.SLOPE_RUNS
        if r.scenario != "rolling_hills"
    ]
    entries[-1].update(ok=False, error="lpv_sim exited with status 3; stderr: physics blow-up")
    (tmp_path / "manifest.json").write_text(json.dumps({"runs": entries}))
    sr = sl.load_slope_runs(tmp_path)
    text = "\n".join(rs.slopes_section(sr, [], "not computed here"))
    assert "* MISSING slope run arc_on_plane_30/lpv: missing file" in text
    failed = entries[-1]
    assert (
        f"* MISSING slope run {failed['scenario']}/{failed['name']}: lpv_sim exited with status 3"
        in text
    )
    # The manifest lists what was run: rolling_hills was not, so it is neither a row nor missing.
    assert "| rolling_hills |" not in text and "slope run rolling_hills" not in text
    lpv = "lpv, body rate from yaw rate"
    assert table_row(text, lpv)[1:5] == ["0.200", "0.220", "–", "–"]
    assert "* not computed: not computed here" in text


def test_without_slope_runs_the_section_says_so_and_keeps_the_pole_table(tmp_path):
    sr = sl.load_slope_runs(tmp_path / "absent")
    text = "\n".join(rs.slopes_section(*rs.slopes_inputs(sr)))
    assert (
        f"* slope runs not reported: no slope runs ({tmp_path / 'absent'} is not a directory)"
        in text
    )
    assert "### Turning on an inclined plane" not in text
    assert "| `paper.yaml` | flat |" in text
    assert "not run (--no-slopes)" in "\n".join(
        rs.slopes_section(*rs.slopes_inputs(sl.load_slope_runs(None)))
    )


def _cli_worst(capsys, gain: str, *extra) -> tuple:
    synth_cli.main(["--check", str(REPO / "config/gains" / gain), "--theta-max", "30", *extra])
    out = capsys.readouterr().out
    re_ = float(re.search(r"worst Re = (\S+) 1/s", out).group(1))
    mod = float(re.search(r"worst \|lambda\| = (\S+) 1/s", out).group(1))
    return re_, mod, out.startswith("PASS")


def test_the_pole_table_is_lpv_synth_check_on_30_deg(capsys):
    rows = {(r.gain, r.theta_max_deg, r.command): r for r in rs.pole_rows()}
    assert len(rows) == 3 * len(rs.POLE_GAINS)
    for gain in rs.POLE_GAINS:
        for command, _ in rs.OMEGA_COMMANDS:
            r = rows[(gain, 30.0, command)]
            cli = _cli_worst(capsys, gain, "--omega-command", command)
            assert abs(r.worst_re - cli[0]) < 1e-5 and abs(r.worst_modulus - cli[1]) < 1e-5
            assert (not r.violations) == cli[2]
        assert not rows[(gain, 0.0, "body-rate")].violations  # every gain holds on the flat
    # Issue 16: the published gain leaves the disk on 30 deg with omega sent as the body rate;
    # the slope-aware gain holds there.
    paper = rows[("paper.yaml", 30.0, "body-rate")]
    assert paper.worst_modulus > 5.0 and any(v.startswith("disk") for v in paper.violations)
    assert not rows[("slope_lpv.yaml", 30.0, "body-rate")].violations
    text = "\n".join(rs.pole_table(list(rows.values())))
    assert "| `slope_lpv.yaml` | \\|theta\\| <= 30 deg | sent as body rate |" in text
