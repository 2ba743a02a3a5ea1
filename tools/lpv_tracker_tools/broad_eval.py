"""lpv-broad-eval: inclination RMSE of our estimators on the BROAD dataset, beside references.

    lpv-broad-eval DATASET_DIR --out DIR [--estimators kf,accel,gyro,inclination]
                   [--lpv-estimate PATH]

DATASET_DIR is a copy of BROAD (Laidig, Caruso, Cereatti, Seel, "BROAD - A Benchmark for Robust
Inertial Orientation Estimation", Data 6(7), 2021, doi:10.3390/data6070072, CC-BY-4.0; e.g.
fetched by scripts/fetch_broad.sh) with its data_mat/*.mat, or a directory of excerpt CSVs
(tests/data/broad/). Each trial is converted to imu.csv (broad_trials.py), each of our
estimators runs over it through the app lpv_estimate, and the references run in Python
(inclination_references.py: accelerometer alone, a one-time-constant complementary filter, VQF
6D). The inclination RMSE over the movement phases is BROAD's (inclination_metric.py). The
authors' own figures (Madgwick and Mahony, 9D with the magnetometer, at their TAGP parameters)
are quoted per trial from DATASET_DIR/example_code/out/results_*_average_rmse.json when the
copy has them.

Writes DIR/trials/<trial>/imu.csv, DIR/trials/<trial>/<estimator>/ (lpv_estimate's set),
DIR/results.json and DIR/table.md (docs/outputs.md).
Exit status: 0 written; 1 an lpv_estimate run failed; 2 bad arguments (an unknown --estimators
name, a number out of lpv_estimate's range) or an unusable input (a trial without movement
samples), checked before anything is written.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from . import bounded_file, broad_trials, inclination_references
from .atomic_file import write_text_atomically
from .cli import EXIT_FAILED, EXIT_OK, UserError, file_error, user_errors
from .inclination_metric import (
    inclination_rmse_deg,
    quat_from_vertical,
    reference_tilt_deg,
    vertical_from_roll_pitch,
)
from .project import REPO

PROG = "lpv-broad-eval"
#: lpv_estimate --estimator names run by default (the wiring layer's, docs/tools.md).
DEFAULT_ESTIMATORS = ("kf", "accel", "gyro", "inclination")
#: The names lpv_estimate accepts (lpv_sim's without truth: a recording has no true attitude).
ESTIMATORS = ("kf", "accel", "gyro", "inclination")
#: lpv_estimate's ranges of --kalman-q and --kalman-r (src/apps/cli_checks.hpp) [-, rad^2].
KALMAN_RANGES = {"--kalman-q": (1e-12, 1e6), "--kalman-r": (1e-12, 100.0)}
#: The files of an lpv_estimate output set (what a stale estimator folder may hold).
ESTIMATE_FILES = {"estimate.csv", "estimate.json"}
#: The authors' result files of the BROAD example code (example_code/out/) and their filters.
AUTHOR_RESULTS = (
    ("madgwick_9d_tagp", "results_madgwick_average_rmse.json"),
    ("mahony_9d_tagp", "results_mahony_average_rmse.json"),
)
#: Columns of table.md: (key in results.json, heading).
REFERENCE_COLUMNS = (
    ("accel_alone", "accelerometer alone (Python)"),
    ("complementary", "complementary (tau)"),
    ("vqf_6d", "VQF 6D (`vqf`)"),
)


def default_lpv_estimate() -> Path:
    """$LPV_ESTIMATE, else lpv_estimate beside $LPV_SIM, else build/src/apps/lpv_estimate."""
    if os.environ.get("LPV_ESTIMATE"):
        return Path(os.environ["LPV_ESTIMATE"])
    if os.environ.get("LPV_SIM"):
        return Path(os.environ["LPV_SIM"]).with_name("lpv_estimate")
    return REPO / "build" / "src" / "apps" / "lpv_estimate"


def run_estimator(app: Path, imu_csv: Path, estimator: str, out: Path, extra: list) -> tuple:
    """(roll, pitch) [rad] per sample from `lpv_estimate`; RuntimeError with its stderr when
    it fails."""
    cmd = [str(app), "--imu", str(imu_csv), "--estimator", estimator, "--out", str(out), "-q"]
    proc = subprocess.run(cmd + extra, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(
            f"{' '.join(cmd + extra)} exited {proc.returncode}: {proc.stderr.strip()}"
        )
    est = np.loadtxt(out / "estimate.csv", delimiter=",", skiprows=1, usecols=(1, 2), ndmin=2)
    return est[:, 0], est[:, 1]


def finite_or_none(value):
    """A float for results.json: a non-finite one (a failed estimate, no samples) is None, JSON
    null, so the file stays strict JSON."""
    return float(value) if value is not None and math.isfinite(value) else None


def rmse_or_none(q_est, q_ref, use):
    """inclination_rmse_deg, or None without a sample to take it over or for a non-finite
    estimate."""
    if not np.any(use & np.all(np.isfinite(q_ref), axis=1)):
        return None
    return finite_or_none(inclination_rmse_deg(q_est, q_ref, use))


def parse_estimators(text: str) -> list:
    """--estimators: comma-separated names lpv_estimate accepts, each once; UserError naming the
    option otherwise."""
    names = [e.strip() for e in text.split(",") if e.strip()]
    if not names:
        raise UserError("--estimators: no estimator given")
    bad = [e for e in names if e not in ESTIMATORS]
    if bad:
        hint = " (lpv_estimate refuses truth: a recording has none)" if "truth" in bad else ""
        raise UserError(
            f"--estimators: {', '.join(map(repr, bad))}: not one of {','.join(ESTIMATORS)}{hint}"
        )
    dup = sorted({e for e in names if names.count(e) > 1})
    if dup:
        raise UserError(f"--estimators: {', '.join(dup)} given twice")
    return names


def check_numbers(args) -> None:
    """The numeric options, before anything is read or written: UserError naming the option."""
    tau = args.complementary_tau
    if not (math.isfinite(tau) and tau > 0):
        raise UserError(f"--complementary-tau: must be a finite number > 0, got {tau}")
    for opt, val in (("--kalman-q", args.kalman_q), ("--kalman-r", args.kalman_r)):
        lo, hi = KALMAN_RANGES[opt]
        if val is not None and not (math.isfinite(val) and lo <= val <= hi):
            raise UserError(f"{opt}: must be a finite number in [{lo:g}, {hi:g}], got {val}")


def check_movement(path: Path, trial) -> None:
    """A trial without a movement sample that has a reference cannot be scored (BROAD's metric
    is taken over the movement phases): an unusable trial file, as a malformed one is."""
    if not trial.movement.any():
        reason = "no movement samples (movement is 0 throughout)"
    elif not np.all(np.isfinite(trial.quat[trial.movement]), axis=1).any():
        reason = "no movement sample has an optical reference (all lost)"
    else:
        return
    raise file_error(path, f"{reason}: nothing to evaluate, the RMSE is over the movement phases")


def remove_stale_outputs(out: Path, trials: list, estimators: list) -> list:
    """Removes from OUT/trials/ what an earlier run into the same --out left and this one did
    not write, so that the folders match results.json: the folders of estimators not run now
    (lpv_estimate sets: estimate.csv and estimate.json only) and the folders of trials not
    evaluated now (imu.csv and such sets only). Anything else is left alone. Returns the removed
    paths."""
    root = out / "trials"
    if not root.is_dir():
        return []

    def is_estimate_set(d: Path) -> bool:
        return d.is_dir() and not d.is_symlink() and {f.name for f in d.iterdir()} <= ESTIMATE_FILES

    def ours(f: Path) -> bool:
        return (f.name == "imu.csv" and f.is_file()) or is_estimate_set(f)

    names = {t.name for t in trials}
    removed = []
    for tdir in sorted(root.iterdir()):
        if not tdir.is_dir() or tdir.is_symlink():
            continue
        entries = sorted(tdir.iterdir())
        if tdir.name not in names:
            if all(ours(f) for f in entries):
                shutil.rmtree(tdir)
                removed.append(tdir)
            continue
        for d in entries:
            if d.name not in estimators and is_estimate_set(d):
                shutil.rmtree(d)
                removed.append(d)
    return removed


def author_figures(dataset: Path) -> dict:
    """{filter: {"source": file, "parameters": ..., "trials": {trial: RMSE [deg]}}} from the
    authors' example_code/out/ files that exist."""
    out = {}
    for key, name in AUTHOR_RESULTS:
        path = dataset / "example_code" / "out" / name
        if not path.is_file():
            continue
        doc = bounded_file.read_json(path)
        try:
            trials = {
                t: float(v["tagp_parameters"]["inclination_rmse_deg"])
                for t, v in doc["trials"].items()
            }
        except (KeyError, TypeError, ValueError):
            raise UserError(f"{path}: trials.*.tagp_parameters.inclination_rmse_deg missing")
        out[key] = {
            "source": f"BROAD example_code/out/{name} (tagp_parameters, inclination_rmse_deg)",
            "parameters": doc.get("tagp_parameters"),
            "trials": trials,
        }
    return out


def evaluate_trial(trial, app: Path, out: Path, estimators, extra: list, tau: float, vqf: bool):
    """Two dicts {estimator or reference: inclination RMSE [deg]}: over the movement phases
    (BROAD's metric), and over the movement samples where the sensor's z axis points up (the
    reference tilt below 90 deg), the range a pitch-only estimator pair can represent. None
    where there is no figure (a non-finite estimate; no movement sample with z up)."""
    tdir = out / "trials" / trial.name
    tdir.mkdir(parents=True, exist_ok=True)
    imu_csv = tdir / "imu.csv"
    broad_trials.write_imu_csv(trial, imu_csv)
    z_up = trial.movement & (reference_tilt_deg(trial.quat) < 90.0)  # NaN compares False
    rmse, rmse_z_up = {}, {}
    for name in estimators:
        roll, pitch = run_estimator(app, imu_csv, name, tdir / name, extra)
        if len(roll) != len(trial.acc):
            raise RuntimeError(
                f"{tdir / name}/estimate.csv: {len(roll)} rows, not {len(trial.acc)}"
            )
        q_est = quat_from_vertical(vertical_from_roll_pitch(roll, pitch))
        rmse[name] = rmse_or_none(q_est, trial.quat, trial.movement)
        rmse_z_up[name] = rmse_or_none(q_est, trial.quat, z_up)
    refs = {
        "accel_alone": inclination_references.accelerometer_alone(trial.acc),
        "complementary": inclination_references.complementary(trial.gyr, trial.acc, trial.dt, tau),
    }
    if vqf:
        refs["vqf_6d"] = inclination_references.vqf_6d(trial.gyr, trial.acc, trial.dt)
    for key, q in refs.items():
        rmse[key] = rmse_or_none(q, trial.quat, trial.movement)
        rmse_z_up[key] = rmse_or_none(q, trial.quat, z_up)
    return rmse, rmse_z_up


def class_means(trials: list, metric: str, key: str) -> dict:
    """{class: mean of the trials' t[metric][key]} in the trials' order, and the mean over all
    trials (BROAD averages a group's per-trial RMSEs the same way)."""
    groups: dict = {}
    for t in trials:
        groups.setdefault(t["class"], []).append(t[metric].get(key))
    groups["mean over the trials"] = [t[metric].get(key) for t in trials]
    return {
        c: (float(np.mean(v)) if all(x is not None for x in v) else None) for c, v in groups.items()
    }


TABLE_INTRO = {
    "rmse_deg": "Inclination RMSE [deg] over the movement phases (BROAD's definition), mean over "
    "the trials of each class:",
    "rmse_deg_z_up": "The same over the movement samples where the IMU's z axis points up (the "
    "reference's tilt below 90 deg), the range a pitch-only estimator pair can represent "
    "(the authors publish no such figure):",
}


def format_table(results: dict, metric: str = "rmse_deg") -> str:
    """table.md's table of `metric` ("rmse_deg" or "rmse_deg_z_up")."""
    trials = results["trials"]
    cols = [(e, f"`{e}` (lpv_estimate)") for e in results["estimators"]]
    cols += [
        (k, h.replace("tau", f"tau {results['complementary_tau_s']:g} s"))
        for k, h in REFERENCE_COLUMNS
    ]
    cols = [(k, h) for k, h in cols if trials and k in trials[0][metric]]
    if metric == "rmse_deg":
        cols += [
            (k, f"authors: {k.split('_')[0].capitalize()} 9D, TAGP") for k in results["authors"]
        ]
    per_class = {k: class_means(trials, metric, k) for k, _ in cols}
    lines = [
        TABLE_INTRO[metric],
        "",
        "| class | trials | " + " | ".join(h for _, h in cols) + " |",
        "|---|---|" + "---|" * len(cols),
    ]
    counts: dict = {}
    for t in trials:
        counts[t["class"]] = counts.get(t["class"], 0) + 1
    counts["mean over the trials"] = len(trials)
    for c in counts:
        cells = [
            f"{per_class[k][c]:.2f}" if per_class[k][c] is not None else "n/a" for k, _ in cols
        ]
        lines.append(f"| {c} | {counts[c]} | " + " | ".join(cells) + " |")
    for t in trials:
        missing = [k for k, _ in cols if t[metric].get(k) is None]
        if missing:
            reason = (
                "no movement sample with the IMU's z axis up"
                if metric == "rmse_deg_z_up" and t.get("z_up_movement_samples") == 0
                else "a non-finite estimate"
            )
            lines.append("")
            lines.append(f"n/a: `{t['name']}` has no figure for {', '.join(missing)}: {reason}.")
    for k in results["authors"] if metric == "rmse_deg" else ():
        lines.append("")
        lines.append(
            f"{k}: quoted from {results['authors'][k]['source']}, parameters "
            f"{json.dumps(results['authors'][k]['parameters'])}."
        )
    return "\n".join(lines) + "\n"


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "dataset", type=Path, help="the BROAD copy (data_mat/) or a directory of excerpt CSVs"
    )
    ap.add_argument("--out", type=Path, required=True, help="output directory")
    ap.add_argument(
        "--estimators",
        default=",".join(DEFAULT_ESTIMATORS),
        help="lpv_estimate --estimator names, comma-separated (default: %(default)s)",
    )
    ap.add_argument(
        "--lpv-estimate",
        type=Path,
        default=None,
        help="the lpv_estimate app (default: $LPV_ESTIMATE, else beside $LPV_SIM, "
        "else build/src/apps/lpv_estimate)",
    )
    ap.add_argument("--kalman-q", type=float, help="lpv_estimate --kalman-q (default: its own)")
    ap.add_argument("--kalman-r", type=float, help="lpv_estimate --kalman-r [rad^2]")
    ap.add_argument(
        "--complementary-tau",
        type=float,
        default=1.0,
        help="time constant of the complementary filter [s] (default: %(default)s)",
    )
    ap.add_argument("--no-vqf", action="store_true", help="skip VQF (e.g. without the vqf package)")
    ap.add_argument(
        "--write-excerpt",
        nargs=4,
        metavar=("TRIAL", "START_S", "SECONDS", "FILE"),
        help="only write samples [START_S, START_S + SECONDS) of TRIAL (a file name "
        "stem of the dataset) as an excerpt CSV to FILE",
    )
    return ap


@user_errors(PROG)
def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    paths = broad_trials.find_trials(args.dataset)
    if args.write_excerpt:
        name, start, seconds, dest = args.write_excerpt
        match = [p for p in paths if p.stem == name]
        if not match:
            raise UserError(f"{args.dataset}: no trial {name!r}")
        ex = broad_trials.write_excerpt(
            broad_trials.load_trial(match[0]), float(start), float(seconds), Path(dest)
        )
        print(f"{PROG}: wrote {len(ex.acc)} samples of {name} to {dest}")
        return EXIT_OK
    estimators = parse_estimators(args.estimators)  # every option and input checked first
    check_numbers(args)
    trials = [broad_trials.load_trial(p) for p in paths]
    for path, trial in zip(paths, trials):
        check_movement(path, trial)
    app = args.lpv_estimate or default_lpv_estimate()
    if not os.access(app, os.X_OK):
        raise UserError(
            f"{app}: lpv_estimate not found or not executable (build it, or pass --lpv-estimate)"
        )
    extra = []
    for opt, val in (("--kalman-q", args.kalman_q), ("--kalman-r", args.kalman_r)):
        if val is not None:
            extra += [opt, repr(val)]
    authors = author_figures(args.dataset)
    args.out.mkdir(parents=True, exist_ok=True)
    results = {
        "dataset": "BROAD (Laidig et al., Data 6(7), 2021, doi:10.3390/data6070072, CC-BY-4.0)",
        "metric": "inclination RMSE [deg] over the movement phases, BROAD's definition",
        "estimators": estimators,
        "lpv_estimate_options": extra,
        "complementary_tau_s": args.complementary_tau,
        "authors": {k: {x: v[x] for x in ("source", "parameters")} for k, v in authors.items()},
        "trials": [],
    }
    for path, trial in zip(paths, trials):
        mismatch = finite_or_none(broad_trials.rest_vertical_mismatch_deg(trial))
        try:
            rmse, rmse_z_up = evaluate_trial(
                trial, app, args.out, estimators, extra, args.complementary_tau, not args.no_vqf
            )
        except RuntimeError as exc:
            print(f"{PROG}: error: {exc}", file=sys.stderr)
            return EXIT_FAILED
        for k, v in authors.items():
            if trial.name in v["trials"]:
                rmse[k] = v["trials"][trial.name]
        results["trials"].append(
            {
                "name": trial.name,
                "class": broad_trials.trial_class(trial.name),
                "source": str(path),
                "samples": len(trial.acc),
                "rate_hz": trial.rate,
                "movement_samples": int(trial.movement.sum()),
                "rest_vertical_mismatch_deg": mismatch,
                "z_up_movement_samples": int(
                    (trial.movement & (reference_tilt_deg(trial.quat) < 90.0)).sum()
                ),
                "rmse_deg": rmse,
                "rmse_deg_z_up": rmse_z_up,
            }
        )
        print(
            f"{PROG}: {trial.name}: "
            + ", ".join(f"{k} {v:.2f}" if v is not None else f"{k} n/a" for k, v in rmse.items())
        )
    results["authors"] = {
        k: v
        for k, v in results["authors"].items()
        if all(k in t["rmse_deg"] for t in results["trials"])
    }
    table = format_table(results, "rmse_deg") + "\n" + format_table(results, "rmse_deg_z_up")
    for stale in remove_stale_outputs(args.out, trials, estimators):
        print(f"{PROG}: removed {stale} (an earlier run's, not in this one)")
    text = json.dumps(results, indent=2, allow_nan=False)
    write_text_atomically(args.out / "results.json", text + "\n")
    write_text_atomically(args.out / "table.md", table)
    print(table, end="")
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
