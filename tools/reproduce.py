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
  when that gain file exists.

With the two paper scenarios that is 2 x (6 + 3) = 18 runs (+ 2 extra). Run directories:
OUT/runs/<scenario stem>/<controller>-<comp|nocomp>-<estimator>/; lpv_sim's stdout/stderr go to
OUT/logs/<scenario stem>/<run>.log; OUT/runs/manifest.json records the commands and outcomes;
the report goes to OUT/report/.

A failed run is reported with its stderr; the others still run, the report is still written
(listing the failed run), and the script exits with status 1.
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
import tempfile
import time
from pathlib import Path
from typing import Optional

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
STDERR_TAIL_LINES = 20


@dataclasses.dataclass
class RunSpec:
    scenario: Path
    name: str  # "<label>-<comp|nocomp>-<estimator>"
    label: str  # controller label: lpv, nonlinear, linear, lpv-ours
    controller: str  # lpv_sim --controller
    compensated: bool
    estimator: str
    gains: Optional[Path]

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
    if not spec.compensated:
        cmd.append("--no-tilt-compensation")
    if args.pose_source is not None:
        cmd += ["--pose-source", args.pose_source]
    if args.seed is not None:
        cmd += ["--seed", str(args.seed)]
    if args.duration is not None:
        cmd += ["--duration", repr(args.duration)]
    return cmd


def _atomic_write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.fchmod(fd, 0o666 & ~mask)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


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
    _atomic_write_text(
        log,
        f"$ {' '.join(cmd)}\n# exit status: {rc}, wall time {wall:.2f} s\n"
        f"## stdout\n{stdout}\n## stderr\n{stderr}\n",
    )
    if error is not None and not any(run_dir.iterdir()):
        run_dir.rmdir()  # a failed run leaves no half-empty directory for the report to trip on
    return RunResult(spec, cmd, rc, wall, stderr, error)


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
    """[p_min, p_max] from a gain file (DESIGN.md section 6); None if it cannot be read."""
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
        "{compensated, uncompensated} + 3 extra pitch estimators) = 18 simulations (+ lpv-ours).",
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
        "--out",
        type=Path,
        default=REPO / "out",
        help="output directory: runs/, logs/ and report/ are created in it",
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
    ap.add_argument("--dry-run", action="store_true", help="print the commands and exit")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error("--jobs must be >= 1")
    if args.timeout <= 0:
        ap.error("--timeout must be > 0")
    if args.duration is not None and args.duration <= 0:
        ap.error("--duration must be > 0")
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
    jobs = [(s, command(lpv_sim, s, runs_dir / s.stem / s.name, args)) for s in specs]
    if args.dry_run:
        for _, cmd in jobs:
            print(" ".join(cmd))
        return 0

    print(f"reproduce: {len(jobs)} runs of {lpv_sim} with {args.jobs} in parallel -> {runs_dir}")
    results = []
    start = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = [
            pool.submit(
                execute,
                s,
                cmd,
                runs_dir / s.stem / s.name,
                logs_dir / s.stem / f"{s.name}.log",
                args.timeout,
            )
            for s, cmd in jobs
        ]
        for fut in concurrent.futures.as_completed(futures):
            r = fut.result()
            results.append(r)
            tag = "ok    " if r.ok else "FAILED"
            print(
                f"[{len(results):2d}/{len(jobs)}] {tag} {r.spec.stem}/{r.spec.name}  ({r.wall_time_s:.1f} s)",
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
    order = {id(s): i for i, s in enumerate(specs)}
    results.sort(key=lambda r: order[id(r.spec)])
    failed = [r for r in results if not r.ok]

    sum_runs = 0.0
    for r in results:
        if r.ok:
            try:
                with open(
                    runs_dir / r.spec.stem / r.spec.name / "metrics.json", encoding="utf-8"
                ) as f:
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
        "runs": [
            {
                "scenario": r.spec.stem,
                "scenario_file": str(r.spec.scenario),
                "name": r.spec.name,
                "controller": r.spec.label,
                "tilt_compensation": r.spec.compensated,
                "estimator": r.spec.estimator,
                "gains": str(r.spec.gains) if r.spec.gains else None,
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
    _atomic_write_text(runs_dir / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    print(
        f"reproduce: simulations finished: {len(results) - len(failed)} ok, {len(failed)} failed; "
        f"wall time {sim_wall:.1f} s ({args.jobs} parallel; sum of lpv_sim loop times {sum_runs:.1f} s)"
    )

    report_rc = 0
    if not args.no_report:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import plot_report

        report_argv = ["--runs", str(runs_dir), "--out", str(args.out / "report")]
        if failed:
            report_argv.append("--partial")
        if args.no_figures:
            report_argv.append("--no-figures")
        report_rc = plot_report.main(report_argv)
    if failed:
        print(f"reproduce: error: {len(failed)} of {len(results)} runs failed:", file=sys.stderr)
        for r in failed:
            print(
                f"  {r.spec.stem}/{r.spec.name}: {r.error} (log: {logs_dir / r.spec.stem / (r.spec.name + '.log')})",
                file=sys.stderr,
            )
        return 1
    return 1 if report_rc else 0


if __name__ == "__main__":
    sys.exit(main())
