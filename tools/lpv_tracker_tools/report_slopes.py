"""The report's section "Slopes": tracking on inclined planes (the slope runs of slope_runs.py)
and the closed-loop poles of the gains on the inclined-plane error model (docs/design.md
section 3.10). Each subsection is one function of SlopeRuns returning markdown lines;
slopes_section() joins them in SUBSECTIONS order. What it shows: docs/experiments.md,
"What the report shows".
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Optional

import numpy as np

from .markdown import cell, esc, md_table
from .project import CONTROLLERS, REPO
from .slope_runs import (
    ARC_SCENARIOS,
    CREASE_MODES,
    CREASE_SCENARIOS,
    CREASES,
    GOVERNOR,
    GOVERNOR_SCENARIOS,
    NO_CONVERSION,
    SLOPE_GAIN,
    SlopeRuns,
)
from .slope_terrain import BEHIND, BEYOND, StripTerrain, near_creases

MM = 1000.0
DEG = 180.0 / math.pi
#: Issue 16's target on the 30 deg arc: rms e2 within this factor of the flat arc's ...
TARGET_RATIO = 1.5
#: ... or below this [m], whichever is larger.
TARGET_FLOOR_M = 1e-4
#: The gain files of the pole table (config/gains/).
POLE_GAINS = ("paper.yaml", "paper_lpv.yaml", "slope_lpv.yaml")
#: The slope range of the pole table's headline [deg].
HEADLINE_THETA_DEG = 30.0
#: How the controller's omega reaches the robot (tools/lpv_synth.py --omega-command): sent as
#: the body z rate (lpv_sim without --body-rate), or converted from the yaw rate (--body-rate).
OMEGA_COMMANDS = (("body-rate", "sent as body rate"), ("yaw-rate", "converted (`--body-rate`)"))


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def _run_label(name: str) -> str:
    conv = not name.endswith(NO_CONVERSION)
    base = name[: -len(NO_CONVERSION) - 1] if not conv else name
    gain = " (slope_lpv.yaml)" if base == SLOPE_GAIN else ""
    ctrl = "lpv" if base == SLOPE_GAIN else base
    return f"{ctrl}{gain}, " + ("body rate from yaw rate" if conv else "no conversion")


def arc_target(flat_m: float, slope_m: float) -> Optional[bool]:
    """Issue 16: rms e2 on the 30 deg arc at most 1.5x the flat arc's, or below 0.1 mm,
    whichever bound is larger; None when a value is not finite."""
    if not (math.isfinite(flat_m) and math.isfinite(slope_m)):
        return None
    return slope_m <= max(TARGET_RATIO * flat_m, TARGET_FLOOR_M)


def arc_comparison(sr: SlopeRuns) -> list:
    """rms e2 of each configuration on the flat, 20 deg and 30 deg arcs, the 30 deg / flat
    ratio and issue 16's target."""
    out = ["", "### Turning on an inclined plane", ""]
    out.append(
        "A 0.5 m circle at v_r0 = 0.3 m/s on flat ground and on a 20 and a 30 deg plane "
        "(`arc_flat`, `arc_on_plane_20`, `arc_on_plane_30`), with the true pitch and roll "
        "(`--estimator truth`): with the yaw-rate to body-rate conversion (`--body-rate`, "
        "docs/design.md section 3.1.1) "
        "and without it (the paper's omega sent as the body rate), and the slope-aware gain. "
        f"Target (issue 16, every controller with the conversion): rms e2 on 30 deg at most "
        f"{TARGET_RATIO:g}x flat, or below {TARGET_FLOOR_M * MM:g} mm, whichever is larger."
    )
    out.append("")
    names = list(CONTROLLERS) + [f"{c}-{NO_CONVERSION}" for c in CONTROLLERS]
    names.append(f"{SLOPE_GAIN}-{NO_CONVERSION}")
    rows = []
    for name in names:
        runs = [sr.get(s, name) for s in ARC_SCENARIOS]
        if all(r is None for r in runs):
            continue
        e2 = [_rms(r.trace["e2"]) if r else math.nan for r in runs]
        mx = float(np.max(np.abs(runs[2].trace["e2"]))) if runs[2] else math.nan
        ratio = e2[2] / e2[0] if e2[0] > 0 else math.nan
        ok = arc_target(e2[0], e2[2])
        verdict = "–" if ok is None else ("met" if ok else "**NOT met**")
        rows.append(
            [_run_label(name)]
            + [cell(v * MM, "{:.3f}") for v in e2]
            + [cell(mx * MM, "{:.2f}"), cell(ratio, "{:.2f}"), verdict]
        )
    header = [
        "controller, omega",
        "rms e2 flat [mm]",
        "rms e2 20 deg [mm]",
        "rms e2 30 deg [mm]",
        "max \\|e2\\| 30 deg [mm]",
        "30 deg / flat",
        "target",
    ]
    out.append(md_table(header, rows) if rows else "* none: no arc run")
    if ARC_FIGURE in sr.figures:
        title = "Lateral error e2 on the 30 deg arc, with and without the conversion"
        out += ["", f"![{title}]({sr.figures[ARC_FIGURE]})", "", f"*{title}.*"]
    return out


#: The figure of arc_comparison (kind in SlopeRuns.figures; file name).
ARC_FIGURE = "slopes_arc_e2"


def fig_arc_errors(sr: SlopeRuns):
    """e2 vs time on arc_on_plane_30, each controller with the conversion (solid) and without
    (dashed), the flat arc's with the conversion (thin); None without any of those runs."""
    from .figures import CONTROLLER_STYLE, _finish, _new_figure

    curves = []
    for c in CONTROLLERS:
        for scenario, name, style in (
            ("arc_on_plane_30", c, dict(lw=1.2)),
            ("arc_on_plane_30", f"{c}-{NO_CONVERSION}", dict(lw=1.0, ls="--")),
            ("arc_flat", c, dict(lw=0.7, alpha=0.6)),
        ):
            r = sr.get(scenario, name)
            if r is not None:
                curves.append((scenario, name, r, dict(style, color=CONTROLLER_STYLE[c]["color"])))
    if not curves:
        return None
    fig, (ax,) = _new_figure(1, height=6.0)
    fig.set_figwidth(11.0)  # room for three legend columns
    for scenario, name, r, style in curves:
        where = "30 deg" if scenario == "arc_on_plane_30" else "flat"
        how = "no conversion" if name.endswith(NO_CONVERSION) else "body rate"
        ctrl = name.split("-")[0]
        label = f"{ctrl}, {where}, {how}: rms {_rms(r.trace['e2']) * MM:.2f} mm"
        ax.plot(r.trace["t"], r.trace["e2"] * MM, label=label, **style)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("e2 [mm]")
    ax.set_title("Lateral error e2: a 0.5 m circle at 0.3 m/s on a 30 deg plane", fontsize="small")
    return _finish(fig, [ax], ncol=3)


def traverse_and_hills(sr: SlopeRuns) -> list:
    """The side-slope traverse and the rolling hills: errors of each controller (conversion
    on, true attitude), with the attitude range the run went through."""
    out = ["", "### Across a side slope and over rolling hills", ""]
    out.append(
        "`side_slope_20`: a 3 m straight traverse across a 20 deg side slope; `rolling_hills`: a "
        "closed 19.5 m oval at 0.4 m/s over a 25 and a 20 deg ridge. Conversion on, true pitch "
        "and roll."
    )
    out.append("")
    rows = []
    for scenario in ("side_slope_20", "rolling_hills"):
        for c in CONTROLLERS:
            r = sr.get(scenario, c)
            if r is None:
                continue
            tr = r.trace
            roll = (
                f"{float(np.max(np.abs(tr['roll_true']))) * DEG:.1f}" if "roll_true" in tr else "–"
            )
            rows.append(
                [scenario, c]
                + [f"{_rms(tr[e]) * MM:.3f}" for e in ("e1", "e2")]
                + [
                    f"{float(np.max(np.abs(tr['e2']))) * MM:.3f}",
                    f"{_rms(tr['e3']) * DEG:.3f}",
                    f"{float(np.max(np.abs(tr['theta_true']))) * DEG:.1f}",
                    roll,
                ]
            )
    header = [
        "scenario",
        "controller",
        "rms e1 [mm]",
        "rms e2 [mm]",
        "max \\|e2\\| [mm]",
        "rms e3 [deg]",
        "max \\|pitch\\| [deg]",
        "max \\|roll\\| [deg]",
    ]
    out.append(md_table(header, rows) if rows else "* none: no side-slope or hills run")
    return out


@dataclasses.dataclass
class PoleRow:
    gain: str  # file name
    theta_max_deg: float  # 0: flat
    command: str  # OMEGA_COMMANDS key
    region: str
    worst_re: float
    worst_modulus: float
    worst_modulus_at: tuple  # (v_r0 [m/s], theta [deg], omega_r [rad/s])
    worst_angle: float
    violations: list


def pole_rows(gain_dir: Path = REPO / "config/gains", files=POLE_GAINS) -> list:
    """Worst closed-loop poles of each gain on the inclined-plane model over v_r0 in the file's
    range (101 values) x |theta| <= theta_max (61 values): on the flat, and on 30 deg with
    omega sent as the body rate and converted; the file's own D-region. The same figures as
    `tools/lpv_synth.py --check FILE --theta-max 30 [--omega-command yaw-rate]`."""
    from . import gain_file
    from .slope_verification import verify_slope

    rows = []
    for f in files:
        gf = gain_file.load(gain_dir / f)
        cases = [(0.0, "body-rate")] + [(HEADLINE_THETA_DEG, c) for c, _ in OMEGA_COMMANDS]
        for theta, command in cases:
            ver = verify_slope(
                gf,
                gf.region,
                (gf.p_min, gf.p_max),
                theta,
                tuple(gf.omega_range),
                command,
                101,
                61 if theta else 1,
                21 if gf.omega_range[0] != gf.omega_range[1] else 1,
            )
            rows.append(
                PoleRow(
                    f,
                    theta,
                    command,
                    gf.region.describe(),
                    ver.worst_real_part,
                    ver.worst_modulus,
                    ver.worst_modulus_at,
                    ver.worst_angle_deg,
                    list(ver.violations),
                )
            )
    return rows


def pole_table(rows: list, error: Optional[str] = None) -> list:
    """The subsection: the pole table of pole_rows()."""
    out = ["", "### Closed-loop poles over (v_r0, theta)", ""]
    out.append(
        "Eigenvalues of A_s(v_r0) - D(theta) B K on the inclined-plane error model "
        "(docs/design.md section 3.10), "
        "K as the controller applies it, over v_r0 in the file's range (101 values) x "
        f"\\|theta\\| <= theta_max (61 values), headline {HEADLINE_THETA_DEG:g} deg. Reproduce: "
        f"`tools/lpv_synth.py --check config/gains/FILE --theta-max {HEADLINE_THETA_DEG:g}` "
        "(add `--omega-command yaw-rate` for the converted rows)."
    )
    out.append("")
    if error:
        return out + [f"* not computed: {error}"]
    table = []
    for r in rows:
        at = r.worst_modulus_at
        table.append(
            [
                f"`{r.gain}`",
                "flat" if r.theta_max_deg == 0 else f"\\|theta\\| <= {r.theta_max_deg:g} deg",
                "–" if r.theta_max_deg == 0 else dict(OMEGA_COMMANDS)[r.command],
                f"{r.worst_re:.3f}",
                f"{r.worst_modulus:.3f} (v_r0 {at[0]:.3g}, theta {at[1] + 0.0:.3g})",
                f"{r.worst_angle:.1f}",
                "**yes**" if not r.violations else esc("no: " + "; ".join(r.violations)),
            ]
        )
    header = [
        "gain",
        "slopes",
        "omega",
        "worst Re [1/s]",
        "worst \\|lambda\\| [1/s] (at m/s, deg)",
        "worst angle [deg]",
        esc(f"in {rows[0].region if rows else 'the region'}?"),
    ]
    out.append(md_table(header, table))
    return out


#: The governor table's "standing while the reference moves": the robot advances less than
#: STAND_ADVANCE [m] along its heading over STAND_WINDOW [s] while the reference speed exceeds
#: 0.05 m/s (the trace has no motor torque: the sim test judges stalls on it).
STAND_WINDOW, STAND_ADVANCE = 0.5, 0.025
#: What each file states (config/scenarios/faults/): the governor's bound.
GOVERNOR_BOUNDS = {
    "too_steep_ramp": "no stall longer than 0.5 s",
    "low_friction_ramp": "no slide faster than 0.1 m/s",
}


def governor_figures(tr: dict) -> dict:
    """Longest standing while the reference moves [s] (counted from the window's start), the
    largest ground speed above the reference's [m/s], the final x [m] and reference speed."""
    t, x, y, psi, v_r0 = tr["t"], tr["x"], tr["y"], tr["psi"], tr["v_r0"]
    dt = float(np.median(np.diff(t)))
    n = max(1, int(round(STAND_WINDOW / dt)))
    step = np.concatenate([[0.0], np.diff(x) * np.cos(psi[1:]) + np.diff(y) * np.sin(psi[1:])])
    advance = np.convolve(step, np.ones(n), mode="full")[: len(t)]  # over the last n steps
    longest = run = 0.0
    for i in range(n, len(t)):
        standing = advance[i] < STAND_ADVANCE and v_r0[i] > 0.05
        run = (run + dt if run > 0 else STAND_WINDOW) if standing else 0.0
        longest = max(longest, run)
    return {
        "stand": longest,
        "slide": float(np.max(tr["ground_speed"] - v_r0)),
        "x": float(x[-1]),
        "v_end": float(v_r0[-1]),
    }


def governor_runs(sr: SlopeRuns) -> list:
    """The slope speed governor off and on on the fault scenarios it is for."""
    out = ["", "### Slope speed governor on the fault scenarios", ""]
    out.append(
        "lpv with the Kalman pitch, `lpv_sim --governor off|on` (docs/design.md section 3.12). "
        f"Standing: the robot advances less than {100 * STAND_ADVANCE:g} cm along its heading "
        f"in {STAND_WINDOW:g} s while its reference moves; slide: ground speed above the "
        "reference speed. The sim test `SlopeGovernorClosedLoop` judges each file's bound on the "
        "motor torque and the wheel rim speed, which the trace does not hold."
    )
    rows = []
    for scen in GOVERNOR_SCENARIOS:
        for g in ("off", "on"):
            run = sr.get(scen, f"{GOVERNOR}-{g}")
            if run is None:
                continue
            f = governor_figures(run.trace)
            rows.append(
                [
                    f"`{scen}`",
                    GOVERNOR_BOUNDS[scen],
                    g,
                    cell(f["stand"], "{:.2f}"),
                    cell(f["slide"], "{:.3f}"),
                    cell(f["x"], "{:.2f}"),
                    cell(f["v_end"], "{:.2f}"),
                ]
            )
    if not rows:
        return out + ["", "No governor runs."]
    header = [
        "scenario",
        "bound (governor on)",
        "governor",
        "longest standing [s]",
        "max slide [m/s]",
        "final x [m]",
        "final reference speed [m/s]",
    ]
    return out + ["", md_table(header, rows)]


def crease_figures(tr: dict, terrain: StripTerrain) -> tuple:
    """rms |ground speed - v_r0| near creases [m/s] and the time near them [s] (reference
    running, no push)."""
    near = near_creases(terrain, tr["x"], tr["y"], tr["psi"])
    use = near & (tr["v_r0"] > 0) & (tr["push_active"] < 0.5)
    e = tr["ground_speed"][use] - tr["v_r0"][use]
    dt = float(np.median(np.diff(tr["t"])))
    return (_rms(e) if e.size else float("nan")), float(use.sum() * dt)


def crease_finding(sr: SlopeRuns, scenario_dir: Path = REPO / "config/scenarios") -> list:
    """The ground-speed error near creases for three choices of the slope in eq. (11)."""
    out = ["", "### Creases: the slope under the driven wheels", ""]
    out.append(
        "rms of \\|ground speed - v_r0\\| [mm/s] near slope changes (the slope along the heading "
        f"changes from {BEHIND:g} m behind the axle to {BEYOND:g} m beyond the caster), lpv with "
        "the true pitch, for three slopes in eq. (11): none (`--no-tilt-compensation`), the "
        "chassis pitch (the paper), and the slope under the driven wheels (`--wheel-slope`: the "
        "chassis pitch half a wheelbase back along the wheel odometry; docs/design.md section 11)."
    )
    rows = []
    for scen in CREASE_SCENARIOS:
        figs = [sr.get(scen, f"{CREASES}-{m}") for m, _ in CREASE_MODES]
        if not any(figs):
            continue
        terrain = StripTerrain(scenario_dir / f"{scen}.yaml")
        res = [crease_figures(f.trace, terrain) if f else None for f in figs]
        near_s = next((r[1] for r in res if r), float("nan"))
        rows.append(
            [f"`{scen}`", cell(near_s, "{:.1f}")]
            + [cell(MM * r[0], "{:.2f}") if r else "–" for r in res]
        )
    if not rows:
        return out + ["", "No crease runs."]
    header = ["scenario", "time near creases [s]", "none", "chassis pitch", "under the wheels"]
    return out + ["", md_table(header, rows)]


#: The run-based subsections, in order (each a function of SlopeRuns).
SUBSECTIONS = (arc_comparison, traverse_and_hills, governor_runs, crease_finding)


def slopes_section(sr: SlopeRuns, poles: list, pole_error: Optional[str] = None) -> list:
    """The section: the run-based subsections (or why there are no runs), the pole table and
    the missing runs."""
    out = ["", "## Slopes", ""]
    out.append(
        "Not in the paper: tracking on slopes that the robot turns on or crosses, from the "
        "slope runs (`OUT/slopes/<scenario>/<run>/`, reproduce.py; `--no-slopes` skips them), "
        "and the D-region guarantee of each gain on the inclined-plane model."
    )
    if sr.error and not sr.runs:
        out += ["", f"* slope runs not reported: {sr.error}"]
    else:
        for sub in SUBSECTIONS:
            out += sub(sr)
    out += pole_table(poles, pole_error)
    for (scenario, name), reason in sorted(sr.missing.items()):
        out.append(f"* MISSING slope run {scenario}/{name}: {reason}")
    return out


def slopes_inputs(sr: SlopeRuns, out_dir: Optional[Path] = None, dpi: int = 110) -> tuple:
    """The arguments of slopes_section(): the runs (their figures written into out_dir, None:
    no figures), the pole rows and an error when a gain file cannot be read (named, not a
    crash)."""
    from .gain_file import GainFileError

    if out_dir is not None:
        fig = fig_arc_errors(sr)
        if fig is not None:
            from .figures import save_figure

            save_figure(fig, out_dir / f"{ARC_FIGURE}.png", dpi)
            sr.figures[ARC_FIGURE] = f"{ARC_FIGURE}.png"

    try:
        return sr, pole_rows(), None
    except GainFileError as exc:
        return sr, [], str(exc)
