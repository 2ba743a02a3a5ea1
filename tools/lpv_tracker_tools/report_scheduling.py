"""report.md's section "Scheduling": the LPV gain against fixed gains designed at p_min, at the
midpoint and at p_max, on the sweep phases of config/scenarios/scheduling_sweep.yaml
(tools/lpv_tracker_tools/scheduling.py; docs/experiments.md "Scheduling")."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .cli import UserError
from .markdown import md_table
from .scheduling import METRICS, PRACTICAL, SETTLE_S, analyse, median_of


def section(directory: Path) -> list:
    """The section's markdown lines; a note when the stage did not run (no manifest)."""
    out = ["", "## Scheduling: LPV against fixed gains over the whole polytope", ""]
    if not (directory / "manifest.json").is_file():
        return out + [f"Not run (no {directory / 'manifest.json'}; tools/reproduce.py writes it)."]
    try:
        res = analyse(directory)
    except (UserError, OSError, ValueError, KeyError) as exc:
        return out + [f"Could not be evaluated: {exc}"]
    man = res["manifest"]
    lo, hi = man["seeds"]
    out.append(
        f"Scenario `{Path(man['scenario']).name}`: the feedforward speed sweeps the polytope "
        "[0.2, 0.5] m/s up and down on flat ground, while turning and on a 15 deg hill. Each "
        f"design runs seeds {lo}..{hi} (only the IMU noise differs). The errors are judged on the "
        "sweep phases, where v_r moves across the polytope: each change of the reference's v_r0 "
        f"between two segments' speeds, plus {SETTLE_S:g} s after it (start and stop excluded). "
        "These sweep phases come from the scenario's reference, like metrics.json's phases, but "
        f"each also holds the {SETTLE_S:g} s after its ramp, where the lateral error the "
        "scheduled gain acts on settles; metrics.json's `speed_change` phase is the ramp alone."
    )
    if man.get("failed") or res["missing"]:
        out += ["", "Failed or missing runs: " + "; ".join(man.get("failed", []) + res["missing"])]
    out += ["", _design_table(res, man), ""]
    out += _sweep_table(res, man)
    out += [
        "",
        f"Paired differences LPV - fixed over the seeds: median and 95 % bootstrap interval; "
        f"a difference counts (better / worse) when the interval excludes 0 and the median "
        f"difference is at least {PRACTICAL:.0%} of the fixed design's error (a practical-"
        "significance threshold: the seed spread is about 1 %).",
        "",
    ]
    rows = [
        [
            c["lpv"],
            c["fixed"],
            c["metric"].replace("rms_", "rms "),
            f"{c['median_difference']:+.4f} [{c['ci_low']:+.4f}, {c['ci_high']:+.4f}]",
            "–"
            if c["relative_median_difference"] is None
            else f"{c['relative_median_difference']:+.1%}",
            c["verdict"],
        ]
        for c in res["comparisons"]
    ]
    out.append(
        md_table(
            [
                "LPV",
                "fixed design",
                "metric",
                "difference (mm, mrad) [95 % CI]",
                "relative",
                "verdict",
            ],
            rows,
        )
    )
    out += ["", "**Verdict (sweep phases):** " + verdict_text(res["comparisons"])]
    return out


def _design_table(res: dict, man: dict) -> str:
    rows = []
    for d in man["designs"]:
        runs = res["runs"][d["label"]]
        row = [d["label"], d["what"], str(len(runs))]
        for m, _, _ in METRICS:
            v = median_of(runs, f"{m}_sweep")
            row.append("–" if v is None else f"{v:.4f}")
        rows.append(row)
    return md_table(["design", "gain", "runs", "rms e1 [mm]", "rms e2 [mm]", "rms e3 [mrad]"], rows)


def _sweep_table(res: dict, man: dict) -> list:
    """Median rms e2 per sweep phase and design: where each fixed design loses."""
    labels = [d["label"] for d in man["designs"] if res["runs"][d["label"]]]
    if not labels:
        return []
    first = next(iter(res["runs"][labels[0]].values()))["per_sweep"]
    rows = []
    for k, ph in enumerate(first):
        where = "slope" if ph["on_slope"] else "flat"
        row = [f"{ph['v_r0'][0]:.2f} -> {ph['v_r0'][1]:.2f} m/s, {where}, t {ph['t'][0]:.1f} s"]
        for lab in labels:
            vals = [r["per_sweep"][k]["rms_e2"] for r in res["runs"][lab].values()]
            row.append(f"{np.median(vals) * 1e3:.1f}")
        rows.append(row)
    return [
        "Median rms e2 [um] per sweep phase (the lateral error, the one the scheduled omega-row "
        "gain acts on):",
        "",
        md_table(["sweep"] + labels, rows),
    ]


def verdict_text(comparisons: list) -> str:
    """One sentence per LPV design: which fixed designs it beats (or loses to), by how much."""
    parts = []
    for lpv in dict.fromkeys(c["lpv"] for c in comparisons):
        mine = [c for c in comparisons if c["lpv"] == lpv]
        better = [c for c in mine if c["verdict"] == "better"]
        worse = [c for c in mine if c["verdict"] == "worse"]

        def say(cs):
            return ", ".join(
                f"{c['fixed']} on {c['metric'].replace('rms_', 'rms ')} by "
                f"{abs(c['relative_median_difference']):.0%}"
                for c in cs
            )

        text = f"`{lpv}` beats " + (say(better) if better else "no fixed design")
        if worse:
            text += f"; it is worse than {say(worse)}"
        ties = sorted({c["fixed"] for c in mine} - {c["fixed"] for c in better + worse})
        if ties:
            text += f"; no practical difference from {', '.join(ties)} on any metric"
        parts.append(text + ".")
    return " ".join(parts) if parts else "not evaluated (no runs)."
