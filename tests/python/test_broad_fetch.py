"""scripts/fetch_broad.sh without the network: from a local copy through file:// URLs, and the
clear failure when the source cannot be reached (a closed loopback port)."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "fetch_broad.sh"
TRIALS = (
    "02_undisturbed_slow_rotation_B",
    "07_undisturbed_fast_rotation_B",
    "10_undisturbed_slow_translation_A",
    "15_undisturbed_fast_translation_A",
    "24_disturbed_tapping_A",
)
pytestmark = pytest.mark.skipif(shutil.which("curl") is None, reason="curl not installed")


def fake_source(root: Path, mat_header: bytes = b"MATLAB 5.0 MAT-file") -> Path:
    for name in (
        "README.md",
        "LICENSE",
        "data_mat/trials.json",
        "example_code/LICENSE",
        "example_code/broad_utils.py",
        "example_code/out/results_madgwick_average_rmse.json",
        "example_code/out/results_mahony_average_rmse.json",
    ):
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(f"{name}\n")
    for t in TRIALS:
        (root / "data_mat" / f"{t}.mat").write_bytes(mat_header + b" fake")
    return root


def run(dest: Path, url: str):
    env = {"PATH": "/usr/bin:/bin", "BROAD_URL": url}
    return subprocess.run([str(SCRIPT), str(dest)], capture_output=True, text=True, env=env)


def test_fetches_the_five_trials_from_a_source(tmp_path):
    src = fake_source(tmp_path / "src")
    r = run(tmp_path / "data", f"file://{src}")
    assert r.returncode == 0, r.stderr
    for t in TRIALS:
        assert (tmp_path / "data" / "data_mat" / f"{t}.mat").read_bytes().startswith(b"MATLAB")
    assert (tmp_path / "data" / "LICENSE").is_file()
    assert not list((tmp_path / "data").rglob("*.part"))


def test_refuses_what_is_not_a_matlab_file(tmp_path):
    src = fake_source(tmp_path / "src", mat_header=b"version https://git-lfs")
    r = run(tmp_path / "data", f"file://{src}")
    assert r.returncode == 1
    assert "is not a Matlab file" in r.stderr
    assert not list((tmp_path / "data").rglob("*.mat*"))


def test_offline_fails_with_a_clear_message(tmp_path):
    r = run(tmp_path / "data", "http://127.0.0.1:9")  # discard port: nothing listens
    assert r.returncode == 1
    assert (
        "fetch_broad.sh: error: cannot download http://127.0.0.1:9/README.md (offline" in r.stderr
    )
