"""Statistics of a Monte Carlo campaign (tools/lpv_campaign.py): per controller, the run counts,
the failure rate and the distribution of every metric over the successful runs (median, 5th and
95th percentiles, worst); between the first controller and each other one, the median of the
paired (same seed, same drawn world) differences with its 95 % bootstrap interval
(bootstrap.py); as OUT/summary.md, OUT/summary.json and the box plot OUT/summary.png."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Optional

import numpy as np

from . import bounded_file
from .atomic_file import write_bytes_atomically, write_text_atomically
from .bootstrap import paired_difference
from .cli import UserError
from .metrics_file import describe, non_finite_metrics

# metric -> (label, unit); all are "lower is better", so "worst" is the maximum.
METRICS = {
    "rms_e1": ("RMS e1", "m"),
    "rms_e2": ("RMS e2", "m"),
    "rms_e3": ("RMS e3", "rad"),
    "max_abs_e2": ("max \\|e2\\|", "m"),
    "ground_speed_rms_error": ("ground-speed RMS error on slopes", "m/s"),
    "pitch_rmse": ("pitch RMSE (fed to the controller)", "rad"),
    "recovery_time": ("recovery time after the push", "s"),
    "time_outside_polytope": ("time outside the polytope", "s"),
    "max_abs_pitch_error_kf": ("max Kalman pitch error", "rad"),
    "pitch_reconvergence_time": ("pitch re-convergence after an IMU fault", "s"),
}


#: A successful run whose max |e2| exceeds this lost the path [m]: counted in the failure rate
#: with the runs that failed (0.5 m: five times paper_ramps' push response, 0.10 m).
LOST_E2 = 0.5


PLOTTED = ("rms_e1", "rms_e2", "rms_e3", "max_abs_e2", "ground_speed_rms_error", "recovery_time")


def load_results(out: Path) -> list:
    results = []
    for f in sorted((out / "runs").glob("*/seed_*.json")):
        try:
            r = bounded_file.read_json(f)
            if not isinstance(r, dict):
                raise UserError(f"{f}: expected a JSON object")
        except UserError as e:
            r = {"status": "failed", "error": f"unreadable result file: {e}"}
        r.setdefault("controller", f.parent.name)
        r.setdefault("seed", None)
        results.append(_checked(r))
    return results


def _checked(result: dict) -> dict:
    """The result, as failed when it says ok but its metrics are not an object or hold a
    non-finite value (a result file written before lpv_campaign checked them)."""
    if result.get("status") != "ok":
        return result
    metrics = result.get("metrics")
    if not isinstance(metrics, dict):
        return {**result, "status": "failed", "error": "no metrics object"}
    bad = non_finite_metrics(metrics, METRICS)
    if bad:
        return {
            **result,
            "status": "failed",
            "error": f"non-finite metrics: {describe(metrics, bad)}",
        }
    return result


def summarise(results: list, order: Optional[list] = None) -> dict:
    """Per controller (in `order` first, then by name): run counts and, per metric, n, missing
    (null), median, p95, worst."""
    by_ctrl: dict = {c: [] for c in (order or [])}
    for r in sorted(results, key=lambda r: (r.get("seed") is None, r.get("seed") or 0)):
        by_ctrl.setdefault(r["controller"], []).append(r)
    summary = {}
    for ctrl, rs in by_ctrl.items():
        if not rs:
            continue
        ok = [r for r in rs if r.get("status") == "ok"]
        lost = [r for r in ok if (r["metrics"].get("max_abs_e2") or 0.0) > LOST_E2]
        entry = {
            "runs": len(rs),
            "ok": len(ok),
            "failed": len(rs) - len(ok),
            "lost": len(lost),
            "failure_rate": (len(rs) - len(ok) + len(lost)) / len(rs),
            "failures": [
                {"seed": r.get("seed"), "error": r.get("error")}
                for r in rs
                if r.get("status") != "ok"
            ],
            "metrics": {},
        }
        for key in METRICS:
            vals = [r["metrics"].get(key) for r in ok]
            present = [float(v) for v in vals if v is not None]
            entry["metrics"][key] = {
                "n": len(present),
                "missing": len(vals) - len(present),
                "p5": float(np.percentile(present, 5)) if present else None,
                "median": float(np.percentile(present, 50)) if present else None,
                "p95": float(np.percentile(present, 95)) if present else None,
                "worst": max(present) if present else None,
                "values": present,
            }
        summary[ctrl] = entry
    return summary


def differences(results: list, order: list) -> dict:
    """{other controller: {metric: PairedDifference.as_dict()}}: the first controller of `order`
    minus each other one, paired by seed over the seeds where both runs are ok and the metric is
    not null (negative: the first controller is better)."""
    by = {}
    for r in results:
        if r.get("status") == "ok" and r.get("seed") is not None:
            by.setdefault(r["controller"], {})[r["seed"]] = r["metrics"]
    if not order or order[0] not in by:
        return {}
    first = by[order[0]]
    out = {}
    for other in order[1:]:
        if other not in by:
            continue
        out[other] = {}
        for key in METRICS:
            seeds = sorted(
                s
                for s in set(first) & set(by[other])
                if first[s].get(key) is not None and by[other][s].get(key) is not None
            )
            if not seeds:
                continue
            d = paired_difference(
                [float(first[s][key]) for s in seeds], [float(by[other][s][key]) for s in seeds]
            )
            out[other][key] = d.as_dict()
    return out


def fmt(v) -> str:
    if v is None:
        return "-"
    return f"{v:.4g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.3e}"


def physics_step(meta: dict) -> str:
    """The campaign's ODE step as the summary states it."""
    dt = meta.get("physics_dt")
    return "the scenario's rates.physics_dt" if dt is None else f"{dt * 1e3:g} ms (--physics-dt)"


def markdown(summary: dict, meta: dict) -> str:
    lines = [
        f"# Campaign: {meta['scenario']}",
        "",
        f"Seeds {meta['seeds']}, controllers {', '.join(summary)}; perturbations: "
        f"{meta['perturbations'] or 'none'}; ODE step {physics_step(meta)}. Generated by "
        f"`tools/lpv_campaign.py` ({meta['command']}).",
        "",
        f"| controller | runs | ok | failed | lost (max \\|e2\\| > {LOST_E2:g} m) | failure rate |",
        "|---|---|---|---|---|---|",
    ]
    for ctrl, e in summary.items():
        lines.append(
            f"| {ctrl} | {e['runs']} | {e['ok']} | {e['failed']} | {e['lost']} | "
            f"{e['failure_rate']:.1%} |"
        )
    lines += [
        "",
        "Distribution over the successful runs (lower is better; `missing` counts runs "
        "where the metric is null, e.g. no recovery within the run):",
        "",
        "| metric | controller | n | missing | 5th pct | median | 95th pct | worst |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for key, (label, unit) in METRICS.items():
        for ctrl, e in summary.items():
            m = e["metrics"][key]
            lines.append(
                f"| {label} [{unit}] | {ctrl} | {m['n']} | {m['missing']} | {fmt(m['p5'])} | "
                f"{fmt(m['median'])} | {fmt(m['p95'])} | {fmt(m['worst'])} |"
            )
    diffs = meta.get("differences") or {}
    if diffs:
        first = next(iter(summary))
        lines += [
            "",
            f"Paired differences {first} - other (same seed, same world): median and 95 % "
            "bootstrap interval (negative: " + first + " lower):",
            "",
            "| metric | other | pairs | median difference | 95 % interval | relative |",
            "|---|---|---|---|---|---|",
        ]
        for key, (label, unit) in METRICS.items():
            for other, per in diffs.items():
                d = per.get(key)
                if d is None:
                    continue
                rel = d["relative_median_difference"]
                lines.append(
                    f"| {label} [{unit}] | {other} | {d['n']} | {fmt(d['median_difference'])} | "
                    f"[{fmt(d['ci_low'])}, {fmt(d['ci_high'])}] | "
                    + ("-" if rel is None else f"{rel:+.1%}")
                    + " |"
                )
    failures = [(c, f) for c, e in summary.items() for f in e["failures"]]
    if failures:
        lines += ["", "Failed runs:", ""]
        lines += [f"- {c} seed {f['seed']}: {f['error']}" for c, f in failures]
    return "\n".join(lines) + "\n"


def plot(summary: dict, path: Path, title: str) -> None:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ctrls = list(summary)
    fig, axes = plt.subplots(2, 3, figsize=(12, 7))
    for ax, key in zip(axes.flat, PLOTTED):
        label, unit = METRICS[key]
        label = label.replace("\\", "")
        data = [summary[c]["metrics"][key]["values"] for c in ctrls]
        if any(data):
            ax.boxplot([d if d else [math.nan] for d in data], whis=(5, 95), showfliers=True)
            ax.set_xticks(range(1, len(ctrls) + 1), ctrls)
        ax.set_ylim(bottom=0)  # every metric is >= 0: compare controllers on an absolute scale
        ax.set_title(label, fontsize=10)
        ax.set_ylabel(f"[{unit}]")
        ax.grid(True, axis="y", alpha=0.3)
        missing = [summary[c]["metrics"][key]["missing"] for c in ctrls]
        if any(missing):
            ax.set_xlabel(
                "null: " + ", ".join(f"{c} {m}" for c, m in zip(ctrls, missing)), fontsize=8
            )
    fig.suptitle(
        title + "\n(box: quartiles, whiskers: 5th-95th percentile, dots: beyond)", fontsize=10
    )
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    write_bytes_atomically(path, buf.getvalue())


def write_summary(out: Path, meta: dict, no_plot: bool) -> dict:
    results = load_results(out)
    summary = summarise(results, meta.get("controllers"))
    diffs = differences(results, list(summary))
    write_text_atomically(out / "summary.md", markdown(summary, {**meta, "differences": diffs}))
    write_text_atomically(
        out / "summary.json",
        json.dumps({"meta": meta, "controllers": summary, "differences": diffs}, indent=1) + "\n",
    )
    if not no_plot and summary:
        title = f"{meta['scenario']}, seeds {meta['seeds']}"
        if meta.get("perturbations"):
            title += "\nperturbed: " + meta["perturbations"]
        plot(summary, out / "summary.png", title)
    return summary
