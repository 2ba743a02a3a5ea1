"""Figures and report.md for the reproduction of the paper's simulations (section 5).

Reads the run directories written by ``lpv_sim`` (format: docs/outputs.md), laid out as

    RUNS/<scenario>/<controller>-<comp|nocomp>-<estimator>/{trace.csv, metrics.json}

(``tools/reproduce.py`` produces exactly this, plus RUNS/manifest.json), and writes into OUT:

* for every scenario, PNG figures matching the paper's figures 4-12: top-down path, 3D path,
  feedforward speeds with and without tilt compensation, control inputs, pose errors, pitch
  estimates;
* ``report.md``: the run design, a metrics table for every run, and for each claim of the paper
  (docs/design.md section 5) a verdict decided by the explicit rules in ``claims.CLAIM_RULES``;
* when the runs include ``lpv-comp-kfcal`` (the baseline with the pitch filter calibrated by
  ``lpv_calibrate``) and the calibration YAML is found: the section "Default vs calibrated pitch
  filter" (estimates vs the paper's defaults, pitch and tracking errors, one figure per scenario).
* when reproduce.py's robustness directory is found (OUT/robustness, or --robustness DIR): the
  section "Robustness" (every fault scenario x controller: finished, non-finite values in
  trace.csv/metrics.json, key metrics, the expectation quoted from the scenario file; totals;
  the Monte Carlo campaign's median / 95th percentile / worst table and box plot from
  tools/lpv_campaign.py; the table "Faults, bad input and fuzzing": fault runs survived,
  malformed files tried and rejected (the corpus test run by reproduce.py), crashes and
  non-finite commands and estimates, each "skipped" when that part did not run; and the latest
  fuzzing results, quoted: fuzzing is part of the test suite (scripts/test.sh runs
  scripts/fuzz.sh), not of reproduce.py, so the table quotes the scripts/fuzz.sh summary.json
  that reproduce.py's manifest points to, naming the file and when it was written, or says that
  fuzzing was not run; a quoted crash is shown, but is not a failure of this job).

Every output is written atomically (temporary file in OUT, then os.replace).

Usage:  lpv-report --runs out/runs --out out/report    (or tools/plot_report.py)

The parts: ``runs`` (run names, trace.csv, loading), ``claims`` (verdict rules), ``calibration``,
``robustness`` and ``robustness_report``, ``figures``, ``markdown``; this module assembles
report.md and is the command line.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Optional

from .atomic_file import write_bytes_atomically, write_text_atomically
from .calibration import Calibration, calibration_section, resolve_calibration
from .claims import derived_metrics, evaluate_claims
from .figures import (
    CAMPAIGN_FIGURE,
    CAMPAIGN_SPREAD_FIGURE,
    fig_campaign_spread,
    make_figures,
    save_figure,
)
from .markdown import cell, figure_title, md_table
from .project import ESTIMATORS
from .robustness import Robustness, load_robustness
from .robustness_report import robustness_section
from .runs import CALIBRATED_RUN, Collection, ReportError, collect_runs, run_sort_key

#: (key, header, format) of the metrics table in report.md.
TABLE_COLUMNS = (
    ("rms_e1", "rms e1 [m]", "{:.4g}"),
    ("rms_e2", "rms e2 [m]", "{:.4g}"),
    ("rms_e3", "rms e3 [rad]", "{:.4g}"),
    ("rms_e1_undisturbed", "rms e1 excl. push [m]", "{:.4g}"),
    ("rms_e2_undisturbed", "rms e2 excl. push [m]", "{:.4g}"),
    ("max_abs_e2", "max abs e2 [m]", "{:.4g}"),
    ("ground_speed_rms_error", "ground speed rms err [m/s]", "{:.4g}"),
    ("pitch_rmse", "pitch rmse [rad]", "{:.4g}"),
    ("time_outside_polytope", "time outside polytope [s]", "{:.2f}"),
    ("recovery_time", "recovery time [s]", "{:.2f}"),
    ("real_time_factor", "real-time factor", "{:.1f}"),
)


DEFAULT_POLYTOPE = (0.2, 0.5)  # the paper's p in [0.2, 0.5] m/s


def render_report(
    coll: Collection,
    claims: list,
    figures: dict,
    polytope: tuple,
    polytope_source: str,
    calibration: Optional[Calibration] = None,
    calibration_error: Optional[str] = None,
    robustness: Optional[Robustness] = None,
    robustness_error: Optional[str] = None,
    campaign_figures: tuple = (None, None),
) -> str:
    """report.md: its sections in order, from the loaded runs, the claims and the figures."""
    out = _header(coll, robustness)
    out += _run_design(coll, polytope, polytope_source)
    out += _claims_section(claims)
    out += ["", "## Other comparisons (no verdict)", ""]
    out += informational(coll)
    out += calibration_section(coll, calibration, calibration_error, figures)
    out += robustness_section(robustness, robustness_error, *campaign_figures)
    out += _metrics_table(coll)
    out += _figures_section(figures)
    out += _notes(coll, calibration_error, robustness, robustness_error)
    return "\n".join(out)


def _header(coll: Collection, robustness: Optional[Robustness]) -> list:
    """Title, run counts, simulator and wall times."""
    m = coll.manifest or {}
    n_runs = sum(len(r) for r in coll.runs.values())
    n_missing = sum(len(r) for r in coll.missing.values())
    out = ["# Reproduction of the paper's simulations (section 5, figures 4-12)", ""]
    out.append(
        f"Generated by `tools/plot_report.py` from {n_runs} run(s)"
        + (f"; {n_missing} expected run(s) are MISSING (see below)" if n_missing else "")
        + "."
    )
    if m.get("lpv_sim"):
        out.append(f"Simulator: `{m['lpv_sim']}`.")
    if m.get("sim_wall_time_s") is not None:
        out.append(
            f"Wall time of all simulations: {m['sim_wall_time_s']:.1f} s "
            f"({m.get('jobs', '?')} in parallel; sum of per-run simulation loops "
            f"{m.get('sum_run_wall_time_s', float('nan')):.1f} s)."
        )
    rob_wall = robustness.manifest.get("wall_time_s") if robustness is not None else None
    if rob_wall is not None:
        out.append(f'Wall time of the robustness stage (section "Robustness"): {rob_wall:.1f} s.')
    return out


def _run_design(coll: Collection, polytope: tuple, polytope_source: str) -> list:
    """The section "Run design", the gain files and the polytope of the figures."""
    out = ["", "## Run design", ""]
    out.append(
        "One factor at a time around the baseline **lpv-comp-kf** (LPV controller with the "
        "published gain, tilt compensation on, Kalman pitch estimate). Per scenario:\n\n"
        "* controller factor: `lpv`, `nonlinear`, `linear`, each with and without tilt "
        "compensation (estimator `kf`): 6 runs;\n"
        "* estimator factor: the LPV controller with compensation and the estimators `accel`, "
        "`gyro`, `truth` (the `kf` one is the baseline): 3 runs;\n"
        "* extra: `lpv-ours-comp-kf`, the LPV controller with our own synthesised gain "
        "(tools/lpv_synth.py), when that gain file exists;\n"
        "* extra: `lpv-comp-kfcal`, the baseline with the pitch filter calibrated by "
        '`lpv_calibrate` (see "Default vs calibrated pitch filter").\n\n'
        "So 2 scenarios x (6 + 3) = 18 runs, plus the extra ones. Run directory names are "
        "`<controller>-<comp|nocomp>-<estimator>`. Every run also logs all three pitch "
        "estimators side by side (`theta_kf`, `theta_accel`, `theta_gyro`), so the pitch "
        "comparison uses the baseline run; the estimator runs show the closed-loop effect of "
        "feeding each estimate to the compensation."
    )
    gains = (coll.manifest or {}).get("gains")
    if gains:
        out += ["", "Gain files: " + ", ".join(f"{k}: `{v}`" for k, v in gains.items()) + "."]
    out += [
        "",
        f"LPV polytope used in figures: p in [{polytope[0]:g}, {polytope[1]:g}] m/s "
        f"({polytope_source}).",
    ]
    return out


def _claims_section(claims: list) -> list:
    """The section "Claims of the paper": the verdict tables, then every comparison."""
    out = ["", "## Claims of the paper", ""]
    out.append(
        "Verdict rule, for every claim: **holds** when every evaluable comparison passes, "
        "**does not hold** when none passes, **mixed** otherwise; comparisons whose run "
        "is missing or whose metric is null are *not evaluated*."
    )
    out.append(
        "\nA tie (values closer than the stated resolution) passes an 'about as good' comparison "
        "and fails a 'lower' one: an improvement smaller than the resolution is not counted."
    )
    out.append("")

    def table(first: str, primary: bool) -> str:
        rows = [
            [c.statement, f"**{c.verdict}**", c.tally()] for c in claims if c.primary == primary
        ]
        return md_table([first, "verdict", "comparisons"], rows)

    out.append(table("claim", True))
    out += ["", "Additional checks (from the paper's text, not the four headline claims):", ""]
    out.append(table("check", False))
    for c in claims:
        out += [
            "",
            f"### {c.statement}",
            "",
            f"Verdict: **{c.verdict}**.",
            "",
            f"Rule: {c.rule}",
            "",
        ]
        for x in c.comparisons:
            mark = "n/a" if x.ok is None else ("tie" if x.tie else ("pass" if x.ok else "FAIL"))
            out.append(f"* [{mark}] {x.scenario}: {x.text}")
    return out


def _metrics_table(coll: Collection) -> list:
    """The section "Metrics of every run" (missing runs listed as such)."""
    out = ["", "## Metrics of every run", ""]
    out.append(
        "From each run's `metrics.json` (definitions in docs/outputs.md). "
        "'–' = null: no slope in the scenario (ground speed), no disturbance or no "
        "recovery (recovery time)."
    )
    out.append("")
    header = ["scenario", "run", "controller", "tilt comp.", "estimator"] + [
        h for _, h, _ in TABLE_COLUMNS
    ]
    rows = []
    for scenario, runs in coll.runs.items():
        for name in sorted(runs, key=run_sort_key):
            r = runs[name]
            rows.append(
                [scenario, name, r.controller, "on" if r.compensated else "off", r.estimator]
                + [cell(r.metrics.get(k), f) for k, _, f in TABLE_COLUMNS]
            )
        for name in coll.missing.get(scenario, {}):
            rows.append([scenario, name, "**MISSING**", "", ""] + ["–"] * len(TABLE_COLUMNS))
    out.append(md_table(header, rows))
    return out


def _figures_section(figures: dict) -> list:
    """The section "Figures": every figure but the calibration ones (embedded in their own
    section)."""
    out = ["", "## Figures", ""]
    if not figures:
        out += ["(not written: --no-figures)", ""]
    for scenario, figs in figures.items():
        out += [f"### {scenario}", ""]
        for kind, name in figs:
            if kind == "calibration":
                continue  # embedded in its own section
            title = figure_title(scenario, kind)
            out += [f"![{title}]({name})", "", f"*{title}.*", ""]
    return out


def _notes(
    coll: Collection,
    calibration_error: Optional[str],
    robustness: Optional[Robustness],
    robustness_error: Optional[str],
) -> list:
    """The section "Notes": robustness totals, failures, missing runs, lpv_sim's warnings and
    compensated runs that left the polytope."""
    notes = []
    if robustness is not None:
        notes.append(_robustness_note(robustness))
    elif robustness_error:
        notes.append(f"* ROBUSTNESS not reported: {robustness_error}")
    if calibration_error:
        notes.append(f"* CALIBRATION FAILED: {calibration_error}")
    for scenario, missing in coll.missing.items():
        for name, reason in missing.items():
            notes.append(f"* MISSING run {scenario}/{name}: {reason}")
    warned = set()
    for entry in (coll.manifest or {}).get("runs", []):
        for w in entry.get("warnings") or []:
            notes.append(f"* {entry['scenario']}/{entry['name']}: lpv_sim said: {w}")
            warned.add((entry["scenario"], entry["name"]))
    for scenario, runs in coll.runs.items():
        for name, r in runs.items():
            top = r.metrics.get("time_outside_polytope")
            if (
                r.compensated
                and isinstance(top, (int, float))
                and top > 0
                and (scenario, name) not in warned
            ):
                notes.append(f"* {scenario}/{name}: v_r outside the polytope for {top:.2f} s")
    out = ["## Notes", ""]
    out += notes if notes else ["* none"]
    out.append("")
    return out


def _robustness_note(robustness: Robustness) -> str:
    t = robustness.totals()
    fuzz = ""
    if robustness.fuzz_state() != "not run":
        fuzz = (
            f" (latest scripts/fuzz.sh summary, quoted: {robustness.fuzz_state()}"
            + ("" if t["fuzz_crashes"] is None else f", {t['fuzz_crashes']} crashes")
            + (f", {robustness.fuzz_made}" if robustness.fuzz_made else "")
            + ")"
        )
    return (
        f"* Robustness ({'PASS' if robustness.ok else 'FAIL'}): fault runs survived "
        f"{t['survived']}/{t['runs']}, crashes {t['crashes']}, NaN outputs {t['nonfinite']}; "
        f"campaign runs ok {t['campaign_ok']}/{t['campaign_runs']}"
        + (f"; campaign: {robustness.campaign_error}" if robustness.campaign_error else "")
        + f"; non-finite commands/estimates {t['nonfinite_outputs']}; malformed-file corpus "
        + robustness.malformed_state()
        + "; fuzzing not run by this job"
        + fuzz
        + "."
    )


def informational(coll: Collection) -> list:
    """Closed-loop effect of the pitch estimator, and our synthesised gain vs the published one."""
    keys = (
        "rms_e1",
        "rms_e2",
        "rms_e3",
        "rms_e1_undisturbed",
        "rms_e2_undisturbed",
        "ground_speed_rms_error",
        "pitch_rmse",
        "recovery_time",
    )
    header = ["scenario", "run"] + [h for k, h, _ in TABLE_COLUMNS if k in keys]
    fmts = [f for k, _, f in TABLE_COLUMNS if k in keys]
    rows = []
    for scenario, runs in coll.runs.items():
        names = [f"lpv-comp-{e}" for e in ESTIMATORS] + [CALIBRATED_RUN, "lpv-ours-comp-kf"]
        for name in (n for n in names if n in runs):
            m = runs[name].metrics
            rows.append([scenario, name] + [cell(m.get(k), f) for k, f in zip(keys, fmts)])
    if not rows:
        return ["* none (the estimator and lpv-ours runs are absent)"]
    return [
        "The LPV controller with compensation fed by each pitch estimator (`lpv-comp-<estimator>`; "
        "`truth` = the true pitch, the best the compensation can do), and with our synthesised "
        "gain (`lpv-ours-comp-kf`, if run) instead of the published one:",
        "",
        md_table(header, rows),
    ]


def resolve_polytope(args_polytope, coll: Collection) -> tuple:
    if args_polytope is not None:
        return tuple(args_polytope), "from --polytope"
    if coll.manifest and coll.manifest.get("polytope"):
        return tuple(coll.manifest["polytope"]), "from the LPV gain file via manifest.json"
    for runs in coll.runs.values():
        for r in runs.values():
            poly = r.metrics.get("polytope")
            if isinstance(poly, list) and len(poly) == 2:
                return (float(poly[0]), float(poly[1])), f"from {r.path}/metrics.json"
            if "p_min" in r.metrics and "p_max" in r.metrics:
                return (
                    float(r.metrics["p_min"]),
                    float(r.metrics["p_max"]),
                ), f"from {r.path}/metrics.json"
    return DEFAULT_POLYTOPE, "the paper's value; no gain information in the runs"


def build_report(
    runs_dir: Path,
    out: Path,
    polytope=None,
    partial: bool = False,
    dpi: int = 110,
    figures: bool = True,
    calibration: Optional[Path] = None,
    robustness: Optional[Path] = None,
    no_robustness: bool = False,
) -> list:
    """Loads the runs, writes the figures (unless `figures` is false) and report.md into `out`;
    returns the claims. `calibration`: the lpv_calibrate YAML of the lpv-comp-kfcal runs
    (default: the manifest's, else RUNS/../calibration/calibration.yaml when it exists).
    `robustness`: reproduce.py's OUT/robustness (default: RUNS/../robustness when it exists)."""
    coll = collect_runs(runs_dir, partial)
    rob, rob_error = None, None
    if not no_robustness:
        if robustness is None and (runs_dir.parent / "robustness").is_dir():
            robustness = runs_dir.parent / "robustness"
        if robustness is not None:
            rob = load_robustness(robustness)
        else:
            rob_error = f"no {runs_dir.parent / 'robustness'} (pass --robustness DIR)"
    cal, cal_error = resolve_calibration(calibration, coll, runs_dir)
    poly, source = resolve_polytope(polytope, coll)
    if not poly[0] < poly[1]:
        raise ReportError(
            f"polytope [{poly[0]}, {poly[1]}] ({source}) is empty: need p_min < p_max"
        )
    out.mkdir(parents=True, exist_ok=True)
    written = make_figures(coll, out, poly, dpi) if figures else {}
    for runs in coll.runs.values():
        for r in runs.values():
            r.metrics.update(derived_metrics(r))
    metrics = {s: {n: r.metrics for n, r in runs.items()} for s, runs in coll.runs.items()}
    claims = evaluate_claims(metrics)
    camp_fig = spread_fig = None
    if rob is not None and figures:
        png = Path((rob.manifest.get("campaign") or {}).get("out") or rob.path / "campaign")
        png = png / "summary.png"
        if png.is_file():
            data = png.read_bytes()
            write_bytes_atomically(out / CAMPAIGN_FIGURE, data)
            camp_fig = CAMPAIGN_FIGURE
        spread = fig_campaign_spread(rob.campaign) if rob.campaign else None
        if spread is not None:
            save_figure(spread, out / CAMPAIGN_SPREAD_FIGURE, dpi)
            spread_fig = CAMPAIGN_SPREAD_FIGURE
    text = render_report(
        coll, claims, written, poly, source, cal, cal_error, rob, rob_error, (camp_fig, spread_fig)
    )
    write_text_atomically(out / "report.md", text)
    return claims


def build_parser() -> argparse.ArgumentParser:
    """The command line of lpv-report (tools/plot_report.py)."""
    ap = argparse.ArgumentParser(
        description="Write the paper-reproduction figures (PNG, cf. paper figs. 4-12) and "
        "report.md (metrics table, claim verdicts) from lpv_sim run directories.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument(
        "--runs",
        type=Path,
        default=Path("out/runs"),
        help="directory holding <scenario>/<controller>-<comp|nocomp>-<estimator>/ "
        "run directories (and optionally manifest.json from reproduce.py)",
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=Path("out/report"),
        help="output directory for the PNG figures and report.md",
    )
    ap.add_argument(
        "--polytope",
        type=float,
        nargs=2,
        metavar=("P_MIN", "P_MAX"),
        default=None,
        help="LPV polytope bounds [m/s] drawn in the figures; default: from "
        "manifest.json, else metrics.json p_min/p_max, else the paper's 0.2 0.5",
    )
    ap.add_argument(
        "--partial",
        action="store_true",
        help="tolerate missing (failed) runs: list them in the report and mark claims "
        "needing them 'not evaluated' instead of stopping with an error",
    )
    ap.add_argument(
        "--calibration",
        type=Path,
        default=None,
        help="calibration YAML (lpv_calibrate) used by the lpv-comp-kfcal runs; default: the "
        "one in manifest.json, else RUNS/../calibration/calibration.yaml if it exists",
    )
    ap.add_argument(
        "--robustness",
        type=Path,
        default=None,
        help="reproduce.py's robustness directory (manifest.json, faults/<scenario>/<controller>/, "
        "campaign/ of tools/lpv_campaign.py) for the section 'Robustness'; default: "
        "RUNS/../robustness if it exists",
    )
    ap.add_argument(
        "--no-robustness",
        action="store_true",
        help="write the section 'Robustness' as not run, even if a robustness directory exists",
    )
    ap.add_argument("--dpi", type=int, default=110, help="resolution of the PNG figures")
    ap.add_argument(
        "--no-figures",
        action="store_true",
        help="write only report.md (metrics and verdicts), no PNG figures",
    )
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    if args.dpi < 20:
        ap.error("--dpi must be >= 20")
    try:
        claims = build_report(
            args.runs,
            args.out,
            args.polytope,
            args.partial,
            args.dpi,
            figures=not args.no_figures,
            calibration=args.calibration,
            robustness=args.robustness,
            no_robustness=args.no_robustness,
        )
    except ReportError as exc:
        print(f"plot_report: error: {exc}", file=sys.stderr)
        return 2
    print(f"plot_report: wrote {args.out / 'report.md'}")
    for c in claims:
        print(f"  [{c.verdict}] {c.statement}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
