"""The paper stage of the reproduction: the experiment matrix of lpv_sim runs, the calibration
of the pitch filter (a recording, lpv_calibrate) and the calibrated reruns, run in parallel,
and OUT/runs/manifest.json."""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import os
import subprocess
import time
from pathlib import Path
from typing import Callable, Optional

from . import bounded_file
from .atomic_file import write_text_atomically
from .cli import UserError
from .runs import CALIBRATED, DESIGN, OURS, run_name
from .simulation import (
    RunResult,
    RunSpec,
    error_text,
    execute,
    execute_then,
    stderr_tail,
    warnings_in,
)


def build_matrix(
    scenarios: list, gains_lpv: Path, gains_linear: Path, gains_ours: Optional[Path]
) -> list:
    """The one-factor-at-a-time design (runs.DESIGN) on every scenario, plus lpv-ours."""
    specs = []
    for sc in scenarios:
        for label, comp, est in DESIGN:
            gains = {"lpv": gains_lpv, "linear": gains_linear}.get(label)
            specs.append(RunSpec(sc, run_name(label, comp, est), label, label, comp, est, gains))
        if gains_ours is not None:
            specs.append(
                RunSpec(sc, run_name(OURS, True, "kf"), OURS, "lpv", True, "kf", gains_ours)
            )
    return specs


def calibrated_specs(scenarios: list, gains_lpv: Path, calibration: Path) -> list:
    """The baseline (lpv, compensated, kf) with the calibrated filter, on every scenario."""
    return [
        RunSpec(
            sc, run_name("lpv", True, CALIBRATED), "lpv", "lpv", True, "kf", gains_lpv, calibration
        )
        for sc in scenarios
    ]


@dataclasses.dataclass
class CalibrationResult:
    recording: Optional[RunResult]
    command: list  # lpv_calibrate's
    returncode: Optional[int]
    wall_time_s: float
    stdout: str
    stderr: str
    error: Optional[str]  # None when calibration.yaml was written

    @property
    def ok(self) -> bool:
        return self.error is None

    @property
    def failed_command(self) -> list:
        """The command that failed: the recording's, or lpv_calibrate's."""
        if self.recording is not None and not self.recording.ok:
            return self.recording.command
        return self.command

    def manifest_entry(self, scenario: Path, skip: float, cal_file: Path, logs: Path) -> dict:
        rec = self.recording
        return {
            "scenario_file": str(scenario),
            "recording": str(cal_file.parent / "recording"),
            "recording_command": rec.command if rec else None,
            "recording_wall_time_s": rec.wall_time_s if rec else None,
            "skip_s": skip,
            "command": self.command,
            "returncode": self.returncode,
            "wall_time_s": self.wall_time_s,
            "file": str(cal_file),
            "ok": self.ok,
            "summary": self.stdout.strip().splitlines(),
            "warnings": warnings_in(self.stderr),
            "error": None if self.ok else error_text(self.error, self.stderr),
            "logs": [str(logs / "recording.log"), str(logs / "lpv_calibrate.log")],
        }


def calibrate(
    lpv_sim: Path,
    lpv_calibrate: Path,
    scenario: Path,
    skip: float,
    out: Path,
    logs: Path,
    timeout: float,
) -> CalibrationResult:
    """Records `scenario` into OUT/recording, then fits OUT/calibration.yaml to its imu.csv. Never
    raises for a failing tool; a stale calibration.yaml is removed first."""
    cal_file = out / "calibration.yaml"
    if cal_file.exists():
        cal_file.unlink()  # a failed calibration must not leave an old file for the runs
    rec_dir = out / "recording"
    cal_cmd = [
        str(lpv_calibrate),
        "--imu",
        str(rec_dir / "imu.csv"),
        "--skip",
        repr(skip),
        "--out",
        str(cal_file),
    ]
    if not (lpv_calibrate.is_file() and os.access(lpv_calibrate, os.X_OK)):
        return CalibrationResult(
            None,
            cal_cmd,
            None,
            0.0,
            "",
            "",
            f"lpv_calibrate {lpv_calibrate} is not an executable file (it is built only when "
            "Ceres is found); pass --lpv-calibrate PATH, or --no-calibration",
        )
    spec = RunSpec(scenario, "recording", "lpv", "lpv", True, "kf", None)
    rec_cmd = [str(lpv_sim), "--scenario", str(scenario), "--out", str(rec_dir)]
    rec = execute(spec, rec_cmd, rec_dir, logs / "recording.log", timeout)
    if not rec.ok:
        return CalibrationResult(
            rec, cal_cmd, None, 0.0, "", rec.stderr, f"recording failed: {rec.error}"
        )
    if not (rec_dir / "imu.csv").is_file():
        return CalibrationResult(
            rec, cal_cmd, None, 0.0, "", "", f"recording wrote no {rec_dir / 'imu.csv'}"
        )
    start = time.monotonic()
    rc, stdout, stderr, error = None, "", "", None
    try:
        proc = subprocess.run(
            cal_cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout
        )
        rc, stdout, stderr = proc.returncode, proc.stdout, proc.stderr
        if rc != 0:
            error = f"lpv_calibrate exited with status {rc}"
        elif not cal_file.is_file():
            error = f"lpv_calibrate exited 0 but did not write {cal_file}"
    except subprocess.TimeoutExpired:
        error = f"lpv_calibrate timed out after {timeout:g} s"
    except OSError as exc:
        stderr, error = str(exc), f"cannot start lpv_calibrate: {exc}"
    wall = time.monotonic() - start
    write_text_atomically(
        logs / "lpv_calibrate.log",
        f"$ {' '.join(cal_cmd)}\n# exit status: {rc}, wall time {wall:.2f} s\n"
        f"## stdout\n{stdout}\n## stderr\n{stderr}\n",
    )
    return CalibrationResult(rec, cal_cmd, rc, wall, stdout, stderr, error)


@dataclasses.dataclass
class MatrixResult:
    results: list  # RunResult, in the order of the specs
    calibration: Optional[CalibrationResult]  # None: --no-calibration
    wall_time_s: float


def run_matrix(
    jobs: list,
    cal_jobs: list,
    runs_dir: Path,
    logs_dir: Path,
    n_parallel: int,
    timeout: float,
    calibration: Optional[tuple] = None,
    cal_file: Optional[Path] = None,
    pool: Optional[concurrent.futures.Executor] = None,
    then: Optional[Callable] = None,
    after_run: Optional[Callable[[Path], None]] = None,
) -> MatrixResult:
    """Runs the (spec, command) jobs, n_parallel at a time, printing each outcome. With
    `calibration` (the arguments of calibrate(), which writes `cal_file`) the calibration goes
    first and the cal_jobs are queued once it succeeded. `pool`: run them there (shared with
    other work) instead of a pool of n_parallel; `then(pool)` is called once the jobs are
    queued (with the calibrated runs: once the calibration ended), to queue more work behind
    them (the scheduling stage). `after_run(run_dir)`: called in the pool's thread after each
    successful run (simulation.execute_then)."""
    n_total = len(jobs) + len(cal_jobs)
    results = []
    cal_result: Optional[CalibrationResult] = None
    start = time.monotonic()

    def submit_run(pool, s, cmd):
        return pool.submit(
            execute_then,
            after_run,
            s,
            cmd,
            (s.root or runs_dir) / s.stem / s.name,
            logs_dir / s.stem / f"{s.name}.log",
            timeout,
        )

    with contextlib.ExitStack() as stack:
        if pool is None:
            pool = stack.enter_context(
                concurrent.futures.ThreadPoolExecutor(max_workers=n_parallel)
            )
        pending = set()
        cal_future = None
        if calibration is not None:
            # First in the queue: the calibrated runs can only start once it is done.
            cal_future = pool.submit(calibrate, *calibration)
            pending.add(cal_future)
        pending |= {submit_run(pool, s, cmd) for s, cmd in jobs}
        if then is not None and cal_future is None:
            then(pool)
        while pending:
            done, pending = concurrent.futures.wait(
                pending, return_when=concurrent.futures.FIRST_COMPLETED
            )
            for fut in done:
                if fut is cal_future:
                    cal_result = fut.result()
                    _print_calibration(cal_result, cal_file, len(cal_jobs))
                    if cal_result.ok:
                        pending |= {submit_run(pool, s, cmd) for s, cmd in cal_jobs}
                    if then is not None:  # behind every run of the matrix
                        then(pool)
                    continue
                r = fut.result()
                results.append(r)
                _print_run(r, len(results), n_total)
    order = {id(s): i for i, (s, _) in enumerate(jobs + cal_jobs)}
    results.sort(key=lambda r: order[id(r.spec)])
    return MatrixResult(results, cal_result, time.monotonic() - start)


def _print_calibration(cal: CalibrationResult, cal_file: Path, n_cal_jobs: int) -> None:
    if cal.ok:
        rec_wall = cal.recording.wall_time_s if cal.recording else 0.0
        print(
            f"[cal  ] ok     calibration: recording ({rec_wall:.1f} s), "
            f"lpv_calibrate ({cal.wall_time_s:.2f} s) -> {cal_file}",
            flush=True,
        )
        return
    print(
        f"[cal  ] FAILED calibration: {cal.error}; the "
        f"{n_cal_jobs} calibrated runs are skipped\n    command: "
        + " ".join(cal.failed_command)
        + "\n    stderr:\n"
        + stderr_tail(cal.stderr),
        flush=True,
    )


def _print_run(r: RunResult, n_done: int, n_total: int) -> None:
    tag = "ok    " if r.ok else "FAILED"
    print(
        f"[{n_done:2d}/{n_total}] {tag} {r.spec.stem}/{r.spec.name}  ({r.wall_time_s:.1f} s)",
        flush=True,
    )
    if not r.ok:
        print(
            f"    {r.error}\n    command: {' '.join(r.command)}\n    stderr:\n"
            + stderr_tail(r.stderr),
            flush=True,
        )


def sum_of_run_times(metric_files: list) -> float:
    """The sum of lpv_sim's own loop times (metrics.json wall_time_s) of the runs."""
    total = 0.0
    for path in metric_files:
        try:
            total += float(bounded_file.read_json(path).get("wall_time_s") or 0.0)
        except (UserError, AttributeError, TypeError, ValueError):
            pass
    return total


def run_entry(r: RunResult, logs_dir: Path) -> dict:
    """One run of OUT/runs/manifest.json."""
    return {
        "scenario": r.spec.stem,
        "scenario_file": str(r.spec.scenario),
        "name": r.spec.name,
        "controller": r.spec.label,
        "tilt_compensation": r.spec.compensated,
        "estimator": r.spec.estimator,
        "gains": str(r.spec.gains) if r.spec.gains else None,
        "calibration": str(r.spec.calibration) if r.spec.calibration else None,
        "command": r.command,
        "returncode": r.returncode,
        "wall_time_s": r.wall_time_s,
        "ok": r.ok,
        "warnings": warnings_in(r.stderr),
        "error": None if r.ok else error_text(r.error, r.stderr),
        "log": str(logs_dir / r.spec.stem / f"{r.spec.name}.log"),
    }
