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
Exit status: 0 written; 1 an lpv_estimate run failed; 2 bad arguments or an unusable input.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from . import bounded_file, broad_trials, inclination_references
from .atomic_file import write_text_atomically
from .cli import EXIT_FAILED, EXIT_OK, UserError, user_errors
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
    reference tilt below 90 deg), the range a pitch-only estimator pair can represent."""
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
        rmse[name] = inclination_rmse_deg(q_est, trial.quat, trial.movement)
        rmse_z_up[name] = inclination_rmse_deg(q_est, trial.quat, z_up)
    refs = {
        "accel_alone": inclination_references.accelerometer_alone(trial.acc),
        "complementary": inclination_references.complementary(trial.gyr, trial.acc, trial.dt, tau),
    }
    if vqf:
        refs["vqf_6d"] = inclination_references.vqf_6d(trial.gyr, trial.acc, trial.dt)
    for key, q in refs.items():
        rmse[key] = inclination_rmse_deg(q, trial.quat, trial.movement)
        rmse_z_up[key] = inclination_rmse_deg(q, trial.quat, z_up)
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
    estimators = [e for e in args.estimators.split(",") if e]
    if not (np.isfinite(args.complementary_tau) and args.complementary_tau > 0):
        raise UserError(
            f"--complementary-tau: must be a finite number > 0, got {args.complementary_tau}"
        )
    trials = [broad_trials.load_trial(p) for p in paths]  # every input checked before any run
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
        mismatch = broad_trials.rest_vertical_mismatch_deg(trial)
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
        print(f"{PROG}: {trial.name}: " + ", ".join(f"{k} {v:.2f}" for k, v in rmse.items()))
    results["authors"] = {
        k: v
        for k, v in results["authors"].items()
        if all(k in t["rmse_deg"] for t in results["trials"])
    }
    table = format_table(results, "rmse_deg") + "\n" + format_table(results, "rmse_deg_z_up")
    write_text_atomically(args.out / "results.json", json.dumps(results, indent=2) + "\n")
    write_text_atomically(args.out / "table.md", table)
    print(table, end="")
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
