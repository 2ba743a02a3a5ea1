"""Reproduce the paper's simulations (section 5): run the experiment matrix with lpv_sim, then
write the figures and report with plot_report.py.

The runs, the robustness stage and the exit status are described in docs/experiments.md; the
output directories in docs/outputs.md.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from . import (
    bounded_file,
    paper_stage,
    physics_stage,
    robustness_stage,
    runs,
    scheduling,
    slope_runs,
)
from .atomic_file import output_dir_problem, write_text_atomically
from .cli import UserError, user_errors
from .paper_stage import build_matrix, calibrated_specs, run_entry, run_matrix, sum_of_run_times
from .project import REPO
from .robustness_stage import (
    FAULT_SEED,
    MALFORMED_FILTER,
    campaign_command,
    default_fuzz_summary,
    fault_specs,
)
from .simulation import (
    DEFAULT_GAINS_LINEAR,
    DEFAULT_GAINS_LPV,
    DEFAULT_GAINS_OURS,
    command,
    find_lpv_sim,
    read_polytope,
)

DEFAULT_SCENARIOS = [
    REPO / "config/scenarios/paper_ramps.yaml",
    REPO / "config/scenarios/paper_curve.yaml",
]
DEFAULT_SLOPE_SCENARIOS_DIR = REPO / "config/scenarios"
DEFAULT_CALIBRATION_SCENARIO = REPO / "config/calibration/record_slope.yaml"
DEFAULT_FAULTS_DIR = REPO / "config/scenarios/faults"
DEFAULT_CAMPAIGN_SCENARIO = REPO / "config/scenarios/paper_ramps.yaml"
DEFAULT_CAMPAIGN_SEEDS = 100
#: ODE step of both campaigns [s]: the friction bound previous_step converges at first order, 2 ms
#: is within 0.5 % of 0.5 ms on paper_ramps (docs/experiments.md), at half the cost of 1 ms.
DEFAULT_CAMPAIGN_PHYSICS_DT = 0.002
#: Start-up dropped from the recording by lpv_calibrate --skip [s] (docs/tools.md: lpv_calibrate).
DEFAULT_CALIBRATION_SKIP = 2.0


def build_parser() -> argparse.ArgumentParser:
    """The command line of lpv-reproduce (tools/reproduce.py)."""
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0] + " Runs 2 scenarios x (3 controllers x "
        "{compensated, uncompensated} + 3 extra pitch estimators) = 18 simulations (+ lpv-ours, "
        "+ the calibration recording and 2 lpv-comp-kfcal runs), about 10-20 s on 2 cores, and "
        "in the same pool 37 slope runs (OUT/slopes, with the governor and crease runs; "
        "--no-slopes skips them); then "
        "the robustness stage (every fault scenario x 3 controllers, and a 100-seed campaign of "
        "the 3 controllers on paper_ramps with tools/lpv_campaign.py, and the malformed-file "
        "corpus test), about 2 min on 2 cores (--no-robustness skips it). Both stages are timed "
        "separately. Fuzzing is part of scripts/test.sh, not of this job: the report quotes the "
        "latest scripts/fuzz.sh summary (--fuzz-summary) when there is one.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    _add_inputs(ap)
    _add_run_options(ap)
    _add_robustness_options(ap)
    return ap


def _add_inputs(ap: argparse.ArgumentParser) -> None:
    """The simulator, the output, the scenarios, the gains and the calibration."""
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
    ap.add_argument(
        "--jobs",
        "-j",
        type=int,
        default=2,
        help="simulations run in parallel, and the report's figures drawn in parallel processes",
    )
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
        "--slope-scenarios-dir",
        type=Path,
        default=DEFAULT_SLOPE_SCENARIOS_DIR,
        help="directory of the slope scenarios ("
        + ", ".join(slope_runs.SLOPE_SCENARIOS)
        + ", .yaml) of the slope runs: OUT/slopes/<scenario>/<run>/, the true attitude, with "
        "and without --body-rate, the slope-aware gain; in the same pool as the paper's runs, "
        "with their own seed and duration",
    )
    ap.add_argument("--no-slopes", action="store_true", help="skip the slope runs")


def _add_run_options(ap: argparse.ArgumentParser) -> None:
    """What every run gets, and what is written."""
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
        help="random seed passed to every run (default: the scenario's)",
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


def _add_robustness_options(ap: argparse.ArgumentParser) -> None:
    """The robustness stage, --dry-run and --ros."""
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
        "--campaign-physics-dt",
        type=float,
        default=DEFAULT_CAMPAIGN_PHYSICS_DT,
        metavar="S",
        help="robustness stage: the ODE step of every run of both campaigns (lpv_sim "
        "--physics-dt) [s]; the paper and slope stages keep their scenarios' rates.physics_dt "
        f"(default {DEFAULT_CAMPAIGN_PHYSICS_DT:g})",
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
    ap.add_argument(
        "--physics-seeds",
        type=int,
        default=physics_stage.DEFAULT_SEEDS,
        metavar="N",
        help="robustness stage: the physics campaign (tools/lpv_campaign.py --physics) of lpv, "
        "nonlinear and linear on --campaign-scenario over seeds 1..N, into OUT/physics (0: skip "
        "it)",
    )
    ap.add_argument(
        "--no-scheduling",
        action="store_true",
        help="skip the scheduling stage (LPV against fixed gains at p_min, the midpoint and "
        "p_max on config/scenarios/scheduling_sweep.yaml)",
    )
    ap.add_argument(
        "--scheduling-seeds",
        type=int,
        default=scheduling.DEFAULT_SEEDS,
        metavar="N",
        help="scheduling stage: seeds 1..N of each design",
    )
    ap.add_argument("--dry-run", action="store_true", help="print the commands and exit")
    ap.add_argument(
        "--ros",
        action="store_true",
        help="also run each scenario's lpv-comp-kf through ROS (sim.launch in lockstep on a real "
        "roscore; needs the ROS build) and check its bag's metrics against lpv_sim's (1%%): "
        "OUT/ros/<scenario>/ (tools/bag_metrics.py)",
    )


def parse_args(argv=None) -> argparse.Namespace:
    ap = build_parser()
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
    if not args.campaign_physics_dt > 0:
        ap.error("--campaign-physics-dt must be > 0")
    if args.physics_seeds < 0:
        ap.error("--physics-seeds must be >= 0")
    if args.scheduling_seeds < 1:
        ap.error("--scheduling-seeds must be >= 1")
    return args


@dataclass
class Plan:
    """What main() runs, from the checked arguments."""

    lpv_sim: Path
    scenarios: list
    gains_ours: Optional[Path]
    lpv_calibrate: Optional[Path]
    faults: list
    runs_dir: Path
    logs_dir: Path
    cal_dir: Path
    cal_file: Path
    specs: list
    jobs: list  # (RunSpec, command) of the matrix
    cal_specs: list
    cal_jobs: list  # (RunSpec, command) of the calibrated runs


def _file_problem(path: Path, role: str) -> Optional[str]:
    """ "FILE: reason (role)" when path is not a readable regular file, else None."""
    try:
        bounded_file.check_regular(path)
    except UserError as exc:
        return f"{exc} ({role})"
    return None


def check_inputs(args) -> tuple:
    """(problems, lpv_sim, gains_ours, lpv_calibrate, fault scenarios) of the arguments; a
    problem is fatal (exit 2), a missing default lpv-ours gain file only skips those runs."""
    lpv_sim = args.lpv_sim or find_lpv_sim()
    problems = []
    if lpv_sim is None:
        problems.append("lpv_sim not found: build it (cmake --build build) or pass --lpv-sim PATH")
    elif not (lpv_sim.is_file() and os.access(lpv_sim, os.X_OK)):
        problems.append(f"{lpv_sim}: lpv_sim is not an executable file")
    stems = [s.stem for s in args.scenarios]
    files = [(sc, "scenario file") for sc in args.scenarios]
    files += [(args.gains_lpv, "--gains-lpv"), (args.gains_linear, "--gains-linear")]
    if not args.no_slopes:
        files += [
            (args.slope_scenarios_dir / f"{s}.yaml", "--slope-scenarios-dir")
            for s in slope_runs.SLOPE_SCENARIOS
        ] + [(slope_runs.DEFAULT_GAINS_SLOPE, "slope-aware gain of the slope runs")]
    if len(set(stems)) != len(stems):
        problems.append(f"scenario file names must have distinct stems: {', '.join(stems)}")
    problems.append(output_dir_problem(args.out))
    gains_ours = None if args.no_ours else args.gains_ours
    if gains_ours is not None and not gains_ours.is_file():
        if gains_ours == DEFAULT_GAINS_OURS:
            print(
                f"reproduce: note: {gains_ours} does not exist (tools/lpv_synth.py writes it); "
                "skipping the lpv-ours runs"
            )
            gains_ours = None
        else:
            files.append((gains_ours, "--gains-ours"))
    lpv_calibrate = None
    if not args.no_calibration:
        files.append((args.calibration_scenario, "--calibration-scenario"))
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
        files.append((args.campaign_scenario, "--campaign-scenario"))
        if args.io_tests is not None:
            files.append((args.io_tests, "--io-tests"))
    problems += [_file_problem(path, role) for path, role in files]
    return [p for p in problems if p], lpv_sim, gains_ours, lpv_calibrate, faults


def make_plan(args, lpv_sim: Path, gains_ours, lpv_calibrate, faults: list) -> Plan:
    """The runs and their commands."""
    lpv_sim = lpv_sim.resolve()
    scenarios = [s.resolve() for s in args.scenarios]
    specs = build_matrix(
        scenarios,
        args.gains_lpv.resolve(),
        args.gains_linear.resolve(),
        gains_ours.resolve() if gains_ours else None,
    )
    runs_dir, logs_dir = args.out / "runs", args.out / "logs"
    slopes_dir = args.out / "slopes"
    cal_dir = args.out / "calibration"
    cal_file = (cal_dir / "calibration.yaml").resolve()
    opts = (args.pose_source, args.seed, args.duration)
    jobs = [(s, command(lpv_sim, s, runs_dir / s.stem / s.name, *opts)) for s in specs]
    if not args.no_slopes:  # the scenarios' own seed and duration
        gains = {"lpv": args.gains_lpv.resolve(), "linear": args.gains_linear.resolve()}
        for s in slope_runs.slope_specs(args.slope_scenarios_dir.resolve(), gains, slopes_dir):
            jobs.append((s, command(lpv_sim, s, s.root / s.stem / s.name)))
    cal_specs = (
        []
        if args.no_calibration
        else calibrated_specs(scenarios, args.gains_lpv.resolve(), cal_file)
    )
    cal_jobs = [(s, command(lpv_sim, s, runs_dir / s.stem / s.name, *opts)) for s in cal_specs]
    return Plan(
        lpv_sim,
        scenarios,
        gains_ours,
        lpv_calibrate,
        faults,
        runs_dir,
        logs_dir,
        cal_dir,
        cal_file,
        specs,
        jobs,
        cal_specs,
        cal_jobs,
    )


def print_dry_run(args, plan: Plan) -> None:
    """--dry-run: every command, in the order they would run."""
    if not args.no_calibration:
        print(
            f"{plan.lpv_sim} --scenario {args.calibration_scenario.resolve()} "
            f"--out {(plan.cal_dir / 'recording').resolve()}"
        )
        print(
            f"{plan.lpv_calibrate} --imu {(plan.cal_dir / 'recording/imu.csv').resolve()} "
            f"--skip {args.calibration_skip!r} --out {plan.cal_file}"
        )
    for _, cmd in plan.jobs + plan.cal_jobs:
        print(" ".join(cmd))
    if not args.no_scheduling:
        for _, cmd, _, _ in scheduling.stage_runs(
            plan.lpv_sim, args.out / "scheduling", args.scheduling_seeds
        ):
            print(" ".join(cmd))
    if not args.no_robustness:
        rob = args.out / "robustness"
        for spec in fault_specs(
            [f.resolve() for f in plan.faults],
            args.gains_lpv.resolve(),
            args.gains_linear.resolve(),
        ):
            print(
                " ".join(
                    command(
                        plan.lpv_sim,
                        spec,
                        rob / "faults" / spec.stem / spec.name,
                        seed=robustness_stage.FAULT_SEED,
                    )
                )
            )
        print(" ".join(campaign_command(args, plan.lpv_sim, rob / "campaign")))
        io_tests = args.io_tests or robustness_stage.find_io_tests(plan.lpv_sim)
        print(
            f"{io_tests} --gtest_filter={MALFORMED_FILTER} "
            f"--gtest_output=json:{rob / 'malformed/gtest.json'}"
        )
        if args.physics_seeds > 0:
            print(" ".join(physics_stage.physics_command(args, plan.lpv_sim, args.out / "physics")))


def paper_simulations(
    args, plan: Plan, pool=None, then=None, after_run=None
) -> paper_stage.MatrixResult:
    """The matrix (and the calibration with the calibrated runs), then OUT/runs/manifest.json.
    `pool`, `then`, `after_run`: those of run_matrix() (a pool shared with the scheduling
    stage)."""
    n_total = len(plan.jobs) + len(plan.cal_jobs)
    print(
        f"reproduce: {n_total} runs of {plan.lpv_sim} with {args.jobs} in parallel -> "
        f"{plan.runs_dir}"
        + ("" if args.no_calibration else " (+ the calibration recording and lpv_calibrate)")
    )
    calibration = None
    if not args.no_calibration:
        calibration = (
            plan.lpv_sim,
            plan.lpv_calibrate.resolve(),
            args.calibration_scenario.resolve(),
            args.calibration_skip,
            plan.cal_dir,
            plan.logs_dir / "calibration",
            args.timeout,
        )
    matrix = run_matrix(
        plan.jobs,
        plan.cal_jobs,
        plan.runs_dir,
        plan.logs_dir,
        args.jobs,
        args.timeout,
        calibration,
        plan.cal_file,
        pool,
        then,
        after_run,
    )
    results, cal_result = matrix.results, matrix.calibration
    failed = [r for r in results if not r.ok]
    metric_files = [
        plan.runs_dir / r.spec.stem / r.spec.name / "metrics.json" for r in results if r.ok
    ]
    if cal_result is not None and cal_result.recording is not None and cal_result.recording.ok:
        metric_files.append(plan.cal_dir / "recording" / "metrics.json")
    sum_runs = sum_of_run_times(metric_files)
    manifest = {
        "lpv_sim": str(plan.lpv_sim),
        "jobs": args.jobs,
        "sim_wall_time_s": matrix.wall_time_s,
        "sum_run_wall_time_s": sum_runs,
        "gains": {
            "lpv": str(args.gains_lpv),
            "linear": str(args.gains_linear),
            **({"lpv-ours": str(plan.gains_ours)} if plan.gains_ours else {}),
        },
        "polytope": read_polytope(args.gains_lpv),
        "calibration": (
            None
            if cal_result is None
            else cal_result.manifest_entry(
                args.calibration_scenario.resolve(),
                args.calibration_skip,
                plan.cal_file,
                plan.logs_dir / "calibration",
            )
        ),
        "runs": [run_entry(r, plan.logs_dir) for r in results if r.spec.root is None],
    }
    write_text_atomically(plan.runs_dir / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    slopes = [
        {**run_entry(r, plan.logs_dir), "options": list(r.spec.options)}
        for r in results
        if r.spec.root is not None
    ]
    if slopes:  # the slope runs: slope_runs.py
        doc = json.dumps({"runs": slopes}, indent=2) + "\n"
        write_text_atomically(args.out / "slopes" / "manifest.json", doc)
    cal_failed = cal_result is not None and not cal_result.ok
    print(
        f"reproduce: simulations finished: {len(results) - len(failed)} ok, {len(failed)} failed"
        + ("; calibration FAILED" if cal_failed else "")
        + "; "
        f"wall time {matrix.wall_time_s:.1f} s ({args.jobs} parallel; sum of lpv_sim loop times "
        f"{sum_runs:.1f} s)"
    )
    return matrix


def _import_report() -> None:
    """Imports the report's modules (matplotlib, a third of a second of CPU) in a thread of the
    simulation pool, beside the first run, instead of after the last one (issue 18)."""
    from . import report  # noqa: F401


def _preload_trace(run_dir: Path) -> None:
    """Reads a finished run's trace.csv in the pool's thread, for the report (runs.read_trace
    takes it if the file is unchanged), while the other runs go on (issue 18)."""
    runs.preload_trace(run_dir / "trace.csv")


def write_report(args, plan: Plan, rob_manifest: Optional[dict], partial: bool) -> int:
    """plot_report's main on the runs (and the robustness directory); its exit status."""
    from . import report  # matplotlib: only when the report is written

    report_argv = ["--runs", str(plan.runs_dir), "--out", str(args.out / "report")]
    report_argv += ["--jobs", str(args.jobs)]
    report_argv += ["--no-slopes"] if args.no_slopes else ["--slopes", str(args.out / "slopes")]
    if rob_manifest is not None:
        report_argv += ["--robustness", str(args.out / "robustness")]
    else:
        report_argv.append("--no-robustness")
    if partial:
        report_argv.append("--partial")
    if args.no_figures:
        report_argv.append("--no-figures")
    return report.main(report_argv)


def print_failures(plan: Plan, matrix: paper_stage.MatrixResult, rob_failed: list) -> None:
    """The failures of both stages, on stderr."""
    cal_result = matrix.calibration
    failed = [r for r in matrix.results if not r.ok]
    if cal_result is not None and not cal_result.ok:
        print(
            f"reproduce: error: calibration failed: {cal_result.error} (command: "
            f"{' '.join(cal_result.failed_command)}; logs: {plan.logs_dir / 'calibration'}); "
            f"the calibrated runs ({', '.join(s.stem + '/' + s.name for s in plan.cal_specs)}) "
            "were not run",
            file=sys.stderr,
        )
    if failed:
        print(
            f"reproduce: error: {len(failed)} of {len(matrix.results)} runs failed:",
            file=sys.stderr,
        )
        for r in failed:
            log = plan.logs_dir / r.spec.stem / (r.spec.name + ".log")
            print(f"  {r.spec.stem}/{r.spec.name}: {r.error} (log: {log})", file=sys.stderr)
    if rob_failed:
        print(f"reproduce: error: robustness stage: {len(rob_failed)} failure(s):", file=sys.stderr)
        for line in rob_failed:
            print(f"  {line}", file=sys.stderr)


@user_errors("reproduce")
def main(argv=None) -> int:
    args = parse_args(argv)
    problems, lpv_sim, gains_ours, lpv_calibrate, faults = check_inputs(args)
    if problems:
        for p in problems:
            print(f"reproduce: error: {p}", file=sys.stderr)
        return 2
    plan = make_plan(args, lpv_sim, gains_ours, lpv_calibrate, faults)
    if args.dry_run:
        print_dry_run(args, plan)
        return 0

    # One pool for the paper's runs and the scheduling stage's, queued behind them, so that
    # the stage fills the cores the matrix's last runs leave idle (docs/experiments.md).
    sched_pending = []

    def queue_scheduling(pool) -> None:
        if not args.no_scheduling:  # docs/experiments.md "Scheduling"
            sched_pending.append(
                scheduling.submit_stage(
                    pool,
                    plan.lpv_sim,
                    args.out / "scheduling",
                    plan.logs_dir / "scheduling",
                    args.scheduling_seeds,
                    args.timeout,
                )
            )

    # The report's start-up in the pool, beside the runs rather than after them (issue 18): its
    # imports first in the queue, and each paper or slope run's trace read in the thread that
    # ran it (the report reads them before drawing; the scheduling stage's, while it draws).
    preload = None if args.no_report else _preload_trace
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        if not args.no_report:
            pool.submit(_import_report)  # a failure shows when write_report() imports it
        matrix = paper_simulations(args, plan, pool, queue_scheduling, preload)
        failed = [r for r in matrix.results if not r.ok]
        cal_failed = matrix.calibration is not None and not matrix.calibration.ok
        sched_failed = []
        for pending in sched_pending:
            sched = scheduling.finish_stage(pending)
            sched_failed = [f"scheduling: {f}" for f in sched["failed"]]
            print(
                f"reproduce: scheduling stage: {len(scheduling.DESIGNS) * args.scheduling_seeds} "
                f"runs, {len(sched_failed)} failed, wall time {sched['wall_time_s']:.1f} s "
                "(queued behind the paper simulations in their pool)"
            )
    rob_manifest = None
    rob_failed = []
    if not args.no_robustness:
        rob_manifest = robustness_stage.robustness_stage(
            args,
            plan.lpv_sim,
            [f.resolve() for f in faults],
            args.out / "robustness",
            plan.logs_dir / "robustness",
        )
        rob_failed = robustness_stage.failures(rob_manifest)
        robustness_stage.print_summary(rob_manifest)
        if args.physics_seeds > 0:  # docs/experiments.md "The physics campaign"
            phys = physics_stage.run_physics(
                args, plan.lpv_sim, args.out / "physics", plan.logs_dir / "physics.log"
            )
            print(
                f"reproduce: physics campaign: {phys['runs']} runs, {phys['failed']} failed, wall "
                f"time {phys['wall_time_s']:.1f} s"
            )
            if phys["error"]:
                rob_failed.append(f"physics campaign: {phys['error']}")
    rob_failed += sched_failed
    print(
        f"reproduce: wall time: paper simulations {matrix.wall_time_s:.1f} s"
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
        report_start = time.monotonic()
        try:
            report_rc = write_report(args, plan, rob_manifest, bool(failed or cal_failed))
        finally:
            runs.clear_preloaded()  # the traces of runs the report did not read
        print(f"reproduce: wall time: report {time.monotonic() - report_start:.1f} s")
    ros_rc = 0
    if args.ros:  # the same runs through ROS: docs/experiments.md, docs/ros.md
        from . import bag_metrics

        ros_rc = bag_metrics.reproduce_check(
            args.out / "ros",
            plan.lpv_sim.parent.parent.parent / "devel",
            plan.scenarios,
            plan.runs_dir,
            args.seed,
            args.duration,
        )
    print_failures(plan, matrix, rob_failed)
    if failed or cal_failed or rob_failed:
        return 1
    return 1 if report_rc or ros_rc else 0


if __name__ == "__main__":
    sys.exit(main())
