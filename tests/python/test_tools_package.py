"""The tools as the package lpv_tracker_tools: its entry points, the compatibility scripts at the
old paths tools/*.py, and the pieces that exist once (the run-name grammar, the trace reader)."""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from lpv_tracker_tools import paper_stage, runs

REPO = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((REPO / "tools/pyproject.toml").read_text())
SCRIPTS = PYPROJECT["project"]["scripts"]
#: tools/X.py -> its entry point.
WRAPPERS = {
    "lpv_synth.py": "lpv-synth",
    "reproduce.py": "lpv-reproduce",
    "plot_report.py": "lpv-report",
    "lpv_campaign.py": "lpv-campaign",
    "bag_metrics.py": "lpv-bag-metrics",
    "bag_to_imu_csv.py": "lpv-bag-to-imu-csv",
    "broad_eval.py": "lpv-broad-eval",
}
#: What tests/ros and bench/ros use of tools/bag_metrics.py, imported from tools/ by path.
BAG_METRICS_NAMES = (
    "read_rows",
    "compute_metrics",
    "control_period",
    "recording_problems",
    "expected_counts",
    "SUMMARY_TOPIC",
    "Row",
    "main",
    "reproduce_check",
    "record",
    "missing_rows",
)


def test_every_entry_point_names_a_main():
    assert set(SCRIPTS) == set(WRAPPERS.values())
    for name, target in SCRIPTS.items():
        module, func = target.split(":")
        assert callable(getattr(importlib.import_module(module), func)), name


@pytest.mark.parametrize("script", sorted(WRAPPERS))
def test_old_paths_still_run(script):
    """tools/X.py is a thin wrapper that calls the package's main: --help works as before."""
    path = REPO / "tools" / script
    assert len(path.read_text().splitlines()) < 30  # a wrapper, not a copy
    r = subprocess.run([sys.executable, str(path), "--help"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("usage: ")


@pytest.mark.parametrize("name", sorted(WRAPPERS.values()))
def test_installed_entry_points_run(name):
    exe = Path(sys.executable).parent / name
    if not exe.is_file():
        pytest.skip(f"{exe} not installed (scripts/setup.sh: pip install -e tools/)")
    r = subprocess.run([str(exe), "--help"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.mark.skipif(not os.access("/usr/bin/python3", os.X_OK), reason="no /usr/bin/python3")
def test_bag_metrics_imports_by_path_with_debians_python():
    """As tests/ros and bench/ros do: tools/ on sys.path, `import bag_metrics`, with Debian's
    interpreter (no numpy, no venv)."""
    code = (
        f"import sys; sys.path.insert(0, {str(REPO / 'tools')!r}); import bag_metrics as b; "
        f"missing = [n for n in {BAG_METRICS_NAMES!r} if not hasattr(b, n)]; "
        "assert not missing, missing; assert 'numpy' not in sys.modules; "
        "print(b.SUMMARY_TOPIC)"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    r = subprocess.run(
        ["/usr/bin/python3", "-c", code], capture_output=True, text=True, cwd="/", env=env
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "/lpv_tracker/recording"


def test_one_run_name_grammar():
    """reproduce's matrix and the report's design are the same names, and they parse back."""
    specs = paper_stage.build_matrix([Path("s.yaml")], Path("g"), Path("l"), Path("o"))
    names = [s.name for s in specs]
    assert names == list(runs.DESIGN_RUNS) + ["lpv-ours-comp-kf"]
    for name in names + list(runs.EXTRA_RUNS):
        c, comp, e = runs.parse_run_name(name)
        assert runs.run_name(c, comp, e) == name
    assert runs.parse_run_name("lpv-comp-nope") is None
    assert runs.parse_run_name("comp-kf") is None


def test_trace_reader_tolerant_and_strict(tmp_path):
    path = tmp_path / "trace.csv"
    header = ",".join(runs.TRACE_COLUMNS)
    row = ",".join(["0.5"] * len(runs.TRACE_COLUMNS))
    path.write_text(f"{header}\n{row}\n{row}\n")
    t = runs.read_trace(path)
    assert (t.rows, t.malformed, t.nonfinite) == (2, None, {})
    assert runs.load_trace(path)["e2"].tolist() == [0.5, 0.5]
    path.write_text(f"{header}\n{row}\nabc{row[3:]}\n{row},7\n")  # 'abc' and a row too long
    t = runs.read_trace(path)
    assert t.rows == 3 and t.nonfinite == {"t": 1} and "column t: 'abc'" in t.malformed
    with pytest.raises(runs.ReportError, match=r"trace.csv: cannot parse as numeric CSV: .*'abc'"):
        runs.load_trace(path)
    with pytest.raises(runs.MissingRunFile):
        runs.read_trace(tmp_path / "none.csv")


def test_a_preloaded_trace_is_taken_once_and_only_while_its_file_is_unchanged(tmp_path):
    # reproduce.py reads each run's trace ahead (runs.preload_trace) for the report's read.
    path = tmp_path / "trace.csv"
    header = ",".join(runs.TRACE_COLUMNS)
    path.write_text(f"{header}\n" + ",".join(["0.5"] * len(runs.TRACE_COLUMNS)) + "\n")
    runs.preload_trace(path)
    preloaded = runs._PRELOADED[path.resolve()][1]
    assert runs.read_trace(tmp_path / "." / "trace.csv").columns is preloaded.columns
    assert not runs._PRELOADED  # taken once: a second read reads the file
    assert runs.read_trace(path).columns is not preloaded.columns
    runs.preload_trace(path)
    path.write_text(f"{header}\n" + ",".join(["0.25"] * len(runs.TRACE_COLUMNS)) + "\n")
    assert runs.read_trace(path).columns["e2"].tolist() == [0.25]  # rewritten: read again
    runs.preload_trace(tmp_path / "none.csv")  # never raises; read_trace() does
    with pytest.raises(runs.MissingRunFile):
        runs.read_trace(tmp_path / "none.csv")
    runs.preload_trace(path)
    runs.clear_preloaded()
    assert not runs._PRELOADED


def test_ruff_format_and_lint_clean():
    """The tools package, its wrappers and these tests follow tools/pyproject.toml's ruff."""
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    if ruff is None:
        pytest.skip("ruff is not installed (tools/requirements.txt)")
    for cmd in (["format", "--check"], ["check"]):
        r = subprocess.run(
            [
                ruff,
                *cmd,
                "--config",
                "pyproject.toml",
                "lpv_tracker_tools",
                *WRAPPERS,
                "../tests/python",
            ],
            cwd=REPO / "tools",
            capture_output=True,
            text=True,
        )
        assert r.returncode == 0, r.stdout + r.stderr
