#!/usr/bin/env python3
"""Reproduce the paper's simulations (section 5): run the experiment matrix with lpv_sim, then
write the figures and report with plot_report.py.

Design: one factor at a time around the baseline `lpv-comp-kf` (LPV controller with the
published gain, tilt compensation on, Kalman pitch estimate). For every scenario:

* the three controllers (lpv, nonlinear, linear), each with and without tilt compensation
  (estimator kf): 6 runs;
* the LPV controller with compensation and each other pitch estimator (accel, gyro, truth):
  3 runs;
* extra: `lpv-ours-comp-kf`, the LPV controller with our synthesised gain (--gains-ours),
  when that gain file exists;
* calibration: lpv_sim records config/calibration/record_slope.yaml into
  OUT/calibration/recording/, lpv_calibrate fits the pitch filter to its imu.csv (--skip 2 s,
  the start-up) into OUT/calibration/calibration.yaml, and the baseline is rerun on every
  scenario with `--calibration` that file: `lpv-comp-kfcal`. The recording runs in parallel with
  the matrix; the calibrated runs are queued as soon as the calibration is written.

Robustness stage (after the paper matrix, timed separately; --no-robustness skips it):

* every fault scenario (config/scenarios/faults/*.yaml, --faults-dir) with the three controllers,
  seed 1, into OUT/robustness/faults/<scenario>/<controller>/ (trace.csv is scanned for
  non-finite values in every column);
* a Monte Carlo campaign of lpv, nonlinear and linear over seeds 1..N (--campaign-seeds, default
  100) on paper_ramps (--campaign-scenario) by tools/lpv_campaign.py, into
  OUT/robustness/campaign/ (summary.md, summary.json, summary.png);
* bad input: the malformed-file corpus test (tests/io/test_malformed_corpus.cpp, gtest filter
  MALFORMED_FILTER of lpv_io_tests, --io-tests; default: BUILD/tests/lpv_io_tests next to
  lpv_sim's build) is run, its gtest JSON read and the corpus files it loads
  (tests/fuzz/corpus/<loader>/ of the binary's source tree) counted per loader, into
  OUT/robustness/malformed/; skipped (and the report says so) when the binary is not built;
* OUT/robustness/manifest.json records the commands, outcomes and wall times, and where the
  latest fuzz summary is (--fuzz-summary).

Fuzzing is test-suite work, not part of this job: scripts/test.sh runs scripts/fuzz.sh (a clang
build of the libFuzzer harnesses), which writes BUILD/fuzz-run/summary.json. The report quotes
the latest one (--fuzz-summary, default $LPV_FUZZ_BUILD/fuzz-run/summary.json, else
REPO/build-fuzz/fuzz-run/summary.json) with its file and time when it exists, and says that
fuzzing was not run otherwise; what it quotes never changes this job's exit status.

It ignores --seed, --duration and --pose-source (each fault scenario states its own expectation).
On 2 shared cores it takes about 2 minutes (18 fault runs ~5 s, then 300 campaign runs ~2 min;
132 s measured), the paper matrix about 10-20 s.

With the two paper scenarios that is 2 x (6 + 3) = 18 runs (+ 2 lpv-ours + 2 kfcal + the
recording). Run directories: OUT/runs/<scenario stem>/<controller>-<comp|nocomp>-<estimator>/;
lpv_sim's stdout/stderr go to OUT/logs/<scenario stem>/<run>.log (the calibration's to
OUT/logs/calibration/); OUT/runs/manifest.json records the commands and outcomes; the report goes
to OUT/report/.

A failed run is reported with its stderr; the others still run, the report is still written
(listing the failed run), and the script exits with status 1. A failed recording or calibration
is reported the same way: the matrix still runs, the calibrated runs are left out (the report
says why) and the exit status is 1. A failed fault run (non-zero exit, timeout, missing
outputs, or a non-finite value in its trace.csv or metrics.json) or campaign run is counted and
reported, the others go on, and the exit status is 1. So is a malformed-corpus test that fails
or crashes.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Optional

from lpv_tracker_tools.atomic_file import write_text_atomically

REPO = Path(__file__).resolve().parent.parent
CONTROLLERS = ("lpv", "nonlinear", "linear")
ESTIMATORS = ("kf", "accel", "gyro", "truth")
DEFAULT_SCENARIOS = [
    REPO / "config/scenarios/paper_ramps.yaml",
    REPO / "config/scenarios/paper_curve.yaml",
]
DEFAULT_GAINS_LPV = REPO / "config/gains/paper.yaml"
DEFAULT_GAINS_OURS = REPO / "config/gains/paper_lpv.yaml"
DEFAULT_GAINS_LINEAR = REPO / "config/gains/linear.yaml"
DEFAULT_CALIBRATION_SCENARIO = REPO / "config/calibration/record_slope.yaml"
DEFAULT_FAULTS_DIR = REPO / "config/scenarios/faults"
DEFAULT_CAMPAIGN_SCENARIO = REPO / "config/scenarios/paper_ramps.yaml"
DEFAULT_CAMPAIGN_SEEDS = 100
#: Seed of every fault-scenario run.
FAULT_SEED = 1
#: The loaders of lpv_tracker_io: each has a malformed-file corpus tests/fuzz/corpus/<loader>/
#: (and a libFuzzer harness tests/fuzz/fuzz_<loader>_file.cpp, run by scripts/test.sh).
LOADERS = ("gain", "robot", "scenario", "calibration")
#: The malformed-corpus tests (tests/io/test_malformed_corpus.cpp) in lpv_io_tests.
MALFORMED_FILTER = "Loaders/MalformedCorpus.*:MalformedCorpus.*"
#: Wall-time limit of the malformed-corpus test binary [s].
MALFORMED_TIMEOUT_S = 300.0
#: lpv_campaign progress lines printed every this many runs.
CAMPAIGN_PROGRESS_EVERY = 50
#: Start-up dropped from the recording by lpv_calibrate --skip [s] (README: "Calibrating").
DEFAULT_CALIBRATION_SKIP = 2.0
#: Estimator part of the run name of the baseline rerun with the calibrated filter.
CALIBRATED = "kfcal"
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


def build_matrix(
    scenarios: list, gains_lpv: Path, gains_linear: Path, gains_ours: Optional[Path]
) -> list:
    """The one-factor-at-a-time design (see the module docstring)."""
    specs = []
    for sc in scenarios:
        design = [(c, comp, "kf") for c in CONTROLLERS for comp in (True, False)]
        design += [("lpv", True, e) for e in ESTIMATORS if e != "kf"]
        for label, comp, est in design:
            gains = {"lpv": gains_lpv, "linear": gains_linear}.get(label)
            specs.append(RunSpec(sc, run_name(label, comp, est), label, label, comp, est, gains))
        if gains_ours is not None:
            specs.append(
                RunSpec(
                    sc, run_name("lpv-ours", True, "kf"), "lpv-ours", "lpv", True, "kf", gains_ours
                )
            )
    return specs


def run_name(label: str, compensated: bool, estimator: str) -> str:
    return f"{label}-{'comp' if compensated else 'nocomp'}-{estimator}"


def command(lpv_sim: Path, spec: RunSpec, run_dir: Path, args: argparse.Namespace) -> list:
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
    if args.pose_source is not None:
        cmd += ["--pose-source", args.pose_source]
    if args.seed is not None:
        cmd += ["--seed", str(args.seed)]
    if args.duration is not None:
        cmd += ["--duration", repr(args.duration)]
    return cmd


def calibrated_specs(scenarios: list, gains_lpv: Path, calibration: Path) -> list:
    """The baseline (lpv, compensated, kf) with the calibrated filter, on every scenario."""
    return [
        RunSpec(sc, run_name("lpv", True, CALIBRATED), "lpv", "lpv", True, "kf", gains_lpv,
                calibration)  # fmt: skip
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
            "warnings": [ln.strip() for ln in self.stderr.splitlines() if "warning" in ln.lower()],
            "error": (
                None
                if self.ok
                else f"{self.error}; stderr: " + " | ".join(self.stderr.strip().splitlines()[-3:])
            ),
            "logs": [str(logs / "recording.log"), str(logs / "lpv_calibrate.log")],
        }


def calibrate(
    lpv_sim: Path, lpv_calibrate: Path, scenario: Path, skip: float, out: Path, logs: Path,
    timeout: float,
) -> CalibrationResult:  # fmt: skip
    """Records `scenario` into OUT/recording, then fits OUT/calibration.yaml to its imu.csv. Never
    raises for a failing tool; a stale calibration.yaml is removed first."""
    cal_file = out / "calibration.yaml"
    if cal_file.exists():
        cal_file.unlink()  # a failed calibration must not leave an old file for the runs
    rec_dir = out / "recording"
    cal_cmd = [str(lpv_calibrate), "--imu", str(rec_dir / "imu.csv"), "--skip", repr(skip),
               "--out", str(cal_file)]  # fmt: skip
    if not (lpv_calibrate.is_file() and os.access(lpv_calibrate, os.X_OK)):
        return CalibrationResult(
            None, cal_cmd, None, 0.0, "", "",
            f"lpv_calibrate {lpv_calibrate} is not an executable file (it is built only when "
            "Ceres is found); pass --lpv-calibrate PATH, or --no-calibration",
        )  # fmt: skip
    spec = RunSpec(scenario, "recording", "lpv", "lpv", True, "kf", None)
    rec_cmd = [str(lpv_sim), "--scenario", str(scenario), "--out", str(rec_dir)]
    rec = execute(spec, rec_cmd, rec_dir, logs / "recording.log", timeout)
    if not rec.ok:
        return CalibrationResult(rec, cal_cmd, None, 0.0, "", rec.stderr,
                                 f"recording failed: {rec.error}")  # fmt: skip
    if not (rec_dir / "imu.csv").is_file():
        return CalibrationResult(rec, cal_cmd, None, 0.0, "", "",
                                 f"recording wrote no {rec_dir / 'imu.csv'}")  # fmt: skip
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


# ---- robustness stage: fault scenarios and the Monte Carlo campaign ---------------------------


def fault_specs(faults: list, gains_lpv: Path, gains_linear: Path) -> list:
    """Every fault scenario with every controller (Kalman pitch, tilt compensation)."""
    return [
        RunSpec(sc, c, c, c, True, "kf", {"lpv": gains_lpv, "linear": gains_linear}.get(c))
        for sc in faults
        for c in CONTROLLERS
    ]


def fault_command(lpv_sim: Path, spec: RunSpec, run_dir: Path) -> list:
    cmd = [str(lpv_sim), "--scenario", str(spec.scenario), "--controller", spec.controller,
           "--out", str(run_dir), "--seed", str(FAULT_SEED)]  # fmt: skip
    if spec.gains is not None:
        cmd += ["--gains", str(spec.gains)]
    return cmd


def campaign_command(args: argparse.Namespace, lpv_sim: Path, out: Path) -> list:
    """tools/lpv_campaign.py over seeds 1..--campaign-seeds for the three controllers; a gain
    file other than lpv_sim's default is passed as NAME:GAINFILE."""
    ctrls = []
    for c in CONTROLLERS:
        gains = {"lpv": args.gains_lpv, "linear": args.gains_linear}.get(c)
        default = {"lpv": DEFAULT_GAINS_LPV, "linear": DEFAULT_GAINS_LINEAR}.get(c)
        same = gains is None or gains.resolve() == default.resolve()
        ctrls.append(c if same else f"{c}:{gains.resolve()}")
    return [sys.executable, str(REPO / "tools" / "lpv_campaign.py"),
            "--scenario", str(args.campaign_scenario.resolve()), "--controllers", *ctrls,
            "--seeds", "1", str(args.campaign_seeds), "--jobs", str(args.jobs),
            "--out", str(out), "--lpv-sim", str(lpv_sim), "--timeout", repr(args.timeout)]  # fmt: skip


def run_campaign(cmd: list, out: Path, log: Path) -> dict:
    """Runs lpv_campaign, streaming its progress (every CAMPAIGN_PROGRESS_EVERY runs and every
    failure) and its whole output to `log`. Never raises for a failing tool."""
    if out.exists():
        shutil.rmtree(out)  # the summary globs every run file: no stale seeds may survive
    log.parent.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    lines, rc, error = [], None, None
    try:
        with subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True) as proc:  # fmt: skip
            for line in proc.stdout:
                lines.append(line)
                head = line.split("]", 1)[0]
                if "run failed" in line:
                    print(f"[camp ] FAILED {line.strip()}", flush=True)
                elif head.startswith("[") and "/" in head:
                    n = head[1:].split("/")[0]
                    if n.isdigit() and int(n) % CAMPAIGN_PROGRESS_EVERY == 0:
                        print(f"[camp ] {line.strip()}", flush=True)
            rc = proc.wait()
        if rc != 0:
            error = f"lpv_campaign exited with status {rc}"
            if not (out / "summary.json").is_file():
                error += " and wrote no summary.json"
    except OSError as exc:
        error = f"cannot start lpv_campaign: {exc}"
    wall = time.monotonic() - start
    write_text_atomically(log, f"$ {' '.join(cmd)}\n# exit status: {rc}, wall time {wall:.2f} s\n"
                            + "".join(lines))  # fmt: skip
    failed = None
    try:
        with open(out / "summary.json", encoding="utf-8") as f:
            ctrls = json.load(f)["controllers"]
        failed = sum(int(e["failed"]) for e in ctrls.values())
        runs = sum(int(e["runs"]) for e in ctrls.values())
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        runs = None
        if error is None:
            error = f"lpv_campaign exited 0 but {out / 'summary.json'} is unreadable"
    return {"command": cmd, "returncode": rc, "wall_time_s": wall, "out": str(out),
            "log": str(log), "runs": runs, "failed": failed, "ok": error is None,
            "error": error,
            "tail": [ln.rstrip() for ln in lines[-STDERR_TAIL_LINES:]]}  # fmt: skip


def check_outputs(r: RunResult, run_dir: Path) -> dict:
    """Non-finite values in a finished fault run's trace.csv (every column) and metrics.json;
    the trace's rows, and the cells and non-finite cells of its command and estimate columns
    (plot_report.OUTPUT_COLUMNS present in it)."""
    import plot_report  # the same scan as the report's

    try:
        scan = plot_report.scan_run_outputs(run_dir)
    except plot_report.ReportError as exc:
        return {"error": str(exc)}
    return {"nonfinite_trace": scan.nonfinite_trace, "nonfinite_metrics": scan.nonfinite_metrics,
            "rows": scan.rows, "output_cells": scan.output_cells,
            "nonfinite_outputs": scan.nonfinite_outputs}  # fmt: skip


# ---- bad input: the malformed-file corpus test ------------------------------------------------


def find_io_tests(lpv_sim: Path) -> Path:
    """lpv_io_tests of lpv_sim's build tree (BUILD/src/apps/lpv_sim -> BUILD/tests/)."""
    return lpv_sim.parent.parent.parent / "tests" / "lpv_io_tests"


def corpus_dir_of(binary: Path) -> Path:
    """tests/fuzz/corpus of the source tree `binary` was built from (CMAKE_HOME_DIRECTORY in its
    build tree's CMakeCache.txt; the test reads the corpus from there), else of REPO."""
    for d in list(binary.resolve().parents)[:4]:
        cache = d / "CMakeCache.txt"
        if cache.is_file():
            for line in cache.read_text(encoding="utf-8", errors="replace").splitlines():
                if line.startswith("CMAKE_HOME_DIRECTORY:"):
                    return Path(line.split("=", 1)[1].strip()) / "tests/fuzz/corpus"
            break
    return REPO / "tests/fuzz/corpus"


def count_corpus(corpus: Path) -> dict:
    """{loader: {files, malformed, valid}} of the corpus, read as the test reads it: every
    regular file directly in corpus/<loader>/; its first line '# expect: ok' marks a valid file
    (it must load), anything else a malformed one (it must give a ConfigError)."""
    out = {}
    for loader in LOADERS:
        d = corpus / loader
        files = sorted(f for f in d.iterdir() if f.is_file()) if d.is_dir() else []
        valid = 0
        for f in files:
            with open(f, "rb") as fh:
                valid += fh.readline().rstrip(b"\r\n") == b"# expect: ok"
        out[loader] = {"files": len(files), "malformed": len(files) - valid, "valid": valid}
    return out


def run_malformed(binary: Optional[Path], out: Path, log: Path) -> dict:
    """Runs the malformed-corpus tests of `binary` (lpv_io_tests) with gtest JSON output into
    OUT/gtest.json; per loader: the corpus counts and whether each test passed. Never raises for a
    failing binary; a missing one is 'skipped'."""
    entry = {"binary": str(binary) if binary else None, "filter": MALFORMED_FILTER,
             "command": None, "returncode": None, "wall_time_s": 0.0, "skipped": None,
             "ok": False, "crashed": False, "error": None, "corpus": None, "loaders": {},
             "tests": 0, "failed_tests": [], "log": str(log)}  # fmt: skip
    if binary is None or not (binary.is_file() and os.access(binary, os.X_OK)):
        entry["skipped"] = (f"{binary} is not built (the tests are: LPV_TRACKER_TESTS=ON, "
                            "target lpv_io_tests); pass --io-tests PATH")  # fmt: skip
        return entry
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    corpus = corpus_dir_of(binary)
    entry["corpus"] = str(corpus)
    gtest_json = out / "gtest.json"
    cmd = [str(binary), f"--gtest_filter={MALFORMED_FILTER}", f"--gtest_output=json:{gtest_json}"]
    entry["command"] = cmd
    start = time.monotonic()
    rc, stdout, stderr, error = None, "", "", None
    try:
        proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                              timeout=MALFORMED_TIMEOUT_S)  # fmt: skip
        rc, stdout, stderr = proc.returncode, proc.stdout, proc.stderr
    except subprocess.TimeoutExpired:
        error = f"{binary.name} timed out after {MALFORMED_TIMEOUT_S:g} s"
    except OSError as exc:
        error = f"cannot start {binary}: {exc}"
    entry["wall_time_s"] = wall = time.monotonic() - start
    entry["returncode"] = rc
    write_text_atomically(log, f"$ {' '.join(cmd)}\n# exit status: {rc}, wall time {wall:.2f} s\n"
                            f"## stdout\n{stdout}\n## stderr\n{stderr}\n")  # fmt: skip
    if rc is not None and rc < 0:
        entry["crashed"] = True
        error = f"{binary.name} killed by signal {-rc}"
    results = {}  # "Suite.Test" -> list of failure messages
    try:
        with open(gtest_json, encoding="utf-8") as f:
            doc = json.load(f)
        for suite in doc.get("testsuites") or []:
            for t in suite.get("testsuite") or []:
                if t.get("result", "COMPLETED") == "SKIPPED" or t.get("status") == "NOTRUN":
                    continue
                results[f"{suite['name']}.{t['name']}"] = [
                    str(x.get("failure", "")).strip().splitlines()[0][:300]
                    for x in t.get("failures") or [] if str(x.get("failure", "")).strip()
                ]  # fmt: skip
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        if error is None:
            error = (f"{binary.name} exited with status {rc} and wrote no readable {gtest_json} "
                     f"({exc})")  # fmt: skip
    entry["tests"] = len(results)
    entry["failed_tests"] = sorted(k for k, v in results.items() if v)
    counts = count_corpus(corpus)
    for loader in LOADERS:
        own = results.get(f"Loaders/MalformedCorpus.EveryFileGivesTheExpectedConfigError/{loader}")
        cross = results.get(f"Loaders/MalformedCorpus.OtherLoadersGiveOnlyConfigErrors/{loader}")
        cats = results.get(f"Loaders/MalformedCorpus.CoversEveryCategory/{loader}")
        c = counts[loader]
        entry["loaders"][loader] = {
            **c,
            # Corpus files of the other loaders fed to this one (each must be a ConfigError).
            "cross_fed": sum(counts[o]["files"] for o in LOADERS if o != loader),
            "expected_outcomes": None if own is None else not own,
            "cross_fed_rejected": None if cross is None else not cross,
            "categories_covered": None if cats is None else not cats,
            "failures": (own or []) + (cross or []) + (cats or []),
        }
    if error is None:
        missing = [lo for lo, e in entry["loaders"].items() if e["expected_outcomes"] is None]
        empty = [lo for lo, e in entry["loaders"].items() if e["files"] == 0]
        if rc != 0 or entry["failed_tests"]:
            error = (f"{binary.name} exited with status {rc}; failed: "
                     + (", ".join(entry["failed_tests"]) or "(none reported)"))  # fmt: skip
        elif missing:
            error = (f"no malformed-corpus test ran for {', '.join(missing)} (filter "
                     f"{MALFORMED_FILTER})")  # fmt: skip
        elif empty:
            error = f"empty corpus for {', '.join(empty)} in {corpus}"
    entry["error"] = error
    entry["ok"] = error is None
    return entry


def default_fuzz_summary() -> Path:
    """Where scripts/fuzz.sh (run by scripts/test.sh) leaves its summary: BUILD/fuzz-run/ of its
    build directory, $LPV_FUZZ_BUILD or REPO/build-fuzz."""
    return Path(os.environ.get("LPV_FUZZ_BUILD") or REPO / "build-fuzz") / "fuzz-run/summary.json"


def robustness_stage(args, lpv_sim: Path, faults: list, out: Path, logs: Path) -> dict:
    """Runs the malformed-corpus test, the fault scenarios (args.jobs in parallel), then the
    campaign; returns the robustness manifest (also written to OUT/robustness/manifest.json),
    which also says where the latest fuzz summary is (the report quotes it)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    start = time.monotonic()
    io_tests = args.io_tests or find_io_tests(lpv_sim)
    malformed = run_malformed(io_tests, out / "malformed", logs / "malformed_corpus.log")
    if malformed["skipped"]:
        print(f"reproduce: robustness: malformed-file corpus skipped: {malformed['skipped']}",
              flush=True)  # fmt: skip
    else:
        files = sum(e["files"] for e in malformed["loaders"].values())
        bad = sum(e["malformed"] for e in malformed["loaders"].values())
        print(f"[bad  ] {'ok    ' if malformed['ok'] else 'FAILED'} malformed-file corpus: {files} "
              f"files ({bad} malformed) through {io_tests.name} ({malformed['wall_time_s']:.1f} s)"
              + (f"  {malformed['error']}" if malformed["error"] else ""), flush=True)  # fmt: skip
    faults_start = time.monotonic()
    faults_out = out / "faults"
    if faults_out.exists():
        shutil.rmtree(faults_out)
    specs = fault_specs(faults, args.gains_lpv.resolve(), args.gains_linear.resolve())
    jobs = [(s, fault_command(lpv_sim, s, faults_out / s.stem / s.name)) for s in specs]
    print(f"reproduce: robustness: {len(jobs)} fault runs ({len(faults)} scenarios x "
          f"{len(CONTROLLERS)} controllers, seed {FAULT_SEED}), then a campaign of "
          f"{len(CONTROLLERS)} x {args.campaign_seeds} runs", flush=True)  # fmt: skip
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futs = {pool.submit(execute, s, cmd, faults_out / s.stem / s.name,
                            logs / s.stem / f"{s.name}.log", args.timeout): s
                for s, cmd in jobs}  # fmt: skip
        for fut in concurrent.futures.as_completed(futs):
            r = fut.result()
            run_dir = faults_out / r.spec.stem / r.spec.name
            check = check_outputs(r, run_dir) if r.ok else {}
            bad = {k: check[k] for k in ("error", "nonfinite_trace", "nonfinite_metrics")
                   if check.get(k)}  # fmt: skip
            results.append((r, check))
            tag = "ok    " if r.ok and not bad else "FAILED"
            print(f"[fault] {tag} {r.spec.stem}/{r.spec.name}  ({r.wall_time_s:.1f} s)"
                  + (f"  {r.error}" if r.error else "")
                  + (f"  non-finite outputs: {bad}" if bad else ""), flush=True)  # fmt: skip
    faults_wall = time.monotonic() - faults_start
    order = {id(s): i for i, s in enumerate(specs)}
    results.sort(key=lambda rc: order[id(rc[0].spec)])
    camp_out = out / "campaign"
    camp_cmd = campaign_command(args, lpv_sim, camp_out)
    print(f"reproduce: robustness: campaign ({len(CONTROLLERS)} x {args.campaign_seeds} runs, "
          f"{args.jobs} in parallel) -> {camp_out}", flush=True)  # fmt: skip
    camp = run_campaign(camp_cmd, camp_out, logs / "campaign.log")
    camp.update(scenario_file=str(args.campaign_scenario.resolve()), seeds=[1, args.campaign_seeds])
    fault_entries = []
    for r, check in results:
        if not r.ok:
            error = f"{r.error}; stderr: " + " | ".join(r.stderr.strip().splitlines()[-3:])
        else:
            error = check.get("error")  # outputs written but unreadable
        nonfinite = {k: check.get(k) for k in ("nonfinite_trace", "nonfinite_metrics")
                     if check.get(k)}  # fmt: skip
        fault_entries.append({
            "scenario": r.spec.stem,
            "scenario_file": str(r.spec.scenario),
            "controller": r.spec.name,
            "gains": str(r.spec.gains) if r.spec.gains else None,
            "seed": FAULT_SEED,
            "command": r.command,
            "returncode": r.returncode,
            "wall_time_s": r.wall_time_s,
            "finished": r.ok,
            "ok": error is None and not nonfinite,
            "error": error,
            "nonfinite_trace": check.get("nonfinite_trace", {}),
            "nonfinite_metrics": check.get("nonfinite_metrics", []),
            # Commands and estimates (plot_report.OUTPUT_COLUMNS): cells, non-finite ones.
            "rows": check.get("rows"),
            "output_cells": check.get("output_cells"),
            "nonfinite_outputs": check.get("nonfinite_outputs"),
            "run_dir": str(faults_out / r.spec.stem / r.spec.name),
            "log": str(logs / r.spec.stem / f"{r.spec.name}.log"),
        })  # fmt: skip
    fuzz_summary = args.fuzz_summary.resolve()
    fuzz = {"run_by_this_job": False, "summary_file": str(fuzz_summary),
            "exists": fuzz_summary.is_file()}  # fmt: skip
    print("reproduce: robustness: fuzzing is not part of this job (scripts/test.sh runs "
          "scripts/fuzz.sh); the report "
          + (f"quotes the latest summary {fuzz_summary}" if fuzz["exists"] else
             f"says so (no fuzz summary {fuzz_summary})"), flush=True)  # fmt: skip
    manifest = {
        "lpv_sim": str(lpv_sim),
        "jobs": args.jobs,
        "faults_dir": str(args.faults_dir.resolve()),
        "fault_seed": FAULT_SEED,
        "faults_wall_time_s": faults_wall,
        "campaign_wall_time_s": camp["wall_time_s"],
        "malformed_wall_time_s": malformed["wall_time_s"],
        "wall_time_s": time.monotonic() - start,
        "faults": fault_entries,
        "nonfinite_outputs": sum(e["nonfinite_outputs"] or 0 for e in fault_entries),
        "campaign": camp,
        "malformed": malformed,
        "fuzz": fuzz,
    }
    write_text_atomically(out / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    return manifest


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
        import yaml  # pyyaml, in tools/requirements.txt
    except ImportError:
        return None
    try:
        with open(gains, encoding="utf-8") as f:
            doc = yaml.safe_load(f)
        return [float(doc["p_min"]), float(doc["p_max"])]
    except (OSError, KeyError, TypeError, ValueError, yaml.YAMLError):
        return None


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0] + " Runs 2 scenarios x (3 controllers x "
        "{compensated, uncompensated} + 3 extra pitch estimators) = 18 simulations (+ lpv-ours, "
        "+ the calibration recording and 2 lpv-comp-kfcal runs), about 10-20 s on 2 cores; then "
        "the robustness stage (every fault scenario x 3 controllers, and a 100-seed campaign of "
        "the 3 controllers on paper_ramps with tools/lpv_campaign.py, and the malformed-file "
        "corpus test), about 2 min on 2 cores (--no-robustness skips it). Both stages are timed "
        "separately. Fuzzing is part of scripts/test.sh, not of this job: the report quotes the "
        "latest scripts/fuzz.sh summary (--fuzz-summary) when there is one.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument(
        "--lpv-sim",
        type=Path,
        default=None,
        help="path of the lpv_sim executable; default: $LPV_SIM, else the newest "
        "build*/src/apps/lpv_sim (or build*/**/lpv_sim) in the repository",
    )
    ap.add_argument(
        "--lpv-calibrate",
        type=Path,
        default=None,
        help="path of the lpv_calibrate executable; default: lpv_calibrate next to lpv_sim",
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=REPO / "out",
        help="output directory: runs/, logs/, calibration/ and report/ are created in it",
    )
    ap.add_argument("--jobs", "-j", type=int, default=2, help="simulations run in parallel")
    ap.add_argument(
        "--scenarios",
        type=Path,
        nargs="+",
        default=DEFAULT_SCENARIOS,
        help="scenario YAML files; each file's stem names its run directory",
    )
    ap.add_argument(
        "--gains-lpv",
        type=Path,
        default=DEFAULT_GAINS_LPV,
        help="LPV gain file for the lpv runs (default: the paper's published gain)",
    )
    ap.add_argument(
        "--gains-ours",
        type=Path,
        default=DEFAULT_GAINS_OURS,
        help="our synthesised LPV gain, run as the extra 'lpv-ours-comp-kf'; "
        "skipped with a note when the default file does not exist",
    )
    ap.add_argument("--no-ours", action="store_true", help="skip the extra lpv-ours runs")
    ap.add_argument(
        "--gains-linear",
        type=Path,
        default=DEFAULT_GAINS_LINEAR,
        help="fixed gain file for the linear controller",
    )
    ap.add_argument(
        "--calibration-scenario",
        type=Path,
        default=DEFAULT_CALIBRATION_SCENARIO,
        help="scenario recorded (with its own seed and duration) for lpv_calibrate",
    )
    ap.add_argument(
        "--calibration-skip",
        type=float,
        default=DEFAULT_CALIBRATION_SKIP,
        help="start-up dropped from the recording (lpv_calibrate --skip) [s]",
    )
    ap.add_argument(
        "--no-calibration",
        action="store_true",
        help="skip the recording, lpv_calibrate and the calibrated lpv-comp-kfcal runs",
    )
    ap.add_argument(
        "--pose-source",
        choices=("truth", "odometry", "odometry-tilt"),
        default=None,
        help="pose the controllers see (passed to lpv_sim; default: lpv_sim's, truth)",
    )
    ap.add_argument(
        "--seed",
        type=int,
        default=None,
        help="random seed passed to every run " "(default: the scenario's)",
    )
    ap.add_argument(
        "--duration",
        type=float,
        default=None,
        help="simulated time per run [s] (default: the scenario's)",
    )
    ap.add_argument("--timeout", type=float, default=300.0, help="wall-time limit per run [s]")
    ap.add_argument("--no-report", action="store_true", help="only run the simulations")
    ap.add_argument(
        "--no-figures",
        action="store_true",
        help="write report.md (metrics and verdicts) without the PNG figures",
    )
    ap.add_argument(
        "--no-robustness",
        action="store_true",
        help="skip the robustness stage (the fault scenarios, the Monte Carlo campaign and the "
        "malformed-file corpus; ~2 min on 2 cores)",
    )
    ap.add_argument(
        "--faults-dir",
        type=Path,
        default=DEFAULT_FAULTS_DIR,
        help="robustness stage: every *.yaml in it is run with the three controllers, seed "
        f"{FAULT_SEED}",
    )
    ap.add_argument(
        "--campaign-seeds",
        type=int,
        default=DEFAULT_CAMPAIGN_SEEDS,
        metavar="N",
        help="robustness stage: seeds 1..N of the campaign (tools/lpv_campaign.py) of lpv, "
        "nonlinear and linear on --campaign-scenario",
    )
    ap.add_argument(
        "--campaign-scenario",
        type=Path,
        default=DEFAULT_CAMPAIGN_SCENARIO,
        help="robustness stage: scenario of the campaign",
    )
    ap.add_argument(
        "--io-tests",
        type=Path,
        default=None,
        help="robustness stage: the lpv_io_tests binary whose malformed-corpus tests (gtest "
        f"filter {MALFORMED_FILTER}) are run; default: BUILD/tests/lpv_io_tests of lpv_sim's "
        "build tree (skipped, and the report says so, when it is not built)",
    )
    ap.add_argument(
        "--fuzz-summary",
        type=Path,
        default=default_fuzz_summary(),
        help="robustness stage: the scripts/fuzz.sh summary.json the report quotes (with its file "
        "and time) when it exists; this job does not fuzz (scripts/test.sh runs scripts/fuzz.sh); "
        "default: $LPV_FUZZ_BUILD/fuzz-run/summary.json, else build-fuzz/fuzz-run/summary.json in "
        "the repository",
    )
    ap.add_argument("--dry-run", action="store_true", help="print the commands and exit")
    ap.add_argument(
        "--ros",
        action="store_true",
        help="also run each scenario's lpv-comp-kf through ROS (sim.launch in lockstep on a real "
        "roscore; needs the ROS build) and check its bag's metrics against lpv_sim's (1%%): "
        "OUT/ros/<scenario>/ (tools/bag_metrics.py)",
    )
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error("--jobs must be >= 1")
    if args.timeout <= 0:
        ap.error("--timeout must be > 0")
    if args.duration is not None and args.duration <= 0:
        ap.error("--duration must be > 0")
    if args.calibration_skip < 0:
        ap.error("--calibration-skip must be >= 0")
    if args.campaign_seeds < 1:
        ap.error("--campaign-seeds must be >= 1")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    lpv_sim = args.lpv_sim or find_lpv_sim()
    problems = []
    if lpv_sim is None:
        problems.append("lpv_sim not found: build it (cmake --build build) or pass --lpv-sim PATH")
    elif not (lpv_sim.is_file() and os.access(lpv_sim, os.X_OK)):
        problems.append(f"lpv_sim {lpv_sim} is not an executable file")
    stems = [s.stem for s in args.scenarios]
    for sc in args.scenarios:
        if not sc.is_file():
            problems.append(f"scenario file {sc} does not exist")
    if len(set(stems)) != len(stems):
        problems.append(f"scenario file names must have distinct stems: {', '.join(stems)}")
    for opt, path in (("--gains-lpv", args.gains_lpv), ("--gains-linear", args.gains_linear)):
        if not path.is_file():
            problems.append(f"{opt} {path} does not exist")
    gains_ours = None if args.no_ours else args.gains_ours
    if gains_ours is not None and not gains_ours.is_file():
        if gains_ours == DEFAULT_GAINS_OURS:
            print(
                f"reproduce: note: {gains_ours} does not exist (tools/lpv_synth.py writes it); "
                "skipping the lpv-ours runs"
            )
            gains_ours = None
        else:
            problems.append(f"--gains-ours {gains_ours} does not exist")
    lpv_calibrate = None
    if not args.no_calibration:
        if not args.calibration_scenario.is_file():
            problems.append(f"--calibration-scenario {args.calibration_scenario} does not exist")
        if args.lpv_calibrate is not None:
            lpv_calibrate = args.lpv_calibrate
        elif lpv_sim is not None:
            lpv_calibrate = lpv_sim.parent / "lpv_calibrate"
        # A missing lpv_calibrate is not fatal: the calibration step fails and is reported.
    faults = []
    if not args.no_robustness:
        faults = sorted(args.faults_dir.glob("*.yaml")) if args.faults_dir.is_dir() else []
        if not faults:
            problems.append(f"--faults-dir {args.faults_dir}: no *.yaml fault scenario in it")
        if not args.campaign_scenario.is_file():
            problems.append(f"--campaign-scenario {args.campaign_scenario} does not exist")
        if args.io_tests is not None and not args.io_tests.is_file():
            problems.append(f"--io-tests {args.io_tests} does not exist")
    if problems:
        for p in problems:
            print(f"reproduce: error: {p}", file=sys.stderr)
        return 2

    lpv_sim = lpv_sim.resolve()
    scenarios = [s.resolve() for s in args.scenarios]
    specs = build_matrix(
        scenarios,
        args.gains_lpv.resolve(),
        args.gains_linear.resolve(),
        gains_ours.resolve() if gains_ours else None,
    )
    runs_dir, logs_dir = args.out / "runs", args.out / "logs"
    cal_dir = args.out / "calibration"
    cal_file = (cal_dir / "calibration.yaml").resolve()
    jobs = [(s, command(lpv_sim, s, runs_dir / s.stem / s.name, args)) for s in specs]
    cal_specs = (
        []
        if args.no_calibration
        else calibrated_specs(scenarios, args.gains_lpv.resolve(), cal_file)
    )
    cal_jobs = [(s, command(lpv_sim, s, runs_dir / s.stem / s.name, args)) for s in cal_specs]
    if args.dry_run:
        if not args.no_calibration:
            print(f"{lpv_sim} --scenario {args.calibration_scenario.resolve()} "
                  f"--out {(cal_dir / 'recording').resolve()}")  # fmt: skip
            print(f"{lpv_calibrate} --imu {(cal_dir / 'recording/imu.csv').resolve()} "
                  f"--skip {args.calibration_skip!r} --out {cal_file}")  # fmt: skip
        for _, cmd in jobs + cal_jobs:
            print(" ".join(cmd))
        if not args.no_robustness:
            rob = args.out / "robustness"
            for spec in fault_specs([f.resolve() for f in faults], args.gains_lpv.resolve(),
                                    args.gains_linear.resolve()):  # fmt: skip
                print(" ".join(fault_command(lpv_sim, spec, rob / "faults" / spec.stem / spec.name)))
            print(" ".join(campaign_command(args, lpv_sim, rob / "campaign")))
            io_tests = args.io_tests or find_io_tests(lpv_sim)
            print(f"{io_tests} --gtest_filter={MALFORMED_FILTER} "
                  f"--gtest_output=json:{rob / 'malformed/gtest.json'}")  # fmt: skip
        return 0

    n_total = len(jobs) + len(cal_jobs)
    print(
        f"reproduce: {n_total} runs of {lpv_sim} with {args.jobs} in parallel -> {runs_dir}"
        + ("" if args.no_calibration else " (+ the calibration recording and lpv_calibrate)")
    )
    results = []
    cal_result: Optional[CalibrationResult] = None
    start = time.monotonic()

    def submit_run(pool, s, cmd):
        return pool.submit(
            execute, s, cmd, runs_dir / s.stem / s.name, logs_dir / s.stem / f"{s.name}.log",
            args.timeout,
        )  # fmt: skip

    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        pending = set()
        cal_future = None
        if not args.no_calibration:
            # First in the queue: the calibrated runs can only start once it is done.
            cal_future = pool.submit(
                calibrate, lpv_sim, lpv_calibrate.resolve(), args.calibration_scenario.resolve(),
                args.calibration_skip, cal_dir, logs_dir / "calibration", args.timeout,
            )  # fmt: skip
            pending.add(cal_future)
        pending |= {submit_run(pool, s, cmd) for s, cmd in jobs}
        while pending:
            done, pending = concurrent.futures.wait(
                pending, return_when=concurrent.futures.FIRST_COMPLETED
            )
            for fut in done:
                if fut is cal_future:
                    cal_result = fut.result()
                    rec_wall = cal_result.recording.wall_time_s if cal_result.recording else 0.0
                    if cal_result.ok:
                        print(
                            f"[cal  ] ok     calibration: recording ({rec_wall:.1f} s), "
                            f"lpv_calibrate ({cal_result.wall_time_s:.2f} s) -> {cal_file}",
                            flush=True,
                        )
                        pending |= {submit_run(pool, s, cmd) for s, cmd in cal_jobs}
                    else:
                        tail = "\n".join(
                            cal_result.stderr.rstrip().splitlines()[-STDERR_TAIL_LINES:]
                        )
                        print(
                            f"[cal  ] FAILED calibration: {cal_result.error}; the "
                            f"{len(cal_jobs)} calibrated runs are skipped\n    command: "
                            + " ".join(cal_result.failed_command)
                            + "\n    stderr:\n"
                            + "\n".join(
                                f"      {line}" for line in (tail or "(empty)").splitlines()
                            ),
                            flush=True,
                        )
                    continue
                r = fut.result()
                results.append(r)
                tag = "ok    " if r.ok else "FAILED"
                print(
                    f"[{len(results):2d}/{n_total}] {tag} {r.spec.stem}/{r.spec.name}  "
                    f"({r.wall_time_s:.1f} s)",
                    flush=True,
                )
                if not r.ok:
                    tail = "\n".join(r.stderr.rstrip().splitlines()[-STDERR_TAIL_LINES:])
                    print(
                        f"    {r.error}\n    command: {' '.join(r.command)}\n    stderr:\n"
                        + "\n".join(f"      {line}" for line in (tail or "(empty)").splitlines()),
                        flush=True,
                    )
    sim_wall = time.monotonic() - start
    order = {id(s): i for i, s in enumerate(specs + cal_specs)}
    results.sort(key=lambda r: order[id(r.spec)])
    failed = [r for r in results if not r.ok]

    sum_runs = 0.0
    metric_files = [runs_dir / r.spec.stem / r.spec.name / "metrics.json" for r in results if r.ok]
    if cal_result is not None and cal_result.recording is not None and cal_result.recording.ok:
        metric_files.append(cal_dir / "recording" / "metrics.json")
    for path in metric_files:
        try:
            with open(path, encoding="utf-8") as f:
                sum_runs += float(json.load(f).get("wall_time_s") or 0.0)
        except (OSError, ValueError):
            pass
    manifest = {
        "lpv_sim": str(lpv_sim),
        "jobs": args.jobs,
        "sim_wall_time_s": sim_wall,
        "sum_run_wall_time_s": sum_runs,
        "gains": {
            "lpv": str(args.gains_lpv),
            "linear": str(args.gains_linear),
            **({"lpv-ours": str(gains_ours)} if gains_ours else {}),
        },
        "polytope": read_polytope(args.gains_lpv),
        "calibration": (
            None
            if cal_result is None
            else cal_result.manifest_entry(
                args.calibration_scenario.resolve(), args.calibration_skip, cal_file,
                logs_dir / "calibration",
            )  # fmt: skip
        ),
        "runs": [
            {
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
                "warnings": [ln.strip() for ln in r.stderr.splitlines() if "warning" in ln.lower()],
                "error": (
                    None
                    if r.ok
                    else f"{r.error}; stderr: " + " | ".join(r.stderr.strip().splitlines()[-3:])
                ),
                "log": str(logs_dir / r.spec.stem / f"{r.spec.name}.log"),
            }
            for r in results
        ],
    }
    write_text_atomically(runs_dir / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    cal_failed = cal_result is not None and not cal_result.ok
    print(
        f"reproduce: simulations finished: {len(results) - len(failed)} ok, {len(failed)} failed"
        + ("; calibration FAILED" if cal_failed else "")
        + "; "
        f"wall time {sim_wall:.1f} s ({args.jobs} parallel; sum of lpv_sim loop times {sum_runs:.1f} s)"
    )

    rob_manifest = None
    rob_failed = []
    if not args.no_robustness:
        rob_manifest = robustness_stage(
            args, lpv_sim, [f.resolve() for f in faults], args.out / "robustness",
            logs_dir / "robustness",
        )  # fmt: skip
        rob_failed = [f"fault run {e['scenario']}/{e['controller']}: "
                      + (e["error"] or f"non-finite outputs {e['nonfinite_trace'] or ''}"
                         f"{e['nonfinite_metrics'] or ''}") + f" (log: {e['log']})"
                      for e in rob_manifest["faults"] if not e["ok"]]  # fmt: skip
        camp = rob_manifest["campaign"]
        if not camp["ok"]:
            rob_failed.append(f"campaign: {camp['error']} ({camp['failed']} of {camp['runs']} "
                              f"runs failed; log: {camp['log']})")  # fmt: skip
        bad_in = rob_manifest["malformed"]
        if not bad_in["skipped"] and not bad_in["ok"]:
            rob_failed.append(f"malformed-file corpus: {bad_in['error']} (log: {bad_in['log']})")
        n_f = len(rob_manifest["faults"])
        files = sum(e["files"] for e in bad_in["loaders"].values())
        print(
            f"reproduce: robustness finished: fault runs {sum(e['ok'] for e in rob_manifest['faults'])}"
            f"/{n_f} ok, non-finite commands/estimates {rob_manifest['nonfinite_outputs']}; "
            f"campaign {camp['runs'] if camp['runs'] is not None else '?'} runs, "
            f"{camp['failed'] if camp['failed'] is not None else '?'} failed; malformed-file "
            + ("corpus skipped" if bad_in["skipped"] else
               f"corpus {files} files, {'as expected' if bad_in['ok'] else 'FAILED'}")
        )  # fmt: skip
    print(
        f"reproduce: wall time: paper simulations {sim_wall:.1f} s"
        + (
            ""
            if rob_manifest is None
            else f"; robustness stage {rob_manifest['wall_time_s']:.1f} s (fault scenarios "
            f"{rob_manifest['faults_wall_time_s']:.1f} s, campaign "
            f"{rob_manifest['campaign_wall_time_s']:.1f} s, malformed corpus "
            f"{rob_manifest['malformed_wall_time_s']:.1f} s)"
        )
    )

    report_rc = 0
    if not args.no_report:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import plot_report

        report_argv = ["--runs", str(runs_dir), "--out", str(args.out / "report")]
        if rob_manifest is not None:
            report_argv += ["--robustness", str(args.out / "robustness")]
        else:
            report_argv.append("--no-robustness")
        if failed or cal_failed:
            report_argv.append("--partial")
        if args.no_figures:
            report_argv.append("--no-figures")
        report_rc = plot_report.main(report_argv)
    ros_rc = 0
    if args.ros:  # the same runs through ROS: docs/design.md section 6, README "ROS 1"
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import bag_metrics

        ros_rc = bag_metrics.reproduce_check(
            args.out / "ros", lpv_sim.parent.parent.parent / "devel", scenarios, runs_dir,
            args.seed, args.duration,
        )  # fmt: skip
    if cal_failed:
        print(
            f"reproduce: error: calibration failed: {cal_result.error} (command: "
            f"{' '.join(cal_result.failed_command)}; logs: {logs_dir / 'calibration'}); "
            f"the calibrated runs ({', '.join(s.stem + '/' + s.name for s in cal_specs)}) "
            "were not run",
            file=sys.stderr,
        )
    if failed:
        print(f"reproduce: error: {len(failed)} of {len(results)} runs failed:", file=sys.stderr)
        for r in failed:
            print(
                f"  {r.spec.stem}/{r.spec.name}: {r.error} (log: {logs_dir / r.spec.stem / (r.spec.name + '.log')})",
                file=sys.stderr,
            )
    if rob_failed:
        print(f"reproduce: error: robustness stage: {len(rob_failed)} failure(s):", file=sys.stderr)
        for line in rob_failed:
            print(f"  {line}", file=sys.stderr)
    if failed or cal_failed or rob_failed:
        return 1
    return 1 if report_rc or ros_rc else 0


if __name__ == "__main__":
    sys.exit(main())
