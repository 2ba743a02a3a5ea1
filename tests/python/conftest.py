"""Shared setup of tests/python.

lpv_tracker_tools is imported as installed: scripts/setup.sh installs tools/ editable into .venv
(`.venv/bin/pip install -e tools/ --no-deps`). Without that install it is taken from tools/ of
this checkout. scripts/ is importable too (test_check_install imports check_install).
"""

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

try:
    import lpv_tracker_tools  # noqa: F401
except ImportError:
    sys.path.insert(0, str(REPO / "tools"))
sys.path.insert(0, str(REPO / "scripts"))


# Fixtures of the report tests (test_report*.py, test_reproduce.py), on report_fixtures.py's
# synthetic runs. Imported here, after the path setup above.
import report_fixtures as rf  # noqa: E402

from lpv_tracker_tools import report as lt_report  # noqa: E402


@pytest.fixture(scope="module")
def holds_report(tmp_path_factory):
    root = tmp_path_factory.mktemp("holds")
    written = rf.write_matrix(
        root / "runs", rf.HOLDS, extra_ours=True, calibrated=rf.CALIBRATED_BETTER
    )
    rf.write_robustness(root)  # found as RUNS/../robustness
    claims = lt_report.build_report(root / "runs", root / "report")
    return root, written, claims


@pytest.fixture
def fake_setup(tmp_path):
    sim = rf.write_fake_sim(tmp_path / "fake_lpv_sim", sys.executable)
    # Found by the default of --lpv-calibrate: next to lpv_sim.
    rf.write_fake_calibrate(tmp_path / "lpv_calibrate", sys.executable)
    scen = tmp_path / "scenarios"
    scen.mkdir()
    for s in ("paper_ramps", "paper_curve", "record_slope"):
        # (lpv_campaign reads the scenario and its robot file.)
        (scen / f"{s}.yaml").write_text("# fake scenario\nrobot: robot.yaml\n")
    (scen / "robot.yaml").write_text("chassis: {mass: 5.0}\n")
    faults = scen / "faults"
    faults.mkdir()
    for s, (comment, _) in rf.FAULTS.items():
        (faults / f"{s}.yaml").write_text(comment + "robot: ../robot.yaml\n")
    gains = tmp_path / "gains"
    gains.mkdir()
    for g in ("paper", "linear", "ours"):
        (gains / f"{g}.yaml").write_text("p_min: 0.2\np_max: 0.5\n")
    # The bad-input part: a fake of lpv_io_tests; the fuzz summary the report quotes is looked
    # for in tmp_path/fuzz-build (none unless a test writes one).
    io_tests = rf.write_fake_io_tests(tmp_path / "lpv_io_tests", sys.executable)
    argv = [
        "--io-tests",
        str(io_tests),
        "--fuzz-summary",
        str(tmp_path / "fuzz-build/fuzz-run/summary.json"),
        "--lpv-sim",
        str(sim),
        "--out",
        str(tmp_path / "out"),
        "--jobs",
        "2",
        "--scenarios",
        str(scen / "paper_ramps.yaml"),
        str(scen / "paper_curve.yaml"),
        "--gains-lpv",
        str(gains / "paper.yaml"),
        "--gains-linear",
        str(gains / "linear.yaml"),
        "--gains-ours",
        str(gains / "ours.yaml"),
        "--calibration-scenario",
        str(scen / "record_slope.yaml"),
        "--faults-dir",
        str(faults),
        "--campaign-scenario",
        str(scen / "paper_ramps.yaml"),
        "--campaign-seeds",
        "2",
        "--no-scheduling",  # its runs need the real scenario (test_scheduling.py)
        "--physics-seeds",
        "0",  # lpv_campaign --physics: test_physics_campaign.py
    ]
    return tmp_path, argv, gains
