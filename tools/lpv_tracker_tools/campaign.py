"""Monte Carlo campaigns: run lpv_sim on one scenario over a range of seeds, for several
controllers, with random perturbations of the scenario and robot, in parallel processes, and
summarise the distribution of every metric (median, 95th percentile, worst) per controller into
a markdown table and a box plot.

Example (the three controllers over 100 seeds on the paper's ramp experiment):

    tools/lpv_campaign.py --scenario config/scenarios/paper_ramps.yaml \\
        --controllers lpv nonlinear linear --seeds 1 100 --jobs 2 --out out/campaign

Perturbations (each optional; a range LO HI draws one factor per run, uniformly, from a
generator seeded by the run's seed, so the same seed gets the same perturbation for every
controller):

* --slope-scale LO HI: every terrain section's slope_deg is multiplied by the factor; strips that
  started where another strip ended (a plateau after a climb) are moved to the new end height;
* --friction-scale LO HI: every terrain friction coefficient and the tyre friction (a contact
  uses min(tyre, surface)) are multiplied by the factor;
* --imu-noise-scale LO HI: imu.accel_noise_std and imu.gyro_noise_std are multiplied (lpv_sim
  sets the Kalman R from accel_noise_std, so the filter follows the new noise);
* --mass-scale LO HI: the chassis mass of the robot is multiplied (wheels unchanged);
* gain files: a controller spec NAME:GAINFILE (e.g. lpv:config/gains/paper_lpv.yaml) runs that
  controller with that gain file; several specs of one controller compare gains.

--physics instead draws the physics campaign's world per seed (physics_draws.py: mass and its
centre, wheel radius and track, friction, torque limit, IMU mounting, noise and bias, slopes,
start pose) and keeps the controllers on the nominal robot and Kalman R.

Scale-out: --dask runs the same task list on a dask.distributed LocalCluster (--jobs workers), or
--scheduler ADDRESS on a running cluster (docs/tools.md "On a cluster").

Each perturbed run gets a temporary copy of the scenario (and robot) YAML written with PyYAML;
lpv_sim writes into a temporary directory and only its metrics.json is kept. Runs without a
perturbation (a seed-only campaign) go to lpv_sim in batches of up to BATCH_SIZE seeds of one
controller (`lpv_sim --batch-seeds`: one process, the files read once, one batch.json); a batch
that does not finish with its batch.json (a crash, a timeout) is run again seed by seed, so
that only the runs that fail count as failed. --no-batch runs every seed in its own process.

Sharding: --shard I/N runs the seeds whose position in the range is I mod N (0 <= I < N), so a
batch scheduler can split one campaign over N jobs or machines writing to the same (or merged)
--out directory; or give each job its own --seeds range. --summarize-only (with the
campaign's other options, which label the summary) then writes the summary from every run file
found. --resume skips runs whose result file says "ok".

Outputs (each written atomically, temp file + rename):
  OUT/runs/<controller label>/seed_<seed>.json   one per run: status, command, perturbation,
                                                metrics (or the error)
  OUT/summary.md, OUT/summary.json, OUT/summary.png  (unless --no-summary)

A failed run (non-zero exit, timeout, unreadable metrics) is reported and counted in the
summary; the other runs go on. Exit status: 0 all runs ok, 1 some run failed, 2 bad arguments.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import copy
import functools
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import yaml

from . import bounded_file, physics_draws  # (physics_draws uses perturb_scenario)
from .atomic_file import write_text_atomically
from .campaign_stats import METRICS, fmt, write_summary
from .cli import UserError, user_errors
from .metrics_file import describe, non_finite_metrics
from .project import CONTROLLERS, REPO

DEFAULT_LPV_SIM = REPO / "build" / "src" / "apps" / "lpv_sim"
#: The most seeds one `lpv_sim --batch-seeds` process runs (a batch's runs share its fate on a
#: crash, and the pool balances whole batches).
BATCH_SIZE = 10
PERTURBATIONS = ("slope_scale", "friction_scale", "imu_noise_scale", "mass_scale")


def draw_perturbation(seed: int, ranges: dict) -> dict:
    """One factor per perturbation given, uniform in [lo, hi], from a generator seeded by seed
    (independent of the controller, so every controller meets the same perturbed world)."""
    rng = random.Random(f"lpv_campaign:{seed}")
    out = {}
    for name in PERTURBATIONS:  # fixed order: the draws do not depend on which are given
        u = rng.random()
        if ranges.get(name) is not None:
            lo, hi = ranges[name]
            out[name] = lo + (hi - lo) * u
    return out


def _section_rise(sections: list) -> float:
    return sum(float(s["length"]) * math.tan(math.radians(float(s["slope_deg"]))) for s in sections)


def perturb_scenario(scenario: dict, robot: dict, p: dict) -> tuple[dict, dict]:
    """Returns perturbed deep copies of the scenario and robot mappings (see the module doc)."""
    sc = copy.deepcopy(scenario)
    rb = copy.deepcopy(robot)
    terrain = sc.get("terrain", {})
    strips = terrain.get("strips") or []
    if "slope_scale" in p:
        k = p["slope_scale"]
        old_ends, new_ends = [], []
        for s in strips:
            z_old = float(s["start"][2])
            end_old = z_old + _section_rise(s["sections"])
            z_new = z_old
            for e_old, e_new in zip(old_ends, new_ends):  # chained onto an earlier strip's end
                if abs(z_old - e_old) < 1e-4:
                    z_new = e_new
                    break
            for sec in s["sections"]:
                sec["slope_deg"] = float(sec["slope_deg"]) * k
            s["start"] = [float(s["start"][0]), float(s["start"][1]), z_new]
            old_ends.append(end_old)
            new_ends.append(z_new + _section_rise(s["sections"]))
    if "friction_scale" in p:
        k = p["friction_scale"]
        terrain["ground_friction"] = float(terrain["ground_friction"]) * k
        for s in strips:
            if "friction" in s:
                s["friction"] = float(s["friction"]) * k
            for sec in s["sections"]:
                if "friction" in sec:
                    sec["friction"] = float(sec["friction"]) * k
        rb["wheels"]["friction"] = float(rb["wheels"]["friction"]) * k
    if "imu_noise_scale" in p:
        k = p["imu_noise_scale"]
        sc["imu"]["accel_noise_std"] = float(sc["imu"]["accel_noise_std"]) * k
        sc["imu"]["gyro_noise_std"] = float(sc["imu"]["gyro_noise_std"]) * k
    if "mass_scale" in p:
        rb["chassis"]["mass"] = float(rb["chassis"]["mass"]) * p["mass_scale"]
    return sc, rb


@dataclass
class ControllerSpec:
    name: str  # lpv | nonlinear | linear
    gains: Optional[Path] = None

    @property
    def label(self) -> str:
        return self.name if self.gains is None else f"{self.name}-{self.gains.stem}"


def parse_controller(text: str) -> ControllerSpec:
    name, _, gains = text.partition(":")
    if name not in CONTROLLERS:
        raise argparse.ArgumentTypeError(
            f"controller must be one of {', '.join(CONTROLLERS)} (optionally NAME:GAINFILE), "
            f"got '{text}'"
        )
    if gains:
        if name == "nonlinear":
            raise argparse.ArgumentTypeError("the nonlinear controller takes no gain file")
        g = Path(gains)
        if not g.is_file():
            raise argparse.ArgumentTypeError(f"gain file not found: {gains}")
        return ControllerSpec(name, g.resolve())
    return ControllerSpec(name)


@dataclass
class Job:
    controller: ControllerSpec
    seed: int
    perturbation: dict = field(default_factory=dict)

    def result_path(self, out: Path) -> Path:
        return out / "runs" / self.controller.label / f"seed_{self.seed:06d}.json"


def _new_result(job: Job) -> dict:
    return {
        "controller": job.controller.label,
        "seed": job.seed,
        "perturbation": job.perturbation,
        "status": "failed",
    }


def _controller_args(controller: ControllerSpec, args, scenario: dict, robot: dict) -> list:
    """lpv_sim's arguments after --scenario, --out and the seed(s), the same for every run of a
    controller."""
    cmd = ["--controller", controller.name, "-q"]
    if controller.gains is not None:
        cmd += ["--gains", str(controller.gains)]
    if args.duration is not None:
        cmd += ["--duration", str(args.duration)]
    if args.physics_dt is not None:
        cmd += ["--physics-dt", repr(args.physics_dt)]
    if args.physics:  # the controller side keeps the nominal robot and IMU noise
        cmd += physics_draws.nominal_controller_args(scenario, robot)
    return cmd + args.sim_args


# CLI11's last line after a bad command line: says nothing about what is wrong.
_CLI11_HINT = "Run with --help for more information."
_SHORT_STDERR_LINES = 3


def stderr_error(stderr: str) -> str:
    """The error of a failed lpv_sim run from its stderr: the first line that says "error", else
    the whole stderr when it is short (CLI11's "--estimator: foo not in {...}"), joined by " | ",
    else its last line; CLI11's "Run with --help ..." hint is left out."""
    lines = [ln.strip() for ln in stderr.splitlines()]
    lines = [ln for ln in lines if ln and ln != _CLI11_HINT]
    if not lines:
        return "(no stderr)" if not stderr.strip() else stderr.strip().splitlines()[-1].strip()
    for ln in lines:
        if "error" in ln.lower():
            return ln
    if len(lines) <= _SHORT_STDERR_LINES:
        return " | ".join(lines)
    return lines[-1]


def _take_metrics(result: dict, metrics) -> None:
    """Puts one run's metrics.json object into its result: status ok, or the error."""
    if not isinstance(metrics, dict):
        raise ValueError("metrics.json is not a JSON object")
    result["metrics"] = metrics
    result["sim_loop_s"] = metrics.get("wall_time_s")
    bad = non_finite_metrics(metrics, METRICS)
    if bad:
        result["error"] = f"non-finite metrics: {describe(metrics, bad)}"
    else:
        result["status"] = "ok"


def run_one(job: Job, args, scenario: dict, robot: dict) -> dict:
    """Runs lpv_sim once; never raises: a failure is returned as a result with status 'failed'."""
    start = time.monotonic()
    result = _new_result(job)
    try:
        with tempfile.TemporaryDirectory(prefix="lpv_campaign_") as tmp:
            tmp = Path(tmp)
            if job.perturbation:
                if args.physics:
                    sc, rb = physics_draws.apply_physics(scenario, robot, job.perturbation)
                else:
                    sc, rb = perturb_scenario(scenario, robot, job.perturbation)
                robot_file = tmp / "robot.yaml"
                robot_file.write_text(yaml.safe_dump(rb, sort_keys=False))
                sc["robot"] = str(robot_file)
                scenario_file = tmp / args.scenario.name
                scenario_file.write_text(yaml.safe_dump(sc, sort_keys=False))
            else:
                scenario_file = args.scenario
            cmd = [str(args.lpv_sim), "--scenario", str(scenario_file), "--out", str(tmp / "out")]
            cmd += ["--seed", str(job.seed)]
            cmd += _controller_args(job.controller, args, scenario, robot)
            result["command"] = cmd
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
            result["returncode"] = p.returncode
            if p.returncode != 0:
                result["error"] = stderr_error(p.stderr)
            else:
                _take_metrics(result, bounded_file.read_json(tmp / "out" / "metrics.json"))
    except subprocess.TimeoutExpired:
        result["error"] = f"timed out after {args.timeout} s"
    except UserError as e:
        result["error"] = str(e)
    except (OSError, ValueError, KeyError, yaml.YAMLError) as e:
        result["error"] = f"{type(e).__name__}: {e}"
    result["wall_time_s"] = time.monotonic() - start
    return result


#: The simulated time of the pre-flight run of each controller [s].
PREFLIGHT_DURATION = 0.01


def preflight(args, scenario: dict, robot: dict, seed: int) -> None:
    """One short lpv_sim run per controller on the files as given (unperturbed), before any
    output is written: a file lpv_sim refuses (an unknown key, a wrong type, a gain file's
    mistake) is a UserError naming the file and key, not a failure of every seed."""
    short = argparse.Namespace(**{**vars(args), "duration": PREFLIGHT_DURATION})
    for controller in args.controllers:
        with tempfile.TemporaryDirectory(prefix="lpv_campaign_check_") as tmp:
            cmd = [str(args.lpv_sim), "--scenario", str(args.scenario), "--out", tmp + "/out"]
            cmd += ["--seed", str(seed), *_controller_args(controller, short, scenario, robot)]
            try:
                p = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
            except subprocess.TimeoutExpired:
                return  # a slow machine: the runs themselves will tell
            if p.returncode != 0:
                raise UserError(
                    f"{controller.label}: lpv_sim refuses the run: {stderr_error(p.stderr)}"
                )


def run_batch(jobs: list, args, scenario: dict, robot: dict) -> list:
    """Runs the jobs (one controller, no perturbation) in one `lpv_sim --batch-seeds` process;
    returns their results in order. If lpv_sim ends without its batch.json (a crash, a timeout,
    an unreadable file), each job runs again on its own (run_one). Never raises."""
    start = time.monotonic()
    results = [_new_result(j) for j in jobs]
    try:
        with tempfile.TemporaryDirectory(prefix="lpv_campaign_") as tmp:
            out = Path(tmp) / "out"
            cmd = [str(args.lpv_sim), "--scenario", str(args.scenario), "--out", str(out)]
            cmd += ["--batch-seeds", *(str(j.seed) for j in jobs)]
            cmd += _controller_args(jobs[0].controller, args, scenario, robot)
            p = subprocess.run(
                cmd, capture_output=True, text=True, timeout=args.timeout * len(jobs)
            )
            if p.returncode not in (0, 1) or not (out / "batch.json").is_file():
                raise OSError(f"lpv_sim --batch-seeds exited with status {p.returncode}")
            runs = bounded_file.read_json(out / "batch.json")["runs"]
            if [r["seed"] for r in runs] != [j.seed for j in jobs]:
                raise ValueError("batch.json does not hold the seeds asked for")
            wall = (time.monotonic() - start) / len(jobs)
            for res, run in zip(results, runs):
                res["command"] = cmd
                res["returncode"] = p.returncode
                if run["status"] == "ok":
                    _take_metrics(res, run["metrics"])
                else:
                    res["error"] = run["error"]
                res["wall_time_s"] = wall
            return results
    except (subprocess.TimeoutExpired, OSError, ValueError, KeyError, TypeError, UserError):
        return [run_one(j, args, scenario, robot) for j in jobs]


def _tasks(jobs: list, args) -> list:
    """The jobs in tasks: batches of one controller's seeds (run_batch) where lpv_sim can, else
    one job each (run_one). A batch is small enough that the pool keeps every worker busy."""
    if not args.batch:
        return [[j] for j in jobs]
    size = max(1, min(BATCH_SIZE, math.ceil(len(jobs) / (4 * args.jobs))))
    singles, by_controller = [], {}
    for j in jobs:
        if j.perturbation:
            singles.append([j])
        else:
            by_controller.setdefault(j.controller.label, []).append(j)
    batches = [c[k : k + size] for c in by_controller.values() for k in range(0, len(c), size)]
    return batches + singles


def run_task(task: list, args, scenario: dict, robot: dict) -> list:
    """[(job, result)] of a task of _tasks()."""
    if args.batch and not task[0].perturbation:
        return list(zip(task, run_batch(task, args, scenario, robot)))
    return [(j, run_one(j, args, scenario, robot)) for j in task]


def parse_shard(text: str) -> tuple[int, int]:
    try:
        i, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--shard must be I/N, got '{text}'")
    if n < 1 or not 0 <= i < n:
        raise argparse.ArgumentTypeError(f"--shard I/N needs 0 <= I < N, got '{text}'")
    return i, n


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="lpv_campaign.py",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--scenario", type=Path, required=True, help="scenario YAML file")
    p.add_argument(
        "--controllers",
        nargs="+",
        type=parse_controller,
        default=[parse_controller(c) for c in CONTROLLERS],
        metavar="NAME[:GAINS]",
        help="controllers to run: lpv, nonlinear, linear, optionally NAME:GAINFILE "
        "to use that gain file (default: lpv nonlinear linear with lpv_sim's "
        "default gains)",
    )
    p.add_argument(
        "--seeds",
        nargs=2,
        type=int,
        metavar=("START", "COUNT"),
        default=[1, 10],
        help="seed range START .. START+COUNT-1 (default: 1 10)",
    )
    p.add_argument(
        "--shard",
        type=parse_shard,
        default=(0, 1),
        metavar="I/N",
        help="run only the seeds at positions I, I+N, I+2N, ... of the range (default 0/1: all)",
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=max(1, (os.cpu_count() or 2) // 2),
        help="parallel lpv_sim processes (default: half the CPUs)",
    )
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument(
        "--lpv-sim",
        type=Path,
        default=Path(os.environ.get("LPV_SIM", DEFAULT_LPV_SIM)),
        help="lpv_sim binary (default: $LPV_SIM or build/src/apps/lpv_sim)",
    )
    _add_perturbations(p)
    _add_scale_out(p)
    _add_run_options(p)
    return p


def _add_perturbations(p: argparse.ArgumentParser) -> None:
    """--slope-scale, --friction-scale, --imu-noise-scale, --mass-scale."""
    for name, what in (
        ("slope-scale", "terrain slopes"),
        ("friction-scale", "terrain and tyre friction"),
        ("imu-noise-scale", "IMU accelerometer and gyro noise std"),
        ("mass-scale", "chassis mass"),
    ):
        p.add_argument(
            f"--{name}",
            nargs=2,
            type=float,
            metavar=("LO", "HI"),
            help=f"multiply the {what} by a factor drawn per seed, uniform in "
            f"[LO, HI] (LO = HI: a fixed factor)",
        )


def _add_scale_out(p: argparse.ArgumentParser) -> None:
    """--physics, --dask, --scheduler."""
    p.add_argument(
        "--physics",
        action="store_true",
        help="the physics campaign: draw the plant's mass and its centre, wheel radius and "
        "track, friction, torque limit, IMU mounting, noise and bias, slopes and start pose per "
        "seed within physics_draws.PHYSICS_RANGES (docs/tools.md); the controllers keep the "
        "nominal robot and Kalman R (not with the four factor options)",
    )
    p.add_argument(
        "--dask",
        action="store_true",
        help="run the task list on Dask (dask.distributed): a LocalCluster of --jobs worker "
        "processes, or the cluster of --scheduler",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786 (implies --dask); its workers "
        "need lpv_sim, the scenario and gain files at the same paths",
    )


def _add_run_options(p: argparse.ArgumentParser) -> None:
    """Each run, resuming, sharded summaries, output."""
    p.add_argument("--duration", type=float, help="override the scenario duration [s]")
    p.add_argument(
        "--physics-dt",
        type=float,
        metavar="S",
        help="override the scenario's rates.physics_dt, the ODE step of every run (lpv_sim "
        "--physics-dt) [s]",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=600.0,
        help="a run taking longer than this is killed and counted failed [s] (default 600)",
    )
    p.add_argument(
        "--sim-arg",
        dest="sim_args",
        action="append",
        default=[],
        metavar="ARG",
        help="extra argument passed to every lpv_sim run (repeat, e.g. "
        "--sim-arg=--estimator --sim-arg=accel)",
    )
    p.add_argument(
        "--resume", action="store_true", help="skip runs whose result file exists with status ok"
    )
    p.add_argument(
        "--no-batch",
        action="store_true",
        help="run every seed in its own lpv_sim process (default: the runs without a "
        f"perturbation go in batches of up to {BATCH_SIZE} seeds, lpv_sim --batch-seeds)",
    )
    p.add_argument(
        "--summarize-only",
        action="store_true",
        help="run nothing; write the summary from the run files in --out (e.g. "
        "after all shards finished)",
    )
    p.add_argument(
        "--no-summary",
        action="store_true",
        help="do not write the summary (e.g. in each shard of a split campaign)",
    )
    p.add_argument("--no-plot", action="store_true", help="write no summary.png")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")


def _ranges(parser: argparse.ArgumentParser, args) -> dict:
    """The perturbation ranges given, {name: (lo, hi)}; a bad one is a usage error."""
    ranges = {}
    for name in PERTURBATIONS:
        r = getattr(args, name)
        if r is not None:
            if not (math.isfinite(r[0]) and math.isfinite(r[1])) or r[0] <= 0 or r[1] < r[0]:
                parser.error(f"--{name.replace('_', '-')} needs 0 < LO <= HI, got {r}")
            ranges[name] = tuple(r)
    return ranges


def _read_scenario(path: Path) -> tuple:
    """(scenario, robot) mappings of the scenario file and the robot file it names."""
    scenario = bounded_file.read_yaml(path)
    if not isinstance(scenario, dict) or not isinstance(scenario.get("robot"), str):
        raise UserError(f"{path}: robot: missing (expected the robot file's path)")
    robot_path = Path(scenario["robot"])
    if not robot_path.is_absolute():
        robot_path = path.parent / robot_path
    robot = bounded_file.read_yaml(robot_path)
    if not isinstance(robot, dict):
        raise UserError(f"{robot_path}: expected a YAML mapping at the top level")
    return scenario, robot


def _thread_results(tasks: list, args, scenario: dict, robot: dict):
    """(job, result) as their tasks finish, args.jobs lpv_sim processes at a time (the
    default)."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(run_task, t, args, scenario, robot) for t in tasks]
        for fut in concurrent.futures.as_completed(futures):
            yield from fut.result()


def _dask_results(tasks: list, args, scenario: dict, robot: dict):
    """(job, result) as their tasks finish on Dask: the same run_task tasks, on a LocalCluster
    of args.jobs single-threaded worker processes or on the --scheduler's cluster."""
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(
            n_workers=args.jobs, threads_per_worker=1, dashboard_address=None, processes=True
        )
        client = Client(cluster)
    try:
        futures = [
            client.submit(run_task, t, args, scenario, robot, pure=False, key=f"task-{k}")
            for k, t in enumerate(tasks)
        ]
        for fut in as_completed(futures):
            yield from fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_jobs(jobs: list, args, scenario: dict, robot: dict) -> int:
    """Runs the jobs, writing each result file; returns the failures."""
    failed = 0
    t0 = time.monotonic()
    results = _dask_results if args.dask else _thread_results
    for n, (job, res) in enumerate(results(_tasks(jobs, args), args, scenario, robot), 1):
        write_text_atomically(job.result_path(args.out), json.dumps(res, indent=1) + "\n")
        if res["status"] != "ok":
            failed += 1
            print(
                f"lpv_campaign: run failed: {job.controller.label} seed {job.seed}: "
                f"{res.get('error')}",
                file=sys.stderr,
            )
        elif not args.quiet:
            print(
                f"[{n}/{len(jobs)}] {job.controller.label} seed {job.seed}: rms e2 "
                f"{fmt(res['metrics'].get('rms_e2'))} m ({res['wall_time_s']:.2f} s)"
            )
    if not args.quiet:
        print(f"{len(jobs)} runs ({failed} failed) in {time.monotonic() - t0:.1f} s")
    return failed


@functools.lru_cache(maxsize=None)
def _help_text(lpv_sim: Path) -> str:
    """`lpv_sim --help`'s output ("" if it cannot run)."""
    try:
        p = subprocess.run([str(lpv_sim), "--help"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return p.stdout


def _has_option(lpv_sim: Path, option: str) -> bool:
    """Whether `lpv_sim --help` lists the option (e.g. --no-trace, which a newer build has)."""
    return option in _help_text(lpv_sim)


def _done(job: Job, out: Path) -> bool:
    """Whether the job's result file exists with status ok (--resume)."""
    try:
        return bounded_file.read_json(job.result_path(out)).get("status") == "ok"
    except (UserError, AttributeError):
        return False


@user_errors("lpv_campaign")
def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.seeds[1] < 1:
        parser.error("--seeds COUNT must be >= 1")
    if args.seeds[0] < 0:
        parser.error("--seeds START must be >= 0")
    if args.jobs < 1:
        parser.error("--jobs must be >= 1")
    if args.physics_dt is not None and not args.physics_dt > 0:
        parser.error("--physics-dt must be > 0")
    ranges = _ranges(parser, args)
    if args.physics and ranges:
        parser.error("--physics draws every factor itself: drop the --*-scale options")
    if args.scheduler:
        args.dask = True
    bounded_file.check_regular(args.scenario)

    start, count = args.seeds
    shard_i, shard_n = args.shard
    meta = {
        "scenario": args.scenario.stem,
        "scenario_file": str(args.scenario),
        "seeds": f"{start}..{start + count - 1}",
        "controllers": [c.label for c in args.controllers],
        "perturbations": (
            "physics (physics_draws.PHYSICS_RANGES; controllers on the nominal robot)"
            if args.physics
            else ", ".join(f"{k} in [{lo:g}, {hi:g}]" for k, (lo, hi) in ranges.items())
        ),
        "physics_dt": args.physics_dt,  # None: the scenario's rates.physics_dt
        "command": "lpv_campaign.py " + " ".join(argv if argv is not None else sys.argv[1:]),
    }
    if args.summarize_only:
        summary = write_summary(args.out, meta, args.no_plot)
        for ctrl, entry in summary.items():
            for f in entry["failures"]:
                print(
                    f"lpv_campaign: run failed: {ctrl} seed {f['seed']}: {f['error']}",
                    file=sys.stderr,
                )
        if not args.quiet:
            print(
                f"summary of {sum(e['runs'] for e in summary.values())} runs -> "
                f"{args.out / 'summary.md'}"
            )
        return 0 if all(e["failed"] == 0 for e in summary.values()) else 1

    if not args.lpv_sim.exists():
        parser.error(f"--lpv-sim: not found: {args.lpv_sim} (build it, or set $LPV_SIM)")
    scenario, robot = _read_scenario(args.scenario)
    created = not args.out.exists()
    try:  # an --out that cannot be written fails now, not after the first run
        (args.out / "runs").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"{args.out}: cannot write: {exc.strerror}") from None
    try:
        preflight(args, scenario, robot, start)
    except UserError:
        if created:  # the empty directories made just now, nothing else
            (args.out / "runs").rmdir()
            args.out.rmdir()
        raise
    seeds = [s for k, s in enumerate(range(start, start + count)) if k % shard_n == shard_i]
    draw = physics_draws.draw_physics if args.physics else lambda s: draw_perturbation(s, ranges)
    jobs = [Job(c, s, draw(s)) for s in seeds for c in args.controllers]
    if "--no-trace" not in args.sim_args and _has_option(args.lpv_sim, "--no-trace"):
        args.sim_args = args.sim_args + ["--no-trace"]  # only metrics.json is kept anyway
    # Batches need --batch-seeds (a newer lpv_sim), which needs --no-trace.
    args.batch = (
        not args.no_batch
        and "--no-trace" in args.sim_args
        and _has_option(args.lpv_sim, "--batch-seeds")
    )
    if args.resume:
        jobs = [j for j in jobs if not _done(j, args.out)]
    failed = _run_jobs(jobs, args, scenario, robot)
    if not args.no_summary:
        write_summary(args.out, meta, args.no_plot)
        if not args.quiet:
            print(f"summary -> {args.out / 'summary.md'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
