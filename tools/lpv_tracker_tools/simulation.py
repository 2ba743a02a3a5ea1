"""Running lpv_sim for the reproduction: one run's specification, its command line, running it
(never raising for a failing simulator), and finding the simulator."""

from __future__ import annotations

import dataclasses
import os
import shutil
import subprocess
import time
from pathlib import Path
from typing import Callable, Optional

from . import bounded_file
from .atomic_file import write_text_atomically
from .cli import UserError
from .project import REPO

DEFAULT_GAINS_LPV = REPO / "config/gains/paper.yaml"
DEFAULT_GAINS_OURS = REPO / "config/gains/paper_lpv.yaml"
DEFAULT_GAINS_LINEAR = REPO / "config/gains/linear.yaml"
STDERR_TAIL_LINES = 20


@dataclasses.dataclass
class RunSpec:
    scenario: Path
    name: str  # "<label>-<comp|nocomp>-<estimator>"
    label: str  # controller label: lpv, nonlinear, linear, lpv-ours
    controller: str  # lpv_sim --controller
    compensated: bool
    estimator: str  # lpv_sim --estimator
    gains: Optional[Path]
    calibration: Optional[Path] = None  # lpv_sim --calibration
    options: tuple = ()  # further lpv_sim options (the slope runs: --body-rate)
    root: Optional[Path] = None  # run directory root when not OUT/runs (slope runs: OUT/slopes)

    @property
    def stem(self) -> str:
        return self.scenario.stem


@dataclasses.dataclass
class RunResult:
    spec: RunSpec
    command: list
    returncode: Optional[int]
    wall_time_s: float
    stderr: str
    error: Optional[str]  # None when the run succeeded

    @property
    def ok(self) -> bool:
        return self.error is None


def command(
    lpv_sim: Path,
    spec: RunSpec,
    run_dir: Path,
    pose_source: Optional[str] = None,
    seed: Optional[int] = None,
    duration: Optional[float] = None,
) -> list:
    """The one lpv_sim command line of a run (paper matrix, calibration and fault runs); None
    leaves an option at lpv_sim's default (the scenario's seed and duration)."""
    cmd = [
        str(lpv_sim),
        "--scenario",
        str(spec.scenario),
        "--controller",
        spec.controller,
        "--out",
        str(run_dir),
        "--estimator",
        spec.estimator,
    ]
    if spec.gains is not None:
        cmd += ["--gains", str(spec.gains)]
    if spec.calibration is not None:
        cmd += ["--calibration", str(spec.calibration)]
    if not spec.compensated:
        cmd.append("--no-tilt-compensation")
    cmd += list(spec.options)
    if pose_source is not None:
        cmd += ["--pose-source", pose_source]
    if seed is not None:
        cmd += ["--seed", str(seed)]
    if duration is not None:
        cmd += ["--duration", repr(duration)]
    return cmd


def execute(spec: RunSpec, cmd: list, run_dir: Path, log: Path, timeout: float) -> RunResult:
    """Runs one simulation; never raises for a failing simulator (the failure is the result)."""
    if run_dir.exists():
        shutil.rmtree(run_dir)  # no stale outputs may survive a failed rerun
    run_dir.mkdir(parents=True)
    start = time.monotonic()
    error = None
    rc = None
    try:
        proc = subprocess.run(
            cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout
        )
        rc, stdout, stderr = proc.returncode, proc.stdout, proc.stderr
        if rc != 0:
            error = f"lpv_sim exited with status {rc}"
        else:
            absent = [f for f in ("trace.csv", "metrics.json") if not (run_dir / f).is_file()]
            if absent:
                error = f"lpv_sim exited 0 but did not write {', '.join(absent)} in {run_dir}"
    except subprocess.TimeoutExpired as exc:
        stdout = (
            exc.stdout.decode(errors="replace")
            if isinstance(exc.stdout, bytes)
            else (exc.stdout or "")
        )
        stderr = (
            exc.stderr.decode(errors="replace")
            if isinstance(exc.stderr, bytes)
            else (exc.stderr or "")
        )
        error = f"timed out after {timeout:g} s"
    except OSError as exc:
        stdout, stderr = "", str(exc)
        error = f"cannot start lpv_sim: {exc}"
    wall = time.monotonic() - start
    write_text_atomically(
        log,
        f"$ {' '.join(cmd)}\n# exit status: {rc}, wall time {wall:.2f} s\n"
        f"## stdout\n{stdout}\n## stderr\n{stderr}\n",
    )
    if error is not None and not any(run_dir.iterdir()):
        run_dir.rmdir()  # a failed run leaves no half-empty directory for the report to trip on
    return RunResult(spec, cmd, rc, wall, stderr, error)


def execute_then(
    after: Optional[Callable[[Path], None]],
    spec: RunSpec,
    cmd: list,
    run_dir: Path,
    log: Path,
    timeout: float,
) -> RunResult:
    """execute(), then after(run_dir) in the same thread once the run succeeded (reproduce.py
    reads the run's trace there, while the pool's other runs go on: issue 18)."""
    result = execute(spec, cmd, run_dir, log, timeout)
    if after is not None and result.ok:
        after(run_dir)
    return result


def find_lpv_sim() -> Optional[Path]:
    """$LPV_SIM, else the newest executable lpv_sim under REPO/build*/."""
    env = os.environ.get("LPV_SIM")
    if env:
        return Path(env)
    found = [
        p
        for d in REPO.glob("build*")
        if d.is_dir()
        for p in list(d.glob("src/apps/lpv_sim")) + list(d.glob("**/lpv_sim"))
        if p.is_file() and os.access(p, os.X_OK)
    ]
    return max(found, key=lambda p: p.stat().st_mtime) if found else None


def read_polytope(gains: Path) -> Optional[list]:
    """[p_min, p_max] from a gain file (docs/design.md section 6); None if it cannot be read."""
    try:
        doc = bounded_file.read_yaml(gains, bounded_file.MAX_CONFIG_BYTES)
        return [float(doc["p_min"]), float(doc["p_max"])]
    except (ImportError, UserError, KeyError, TypeError, ValueError):
        return None


def error_text(error: str, stderr: str) -> str:
    """A failure for a manifest: the error and the last 3 lines of stderr."""
    return f"{error}; stderr: " + " | ".join(stderr.strip().splitlines()[-3:])


def warnings_in(stderr: str) -> list:
    """The lines of stderr that are warnings."""
    return [ln.strip() for ln in stderr.splitlines() if "warning" in ln.lower()]


def stderr_tail(stderr: str, indent: str = "      ") -> str:
    """The last STDERR_TAIL_LINES lines of stderr, indented, for the console."""
    tail = "\n".join(stderr.rstrip().splitlines()[-STDERR_TAIL_LINES:])
    return "\n".join(f"{indent}{line}" for line in (tail or "(empty)").splitlines())
