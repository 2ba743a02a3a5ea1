"""lpv_sim as a user runs it: outputs, their format (docs/outputs.md) and its errors.

Needs the built binary: build/src/apps/lpv_sim, or the path in $LPV_SIM (skipped otherwise, so
that the Python tools can be tested without a C++ build).
"""
import csv
import json
import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LPV_SIM = Path(os.environ.get("LPV_SIM", ROOT / "build" / "src" / "apps" / "lpv_sim"))
SHORT = ROOT / "config" / "scenarios" / "short_test.yaml"

pytestmark = pytest.mark.skipif(not LPV_SIM.exists(), reason=f"{LPV_SIM} not built")


def documented_columns():
    """The trace.csv column names listed in docs/outputs.md, in order."""
    text = (ROOT / "docs" / "outputs.md").read_text()
    section = text.split("## `trace.csv`")[1].split("## ")[0]
    names = []
    for line in section.splitlines():
        if line.startswith("| `"):
            names += re.findall(r"`([a-z_0-9]+)`", line.split("|")[1])
    return names


def run(*args):
    return subprocess.run([str(LPV_SIM), *map(str, args)], capture_output=True, text=True)


def test_writes_the_documented_outputs(tmp_path):
    r = run("--scenario", SHORT, "--controller", "lpv", "--out", tmp_path, "--quiet")
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "trace.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == documented_columns()
    duration = json.loads((tmp_path / "metrics.json").read_text())["duration_s"]
    assert len(rows) - 1 == pytest.approx(duration / 0.01, abs=1)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    for key in ["rms_e1", "rms_e2", "rms_e3", "max_abs_e2", "ground_speed_rms_error",
                "pitch_rmse", "time_outside_polytope", "recovery_time", "wall_time_s",
                "real_time_factor"]:
        assert key in metrics, key
    imu = (tmp_path / "imu.csv").read_text().splitlines()
    assert imu[0] == "t,ax,ay,az,gx,gy,gz"
    assert len(imu) > 100
    assert not list(tmp_path.glob("*.tmp*")), "a temporary file was left behind"


def test_options_change_the_run(tmp_path):
    base = run("--scenario", SHORT, "--out", tmp_path / "a", "-q", "--duration", "3")
    other = run("--scenario", SHORT, "--out", tmp_path / "b", "-q", "--duration", "3",
                "--controller", "nonlinear", "--estimator", "accel", "--no-tilt-compensation",
                "--seed", "99")
    assert base.returncode == 0 and other.returncode == 0, base.stderr + other.stderr
    a = json.loads((tmp_path / "a" / "metrics.json").read_text())
    b = json.loads((tmp_path / "b" / "metrics.json").read_text())
    assert a["duration_s"] == pytest.approx(3.0, abs=0.011)
    assert (b["controller"], b["estimator"], b["tilt_compensation"], b["seed"]) == (
        "nonlinear", "accel", False, 99)
    assert a["rms_e2"] != b["rms_e2"]


def test_a_malformed_scenario_names_the_key_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    text = SHORT.read_text().replace("robot: ../robots/default.yaml",
                                     f"robot: {ROOT / 'config' / 'robots' / 'default.yaml'}")
    bad.write_text(text.replace("control_dt: 0.01", "control_dt: .nan"))
    out = tmp_path / "out"
    r = run("--scenario", bad, "--out", out, "-q")
    assert r.returncode != 0
    assert "bad.yaml" in r.stderr and "control_dt" in r.stderr, r.stderr
    assert not (out / "trace.csv").exists()


def test_bad_command_line_is_refused(tmp_path):
    r = run("--scenario", SHORT, "--out", tmp_path, "--controller", "pid")
    assert r.returncode != 0 and "controller" in r.stderr
