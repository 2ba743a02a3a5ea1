"""The PNG figures of report.md, matching the paper's figures 4-12 for every scenario (top-down
and 3D path, feedforward speeds with and without tilt compensation, control inputs, pose errors,
pitch estimates), the default-vs-calibrated pitch filter, and the campaign's spread."""

from __future__ import annotations

import math
from functools import partial
from pathlib import Path
from typing import Iterable, Optional

import matplotlib
import numpy as np

from . import campaign_stats
from .atomic_file import atomic_output
from .claims import DISTURBANCE_WINDOW_AFTER, STARTUP_S
from .markdown import figure_title
from .project import CONTROLLERS
from .robustness import campaign_spread
from .runs import BASELINE, CALIBRATED_RUN, DEG, ESTIMATOR_LABEL, Collection, Run, intervals

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import matplotlib.ticker  # noqa: E402

#: Figure of the campaign (lpv_campaign's summary.png), copied next to report.md.
CAMPAIGN_FIGURE = "robustness_campaign.png"


#: The same distributions relative to each controller's median (drawn here: on lpv_campaign's
#: absolute scale a spread of a fraction of a percent is invisible).
CAMPAIGN_SPREAD_FIGURE = "robustness_campaign_spread.png"


CONTROLLER_STYLE = {
    "lpv": dict(color="tab:blue", label="LPV"),
    "nonlinear": dict(color="tab:green", label="nonlinear"),
    "linear": dict(color="tab:red", label="linear"),
    "lpv-ours": dict(color="tab:purple", label="LPV (our gain)"),
}


FIGSIZE = (9.0, 6.0)


def _mark_disturbance(axes: Iterable, run: Run, label: bool = True) -> None:
    spans = intervals(run.trace["t"], run.trace["push_active"])
    for ax in axes:
        for i, (a, b) in enumerate(spans):
            ax.axvspan(
                a,
                b,
                color="tab:red",
                alpha=0.18,
                lw=0,
                label="disturbance (push)" if (label and i == 0 and ax is axes[0]) else None,
            )
            ax.axvline(a, color="tab:red", lw=0.8, ls=":")


def _style(run_or_controller) -> dict:
    c = run_or_controller.controller if isinstance(run_or_controller, Run) else run_or_controller
    return CONTROLLER_STYLE.get(c, dict(color="tab:gray", label=c))


def _finish(fig: plt.Figure, axes: list, ncol: int = 3) -> plt.Figure:
    """One legend for the whole figure, below the panels, so it never hides a curve."""
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    rows = math.ceil(len(labels) / ncol) if labels else 0
    if labels:
        fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize="small", frameon=False)
    fixed_layout(fig, axes, legend_in=0.15 + 0.22 * rows)
    return fig


#: Fixed margins of the figures [in], instead of tight_layout's measuring pass (a third of a
#: figure's drawing time; issue 18): the y tick labels and the y label at the left, a title line
#: (12 pt), the x tick labels and the x label, and the gap between stacked panels (their shared
#: x axis has no tick labels between them). Every text stays inside the figure: tests/python/
#: test_report_parallel.py.
LEFT_IN = 0.95
RIGHT_IN = 0.25
TOP_IN = 0.12
TITLE_LINE_IN = 0.22
XAXIS_IN = 0.58
GAP_IN = 0.15
#: A 3D panel's z label is at its right, and its box sits inside the axes with room around it.
RIGHT_3D_IN = 0.65


def fixed_layout(fig: plt.Figure, axes: list, legend_in: float = 0.0, gap_in: float = GAP_IN):
    """Places the panels of a grid (one figure's `axes`) with the fixed margins above, leaving
    legend_in inches at the bottom for the figure's legend and gap_in between panels."""
    width, height = fig.get_size_inches()
    lines = max((ax.get_title().count("\n") + 1) if ax.get_title() else 0 for ax in axes)
    is_3d = any(ax.name == "3d" for ax in axes)
    nrows, ncols = axes[0].get_subplotspec().get_gridspec().get_geometry()
    left, right = (0.0, RIGHT_3D_IN) if is_3d else (LEFT_IN, RIGHT_IN)
    top = TOP_IN + lines * TITLE_LINE_IN
    bottom = legend_in + (0.0 if is_3d else XAXIS_IN)
    panel_h = (height - top - bottom - (nrows - 1) * gap_in) / nrows
    panel_w = (width - left - right - (ncols - 1) * LEFT_IN) / ncols
    fig.subplots_adjust(
        left=left / width,
        right=1.0 - right / width,
        bottom=bottom / height,
        top=1.0 - top / height,
        hspace=gap_in / panel_h,
        wspace=LEFT_IN / panel_w,
    )
    if ncols == 1 and not is_3d:  # long titles: centred on the figure, not on the offset panel
        x = (0.5 * width - left) / (width - left - right)
        for ax in axes:
            ax.title.set_x(x)


def _new_figure(nrows: int = 1, height: float = FIGSIZE[1], sharex: bool = True):
    fig, axes = plt.subplots(nrows, 1, figsize=(FIGSIZE[0], height), sharex=sharex, squeeze=False)
    axes = list(axes[:, 0])
    for ax in axes:
        ax.grid(True, alpha=0.4)
    return fig, axes


def fig_path_top(scenario: str, runs: list) -> plt.Figure:
    ref = runs[0].trace
    push_idx = np.flatnonzero(ref["push_active"] > 0.5)
    zoom = push_idx.size > 0
    fig, axes = plt.subplots(
        1,
        2 if zoom else 1,
        figsize=(13.0 if zoom else 9.0, 6.0),
        squeeze=False,
        gridspec_kw={"width_ratios": [1.6, 1]} if zoom else None,
    )
    axes = list(axes[0])
    for ax in axes:
        ax.grid(True, alpha=0.4)
        ax.plot(ref["x_r"], ref["y_r"], "k--", lw=1.6, label="reference", zorder=3)
        for r in runs:
            tr = r.trace
            ax.plot(tr["x"], tr["y"], lw=1.3, **_style(r))
            push = np.flatnonzero(tr["push_active"] > 0.5)
            if push.size:
                k = push[0]
                ax.plot(tr["x"][k], tr["y"][k], "x", color=_style(r)["color"], ms=8, mew=2)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (east) [m]")
        ax.set_ylabel("y (north) [m]")
    axes[0].plot(ref["x_r"][0], ref["y_r"][0], "ko", ms=5, label="start")
    if zoom:
        axes[0].plot([], [], "kx", ms=8, mew=2, label="pose when the push starts")
        # Zoom window around the disturbance: from the push until ~4 s later.
        t = ref["t"]
        sel = (t >= t[push_idx[0]] - 1.0) & (t <= t[push_idx[-1]] + 4.0)
        xs = np.concatenate([r.trace["x"][sel] for r in runs] + [ref["x_r"][sel]])
        ys = np.concatenate([r.trace["y"][sel] for r in runs] + [ref["y_r"][sel]])
        # Not to scale: the deviation across the path is what matters, so each axis is fitted.
        box = []
        for v in (xs, ys):
            half = max(0.5 * float(np.ptp(v)) * 1.15, 0.02)
            mid = 0.5 * (float(np.max(v)) + float(np.min(v)))
            box.append((mid - half, mid + half))
        axes[1].set_aspect("auto")
        axes[1].set_xlim(*box[0])
        axes[1].set_ylim(*box[1])
        axes[1].set_title("zoom: push and recovery (axes not to scale)")
        axes[0].add_patch(
            plt.Rectangle(
                (box[0][0], box[1][0]),
                box[0][1] - box[0][0],
                box[1][1] - box[1][0],
                fill=False,
                ec="gray",
                lw=0.8,
            )
        )
    axes[0].set_title(figure_title(scenario, "path_top") + "\ntilt-compensated, Kalman pitch")
    return _finish(fig, axes, ncol=6)


def fig_path_3d(scenario: str, runs: list) -> plt.Figure:
    fig = plt.figure(figsize=(FIGSIZE[0], 7.0))
    ax = fig.add_subplot(projection="3d")
    ref = runs[0].trace
    zs = np.concatenate([r.trace["z"] for r in runs])
    # The trace has no reference height: draw the reference at the height of the first run
    # (the LPV one) at the same time; the tracking errors are far below the ramps' size.
    ax.plot(
        ref["x_r"],
        ref["y_r"],
        ref["z"],
        "k--",
        lw=1.0,
        label=f"reference (height taken from {runs[0].name})",
        zorder=5,
    )
    for r in runs:
        ax.plot(r.trace["x"], r.trace["y"], r.trace["z"], lw=1.4, **_style(r))
    # Equal scale on all axes so the slopes look like slopes (z range padded to stay visible).
    xs = np.concatenate([r.trace["x"] for r in runs] + [ref["x_r"]])
    ys = np.concatenate([r.trace["y"] for r in runs] + [ref["y_r"]])
    # Equal scale on all axes (slopes look like slopes), except that a short axis is widened
    # to at least 30 % of the longest one so its ticks stay legible.
    longest = max(float(np.ptp(xs)), float(np.ptp(ys)), 0.5)
    spans = []
    for v, setlim in ((xs, ax.set_xlim), (ys, ax.set_ylim), (zs, ax.set_zlim)):
        span = max(float(np.ptp(v)) * 1.05, 0.3 * longest)
        mid = 0.5 * (float(np.max(v)) + float(np.min(v)))
        setlim(mid - 0.5 * span, mid + 0.5 * span)
        spans.append(span)
    ax.set_box_aspect(spans, zoom=1.25)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(matplotlib.ticker.MaxNLocator(5))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(figure_title(scenario, "path_3d") + "\ntilt-compensated, Kalman pitch")
    return _finish(fig, [ax], ncol=4)


def fig_feedforward(scenario: str, comp: Run, nocomp: Optional[Run], polytope: tuple) -> plt.Figure:
    """Top: the polytope, the measured ground speeds and the feedforward with and without tilt
    compensation (eq. 11); bottom: the true and the estimated pitch."""
    fig, (ax, ax2) = _new_figure(2, height=7.0)
    _feedforward_speeds(ax, comp, nocomp, polytope)
    _fit_speed_axis(ax, comp, nocomp, polytope)
    ax.set_ylabel("speed [m/s]")
    ax.set_title(
        figure_title(scenario, "feedforward") + f"\ncontroller {comp.controller.upper()}, "
        "Kalman pitch"
    )
    _pitch_used_for_compensation(ax2, comp)
    _mark_disturbance([ax, ax2], comp)
    return _finish(fig, [ax, ax2], ncol=2)


def _feedforward_speeds(ax, comp: Run, nocomp: Optional[Run], polytope: tuple) -> None:
    """The polytope band, the ground speeds and v_r of both runs, v_r0."""
    tc = comp.trace
    ax.axhspan(
        polytope[0],
        polytope[1],
        color="tab:blue",
        alpha=0.07,
        label=f"LPV polytope [{polytope[0]:g}, {polytope[1]:g}] m/s",
    )
    for p in polytope:
        ax.axhline(p, color="tab:blue", lw=0.8, ls=":")
    ax.plot(
        tc["t"],
        tc["ground_speed"],
        color="tab:cyan",
        lw=0.8,
        alpha=0.8,
        label=f"measured ground speed, compensated ({comp.name})",
    )
    if nocomp is not None:
        tn = nocomp.trace
        ax.plot(
            tn["t"],
            tn["ground_speed"],
            color="tab:orange",
            lw=0.8,
            alpha=0.8,
            label=f"measured ground speed, uncompensated ({nocomp.name})",
        )
        ax.plot(
            tn["t"],
            tn["v_r"],
            color="tab:orange",
            lw=1.4,
            ls="--",
            label="feedforward $v_r$ without compensation",
        )
    ax.plot(
        tc["t"],
        tc["v_r"],
        color="tab:blue",
        lw=1.6,
        label="$v_r = v_{r0}/\\cos\\hat\\theta$, eq. (11)",
    )
    ax.plot(tc["t"], tc["v_r0"], color="k", lw=1.2, ls="--", label="base feedforward $v_{r0}$")


def _fit_speed_axis(ax, comp: Run, nocomp: Optional[Run], polytope: tuple) -> None:
    """Fits the speed axis to the feedforward and the polytope; transient ground-speed peaks (the
    push, the start) would squash the interesting part, so they are clipped and noted."""
    tc = comp.trace
    top = 1.2 * max(polytope[1], float(np.max(tc["v_r"])), float(np.max(tc["v_r0"])))
    bottom = min(0.0, float(np.min(tc["v_r"]))) - 0.05 * top
    ax.set_ylim(bottom, top)
    peaks = [float(np.max(r.trace["ground_speed"])) for r in (comp, nocomp) if r is not None]
    lows = [float(np.min(r.trace["ground_speed"])) for r in (comp, nocomp) if r is not None]
    if max(peaks) > top or min(lows) < bottom:
        ax.text(
            0.01,
            0.97,
            f"ground speed clipped: range [{min(lows):.2f}, {max(peaks):.2f}] m/s",
            transform=ax.transAxes,
            va="top",
            fontsize="small",
            color="0.3",
        )


def _pitch_used_for_compensation(ax, comp: Run) -> None:
    tc = comp.trace
    ax.plot(tc["t"], tc["theta_true"] * DEG, "k", lw=1.2, label="true pitch $\\theta$")
    ax.plot(
        tc["t"],
        tc["theta_hat"] * DEG,
        color="tab:blue",
        lw=1.0,
        ls="--",
        label="$\\hat\\theta$ used for compensation",
    )
    ax.set_ylabel("pitch [deg]")
    ax.set_xlabel("time [s]")


def fig_inputs(scenario: str, runs: list) -> plt.Figure:
    fig, (ax1, ax2) = _new_figure(2)
    ref = runs[0].trace
    ax1.plot(ref["t"], ref["v_r"], "k--", lw=1.0, label="feedforward $v_r$")
    ax2.plot(ref["t"], ref["omega_r"], "k--", lw=1.0, label="feedforward $\\omega_r$")
    for r in runs:
        ax1.plot(r.trace["t"], r.trace["v_cmd"], lw=1.1, **_style(r))
        ax2.plot(r.trace["t"], r.trace["omega_cmd"], lw=1.1, **_style(r))
    ax1.set_ylabel("linear speed $v$ [m/s]")
    ax2.set_ylabel("angular rate $\\omega$ [rad/s]")
    ax2.set_xlabel("time [s]")
    ax1.set_title(figure_title(scenario, "inputs") + "\ntilt-compensated, Kalman pitch")
    _mark_disturbance([ax1, ax2], runs[0])
    return _finish(fig, [ax1, ax2], ncol=6)


def fig_errors(scenario: str, runs: list, detail: bool = False, extra: list = ()) -> plt.Figure:
    """Pose errors per controller. detail: the y-range is fitted to the samples outside the push
    window (push .. DISTURBANCE_WINDOW_AFTER s later) so the small errors while the speed and
    slope vary are visible; the push transient leaves the axes. `extra` runs are drawn dashed."""
    fig, axes = _new_figure(3, height=7.5)
    spans = intervals(runs[0].trace["t"], runs[0].trace["push_active"])

    def quiet(t):
        if not spans:
            return np.ones_like(t, dtype=bool)
        return ~((t >= spans[0][0]) & (t < spans[-1][1] + DISTURBANCE_WINDOW_AFTER))

    for key, ax, label in zip(
        ("e1", "e2", "e3"),
        axes,
        ("$e_1$ along-track [m]", "$e_2$ cross-track [m]", "$e_3$ heading [rad]"),
    ):
        ax.axhline(0.0, color="k", lw=0.6)
        for r in runs:
            ax.plot(r.trace["t"], r.trace[key], lw=1.1, **_style(r))
        for r in extra:
            st = dict(_style(r))
            st["label"] = f"{st['label']} without tilt compensation"
            ax.plot(r.trace["t"], r.trace[key], lw=1.0, ls="--", **st)
        vals = np.concatenate([r.trace[key][quiet(r.trace["t"])] for r in [*runs, *extra]])
        if detail and vals.size:
            lim = max(float(np.max(np.abs(vals))) * 1.15, 1e-4)
            ax.set_ylim(-lim, lim)
        ax.set_ylabel(label)
    axes[-1].set_xlabel("time [s]")
    sub = "tilt-compensated, Kalman pitch"
    if detail:
        sub = "y-range fitted outside the push (its transient leaves the axes); " if spans else ""
        sub += "dashed: without tilt compensation" if extra else ""
    axes[0].set_title(figure_title(scenario, "errors_detail" if detail else "errors") + "\n" + sub)
    _mark_disturbance(axes, runs[0])
    return _finish(fig, axes, ncol=3 if extra else 4)


#: The phases of the per-phase figure, in driving order (docs/outputs.md "Phases").
FIGURE_PHASES = (
    "startup",
    "slope",
    "crease",
    "speed_change",
    "flat_turn",
    "flat_straight",
    "push",
    "stop",
)


def fig_phase_errors(scenario: str, runs: list) -> Optional[plt.Figure]:
    """RMS e1 and e2 of each phase (metrics.json "phases") per controller, log scale; None when
    the runs' metrics.json have no phases."""
    phases = [
        p
        for p in FIGURE_PHASES
        if any(isinstance((r.metrics.get("phases") or {}).get(p), dict) for r in runs)
    ]
    if not phases:
        return None
    fig, axes = _new_figure(2, height=6.5, sharex=True)
    width = 0.8 / max(len(runs), 1)
    x = np.arange(len(phases))
    for ax, key, label in zip(
        axes, ("rms_e1", "rms_e2"), ("RMS $e_1$ along-track [mm]", "RMS $e_2$ cross-track [mm]")
    ):
        for i, r in enumerate(runs):
            ph = r.metrics.get("phases") or {}
            vals = [
                1e3 * float(ph[p][key]) if isinstance(ph.get(p), dict) else np.nan for p in phases
            ]
            st = _style(r)
            ax.bar(
                x + (i - (len(runs) - 1) / 2) * width,
                vals,
                width,
                color=st.get("color"),
                label=st.get("label"),
            )
        ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, axis="y", which="both", alpha=0.3)
    axes[-1].set_xticks(x)
    axes[-1].set_xticklabels([p.replace("_", " ") for p in phases])
    axes[-1].set_xlabel("phase (boundaries from the scenario: docs/outputs.md)")
    axes[0].set_title(figure_title(scenario, "phases") + "\ntilt-compensated, Kalman pitch")
    return _finish(fig, list(axes), ncol=3)


def fig_pitch(scenario: str, run: Run) -> plt.Figure:
    fig, (ax1, ax2) = _new_figure(2, height=7.0)
    tr = run.trace
    t, truth = tr["t"], tr["theta_true"]
    styles = (
        ("theta_accel", "accel", dict(color="tab:orange", lw=0.6, alpha=0.7)),
        ("theta_gyro", "gyro", dict(color="tab:green", lw=1.2)),
        ("theta_kf", "kf", dict(color="tab:blue", lw=1.4)),
    )
    # Error axis fitted to the Kalman error and the bulk (99 %) of the accelerometer error; the
    # gyro-only drift may leave it (then its label says so).
    lim = max(
        float(np.max(np.abs(tr["theta_kf"] - truth))) * DEG * 1.15,
        float(np.percentile(np.abs(tr["theta_accel"] - truth), 99)) * DEG * 1.15,
        0.5,
    )
    ax1.plot(t, truth * DEG, "k", lw=2.0, label="true pitch", zorder=1)
    for col, est, st in styles:
        err = (tr[col] - truth) * DEG
        rmse = float(np.sqrt(np.mean(err**2)))
        label = f"{ESTIMATOR_LABEL[est]} (RMSE {rmse:.2f} deg"
        if float(np.max(np.abs(err))) > lim:
            label += f"; error up to {float(np.max(np.abs(err))):.1f} deg, clipped below"
        ax1.plot(t, tr[col] * DEG, label=label + ")", **st)
        ax2.plot(t, err, **st)
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.set_ylim(-lim, lim)
    ax1.set_ylabel("pitch $\\theta$ [deg]")
    ax2.set_ylabel("estimate - true [deg]")
    ax2.set_xlabel("time [s]")
    ax1.set_title(
        figure_title(scenario, "pitch") + f"\nall estimators side by side in run {run.name}"
    )
    _mark_disturbance([ax1, ax2], run)
    return _finish(fig, [ax1], ncol=2)


#: The zoomed error panel of fig_calibration spans 2x this percentile of |error| after STARTUP_S.
ZOOM_PERCENTILE = 95.0


def fig_calibration(scenario: str, default: Run, calibrated: Run) -> plt.Figure:
    """True pitch vs the default and the calibrated Kalman filter (each from its own closed-loop
    run), their errors over the whole run, and the errors from STARTUP_S on with a fitted axis."""
    fig, axes = _new_figure(3, height=9.0)
    ax1, ax2, ax3 = axes
    runs = (
        (default, "default Kalman (q = 0.01)", dict(color="tab:orange", lw=1.2)),
        (calibrated, "calibrated Kalman", dict(color="tab:blue", lw=1.2)),
    )
    ax1.plot(
        default.trace["t"],
        default.trace["theta_true"] * DEG,
        "k",
        lw=2.2,
        label=f"true pitch ({default.name})",
        zorder=1,
    )
    late_bulk, late_max = 0.0, 0.0
    for run, label, st in runs:
        tr = run.trace
        t, err = tr["t"], (tr["theta_kf"] - tr["theta_true"]) * DEG
        late = t >= t[0] + STARTUP_S
        rmse = float(np.sqrt(np.mean(err**2)))
        rmse_late = float(np.sqrt(np.mean(err[late] ** 2))) if late.any() else float("nan")
        q = run.metrics.get("kalman_q")
        if isinstance(q, (int, float)):
            label = label.split(" (")[0] + f" (q = {q:.2g})"  # the q the run logged
        name = label
        ax1.plot(
            t,
            tr["theta_kf"] * DEG,
            label=f"{name}, {run.name}: RMSE {rmse:.2f} deg, "
            f"{rmse_late:.2f} deg from {STARTUP_S:g} s",
            **st,
        )
        ax2.plot(t, err, **st)
        ax3.plot(t[late], err[late], **st)
        if late.any():
            late_bulk = max(late_bulk, float(np.percentile(np.abs(err[late]), ZOOM_PERCENTILE)))
            late_max = max(late_max, float(np.max(np.abs(err[late]))))
    for ax in (ax2, ax3):
        ax.axhline(0.0, color="k", lw=0.6)
    for ax in axes:
        ax.axvline(default.trace["t"][0] + STARTUP_S, color="0.4", lw=0.9, ls="--")
    ax1.plot(
        [], [], color="0.4", lw=0.9, ls="--", label=f"end of the start-up (t = {STARTUP_S:g} s)"
    )
    # Bottom panel: fitted to the bulk of the errors after the start-up, so the small steady-state
    # errors are visible; short transients (the push, speed steps) leave it, as its note says.
    lim = max(late_bulk * 2.0, 0.05)
    ax3.set_ylim(-lim, lim)
    if late_max > lim:
        note = (
            f"y-range: 2x the {ZOOM_PERCENTILE:g}th percentile of |error|; transients up to "
            f"{late_max:.1f} deg are clipped"
        )
        ax3.text(
            0.01,
            0.96,
            note,
            transform=ax3.transAxes,
            va="top",
            fontsize="small",
            color="0.3",
            bbox=dict(fc="white", ec="none", alpha=0.85),
        )
    ax1.set_ylabel("pitch $\\theta$ [deg]")
    ax2.set_ylabel("error, whole run [deg]")
    ax3.set_ylabel(f"error from {STARTUP_S:g} s, zoom [deg]")
    ax3.set_xlabel("time [s]")
    ax1.set_title(
        figure_title(scenario, "calibration") + "\nKalman estimates and their errors (estimate - "
        "true); LPV, tilt-compensated,\none closed-loop run per filter"
    )
    _mark_disturbance(axes, default)
    return _finish(fig, [ax1], ncol=1)


def fig_campaign_spread(campaign: dict) -> Optional[plt.Figure]:

    spread = campaign_spread(campaign)
    if not spread:
        return None
    meta = campaign.get("meta") or {}
    fig, axes = plt.subplots(2, 3, figsize=(12, 7))
    for ax, key in zip(axes.flat, campaign_stats.PLOTTED):
        label = campaign_stats.METRICS[key][0].replace("\\", "")
        data = spread.get(key)
        if data:
            ax.boxplot(list(data.values()), whis=(5, 95))
            ax.set_xticks(range(1, len(data) + 1), list(data))
            ax.axhline(0.0, color="0.5", lw=0.8)
            lim = max(max(abs(v) for v in d) for d in data.values())
            ax.set_ylim(-1.15 * lim - 1e-6, 1.15 * lim + 1e-6)  # symmetric, nothing clipped
        else:
            ax.text(0.5, 0.5, "null in every run", ha="center", va="center", transform=ax.transAxes)
        ax.set_title(label, fontsize=10)
        ax.set_ylabel("value / median - 1 [%]")
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(
        f"Campaign on {meta.get('scenario', '?')}, seeds {meta.get('seeds', '?')}: "
        "spread over the seeds relative to each controller's median\n(box: quartiles, "
        "whiskers: 5th-95th percentile, circles: beyond)",
        fontsize=10,
    )
    fig.tight_layout()
    return fig


#: zlib level of the PNG files (Pillow's default is 6). PNG is lossless: the level changes only
#: how hard zlib packs the same pixels. Level 1 takes a third less encoding CPU than 6 (0.85 ->
#: 0.58 s for the 19 figures of the issue's scope) for files 10 % larger (2.0 -> 2.2 MB; issue
#: 18, docs/performance.md).
PNG_COMPRESS_LEVEL = 1


def save_figure(fig: plt.Figure, path: Path, dpi: int) -> None:
    """Writes `fig` as a PNG at `dpi` (atomically) and closes it."""
    try:
        with atomic_output(path, binary=True) as f:
            fig.savefig(f, format="png", dpi=dpi, pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
    finally:
        plt.close(fig)


def figure_jobs(coll: Collection, out: Path, polytope: tuple) -> list:
    """(scenario, kind, path, make) of every PNG of make_figures(), in the report's order;
    make() draws the figure (None: nothing to draw). Figures whose runs are missing (only
    possible with --partial) have no job."""
    todo = []
    for scenario, runs in coll.runs.items():
        comp = [runs[f"{c}-comp-kf"] for c in CONTROLLERS if f"{c}-comp-kf" in runs]
        base = runs.get(BASELINE)
        nocomp = runs.get("lpv-nocomp-kf")
        cal = runs.get(CALIBRATED_RUN)
        jobs = []  # partial, not lambda: each job keeps this scenario's runs
        if comp:
            jobs += [
                ("path_top", partial(fig_path_top, scenario, comp)),
                ("path_3d", partial(fig_path_3d, scenario, comp)),
            ]
        if base is not None:
            jobs.append(("feedforward", partial(fig_feedforward, scenario, base, nocomp, polytope)))
        if comp:
            extra = [nocomp] if nocomp is not None else []
            jobs += [
                ("inputs", partial(fig_inputs, scenario, comp)),
                ("errors", partial(fig_errors, scenario, comp)),
                ("errors_detail", partial(fig_errors, scenario, comp, True, extra)),
            ]
        if base is not None:
            jobs.append(("pitch", partial(fig_pitch, scenario, base)))
        if comp:
            jobs.append(("phases", partial(fig_phase_errors, scenario, comp)))
        if base is not None and cal is not None:
            jobs.append(("calibration", partial(fig_calibration, scenario, base, cal)))
        todo += [(scenario, kind, out / f"{scenario}_{kind}.png", make) for kind, make in jobs]
    return todo


def figures_written(coll: Collection, todo: list, wrote: list) -> dict:
    """{scenario: [(kind, file name)]} of the jobs of figure_jobs() that wrote their figure."""
    written: dict = {scenario: [] for scenario in coll.runs}
    for (scenario, kind, path, _), ok in zip(todo, wrote):
        if ok:  # (not the phases figure of runs without phases)
            written[scenario].append((kind, path.name))
    return written


def make_figures(coll: Collection, out: Path, polytope: tuple, dpi: int, jobs: int = 1) -> dict:
    """Writes the PNGs, in `jobs` parallel processes (figure_pool); returns {scenario:
    [(kind, file name)]}."""
    from .figure_pool import FigureBatch

    todo = figure_jobs(coll, out, polytope)
    batch = FigureBatch(dpi, jobs)
    for _, _, path, make in todo:
        batch.add(path, make)
    batch.start()
    return figures_written(coll, todo, batch.results())
