"""The report's section "Estimators": the pitch and roll estimators side by side.

Every lpv_sim run logs all estimators beside the one it feeds to the controller (trace.csv
theta_kf, theta_accel, theta_gyro of the paper's filters, eqs. 21-25, and theta_incl, roll_incl
of the odometry-aided inclination filter, docs/design.md section 3.11), so one run per scenario
compares them on the same IMU samples: the paper runs' baseline and the LPV slope runs.
Errors are over the whole run, start-up, push and stop included. What it shows:
docs/experiments.md, "What the report shows".
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Optional

import numpy as np

from .markdown import md_table
from .runs import BASELINE

DEG = 180.0 / math.pi

#: (trace.csv column, --estimator name, label) of each pitch estimate.
PITCH_ESTIMATES = (
    ("theta_kf", "kf", "Kalman (paper, eqs. 23-25)"),
    ("theta_accel", "accel", "accelerometer only (eq. 21)"),
    ("theta_gyro", "gyro", "gyro only (eq. 22)"),
    ("theta_incl", "inclination", "odometry-aided inclination filter"),
)
#: The estimator that also estimates roll, and its trace.csv column.
ROLL_ESTIMATE = ("roll_incl", "inclination")
#: The figure of the section, next to report.md.
ESTIMATORS_FIGURE = "estimators.png"
#: Scenarios drawn in the figure: (scenario, "pitch" or "roll").
FIGURE_PANELS = (("paper_ramps", "pitch"), ("paper_curve", "pitch"), ("side_slope_20", "roll"))


@dataclasses.dataclass
class Source:
    """One run whose side-by-side estimates the section compares."""

    scenario: str
    run: str  # the run's name, as the report names it
    trace: dict  # trace.csv column -> array
    metrics: dict  # metrics.json


@dataclasses.dataclass
class ErrorFigures:
    """Figures of (estimate - truth) over a run [deg, s]; nonfinite counts the samples where
    the estimate is not a finite number (then rmse and max are NaN: never left out)."""

    rmse_deg: float
    max_abs_deg: float
    t_at_max: float
    nonfinite: int


def error_figures(t: np.ndarray, estimate: np.ndarray, truth: np.ndarray) -> ErrorFigures:
    """RMSE and largest |estimate - truth| [deg] and when the largest occurs [s]."""
    err = (np.asarray(estimate, float) - np.asarray(truth, float)) * DEG
    bad = int(np.count_nonzero(~np.isfinite(err)))
    if bad or err.size == 0:
        return ErrorFigures(math.nan, math.nan, math.nan, bad)
    i = int(np.argmax(np.abs(err)))
    return ErrorFigures(
        float(np.sqrt(np.mean(err**2))), float(abs(err[i])), float(np.asarray(t)[i]), 0
    )


def estimator_sources(coll, slope_runs=None) -> tuple:
    """(sources, missing) of the section: the baseline run (BASELINE) of every paper scenario
    in `coll` (a runs.Collection), then the LPV run of every slope scenario in `slope_runs` (a
    slope_runs.SlopeRuns, its name "slopes/lpv"); missing: "scenario/run: reason"."""
    sources, missing = [], []
    for scenario, runs in coll.runs.items():
        if BASELINE in runs:
            r = runs[BASELINE]
            sources.append(Source(scenario, BASELINE, r.trace, r.metrics))
        else:
            why = coll.missing.get(scenario, {}).get(BASELINE, "not run")
            missing.append(f"{scenario}/{BASELINE}: {why}")
    if slope_runs is not None:
        from .slope_runs import SLOPE_SCENARIOS

        for scenario in SLOPE_SCENARIOS:
            r = slope_runs.get(scenario, "lpv")
            if r is not None:
                sources.append(Source(scenario, "slopes/lpv", r.trace, r.metrics))
            elif (scenario, "lpv") in slope_runs.missing:
                missing.append(f"{scenario}/slopes/lpv: {slope_runs.missing[(scenario, 'lpv')]}")
    return sources, missing


def estimator_row(src: Source) -> list:
    """The table row of one run: per pitch estimate "RMSE / max |error| (t of the max)" [deg,
    s], then the same for the roll estimate, the true roll's RMS [deg] and the inclination
    filter's pitch target (incl_target). A column absent from the trace (a run from before that
    estimator existed) says "not logged"."""
    tr = src.trace
    row = [src.scenario, src.run]
    for col, _, _ in PITCH_ESTIMATES:
        row.append(_figures_cell(tr, col, "theta_true"))
    if "roll_true" not in tr:
        row += ["not logged (no `roll_true`)", "–"]
    else:
        row.append(_figures_cell(tr, ROLL_ESTIMATE[0], "roll_true"))
        row.append(f"{float(np.sqrt(np.mean(np.square(tr['roll_true'])))) * DEG:.2f}")
    ok = incl_target(tr)
    return row + ["–" if ok is None else ("met" if ok else "**NOT met**")]


#: Issue 15's target for the odometry-aided filter's pitch over a whole run [deg].
TARGET_RMSE_DEG = 0.4
TARGET_MAX_DEG = 3.0


def incl_target(tr: dict) -> Optional[bool]:
    """Pitch RMSE <= TARGET_RMSE_DEG and max |error| <= TARGET_MAX_DEG for the inclination
    filter; None when it is not logged (a non-finite estimate fails)."""
    if "theta_incl" not in tr:
        return None
    f = error_figures(tr["t"], tr["theta_incl"], tr["theta_true"])
    return f.rmse_deg <= TARGET_RMSE_DEG and f.max_abs_deg <= TARGET_MAX_DEG


def _figures_cell(tr: dict, col: str, truth: str) -> str:
    if col not in tr:
        return "not logged"
    f = error_figures(tr["t"], tr[col], tr[truth])
    if f.nonfinite:
        return f"NON-FINITE in {f.nonfinite} sample(s)"
    return f"{f.rmse_deg:.3g} / {f.max_abs_deg:.3g} ({f.t_at_max:.1f} s)"


#: The table's header: estimate columns in PITCH_ESTIMATES order, then the roll.
TABLE_HEADER = (
    ["scenario", "run"]
    + [f"`{name}` pitch" for _, name, _ in PITCH_ESTIMATES]
    + [f"`{ROLL_ESTIMATE[1]}` roll", "true roll RMS", "`inclination` pitch target"]
)


def slip_line(sources: list) -> list:
    """The inclination filter's wheel-slip time per run (metrics.json incl_slip_time)."""
    parts = [
        f"{s.scenario} {s.metrics['incl_slip_time']:.2f} s"
        for s in sources
        if isinstance(s.metrics.get("incl_slip_time"), (int, float))
    ]
    if not parts:
        return []
    return [
        "",
        "Time the inclination filter flagged wheel slip and bridged on the gyro "
        "(`incl_slip_time`): " + ", ".join(parts) + ".",
    ]


def estimators_section(
    sources: list, figure: Optional[str], missing: list = (), broad: tuple = (None, None)
) -> list:
    """The section: the table over `sources`, the figure (file name, or None), the runs it
    wanted but could not find (`missing`: "scenario/run: reason") and the external dataset
    (`broad`: broad_part()'s (source, table.md text or error))."""
    out = ["", "## Estimators", ""]
    out.append(
        "Every run logs all pitch estimators side by side on the same IMU samples (and the "
        "inclination filter's roll), whichever one it feeds to the controller; the table takes "
        "one run per scenario. Errors are estimate - truth over the whole run, start-up, push "
        "and stop included [deg]. The inclination filter uses the simulated wheel encoders "
        "(not the truth) to remove the robot's own acceleration "
        "(docs/design.md section 3.11). The paper runs feed the Kalman pitch to the controller, "
        "the slope runs (`slopes/lpv`) the true pitch and roll. Target of the odometry-aided "
        f"filter (issue 15): pitch RMSE <= {TARGET_RMSE_DEG:g} deg and max \\|error\\| <= "
        f"{TARGET_MAX_DEG:g} deg."
    )
    out.append("")
    out.append(
        "Each cell: RMSE / max \\|error\\| [deg] (time of the max [s]). Estimators: "
        + "; ".join(f"`{name}` {label}" for _, name, label in PITCH_ESTIMATES)
        + ". The paper's filters have no roll: their roll error is the true roll."
    )
    out.append("")
    rows = [estimator_row(s) for s in sources]
    out.append(md_table(TABLE_HEADER, rows) if rows else "* none: no run to compare on")
    out += slip_line(sources)
    for m in missing:
        out.append(f"* MISSING for this section: {m}")
    if figure:
        title = "Estimation errors of the estimators, side by side"
        out += ["", f"![{title}]({figure})", "", f"*{title}.*"]
    return out + broad_lines(*broad)


def broad_part(broad_dir: Optional[Path]) -> tuple:
    """(source, text, error) of the external dataset: lpv-broad-eval's DIR/table.md as written
    (BROAD trials, inclination RMSE per class beside VQF and the authors' figures); (None, None,
    None) without a directory. A directory given that is not one, or whose table.md cannot be
    read, is the user's mistake, as a wrong --calibration: ReportError naming it (lpv-report
    exits 2 before writing anything)."""
    from . import bounded_file
    from .runs import ReportError, _read_text

    if broad_dir is None:
        return None, None, None
    if not Path(broad_dir).is_dir():
        raise ReportError(
            f"{broad_dir}: --broad: not a directory (the --out of lpv-broad-eval, with its "
            "table.md)"
        )
    path = Path(broad_dir) / "table.md"
    if not path.exists():
        raise ReportError(f"{path}: --broad: no table.md (is {broad_dir} lpv-broad-eval's --out?)")
    return path, _read_text(path, bounded_file.MAX_JSON_BYTES), None


def broad_lines(source: Optional[Path], text: Optional[str] = None, error=None) -> list:
    """The subsection "External dataset" (from broad_part())."""
    out = ["", "### External dataset", ""]
    if source is None:
        return out + [
            "Not given (`lpv-report --broad DIR`, DIR the `--out` of `lpv-broad-eval`): the "
            'BROAD figures are in docs/experiments.md, "External dataset".'
        ]
    if error:
        return out + [f"* not reported: {error}"]
    return out + [f"From `{source}` (`lpv-broad-eval`), as written:", "", text.rstrip()]


NO_ROLL = "no roll (paper's filters)"
#: How each curve sets the error axis: its max |error|, 99.5 % of it (the accelerometer's
#: noise and spikes), or not at all (the gyro's drift, the true roll); a curve beyond the axis
#: says so in its label.
AXIS_FIT = {"kf": "max", "inclination": "max", "accel": "percentile", "gyro": None, NO_ROLL: None}
#: Line style per curve: the noisy accelerometer thin and underneath, the filters on top.
STYLES = {
    "accel": dict(color="tab:orange", lw=0.5, alpha=0.6, zorder=1),
    "gyro": dict(color="tab:green", lw=1.0, zorder=2),
    "kf": dict(color="tab:blue", lw=1.3, zorder=3),
    "inclination": dict(color="tab:purple", lw=1.6, zorder=4),
    NO_ROLL: dict(color="tab:gray", lw=1.0, zorder=2),
}


def _panel_series(src: Source, kind: str) -> list:
    """(label, error [rad]) of one panel: every pitch estimate, or the roll estimate and the
    error of the paper's filters, which have no roll (-true roll)."""
    tr = src.trace
    if kind == "pitch":
        return [(name, tr[col] - tr["theta_true"]) for col, name, _ in PITCH_ESTIMATES if col in tr]
    if "roll_true" not in tr:
        return []
    out = [(NO_ROLL, -tr["roll_true"])]
    if ROLL_ESTIMATE[0] in tr:
        out.insert(0, (ROLL_ESTIMATE[1], tr[ROLL_ESTIMATE[0]] - tr["roll_true"]))
    return out


def _axis_limit(errs: list) -> float:
    """Half-height of a panel's error axis [deg]: AXIS_FIT of its curves, at least 0.5."""
    lim = 0.5
    for label, e in errs:
        fit = AXIS_FIT.get(label, "max")
        if fit == "max":
            lim = max(lim, 1.15 * float(np.nanmax(np.abs(e))))
        elif fit == "percentile":
            lim = max(lim, 1.15 * float(np.nanpercentile(np.abs(e), 99.5)))
    return lim


#: Gap between the figure's panels [in]: the x tick labels of one, the title of the next.
ESTIMATOR_GAP_IN = 0.6


def fig_estimators(sources: list):
    """Pitch error vs time of every estimator on paper_ramps and paper_curve, roll error on
    side_slope_20 (FIGURE_PANELS; a panel whose run is absent is left out); None when no panel
    has a run. The error axis: _axis_limit()."""
    from .figures import _new_figure, fixed_layout

    by_scenario = {s.scenario: s for s in sources}
    panels = [(by_scenario[sc], kind) for sc, kind in FIGURE_PANELS if sc in by_scenario]
    panels = [(src, kind, _panel_series(src, kind)) for src, kind in panels]
    panels = [p for p in panels if p[2]]
    if not panels:
        return None
    fig, axes = _new_figure(len(panels), height=2.8 * len(panels) + 0.6, sharex=False)
    for ax, (src, kind, series) in zip(axes, panels):
        errs = [(label, np.asarray(e, float) * DEG) for label, e in series]
        lim = _axis_limit(errs)
        for label, e in errs:
            text = f"{label}: RMSE {float(np.sqrt(np.nanmean(e**2))):.2f} deg"
            if float(np.nanmax(np.abs(e))) > lim:
                text += f", max {float(np.nanmax(np.abs(e))):.1f} deg (clipped)"
            ax.plot(src.trace["t"], e, label=text, **STYLES.get(label, {}))
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylim(-lim, lim)
        ax.set_ylabel(f"{kind} error [deg]")
        ax.set_title(f"{src.scenario} (run {src.run}): {kind} estimate - true", fontsize="small")
        ax.legend(fontsize="x-small", loc="upper right", ncol=2)
    axes[-1].set_xlabel("time [s]")
    fixed_layout(fig, axes, gap_in=ESTIMATOR_GAP_IN)  # each panel has x tick labels and a title
    return fig


def estimators_inputs(
    coll, slope_runs, out_dir: Optional[Path], dpi: int, broad: tuple = (None, None, None)
) -> tuple:
    """The arguments of estimators_section(), writing the figure into out_dir (None: no
    figures); broad: broad_part() of lpv-broad-eval's output (read before any work, so a wrong
    --broad stops the report before anything is written)."""
    from .figures import save_figure

    sources, missing = estimator_sources(coll, slope_runs)
    fig = fig_estimators(sources) if out_dir is not None else None
    if fig is not None:
        save_figure(fig, out_dir / ESTIMATORS_FIGURE, dpi)
    return sources, ESTIMATORS_FIGURE if fig is not None else None, missing, tuple(broad)
