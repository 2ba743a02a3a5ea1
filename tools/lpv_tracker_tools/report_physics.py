"""report.md's section "Physics campaign": lpv_campaign --physics (tools/reproduce.py, OUT/physics/
summary.json): per controller the failure rate and the 5th percentile, median and 95th
percentile of the main metrics, and the paired differences LPV - other with their 95 % bootstrap
intervals; the seed-only campaign (OUT/robustness/campaign) as the noise floor."""

from __future__ import annotations

import json
from pathlib import Path

from .campaign_stats import LOST_E2, METRICS, fmt, physics_step
from .markdown import md_table

SHOWN = (
    "rms_e1",
    "rms_e2",
    "rms_e3",
    "max_abs_e2",
    "ground_speed_rms_error",
    "pitch_rmse",
    "recovery_time",
)


def section(physics_dir: Path, noise_floor_dir: Path) -> list:
    out = ["", "## Physics campaign: perturbed plant, nominal controllers", ""]
    f = physics_dir / "summary.json"
    if not f.is_file():
        return out + [f"Not run (no {f}; tools/reproduce.py writes it unless --physics-seeds 0)."]
    try:
        s = json.loads(f.read_text())
        meta, ctrls, diffs = s["meta"], s["controllers"], s.get("differences") or {}
    except (OSError, ValueError, KeyError) as exc:
        return out + [f"Could not be read: {f}: {exc}"]
    out.append(
        f"`tools/lpv_campaign.py --physics` on `{meta.get('scenario', '?')}`, seeds "
        f"{meta.get('seeds', '?')}: per seed one world drawn from the documented ranges (mass and "
        "its centre, wheel radius and track, friction, torque limit, IMU mounting, noise and "
        'bias, slopes, start pose; docs/tools.md "The physics campaign"), the same for every '
        "controller; the controllers keep the nominal robot model and Kalman R. A run fails when "
        f"lpv_sim fails or a metric is not finite, and is lost when max |e2| > {LOST_E2:g} m. "
        f"ODE step: {physics_step(meta)}."
    )
    out += [
        "",
        md_table(
            ["controller", "runs", "failed", "lost", "failure rate"],
            [
                [c, e["runs"], e["failed"], e.get("lost", "–"), f"{e.get('failure_rate', 0):.1%}"]
                for c, e in ctrls.items()
            ],
        ),
        "",
        "5th percentile / median / 95th percentile over the successful runs:",
        "",
    ]
    rows = []
    for key in SHOWN:
        label, unit = METRICS[key]
        row = [f"{label} [{unit}]"]
        for e in ctrls.values():
            m = e["metrics"].get(key) or {}
            row.append(f"{fmt(m.get('p5'))} / {fmt(m.get('median'))} / {fmt(m.get('p95'))}")
        rows.append(row)
    out.append(md_table(["metric"] + list(ctrls), rows))
    if diffs:
        first = next(iter(ctrls))
        out += [
            "",
            f"Paired differences {first} - other (same seed, same world): median [95 % bootstrap "
            f"interval]; negative: {first} lower. Noise floor: the same difference in the "
            "seed-only campaign (only the IMU noise realisation varies).",
            "",
        ]
        floor = _floor(noise_floor_dir)
        rows = []
        for key in SHOWN:
            label, unit = METRICS[key]
            for other, per in diffs.items():
                d = per.get(key)
                if d is None:
                    continue
                fl = (floor.get(other) or {}).get(key)
                rows.append(
                    [
                        f"{label} [{unit}]",
                        other,
                        f"{fmt(d['median_difference'])} [{fmt(d['ci_low'])}, {fmt(d['ci_high'])}]",
                        "–"
                        if d["relative_median_difference"] is None
                        else f"{d['relative_median_difference']:+.1%}",
                        "–"
                        if fl is None
                        else f"{fmt(fl['median_difference'])} [{fmt(fl['ci_low'])}, "
                        f"{fmt(fl['ci_high'])}]",
                    ]
                )
        out.append(
            md_table(["metric", "other", "difference [95 % CI]", "relative", "noise floor"], rows)
        )
    return out


def _floor(noise_floor_dir: Path) -> dict:
    """The seed-only campaign's paired differences (summary.json 'differences'), or {}."""
    try:
        return json.loads((noise_floor_dir / "summary.json").read_text()).get("differences") or {}
    except (OSError, ValueError, AttributeError):
        return {}
