"""The report's governor and crease subsections (report_slopes.governor_runs, crease_finding)
and their geometry (slope_terrain.py): the crease window on a strip, the governor figures of a
synthetic stall, the crease table's known answers, and the runs the slope stage makes."""

from __future__ import annotations

import math

import numpy as np
import report_fixtures as rf

from lpv_tracker_tools import report_slopes as rs
from lpv_tracker_tools import slope_runs as sl
from lpv_tracker_tools import slope_terrain as st

SCENARIO = """
terrain:
  ground_friction: 1.0
  strips:
    - start: [1.0, 0.0, 0.0]
      heading_deg: 0.0
      width: 1.2
      sections:
        - {length: 0.4, slope_deg: 15.0}
        - {length: 1.0, slope_deg: 30.0}
"""


def test_the_strip_slope_and_the_crease_window(tmp_path):
    (tmp_path / "s.yaml").write_text(SCENARIO)
    terrain = st.StripTerrain(tmp_path / "s.yaml")
    x = np.array([0.0, 1.2, 1.6, 1.6, 3.0])
    psi = np.array([0.0, 0.0, 0.0, math.pi / 2, 0.0])
    slope = terrain.slope_along(x, np.zeros(5), psi)
    assert np.allclose(slope, [0.0, math.radians(15), math.radians(30), 0.0, 0.0], atol=1e-12)
    # from 0.1 m behind the axle to 0.1 m beyond the caster (0.33 m ahead)
    x = np.array([0.0, 0.7, 1.2, 1.6, 0.5])
    near = st.near_creases(terrain, x, np.zeros(5), np.zeros(5))
    assert list(near) == [False, True, True, False, False]


def test_governor_figures_of_a_synthetic_stall_and_slide():
    t = np.arange(0.0, 10.0, 0.01)
    v = np.where((t >= 3.0) & (t < 6.0), 0.0, 0.3)  # stands 3 s while the reference runs
    x = np.concatenate([[0.0], np.cumsum(v[1:] * 0.01)])
    ground = v.copy()
    ground[800] = 0.8  # 0.5 m/s above the reference for one sample
    tr = {"t": t, "x": x, "y": 0 * t, "psi": 0 * t, "v_r0": 0 * t + 0.3, "ground_speed": ground}
    f = rs.governor_figures(tr)
    # the 0.5 s window: standing from when less than 2.5 cm is left in it (0.083 s after the
    # stop) to 0.083 s after the restart, counted from the window's start
    assert abs(f["stand"] - (3.0 + 2 * 0.025 / 0.3)) < 0.02
    assert abs(f["slide"] - 0.5) < 1e-9 and abs(f["x"] - x[-1]) < 1e-12
    # standing with the reference stopped (the governor holding) is no stall
    tr["v_r0"] = np.where((t >= 3.0) & (t < 6.0), 0.0, 0.3)
    assert rs.governor_figures(tr)["stand"] < 0.6


def test_the_stage_runs_the_governor_and_crease_variants():
    runs = {(r.scenario, r.name): r for r in sl.SLOPE_RUNS}
    on = runs[("too_steep_ramp", "lpv-governor-on")]
    assert on.options == ("--governor", "on") and on.estimator == "kf"
    assert runs[("paper_curve", "lpv-creases-none")].options == ("--no-tilt-compensation",)
    assert runs[("paper_ramps", "lpv-creases-wheels")].options == ("--wheel-slope",)
    assert runs[("paper_ramps", "lpv-creases-chassis")].estimator == "truth"


def test_the_subsections_from_synthetic_runs(tmp_path):
    scen = tmp_path / "scenarios"
    scen.mkdir()
    for s in sl.CREASE_SCENARIOS:
        (scen / f"{s}.yaml").write_text(SCENARIO)
    t = np.arange(0.0, 8.0, 0.01)
    base = {"t": t, "x": 0.3 * t, "v_r0": 0 * t + 0.3}
    for mode, err in (("none", 0.012), ("chassis", 0.009), ("wheels", 0.006)):
        rf.write_plain_run(
            tmp_path / "runs/paper_ramps" / f"lpv-creases-{mode}",
            {**base, "ground_speed": 0.3 + err + 0 * t},
        )
    rf.write_plain_run(
        tmp_path / "runs/too_steep_ramp/lpv-governor-on",
        {**base, "ground_speed": 0.3 + 0 * t},
    )
    sr = sl.load_slope_runs(tmp_path / "runs")
    text = "\n".join(rs.crease_finding(sr, scen))
    # the robot passes x = 0.7..1.73 m near the creases at 0.3 m/s: the offset there
    assert "| `paper_ramps` |" in text and "| 12.00 | 9.00 | 6.00 |" in text
    assert "paper_curve" not in text  # no runs: no row
    text = "\n".join(rs.governor_runs(sr))
    row = [ln for ln in text.splitlines() if ln.startswith("| `too_steep_ramp`")]
    assert row == [
        "| `too_steep_ramp` | no stall longer than 0.5 s | on | 0.00 | 0.000 | 2.40 | 0.30 |"
    ]
