"""Default vs calibrated pitch filter: the lpv_calibrate YAML, the comparison of the baseline
(lpv-comp-kf) with its rerun on the calibrated filter (lpv-comp-kfcal), and the report section
"Default vs calibrated pitch filter"."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Optional

from . import bounded_file
from .claims import RESOLUTION, STARTUP_S, UNITS
from .cli import UserError
from .markdown import cell, figure_title, md_table, number
from .runs import BASELINE, CALIBRATED_RUN, Collection, ReportError

#: (metric, description, resolution, counted in the verdict of its group) per group. Differences
#: below the resolution are ties. The start-up metric explains the whole-run one (a small q
#: forgets the start-up transient slowly) and is shown, not counted.
CALIBRATION_METRICS = {
    "pitch": (
        ("pitch_rmse_kf_trace", "pitch RMSE, whole run", 1e-4, True),  # [rad]
        ("pitch_rmse_kf_after_startup", f"pitch RMSE from t = {STARTUP_S:g} s", 1e-4, True),
        ("pitch_rmse_kf_startup", f"pitch RMSE over t < {STARTUP_S:g} s", 1e-4, False),
    ),
    "tracking": (
        ("rms_e1", "rms e1", RESOLUTION["rms_e1"], True),  # [m]
        ("rms_e2", "rms e2", RESOLUTION["rms_e2"], True),  # [m]
        ("rms_e3", "rms e3", 0.5e-3, True),  # [rad]
        ("rms_e1_undisturbed", "rms e1 excl. push", RESOLUTION["rms_e1"], True),
        ("rms_e2_undisturbed", "rms e2 excl. push", RESOLUTION["rms_e2"], True),
    ),
}


#: Two closed-loop runs differ slightly anyway: a relative difference below this is a tie too.
CALIBRATION_TIE_BAND = 0.05


@dataclasses.dataclass
class Calibration:
    """The calibration YAML written by lpv_calibrate (docs/outputs.md, docs/tools.md)."""

    path: Path
    q: float
    r: float  # [rad^2]
    initial_bias: float  # [rad/s], paper sign
    standard_errors: dict  # q, r, initial_bias, log_q, log_r (may be empty)
    fit: dict  # log_likelihood, nis_mean, nis_bounds_95, nis_consistent, samples, ...


#: The keys of a calibration file (src/io/calibration_file.cpp, which refuses any other):
#: {block: keys}; "" is the top level. A mounting block is not read by the report.
CALIBRATION_KEYS = {
    "": ("kalman", "mounting", "standard_errors", "fit", "source"),
    "kalman": ("q", "r", "initial_bias"),
    "standard_errors": ("q", "r", "initial_bias", "log_q", "log_r"),
    "fit": (
        "log_likelihood",
        "nis_mean",
        "nis_bounds_95",
        "nis_consistent",
        "samples",
        "innovations",
        "sample_period",
        "duration",
        "iterations",
        "converged",
        "identified",
        "hessian",
    ),
    "source": ("recording", "tool"),
}


def _check_keys(path: Path, doc: dict) -> None:
    """ReportError naming the first unknown key, as lpv_sim's loader does (`kalman.rr: unknown
    key (allowed here: ...)`), before any value is read: a misspelt key is then not reported as
    the right one missing."""
    for block, allowed in CALIBRATION_KEYS.items():
        node = doc if block == "" else doc.get(block)
        if not isinstance(node, dict):
            continue
        for key in node:
            if key not in allowed:
                name = f"{block}.{key}" if block else str(key)
                raise ReportError(
                    f"{path}: {name}: unknown key (allowed here: {', '.join(sorted(allowed))})"
                )


def load_calibration(path: Path) -> Calibration:
    """Reads the YAML; errors name the file and the key (an unknown key too)."""
    if not path.exists():
        raise ReportError(f"{path}: calibration file does not exist")
    try:
        doc = bounded_file.read_yaml(path, bounded_file.MAX_CONFIG_BYTES)
    except UserError as exc:
        raise ReportError(str(exc)) from None
    if isinstance(doc, dict):
        _check_keys(path, doc)
    if not isinstance(doc, dict) or not isinstance(doc.get("kalman"), dict):
        raise ReportError(f"{path}: kalman: missing (expected a map with q, r, initial_bias)")
    values = {}
    for key in ("q", "r", "initial_bias"):
        v = number(doc["kalman"].get(key))
        if v is None:
            raise ReportError(
                f"{path}: kalman: {key}: missing or not a finite number "
                f"({doc['kalman'].get(key)!r})"
            )
        values[key] = v
    se = doc.get("standard_errors") or {}
    fit = doc.get("fit") or {}
    if not isinstance(se, dict) or not isinstance(fit, dict):
        raise ReportError(f"{path}: standard_errors and fit must be maps")
    return Calibration(path, values["q"], values["r"], values["initial_bias"], se, fit)


def resolve_calibration(path: Optional[Path], coll: Collection, runs_dir: Path) -> tuple:
    """(Calibration or None, error text or None). A calibration that reproduce.py reports as
    failed is an error text, not an exception: the rest of the report still stands."""
    info = (coll.manifest or {}).get("calibration")
    if path is None and isinstance(info, dict):
        if not info.get("ok", True):
            return None, str(info.get("error") or "lpv_calibrate failed")
        path = Path(info["file"]) if info.get("file") else None
    if path is None:
        guess = runs_dir.parent / "calibration" / "calibration.yaml"
        if not guess.is_file():
            return None, None
        path = guess
    return load_calibration(path), None


@dataclasses.dataclass
class CalibrationRow:
    key: str
    label: str
    default: Optional[float]
    calibrated: Optional[float]
    outcome: Optional[str]  # "better", "worse", "tie" (for the calibrated filter); None: n/a
    counted: bool


def compare_calibrated(default: dict, calibrated: dict) -> dict:
    """{group: [CalibrationRow]} for the metrics of the default and the calibrated run."""
    out = {}
    for group, rows in CALIBRATION_METRICS.items():
        out[group] = []
        for key, label, res, counted in rows:
            d, c = number(default.get(key)), number(calibrated.get(key))
            if d is None and c is None and key.endswith("_undisturbed"):
                continue  # no push in this scenario: the whole-run metric covers it
            if d is None or c is None:
                outcome = None
            elif abs(c - d) < max(res, CALIBRATION_TIE_BAND * abs(d)):
                outcome = "tie"
            else:
                outcome = "better" if c < d else "worse"
            out[group].append(CalibrationRow(key, label, d, c, outcome, counted))
    return out


def calibration_verdict(rows: list) -> str:
    """better / worse (for the calibrated filter), mixed, tie, or not evaluated, over the rows
    counted in the verdict."""
    outcomes = [r.outcome for r in rows if r.counted and r.outcome is not None]
    if not outcomes:
        return "not evaluated"
    decided = [o for o in outcomes if o != "tie"]
    if not decided:
        return "tie"
    if all(o == "better" for o in decided):
        return "better"
    if all(o == "worse" for o in decided):
        return "worse"
    return "mixed"


VERDICT_WORDS = {
    "better": "the calibrated filter is better",
    "worse": "the default filter is better",
    "mixed": "mixed: neither filter is better on every measure",
    "tie": "no difference larger than the resolution",
    "not evaluated": "not evaluated",
}


def _change(row: CalibrationRow) -> str:
    """'-37 %' or '4.5x lower' style change of the calibrated value relative to the default."""
    d, c = row.default, row.calibrated
    if d is None or c is None:
        return "n/a"
    if row.outcome == "tie":
        return "tie"
    if c > 0 and d / c >= 2.0:
        return f"{d / c:.1f}x lower"
    if d > 0 and c / d >= 2.0:
        return f"{c / d:.1f}x higher"
    return f"{(c - d) / d:+.0%}" if d > 0 else "n/a"


def _sentence(rows: list, ties: bool = True) -> str:
    """'pitch RMSE, whole run: calibrated 0.0232 vs default 0.0371 rad (-37%); ...'; without
    `ties`, the tied rows are only counted."""
    parts = []
    n_ties = 0
    for r in rows:
        if r.outcome is None:
            parts.append(f"{r.label}: n/a")
            continue
        if r.outcome == "tie" and not ties:
            n_ties += 1
            continue
        unit = UNITS.get(r.key, "")
        parts.append(
            f"{r.label}: calibrated {r.calibrated:.4g} vs default {r.default:.4g} {unit} "
            f"({_change(r)})"
        )
    if n_ties:
        parts.append(
            f"{'all ' if not parts else ''}{n_ties} {'other ' if parts else ''}"
            f"metric{'s' if n_ties > 1 else ''} tie"
        )
    return "; ".join(parts)


def _explain(groups: dict) -> str:
    """A plain reason for a mixed pitch result, when the rows show the start-up pattern."""
    by = {r.key: r for r in groups["pitch"]}
    whole, late, early = (
        by.get(k)
        for k in ("pitch_rmse_kf_trace", "pitch_rmse_kf_after_startup", "pitch_rmse_kf_startup")
    )
    if late and late.outcome == "better" and early and early.outcome == "worse":
        return (
            f" The calibrated filter is better once the start-up is over, but its small q "
            f"forgets the start-up transient (t < {STARTUP_S:g} s) more slowly"
            + (
                ", and that decides the whole-run RMSE."
                if whole and whole.outcome == "worse"
                else "."
            )
        )
    return ""


def _pm(value: Optional[float], se: Optional[float], fmt: str = "{:.3g}") -> str:
    if value is None:
        return "n/a"
    if se is None:
        return fmt.format(value) + " (no standard error)"
    return f"{fmt.format(value)} ± {fmt.format(se)}"


def calibration_section(
    coll: Collection, cal: Optional[Calibration], cal_error: Optional[str], figures: dict
) -> list:
    """The report section "Default vs calibrated pitch filter" (lines of markdown)."""
    out = ["", "## Default vs calibrated pitch filter", ""]
    info = (coll.manifest or {}).get("calibration") or {}
    pairs = {
        s: (runs.get(BASELINE), runs.get(CALIBRATED_RUN))
        for s, runs in coll.runs.items()
        if runs.get(CALIBRATED_RUN) is not None or CALIBRATED_RUN in coll.missing.get(s, {})
    }
    if cal_error:
        out.append(f"**Calibration FAILED**: {cal_error}. The calibrated runs were not made.")
        return out
    if cal is None and not pairs:
        out.append("Not run (no `lpv-comp-kfcal` runs and no calibration file).")
        return out
    skip = info.get("skip_s")
    if cal is None:
        out += [
            "**No calibration file found** (pass plot_report.py --calibration FILE): the "
            "estimates are not shown; the runs are compared below.",
            "",
        ]
    source = [f"`{Path(info['scenario_file']).name}`"] if info.get("scenario_file") else []
    source += [f"first {skip:g} s skipped"] if skip is not None else []
    out.append(
        "The baseline (`lpv-comp-kf`: LPV, tilt compensation, Kalman pitch with the paper's "
        "defaults) against the same run with the pitch filter calibrated by `lpv_calibrate` "
        "(`lpv-comp-kfcal`, `lpv_sim --calibration`). The calibration is fitted to a separate "
        "recording"
        + (f" ({', '.join(source)})" if source else "")
        + ", not to the paper scenarios themselves."
    )
    if cal is not None:
        out += _parameters(cal, pairs, info)
    out += [
        "",
        "Pitch RMSEs are computed from each run's `trace.csv` (`theta_kf - theta_true`); "
        f"'from t = {STARTUP_S:g} s' leaves out the start-up, whose accelerations corrupt the "
        "accelerometer pitch. The two runs are closed loops, so their trajectories differ "
        "slightly. Rule: a difference smaller than the resolution (1e-4 rad for pitch, "
        f"{RESOLUTION['rms_e1'] * 1e3:g} mm for e1/e2, 5e-4 rad for e3) or than "
        f"{CALIBRATION_TIE_BAND:.0%} of the default value is a tie; a group's verdict "
        "is **better** (or **worse**) when every non-tie counted metric is lower (higher) with "
        f"the calibrated filter, **mixed** otherwise; the t < {STARTUP_S:g} s RMSE is shown, "
        "not counted.",
    ]
    summary = []
    for scenario, (d_run, c_run) in pairs.items():
        out += ["", f"### {scenario}", ""]
        if d_run is None or c_run is None:
            absent = [n for n, r in ((BASELINE, d_run), (CALIBRATED_RUN, c_run)) if r is None]
            reason = "; ".join(
                f"{n}: {coll.missing.get(scenario, {}).get(n, 'absent')}" for n in absent
            )
            out.append(f"Not evaluated: run(s) missing ({reason}).")
            summary.append(f"* **{scenario}**: not evaluated (missing run).")
            continue
        lines, verdict = _scenario(scenario, d_run, c_run, cal, figures.get(scenario, []))
        out += lines
        summary.append(verdict)
    out += ["", "### Which is better", ""] + summary
    return out


def _parameters(cal: Calibration, pairs: dict, info: dict) -> list:
    """The calibration file, its parameters against the defaults the baseline runs used, and
    lpv_calibrate's warnings (lines of markdown)."""
    out = ["", f"Calibration file: `{cal.path}`.", ""]
    # The defaults as lpv_sim used them in the baseline runs.
    d_q = [number(p[0].metrics.get("kalman_q")) for p in pairs.values() if p[0] is not None]
    d_r = [number(p[0].metrics.get("kalman_r")) for p in pairs.values() if p[0] is not None]
    d_q = sorted({v for v in d_q if v is not None})
    d_r = sorted({v for v in d_r if v is not None})
    fmt_set = lambda vs: " / ".join(f"{v:.3g}" for v in vs) if vs else "n/a"  # noqa: E731
    se = cal.standard_errors
    fit = cal.fit
    bounds = fit.get("nis_bounds_95")
    bounds = [number(b) for b in bounds] if isinstance(bounds, list) else []
    nis = number(fit.get("nis_mean"))
    nis_text = "n/a" if nis is None else f"{nis:.4f}"
    if len(bounds) == 2 and None not in bounds:
        nis_text += f" (chi-square 95 % bounds [{bounds[0]:.4f}, {bounds[1]:.4f}]"
        nis_text += {True: ", consistent)", False: ", NOT consistent)"}.get(
            fit.get("nis_consistent"), ")"
        )
    log_likelihood = number(fit.get("log_likelihood"))
    rows = [
        [
            "R = Var(eta_a) [rad^2]",
            f"{fmt_set(d_r)} (lpv_sim: (accel_noise_std / g)^2)",
            _pm(cal.r, number(se.get("r"))),
        ],
        ["q, eq. (25)", f"{fmt_set(d_q)} (the paper's)", _pm(cal.q, number(se.get("q")))],
        [
            "initial gyro bias [rad/s, paper sign]",
            "0 (the filter's default)",
            _pm(cal.initial_bias, number(se.get("initial_bias")), "{:.4g}"),
        ],
        ["mean NIS of the fit", "–", nis_text],
        [
            "log-likelihood [nats]",
            "–",
            "n/a" if log_likelihood is None else f"{log_likelihood:.1f}",
        ],
        [
            "samples / converged / identified",
            "–",
            f"{fit.get('samples', 'n/a')} / {fit.get('converged', 'n/a')} / "
            f"{fit.get('identified', 'n/a')}",
        ],
    ]
    out.append(md_table(["parameter", "default", "calibrated (± 1 standard error)"], rows))
    if d_q and d_r:
        out += [
            "",
            f"The calibrated R is {cal.r / d_r[0]:.2f}x the default; the calibrated q is "
            f"{d_q[0] / cal.q:.3g}x smaller than the paper's {d_q[0]:g}: the calibrated "
            "filter trusts its gyro model far more and averages the accelerometer over a "
            "much longer window.",
        ]
    for w in info.get("warnings") or []:
        out.append(f"\n* lpv_calibrate said: {w}")
    return out


def _scenario(scenario: str, d_run, c_run, cal: Optional[Calibration], figures: list) -> tuple:
    """(lines of markdown, the summary line) of one scenario's default and calibrated runs."""
    out = []
    if cal is not None:
        used = (number(c_run.metrics.get("kalman_q")), number(c_run.metrics.get("kalman_r")))
        if None not in used and not (
            math.isclose(used[0], cal.q, rel_tol=1e-6)
            and math.isclose(used[1], cal.r, rel_tol=1e-6)
        ):
            out.append(
                f"**WARNING**: {CALIBRATED_RUN} ran with q = {used[0]:.4g}, R = "
                f"{used[1]:.4g}, not the calibration file's q = {cal.q:.4g}, R = {cal.r:.4g}."
            )
            out.append("")
    groups = compare_calibrated(d_run.metrics, c_run.metrics)
    better = {"better": "calibrated", "worse": "default", "tie": "tie"}
    rows = [
        [
            f"{r.label} [{UNITS.get(r.key, '')}]" + ("" if r.counted else " (not counted)"),
            cell(r.default, "{:.4g}"),
            cell(r.calibrated, "{:.4g}"),
            _change(r),
            better.get(r.outcome, "n/a"),
        ]
        for grows in groups.values()
        for r in grows
    ]
    header = ["metric", f"default ({BASELINE})", f"calibrated ({CALIBRATED_RUN})", "change"]
    out.append(md_table(header + ["better"], rows))
    pv, tv = (calibration_verdict(groups[g]) for g in ("pitch", "tracking"))
    summary = (
        f"* **{scenario}**: pitch: **{VERDICT_WORDS[pv]}** ({_sentence(groups['pitch'])})."
        + _explain(groups)
        + f" Tracking: **{VERDICT_WORDS[tv]}** ({_sentence(groups['tracking'], ties=False)})."
    )
    out += ["", f"Pitch: **{VERDICT_WORDS[pv]}**; tracking: **{VERDICT_WORDS[tv]}**."]
    for kind, name in figures:
        if kind == "calibration":
            title = figure_title(scenario, kind)
            out += ["", f"![{title}]({name})", "", f"*{title}.*"]
    return out, summary
