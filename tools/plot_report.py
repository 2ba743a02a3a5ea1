#!/usr/bin/env python3
"""Figures and report.md for the reproduction of the paper's simulations (section 5).

Reads the run directories written by ``lpv_sim`` (format: docs/outputs.md), laid out as

    RUNS/<scenario>/<controller>-<comp|nocomp>-<estimator>/{trace.csv, metrics.json}

(``tools/reproduce.py`` produces exactly this, plus RUNS/manifest.json), and writes into OUT:

* for every scenario, PNG figures matching the paper's figures 4-12: top-down path, 3D path,
  feedforward speeds with and without tilt compensation, control inputs, pose errors, pitch
  estimates;
* ``report.md``: the run design, a metrics table for every run, and for each claim of the paper
  (docs/design.md section 5) a verdict decided by the explicit rules in ``CLAIM_RULES`` below;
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

Usage:  plot_report.py --runs out/runs --out out/report
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import math
import sys
from pathlib import Path
from typing import Iterable, Optional

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (backend must be chosen first)
import matplotlib.ticker  # noqa: E402

from lpv_tracker_tools.atomic_file import (  # noqa: E402
    atomic_output,
    write_bytes_atomically,
    write_text_atomically,
)

# --------------------------------------------------------------------------------------------
# Interface with lpv_sim (docs/outputs.md)
# --------------------------------------------------------------------------------------------

#: trace.csv columns this report reads; a run lacking any of them is an error.
# fmt: off
TRACE_COLUMNS = (
    "t", "x", "y", "z", "psi", "theta_true", "theta_hat", "theta_kf",
    "theta_accel", "theta_gyro", "x_r", "y_r", "psi_r", "v_r0", "v_r", "omega_r",
    "v_cmd", "omega_cmd", "e1", "e2", "e3", "p", "ground_speed", "outside_polytope",
    "push_active",
)
# fmt: on

#: metrics.json keys this report reads (a value may be null, the key must be there).
# fmt: off
METRIC_KEYS = (
    "rms_e1", "rms_e2", "rms_e3", "max_abs_e2", "ground_speed_rms_error",
    "pitch_rmse", "pitch_rmse_kf", "pitch_rmse_accel", "pitch_rmse_gyro", "time_outside_polytope",
    "recovery_time", "wall_time_s", "real_time_factor",
)
# fmt: on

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

CONTROLLERS = ("lpv", "nonlinear", "linear")
ESTIMATORS = ("kf", "accel", "gyro", "truth")
BASELINE = "lpv-comp-kf"
#: the one-factor-at-a-time design around BASELINE (see tools/reproduce.py).
DESIGN_RUNS = tuple(
    [f"{c}-{m}-kf" for c in CONTROLLERS for m in ("comp", "nocomp")]
    + [f"lpv-comp-{e}" for e in ESTIMATORS if e != "kf"]
)
#: The baseline rerun with the pitch filter calibrated by lpv_calibrate (lpv_sim --calibration).
CALIBRATED = "kfcal"
CALIBRATED_RUN = f"lpv-comp-{CALIBRATED}"
#: optional runs: the LPV controller with our own synthesised gain (tools/lpv_synth.py), and
#: the calibrated baseline.
EXTRA_RUNS = ("lpv-ours-comp-kf", CALIBRATED_RUN)

CONTROLLER_STYLE = {
    "lpv": dict(color="tab:blue", label="LPV"),
    "nonlinear": dict(color="tab:green", label="nonlinear"),
    "linear": dict(color="tab:red", label="linear"),
    "lpv-ours": dict(color="tab:purple", label="LPV (our gain)"),
}
ESTIMATOR_LABEL = {
    "kf": "Kalman",
    "accel": "accelerometer only",
    "gyro": "gyro only",
    "truth": "true pitch",
    CALIBRATED: "Kalman, calibrated",
}

#: (paper figure for paper_ramps, paper figure for paper_curve, caption) per figure kind.
FIGURES = {
    "path_top": ("4", "10", "Trajectory tracking, top-down view"),
    "path_3d": ("5", "11", "Trajectory tracking, 3D view"),
    "feedforward": (
        "6",
        None,
        "Feedforward reference velocities with and without tilt compensation",
    ),
    "inputs": ("7", None, "Control inputs"),
    "errors": ("8", "12", "Pose errors"),
    "errors_detail": ("8", "12", "Pose errors, detail"),
    "pitch": ("9", None, "Robot pitch estimation"),
    "calibration": (None, None, "Default vs calibrated pitch filter"),
}

DEFAULT_POLYTOPE = (0.2, 0.5)  # the paper's p in [0.2, 0.5] m/s
DEG = 180.0 / math.pi


class ReportError(Exception):
    """A problem with the input runs; the message names the directory, file or column."""


class MissingRunFile(ReportError):
    """trace.csv or metrics.json of a run does not exist (a failed or absent run)."""


# --------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Run:
    scenario: str
    name: str  # directory name, e.g. "lpv-comp-kf"
    controller: str  # "lpv", "nonlinear", "linear", "lpv-ours"
    compensated: bool
    estimator: str
    path: Path
    trace: dict
    metrics: dict


def parse_run_name(name: str) -> Optional[tuple]:
    """'<controller>-<comp|nocomp>-<estimator>' -> (controller, compensated, estimator); the
    estimator 'kfcal' is the Kalman filter with the calibrated parameters."""
    parts = name.split("-")
    if (
        len(parts) < 3
        or parts[-2] not in ("comp", "nocomp")
        or parts[-1] not in ESTIMATORS + (CALIBRATED,)
    ):
        return None
    controller = "-".join(parts[:-2])
    if not controller:
        return None
    return controller, parts[-2] == "comp", parts[-1]


def load_trace(path: Path) -> dict:
    """trace.csv -> {column: array}; errors name the file and the missing columns."""
    if not path.is_file():
        raise MissingRunFile(f"missing file {path}")
    with open(path, encoding="utf-8") as f:
        header = [c.strip() for c in f.readline().strip().split(",")]
    missing = [c for c in TRACE_COLUMNS if c not in header]
    if missing:
        raise ReportError(f"{path}: missing column(s) {', '.join(missing)}")
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as exc:
        raise ReportError(f"{path}: cannot parse as numeric CSV: {exc}") from exc
    if data.shape[0] < 2:
        raise ReportError(f"{path}: needs at least 2 data rows, has {data.shape[0]}")
    if data.shape[1] != len(header):
        raise ReportError(f"{path}: {data.shape[1]} values per row but {len(header)} header names")
    return {c: data[:, i] for i, c in enumerate(header)}


def load_metrics(path: Path) -> dict:
    if not path.is_file():
        raise MissingRunFile(f"missing file {path}")
    try:
        with open(path, encoding="utf-8") as f:
            metrics = json.load(f)
    except json.JSONDecodeError as exc:
        raise ReportError(f"{path}: invalid JSON: {exc}") from exc
    if not isinstance(metrics, dict):
        raise ReportError(f"{path}: expected a JSON object")
    missing = [k for k in METRIC_KEYS if k not in metrics]
    if missing:
        raise ReportError(f"{path}: missing key(s) {', '.join(missing)}")
    return metrics


def load_run(scenario: str, run_dir: Path) -> Run:
    parsed = parse_run_name(run_dir.name)
    if parsed is None:
        raise ReportError(f"{run_dir}: name is not <controller>-<comp|nocomp>-<estimator>")
    controller, compensated, estimator = parsed
    return Run(
        scenario,
        run_dir.name,
        controller,
        compensated,
        estimator,
        run_dir,
        load_trace(run_dir / "trace.csv"),
        load_metrics(run_dir / "metrics.json"),
    )


def load_manifest(runs_dir: Path) -> Optional[dict]:
    path = runs_dir / "manifest.json"
    if not path.is_file():
        return None
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except json.JSONDecodeError as exc:
        raise ReportError(f"{path}: invalid JSON: {exc}") from exc


@dataclasses.dataclass
class Collection:
    """All runs found, grouped by scenario, plus the runs that were expected but are missing."""

    runs: dict  # scenario -> {run name -> Run}
    missing: dict  # scenario -> {run name -> reason}
    manifest: Optional[dict]


def collect_runs(runs_dir: Path, partial: bool) -> Collection:
    """Loads every run. Without `partial`, a missing design run is an error naming its directory."""
    if not runs_dir.is_dir():
        raise ReportError(f"runs directory {runs_dir} does not exist")
    manifest = load_manifest(runs_dir)
    expected: dict = {}  # scenario -> {name -> reason if it failed}
    if manifest is not None:
        for entry in manifest.get("runs", []):
            reason = None if entry.get("ok", True) else entry.get("error", "run failed")
            expected.setdefault(entry["scenario"], {})[entry["name"]] = reason
    else:
        for sdir in sorted(p for p in runs_dir.iterdir() if p.is_dir()):
            names = [d.name for d in sdir.iterdir() if d.is_dir() and parse_run_name(d.name)]
            if names:
                expected[sdir.name] = {n: None for n in set(names) | set(DESIGN_RUNS)}
    if not expected:
        raise ReportError(
            f"no run directories (<scenario>/<controller>-<comp|nocomp>-<estimator>) "
            f"under {runs_dir}"
        )
    runs: dict = {}
    missing: dict = {}
    for scenario in sorted(expected, key=scenario_sort_key):
        runs[scenario] = {}
        missing[scenario] = {}
        for name in sorted(expected[scenario], key=run_sort_key):
            run_dir = runs_dir / scenario / name
            reason = expected[scenario][name]
            if reason is None and not run_dir.is_dir():
                reason = f"directory {run_dir} does not exist"
            if reason is not None:
                if not partial:
                    raise ReportError(f"run {scenario}/{name} is missing: {reason}")
                missing[scenario][name] = reason
                continue
            try:
                runs[scenario][name] = load_run(scenario, run_dir)
            except MissingRunFile as exc:
                # (A malformed file is an interface bug, not a failed run: always an error.)
                if not partial:
                    raise
                missing[scenario][name] = str(exc)
    return Collection(runs, missing, manifest)


def scenario_sort_key(name: str) -> tuple:
    """The paper's order (ramps, then curve), then any other scenario alphabetically."""
    order = ["paper_ramps", "paper_curve"]
    return (order.index(name) if name in order else len(order), name)


def run_sort_key(name: str) -> tuple:
    order = list(DESIGN_RUNS) + list(EXTRA_RUNS)
    return (order.index(name) if name in order else len(order), name)


# --------------------------------------------------------------------------------------------
# Claims: explicit, documented decision rules
# --------------------------------------------------------------------------------------------

#: Relative band for "about as good as": |LPV - nonlinear| <= SIMILAR_BAND * nonlinear.
SIMILAR_BAND = 0.25
#: Differences smaller than this are ties (practically equal): a tie does not count as "lower"
#: (the claim of an improvement is not supported) but counts as "about as good".
RESOLUTION = {
    "rms_e1": 0.5e-3,  # [m]
    "rms_e2": 0.5e-3,  # [m]
    "rms_e1_undisturbed": 0.5e-3,  # [m]
    "rms_e2_undisturbed": 0.5e-3,  # [m]
    "ground_speed_rms_error": 0.5e-3,  # [m/s]
    "recovery_time": 0.05,  # [s]
}
#: After the end of the last push, this much time is left out of the *_undisturbed metrics [s].
DISTURBANCE_WINDOW_AFTER = 5.0
#: The start-up: its accelerations corrupt the accelerometer pitch, which a small q forgets
#: slowly; pitch_rmse_kf_after_startup leaves out the first STARTUP_S of a run [s].
STARTUP_S = 5.0
#: Tracking-error metrics compared between controllers. The *_undisturbed ones (computed here from
#: trace.csv, only for scenarios with a push) leave out the push and the DISTURBANCE_WINDOW_AFTER
#: seconds after it, so they measure tracking while the speed varies, which the paper's
#: LPV-vs-linear claim is about; the whole-run ones are dominated by the push.
TRACKING_METRICS = ("rms_e1", "rms_e2", "rms_e1_undisturbed", "rms_e2_undisturbed")
UNITS = {
    "rms_e1": "m",
    "rms_e2": "m",
    "rms_e3": "rad",
    "rms_e1_undisturbed": "m",
    "rms_e2_undisturbed": "m",
    "ground_speed_rms_error": "m/s",
    "pitch_rmse": "rad",
    "pitch_rmse_kf": "rad",
    "pitch_rmse_accel": "rad",
    "pitch_rmse_gyro": "rad",
    "pitch_rmse_kf_trace": "rad",
    "pitch_rmse_kf_startup": "rad",
    "pitch_rmse_kf_after_startup": "rad",
    "time_outside_polytope": "s",
    "recovery_time": "s",
}


@dataclasses.dataclass
class Comparison:
    scenario: str
    text: str
    ok: Optional[bool]  # None: not evaluable (missing run or null metric)
    tie: bool = False  # the values differ by less than RESOLUTION


@dataclasses.dataclass
class Claim:
    key: str
    statement: str
    rule: str
    comparisons: list
    primary: bool = True  # False: additional check, not one of docs/design.md section 5's claims

    def tally(self) -> str:
        """e.g. '1 pass, 1 fail, 4 ties counted as fail (of 6)'."""
        ok = [c for c in self.comparisons if c.ok is not None]
        parts = [
            f"{sum(1 for c in ok if c.ok and not c.tie)} pass",
            f"{sum(1 for c in ok if not c.ok and not c.tie)} fail",
        ]
        for passed, word in ((True, "pass"), (False, "fail")):
            n = sum(1 for c in ok if c.tie and c.ok == passed)
            if n:
                parts.append(f"{n} tie{'s' if n > 1 else ''} counted as {word}")
        na = len(self.comparisons) - len(ok)
        if na:
            parts.append(f"{na} n/a")
        return ", ".join(parts) + f" (of {len(self.comparisons)})"

    @property
    def verdict(self) -> str:
        """holds: every evaluable comparison passes; does not hold: none passes; else mixed."""
        evaluable = [c.ok for c in self.comparisons if c.ok is not None]
        if not evaluable:
            return "not evaluated"
        if all(evaluable):
            return "holds"
        if not any(evaluable):
            return "does not hold"
        return "mixed"


def derived_metrics(run: "Run") -> dict:
    """Metrics computed here from trace.csv (see TRACKING_METRICS and DISTURBANCE_WINDOW_AFTER)."""
    tr = run.trace
    spans = _intervals(tr["t"], tr["push_active"])
    out = {"has_disturbance": bool(spans)}
    if spans:
        t = tr["t"]
        quiet = ~((t >= spans[0][0]) & (t < spans[-1][1] + DISTURBANCE_WINDOW_AFTER))
        for e in ("e1", "e2"):
            out[f"rms_{e}_undisturbed"] = float(np.sqrt(np.mean(tr[e][quiet] ** 2)))
    else:
        out["rms_e1_undisturbed"] = out["rms_e2_undisturbed"] = None
    t = tr["t"]
    err = tr["theta_kf"] - tr["theta_true"]
    late = t >= t[0] + STARTUP_S
    out["pitch_rmse_kf_trace"] = float(np.sqrt(np.mean(err**2)))
    out["pitch_rmse_kf_startup"] = float(np.sqrt(np.mean(err[~late] ** 2)))
    out["pitch_rmse_kf_after_startup"] = (
        float(np.sqrt(np.mean(err[late] ** 2))) if late.any() else None
    )
    return out


def _fmt(value, key: str = "") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    unit = UNITS.get(key, "")
    return f"{value:.4g} {unit}".strip()


def _value(metrics: dict, scenario: str, run: str, key: str):
    """A metric value, or None when the run is missing or the value is null/non-finite."""
    m = metrics.get(scenario, {}).get(run)
    if m is None:
        return None
    v = m.get(key)
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        return None
    return float(v)


def _missing_text(metrics, scenario, runs, key) -> str:
    absent = [r for r in runs if r not in metrics.get(scenario, {})]
    if absent:
        return f"{key}: not evaluated, run(s) {', '.join(absent)} missing"
    return f"{key}: not evaluated, value is null in {' or '.join(runs)}"


def _res_text(key: str) -> str:
    res, unit = RESOLUTION.get(key, 0.0), UNITS.get(key, "")
    if unit in ("m", "m/s"):
        return f"{res * 1e3:g} m{unit}"
    return f"{res:g} {unit}"


def _tie(a: float, b: float, key: str) -> bool:
    return abs(a - b) < RESOLUTION.get(key, 0.0)


def _compare(metrics, s, key, run_a, run_b, name_a, name_b, mode: str) -> Optional[Comparison]:
    """One comparison of `key` between two runs of scenario s.

    mode "lower": passes when a < b by at least the resolution (a tie fails);
    mode "similar": passes when |a - b| <= SIMILAR_BAND * b, or when they tie.
    Returns None when the metric does not apply (null in both runs, e.g. no slope / no push)."""
    a, b = _value(metrics, s, run_a, key), _value(metrics, s, run_b, key)
    runs_present = all(r in metrics.get(s, {}) for r in (run_a, run_b))
    if a is None or b is None:
        if runs_present and a is None and b is None and key.endswith("_undisturbed"):
            return None  # scenario without a push: the whole-run metric already covers it
        return Comparison(s, _missing_text(metrics, s, [run_a, run_b], key), None)
    head = f"{key}: {name_a} {_fmt(a, key)} vs {name_b} {_fmt(b, key)}"
    tie = _tie(a, b, key)
    if mode == "lower":
        if tie:
            return Comparison(
                s, f"{head} (tie: differ by less than {_res_text(key)})", False, tie=True
            )
        word = f"{name_a} lower" if a < b else f"{name_a} not lower"
        rel = f", {(a - b) / b:+.0%}" if b > 0 else ""
        return Comparison(s, f"{head} ({word}{rel})", a < b)
    rel = (a - b) / b if b > 0 else (0.0 if a == b else math.inf)
    ok = tie or abs(rel) <= SIMILAR_BAND
    note = f"{name_a} {rel:+.0%} relative" + (f"; tie below {_res_text(key)}" if tie else "")
    return Comparison(s, f"{head} ({note})", ok, tie=tie)


def _keep(comps: list) -> list:
    return [c for c in comps if c is not None]


def claim_lpv_beats_linear(metrics: dict) -> Claim:
    comps = _keep(
        [
            _compare(metrics, s, k, "lpv-comp-kf", "linear-comp-kf", "LPV", "linear", "lower")
            for s in metrics
            for k in TRACKING_METRICS
        ]
    )
    return Claim(
        "lpv_beats_linear",
        "The LPV controller beats the fixed-gain linear controller when the feedforward speed "
        "varies.",
        f"Runs lpv-comp-kf vs linear-comp-kf on every scenario; one comparison per metric "
        f"({', '.join(TRACKING_METRICS)}; the *_undisturbed ones leave out the push and the "
        f"{DISTURBANCE_WINDOW_AFTER:g} s after it); it passes when LPV's value is lower by at "
        f"least the resolution ({RESOLUTION['rms_e1'] * 1e3:g} mm; a smaller difference is a "
        "tie and does not pass).",
        comps,
    )


def claim_lpv_like_nonlinear(metrics: dict) -> Claim:
    comps = _keep(
        [
            _compare(
                metrics, s, k, "lpv-comp-kf", "nonlinear-comp-kf", "LPV", "nonlinear", "similar"
            )
            for s in metrics
            for k in TRACKING_METRICS
        ]
    )
    return Claim(
        "lpv_like_nonlinear",
        "The LPV controller performs about as well as the nonlinear (Klancar) controller.",
        f"Runs lpv-comp-kf vs nonlinear-comp-kf on every scenario; one comparison per metric "
        f"({', '.join(TRACKING_METRICS)}); it passes when |LPV - nonlinear| <= "
        f"{SIMILAR_BAND:.0%} of the nonlinear value or the two tie (differ by less than "
        f"{RESOLUTION['rms_e1'] * 1e3:g} mm); a much *better* LPV fails it too.",
        comps,
    )


def _with_vs_without_compensation(metrics: dict, key: str) -> list:
    """<controller>-comp-kf vs <controller>-nocomp-kf on `key` ('lower' passes), every scenario."""
    comps = []
    for s in metrics:
        for c in CONTROLLERS:
            x = _compare(
                metrics, s, key, f"{c}-comp-kf", f"{c}-nocomp-kf", "with", "without", "lower"
            )
            comps.append(dataclasses.replace(x, text=f"{c}: {x.text}"))
    return comps


def claim_compensation_keeps_ground_speed(metrics: dict) -> Claim:
    k = "ground_speed_rms_error"
    comps = _with_vs_without_compensation(metrics, k)
    return Claim(
        "compensation_keeps_ground_speed",
        "Tilt compensation, eq. (11), keeps the ground speed at the base feedforward speed on "
        "ramps.",
        "For each controller and scenario, runs <controller>-comp-kf ('with') vs "
        "<controller>-nocomp-kf ('without'); it passes when ground_speed_rms_error (RMS of true "
        "horizontal speed - v_r0 while |theta| > 2 deg) is lower with compensation by at least "
        f"{RESOLUTION[k] * 1e3:g} mm/s (a smaller difference is a tie and does not pass).",
        comps,
    )


def claim_compensation_reduces_lag(metrics: dict) -> Claim:
    k = "rms_e1"
    comps = _with_vs_without_compensation(metrics, k)
    return Claim(
        "compensation_reduces_lag",
        "Tilt compensation reduces the along-track error e1 (without it the feedback has to make "
        "up the v_r0 (1 - cos theta) speed deficit on slopes).",
        "For each controller and scenario, <controller>-comp-kf vs <controller>-nocomp-kf; it "
        f"passes when rms_e1 is lower with compensation by at least {RESOLUTION[k] * 1e3:g} mm.",
        comps,
        primary=False,
    )


def claim_fused_pitch_best(metrics: dict) -> Claim:
    comps = []
    for s in metrics:
        kf = _value(metrics, s, BASELINE, "pitch_rmse_kf")
        for other in ("accel", "gyro"):
            key = f"pitch_rmse_{other}"
            o = _value(metrics, s, BASELINE, key)
            if kf is None or o is None:
                comps.append(
                    Comparison(
                        s, _missing_text(metrics, s, [BASELINE], f"pitch_rmse_kf/{key}"), None
                    )
                )
                continue
            comps.append(
                Comparison(
                    s,
                    f"Kalman {_fmt(kf, 'pitch_rmse_kf')} ({math.degrees(kf):.2f} deg) vs "
                    f"{ESTIMATOR_LABEL[other]} {_fmt(o, key)} ({math.degrees(o):.2f} deg) "
                    f"({'Kalman lower' if kf < o else 'Kalman not lower'})",
                    kf < o,
                )
            )
    return Claim(
        "fused_pitch_best",
        "The fused (Kalman) pitch estimate beats accelerometer-only and gyro-only estimates.",
        f"In the baseline run {BASELINE} of each scenario (all three estimators run side by side "
        "on the same motion), pitch_rmse_kf vs pitch_rmse_accel and vs pitch_rmse_gyro; each "
        "comparison passes when the Kalman RMSE is strictly lower.",
        comps,
    )


def claim_inside_polytope(metrics: dict) -> Claim:
    comps = []
    k = "time_outside_polytope"
    for s in metrics:
        for c in CONTROLLERS:
            run = f"{c}-comp-kf"
            v = _value(metrics, s, run, k)
            if v is None:
                comps.append(Comparison(s, _missing_text(metrics, s, [run], k), None))
                continue
            comps.append(Comparison(s, f"{run}: {k} = {_fmt(v, k)}", v == 0.0))
    return Claim(
        "inside_polytope",
        "The compensated feedforward speed stays inside the LPV polytope [p_min, p_max].",
        "Runs <controller>-comp-kf of every scenario; passes when time_outside_polytope is 0.",
        comps,
        primary=False,
    )


def claim_disturbance_rejected(metrics: dict) -> Claim:
    comps = []
    k = "recovery_time"
    for s in metrics:
        for c in CONTROLLERS:
            run = f"{c}-comp-kf"
            if run not in metrics.get(s, {}):
                comps.append(Comparison(s, _missing_text(metrics, s, [run], k), None))
                continue
            if metrics[s][run].get("has_disturbance") is False:
                comps.append(Comparison(s, f"{run}: not evaluated, no push in this scenario", None))
                continue
            v = _value(metrics, s, run, k)
            text = _fmt(v, k) if v is not None else "null (no recovery)"
            comps.append(Comparison(s, f"{run}: {k} = {text}", v is not None))
    return Claim(
        "disturbance_rejected",
        "The pose disturbance is rejected (errors return below 0.02 m / 0.02 rad and stay there).",
        "Runs <controller>-comp-kf of every scenario with a push; passes when recovery_time is "
        "not null.",
        comps,
        primary=False,
    )


def claim_lpv_recovers_faster(metrics: dict) -> Claim:
    comps = []
    for s in metrics:
        for other in ("linear", "nonlinear"):
            run_b = f"{other}-comp-kf"
            if metrics.get(s, {}).get("lpv-comp-kf", {}).get("has_disturbance") is False:
                comps.append(Comparison(s, f"recovery_time: no push in this scenario", None))
                continue
            comps.append(
                _compare(metrics, s, "recovery_time", "lpv-comp-kf", run_b, "LPV", other, "lower")
            )
    return Claim(
        "lpv_recovers_faster",
        "The LPV controller rejects the disturbance faster (paper, section 6: 'the faster "
        "response of the LPV controller'; it also says the nonlinear one may be tuned to be "
        "faster).",
        "Runs lpv-comp-kf vs linear-comp-kf and vs nonlinear-comp-kf; passes when LPV's "
        f"recovery_time is lower by at least {RESOLUTION['recovery_time']:g} s.",
        comps,
        primary=False,
    )


#: Every claim of docs/design.md section 5 (primary) and the additional checks, in report order.
CLAIM_RULES: tuple = (
    claim_lpv_beats_linear,
    claim_lpv_like_nonlinear,
    claim_compensation_keeps_ground_speed,
    claim_fused_pitch_best,
    claim_compensation_reduces_lag,
    claim_inside_polytope,
    claim_disturbance_rejected,
    claim_lpv_recovers_faster,
)


def evaluate_claims(metrics: dict) -> list:
    """metrics: {scenario: {run name: metrics dict}} -> list of Claim (verdicts included)."""
    return [rule(metrics) for rule in CLAIM_RULES]


# --------------------------------------------------------------------------------------------
# Default vs calibrated pitch filter (lpv-comp-kf vs lpv-comp-kfcal)
# --------------------------------------------------------------------------------------------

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
    """The calibration YAML written by lpv_calibrate (README: "Calibrating the pitch filter")."""

    path: Path
    q: float
    r: float  # [rad^2]
    initial_bias: float  # [rad/s], paper sign
    standard_errors: dict  # q, r, initial_bias, log_q, log_r (may be empty)
    fit: dict  # log_likelihood, nis_mean, nis_bounds_95, nis_consistent, samples, ...


def load_calibration(path: Path) -> Calibration:
    """Reads the YAML; errors name the file and the key."""
    try:
        import yaml  # pyyaml, in tools/requirements.txt
    except ImportError as exc:
        raise ReportError(f"{path}: reading it needs pyyaml (tools/requirements.txt)") from exc
    if not path.is_file():
        raise ReportError(f"calibration file {path} does not exist")
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f)
    except yaml.YAMLError as exc:
        raise ReportError(f"{path}: invalid YAML: {exc}") from exc
    if not isinstance(doc, dict) or not isinstance(doc.get("kalman"), dict):
        raise ReportError(f"{path}: kalman: missing (expected a map with q, r, initial_bias)")
    values = {}
    for key in ("q", "r", "initial_bias"):
        v = _num(doc["kalman"].get(key))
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


def _num(v) -> Optional[float]:
    """A finite number, or None. Strings are parsed too: PyYAML (YAML 1.1) reads 3e-08, which
    yaml-cpp and lpv_sim take as a number, as a string."""
    if isinstance(v, str):
        try:
            v = float(v)
        except ValueError:
            return None
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return float(v) if math.isfinite(v) else None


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
            d, c = _num(default.get(key)), _num(calibrated.get(key))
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
        parts.append(f"{'all ' if not parts else ''}{n_ties} {'other ' if parts else ''}"
                     f"metric{'s' if n_ties > 1 else ''} tie")  # fmt: skip
    return "; ".join(parts)


def _explain(groups: dict) -> str:
    """A plain reason for a mixed pitch result, when the rows show the start-up pattern."""
    by = {r.key: r for r in groups["pitch"]}
    whole, late, early = (by.get(k) for k in ("pitch_rmse_kf_trace", "pitch_rmse_kf_after_startup",
                                             "pitch_rmse_kf_startup"))  # fmt: skip
    if late and late.outcome == "better" and early and early.outcome == "worse":
        return (
            f" The calibrated filter is better once the start-up is over, but its small q "
            f"forgets the start-up transient (t < {STARTUP_S:g} s) more slowly"
            + (", and that decides the whole-run RMSE." if whole and whole.outcome == "worse"
               else ".")  # fmt: skip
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
        "recording" + (f" ({', '.join(source)})" if source else "")
        + ", not to the paper scenarios themselves."
    )  # fmt: skip
    if cal is not None:
        out += ["", f"Calibration file: `{cal.path}`.", ""]
        # The defaults as lpv_sim used them in the baseline runs.
        d_q = [_num(p[0].metrics.get("kalman_q")) for p in pairs.values() if p[0] is not None]
        d_r = [_num(p[0].metrics.get("kalman_r")) for p in pairs.values() if p[0] is not None]
        d_q = sorted({v for v in d_q if v is not None})
        d_r = sorted({v for v in d_r if v is not None})
        fmt_set = lambda vs: " / ".join(f"{v:.3g}" for v in vs) if vs else "n/a"  # noqa: E731
        se = cal.standard_errors
        fit = cal.fit
        bounds = fit.get("nis_bounds_95")
        bounds = [_num(b) for b in bounds] if isinstance(bounds, list) else []
        nis = _num(fit.get("nis_mean"))
        nis_text = "n/a" if nis is None else f"{nis:.4f}"
        if len(bounds) == 2 and None not in bounds:
            nis_text += f" (chi-square 95 % bounds [{bounds[0]:.4f}, {bounds[1]:.4f}]"
            nis_text += {True: ", consistent)", False: ", NOT consistent)"}.get(
                fit.get("nis_consistent"), ")"
            )
        rows = [
            [
                "R = Var(eta_a) [rad^2]",
                f"{fmt_set(d_r)} (lpv_sim: (accel_noise_std / g)^2)",
                _pm(cal.r, _num(se.get("r"))),
            ],
            ["q, eq. (25)", f"{fmt_set(d_q)} (the paper's)", _pm(cal.q, _num(se.get("q")))],
            [
                "initial gyro bias [rad/s, paper sign]",
                "0 (the filter's default)",
                _pm(cal.initial_bias, _num(se.get("initial_bias")), "{:.4g}"),
            ],
            ["mean NIS of the fit", "–", nis_text],
            [
                "log-likelihood [nats]",
                "–",
                "n/a" if _num(fit.get("log_likelihood")) is None
                else f"{_num(fit['log_likelihood']):.1f}",
            ],  # fmt: skip
            [
                "samples / converged / identified",
                "–",
                f"{fit.get('samples', 'n/a')} / {fit.get('converged', 'n/a')} / "
                f"{fit.get('identified', 'n/a')}",
            ],
        ]
        out.append(_md_table(["parameter", "default", "calibrated (± 1 standard error)"], rows))
        if d_q and d_r:
            out += [
                "",
                f"The calibrated R is {cal.r / d_r[0]:.2f}x the default; the calibrated q is "
                f"{d_q[0] / cal.q:.3g}x smaller than the paper's {d_q[0]:g}: the calibrated "
                "filter trusts its gyro model far more and averages the accelerometer over a "
                "much longer window.",
            ]
        warnings = info.get("warnings") or []
        for w in warnings:
            out.append(f"\n* lpv_calibrate said: {w}")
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
        if cal is not None:
            used = (_num(c_run.metrics.get("kalman_q")), _num(c_run.metrics.get("kalman_r")))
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
        rows = []
        for group, grows in groups.items():
            for r in grows:
                unit = UNITS.get(r.key, "")
                rows.append(
                    [
                        f"{r.label} [{unit}]" + ("" if r.counted else " (not counted)"),
                        _cell(r.default, "{:.4g}"),
                        _cell(r.calibrated, "{:.4g}"),
                        _change(r),
                        {"better": "calibrated", "worse": "default", "tie": "tie"}.get(
                            r.outcome, "n/a"
                        ),
                    ]
                )
        out.append(
            _md_table(
                ["metric", f"default ({BASELINE})", f"calibrated ({CALIBRATED_RUN})",
                 "change", "better"],
                rows,
            )  # fmt: skip
        )
        pv, tv = (calibration_verdict(groups[g]) for g in ("pitch", "tracking"))
        line = (
            f"* **{scenario}**: pitch: **{VERDICT_WORDS[pv]}** ({_sentence(groups['pitch'])})."
            + _explain(groups)
            + f" Tracking: **{VERDICT_WORDS[tv]}** ({_sentence(groups['tracking'], ties=False)})."
        )
        summary.append(line)
        out += ["", f"Pitch: **{VERDICT_WORDS[pv]}**; tracking: **{VERDICT_WORDS[tv]}**."]
        for kind, name in figures.get(scenario, []):
            if kind == "calibration":
                title = _title(scenario, kind)
                out += ["", f"![{title}]({name})", "", f"*{title}.*"]
    out += ["", "### Which is better", ""] + summary
    return out


# --------------------------------------------------------------------------------------------
# Robustness: fault scenarios and the Monte Carlo campaign (reproduce.py's robustness stage)
# --------------------------------------------------------------------------------------------

REPO = Path(__file__).resolve().parent.parent
#: Window at the end of a fault run over which max(|e1|, |e2|) says whether it recovered [s].
END_WINDOW_S = 2.0
#: Figure of the campaign (lpv_campaign's summary.png), copied next to report.md.
CAMPAIGN_FIGURE = "robustness_campaign.png"
#: The same distributions relative to each controller's median (drawn here: on lpv_campaign's
#: absolute scale a spread of a fraction of a percent is invisible).
CAMPAIGN_SPREAD_FIGURE = "robustness_campaign_spread.png"
#: trace.csv columns that are outputs of the controller and the estimators (docs/outputs.md):
#: the commands and the wheel targets sent to the motors, and every pitch and bias estimate.
# fmt: off
OUTPUT_COLUMNS = ("v_cmd", "omega_cmd", "wheel_left", "wheel_right", "theta_hat", "bias_hat",
                  "theta_kf", "theta_accel", "theta_gyro")
# fmt: on
#: The loaders with a malformed-file corpus and a fuzzer (tools/reproduce.py LOADERS).
LOADERS = ("gain", "robot", "scenario", "calibration")
#: The bad-input tests, and what they are.
BAD_INPUT_TESTS = (
    ("tests/io/test_malformed_corpus.cpp", "every loader against the malformed-file corpus "
     "(ctest label unit)"),
    ("tests/fuzz", "libFuzzer harnesses of the loaders"),
    ("scripts/fuzz.sh", "builds the harnesses with clang and runs each for a bounded time"),
    ("tests/unit/test_robustness.cpp", "controller and estimator steps fed random, NaN, inf, "
     "huge and zero-dt inputs"),
)  # fmt: skip


@dataclasses.dataclass
class OutputScan:
    rows: int
    nonfinite_trace: dict  # column -> number of non-finite or non-numeric cells
    nonfinite_metrics: list  # metrics.json keys holding a non-finite number
    columns: tuple = ()  # trace.csv's header

    @property
    def output_columns(self) -> list:
        """The OUTPUT_COLUMNS in this trace."""
        return [c for c in OUTPUT_COLUMNS if c in self.columns]

    @property
    def output_cells(self) -> int:
        return self.rows * len(self.output_columns)

    @property
    def nonfinite_outputs(self) -> int:
        """Non-finite cells in the command and estimate columns."""
        return sum(self.nonfinite_trace.get(c, 0) for c in self.output_columns)


def scan_trace(path: Path) -> tuple:
    """(columns {name: np.array, NaN where unparsable}, rows, {column: bad cells}) of a trace.csv;
    every column is numeric (docs/outputs.md), so a cell that is not a finite number is bad."""
    import csv

    if not path.is_file():
        raise MissingRunFile(f"missing file {path}")
    with open(path, encoding="utf-8", newline="") as f:
        reader = csv.reader(f)
        header = [c.strip() for c in next(reader, [])]
        if not header or not all(header):
            raise ReportError(f"{path}: no header row")
        values = [[] for _ in header]
        bad = dict.fromkeys(header, 0)
        for row in reader:
            if not row:
                continue
            for i, name in enumerate(header):
                try:
                    v = float(row[i])
                except (IndexError, ValueError):
                    v = math.nan
                if not math.isfinite(v):
                    bad[name] += 1
                values[i].append(v)
    cols = {name: np.asarray(v, dtype=float) for name, v in zip(header, values)}
    return cols, len(values[0]), {k: n for k, n in bad.items() if n}


def _nonfinite_keys(doc, prefix: str = "") -> list:
    if isinstance(doc, dict):
        return [k for key, v in doc.items() for k in _nonfinite_keys(v, f"{prefix}{key}.")]
    if isinstance(doc, list):
        return [k for i, v in enumerate(doc) for k in _nonfinite_keys(v, f"{prefix}{i}.")]
    if isinstance(doc, float) and not math.isfinite(doc):
        return [prefix.rstrip(".")]
    return []


def scan_run_outputs(run_dir: Path) -> OutputScan:
    """Non-finite values in a run's trace.csv (every column) and metrics.json (every number;
    Python's json reads NaN and Infinity; a file that is not JSON at all counts as one)."""
    cols, rows, bad = scan_trace(run_dir / "trace.csv")
    path = run_dir / "metrics.json"
    if not path.is_file():
        raise MissingRunFile(f"missing file {path}")
    try:
        with open(path, encoding="utf-8") as f:
            keys = _nonfinite_keys(json.load(f))
    except json.JSONDecodeError:
        keys = ["(not valid JSON)"]
    return OutputScan(rows, bad, keys, tuple(cols))


def fault_expectation(path: Path) -> tuple:
    """(fault, expectation) quoted from the comment block at the top of a fault scenario: the
    text after 'Fault:' up to 'Expectation', and from 'Expectation' to the end of the block."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError:
        return None, None
    block = []
    for ln in lines:
        if not ln.startswith("#"):
            break
        block.append(ln.lstrip("#").strip())
    text = " ".join(b for b in block if b)
    fault, expect = text, None
    i = text.find("Expectation")
    if i >= 0:
        fault, expect = text[:i].strip(), text[i:]
        colon = expect.find(":")
        if 0 <= colon < 60:  # 'Expectation:' or 'Expectation (tests/sim/test_faults.cpp):'
            expect = expect[colon + 1 :].strip()
    if fault.startswith("Fault:"):
        fault = fault[len("Fault:") :].strip()
    return fault or None, expect


@dataclasses.dataclass
class FaultRun:
    scenario: str
    controller: str
    scenario_file: Optional[Path]
    finished: bool
    error: Optional[str]  # why it did not finish
    scan: Optional[OutputScan]
    metrics: dict
    derived: dict  # max_abs_e1, end_error, has_push

    @property
    def nonfinite(self) -> bool:
        return self.scan is not None and bool(self.scan.nonfinite_trace or
                                               self.scan.nonfinite_metrics)  # fmt: skip

    @property
    def survived(self) -> bool:
        return self.finished and self.scan is not None and not self.nonfinite


@dataclasses.dataclass
class Robustness:
    path: Path
    manifest: dict
    faults: list  # FaultRun
    campaign: Optional[dict]  # lpv_campaign's summary.json
    campaign_error: Optional[str]
    # The latest scripts/fuzz.sh summary.json, quoted (this job does not fuzz): its path as
    # reproduce.py's manifest gives it (None: no entry), the summary (None: no usable file),
    # why it is unusable, and when it was written.
    fuzz_file: Optional[Path] = None
    fuzz: Optional[dict] = None
    fuzz_error: Optional[str] = None
    fuzz_made: Optional[str] = None

    @property
    def malformed_info(self) -> Optional[dict]:
        """reproduce.py's record of the malformed-corpus test (None: not in the manifest)."""
        return self.manifest.get("malformed")

    def malformed_state(self) -> str:
        """'not run', 'skipped', 'ok' or 'failed'."""
        m = self.malformed_info
        if m is None:
            return "not run"
        if m.get("skipped"):
            return "skipped"
        return "ok" if m.get("ok") and not m.get("error") else "failed"

    def fuzz_state(self) -> str:
        """Of the quoted fuzz summary: 'not run' (none), 'unreadable', 'ok' or 'failed' (a crash,
        a harness that failed)."""
        if self.fuzz is None:
            return "unreadable" if self.fuzz_error else "not run"
        loaders = self.fuzz.get("loaders") or []
        bad = self.fuzz.get("status") != "ok" or not loaders or any(
            e.get("status") != "ok" or int(e.get("crashes") or 0) for e in loaders)  # fmt: skip
        return "failed" if bad else "ok"

    def totals(self) -> dict:
        f = self.faults
        camp = (self.campaign or {}).get("controllers") or {}
        camp_runs = sum(int(e.get("runs", 0)) for e in camp.values())
        camp_failed = sum(int(e.get("failed", 0)) for e in camp.values())
        camp_nonfinite = sum(1 for e in camp.values() for x in e.get("failures") or []
                             if "non-finite" in str(x.get("error")))  # fmt: skip
        scans = [r.scan for r in f if r.finished and r.scan is not None]
        fuzz_crashes = None  # of the quoted summary: not counted among this job's crashes
        if self.fuzz is not None:
            fuzz_crashes = sum(int(e.get("crashes") or 0) for e in self.fuzz.get("loaders") or [])
        m = self.malformed_info or {}
        return {
            "runs": len(f),
            "survived": sum(r.survived for r in f),
            "crashes": sum(not r.finished for r in f),
            "nonfinite": sum(r.nonfinite for r in f),
            "traces": len(scans),
            "output_cells": sum(sc.output_cells for sc in scans),
            "nonfinite_outputs": sum(sc.nonfinite_outputs for sc in scans),
            "campaign_runs": camp_runs,
            "campaign_ok": camp_runs - camp_failed,
            "campaign_failed": camp_failed,
            "campaign_nonfinite": camp_nonfinite,
            "fuzz_crashes": fuzz_crashes,  # None: no fuzz summary quoted
            "malformed_crashed": bool(m.get("crashed")) if m and not m.get("skipped") else None,
        }

    @property
    def ok(self) -> bool:
        """This job's verdict: the quoted fuzz summary is not part of it."""
        t = self.totals()
        return (t["runs"] > 0 and t["survived"] == t["runs"] and self.campaign_error is None
                and self.campaign is not None and t["campaign_failed"] == 0
                and self.malformed_state() != "failed")  # fmt: skip


def _load_fault_run(entry: dict, root: Path) -> FaultRun:
    scenario, controller = entry["scenario"], entry["controller"]
    run_dir = Path(entry.get("run_dir") or root / "faults" / scenario / controller)
    sc_file = entry.get("scenario_file")
    sc_file = Path(sc_file) if sc_file else REPO / "config/scenarios/faults" / f"{scenario}.yaml"
    finished = bool(entry.get("finished", True))
    error = entry.get("error") if not finished else None
    scan, metrics, derived = None, {}, {}
    if finished:
        try:
            scan = scan_run_outputs(run_dir)
            cols, _, _ = scan_trace(run_dir / "trace.csv")
            with open(run_dir / "metrics.json", encoding="utf-8") as f:
                metrics = json.load(f)
            if not isinstance(metrics, dict):
                metrics = {}
        except MissingRunFile as exc:
            finished, error = False, f"{exc} (lpv_sim did not write it)"
        except (ReportError, ValueError) as exc:
            scan = OutputScan(0, {}, [f"(unreadable: {exc})"])
        else:
            t, v = cols.get("t"), cols.get("v_r0")
            e1, e2 = cols.get("e1"), cols.get("e2")
            if t is not None and t.size and e1 is not None and e2 is not None:
                # Over the reference only: once v_r0 drops to 0 the robot stops with an overshoot.
                moving = np.flatnonzero(v > 0) if v is not None else np.arange(t.size)
                last = int(moving[-1]) if moving.size else t.size - 1
                on = np.arange(t.size) <= last
                end = on & (t >= t[last] - END_WINDOW_S)
                i = int(np.nanargmax(np.abs(e1[on])))
                derived["max_abs_e1"], derived["max_abs_e1_t"] = float(abs(e1[i])), float(t[i])
                derived["end_error"] = float(np.nanmax(np.maximum(np.abs(e1[end]),
                                                                  np.abs(e2[end]))))  # fmt: skip
                if last + 1 < t.size:
                    derived["stop_overshoot_e1"] = float(np.nanmax(np.abs(e1[last + 1 :])))
                push = cols.get("push_active")
                derived["has_push"] = bool(push is not None and np.nansum(push) > 0)
    return FaultRun(scenario, controller, sc_file, finished, error, scan, metrics, derived)


def load_robustness(path: Path) -> Robustness:
    """OUT/robustness as reproduce.py writes it (manifest.json, faults/<scenario>/<controller>/,
    campaign/summary.json); without a manifest, the run directories found are used."""
    if not path.is_dir():
        raise ReportError(f"robustness directory {path} does not exist")
    manifest = {}
    mpath = path / "manifest.json"
    if mpath.is_file():
        try:
            with open(mpath, encoding="utf-8") as f:
                manifest = json.load(f)
        except json.JSONDecodeError as exc:
            raise ReportError(f"{mpath}: invalid JSON: {exc}") from exc
    entries = manifest.get("faults")
    if entries is None:
        entries = [{"scenario": s.name, "controller": c.name}
                   for s in sorted((path / "faults").glob("*")) if s.is_dir()
                   for c in sorted(s.iterdir()) if c.is_dir()]  # fmt: skip
    order = {c: i for i, c in enumerate(CONTROLLERS)}
    entries = sorted(entries, key=lambda e: (e["scenario"], order.get(e["controller"], 9)))
    faults = [_load_fault_run(e, path) for e in entries]
    camp_info = manifest.get("campaign") or {}
    campaign, camp_error = None, None
    summary = Path(camp_info.get("out") or path / "campaign") / "summary.json"
    if summary.is_file():
        try:
            with open(summary, encoding="utf-8") as f:
                campaign = json.load(f)
        except json.JSONDecodeError as exc:
            camp_error = f"{summary}: invalid JSON: {exc}"
    if camp_info and not camp_info.get("ok", True):
        camp_error = camp_info.get("error") or "lpv_campaign failed"
    elif campaign is None and camp_error is None:
        camp_error = f"no campaign summary ({summary} does not exist)"
    info = manifest.get("fuzz")
    fuzz_file = None
    if isinstance(info, dict) and info.get("summary_file"):
        fuzz_file = Path(info["summary_file"])
    fuzz, fuzz_error, fuzz_made = load_fuzz_summary(fuzz_file)
    return Robustness(path, manifest, faults, campaign, camp_error, fuzz_file, fuzz, fuzz_error,
                      fuzz_made)


def load_fuzz_summary(path: Optional[Path]) -> tuple:
    """(summary, error, written) of a scripts/fuzz.sh summary.json: (None, None, None) when
    there is none; `written` is its "finished_utc" (fuzz.sh's timestamp), else the file's
    modification time, as text."""
    if path is None or not path.is_file():
        return None, None, None
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
        if not isinstance(doc, dict) or not isinstance(doc.get("loaders"), list):
            raise ValueError("no 'loaders' list")
        mtime = path.stat().st_mtime
    except (OSError, ValueError) as exc:
        return None, f"{type(exc).__name__}: {exc}", None
    stamp = doc.get("finished_utc")
    if isinstance(stamp, str) and stamp:
        made = f"finished {stamp}"
    else:
        when = datetime.datetime.fromtimestamp(mtime, datetime.timezone.utc)
        made = f"file modified {when.strftime('%Y-%m-%dT%H:%M:%SZ')}"
    if doc.get("commit"):
        made += f", commit {doc['commit']}"
    return doc, None, made


def _esc(text: str) -> str:
    return text.replace("|", "\\|")


def _fault_cells(r: FaultRun) -> list:
    """finished, non-finite, max |e1|, max |e2|, max Kalman pitch err, re-convergence, push
    recovery, end error."""
    if not r.finished:
        return [f"**no**: {_esc(str(r.error))}"] + ["–"] * 7
    bad = []
    if r.scan is not None:
        bad = [f"{c} ({n})" for c, n in r.scan.nonfinite_trace.items()]
        bad += [f"metrics.json {k}" for k in r.scan.nonfinite_metrics]
    m, d = r.metrics, r.derived
    pitch = _num(m.get("max_abs_pitch_error_kf"))
    imu_faults = m.get("imu_faults") or 0
    reconv = _num(m.get("pitch_reconvergence_time"))
    recovery = _num(m.get("recovery_time"))
    return [
        "yes",
        "**" + ", ".join(bad) + "**" if bad else "0",
        _cell(d.get("max_abs_e1"), "{:.3g}")
        + (f" (t = {d['max_abs_e1_t']:.1f} s)" if d.get("max_abs_e1") is not None else ""),
        _cell(_num(m.get("max_abs_e2")), "{:.3g}"),
        "–" if pitch is None else f"{pitch * DEG:.1f}",
        ("never" if reconv is None else f"{reconv:.2f}") if imu_faults else "–",
        ("**not recovered**" if recovery is None else f"{recovery:.2f}")
        if d.get("has_push") else "–",
        _cell(d.get("end_error"), "{:.3g}"),
    ]  # fmt: skip


def _bad_input_sentence(rob: Optional[Robustness] = None) -> str:
    found = [(p, what) for p, what in BAD_INPUT_TESTS if (REPO / p).exists()]
    if not found:
        return ("Malformed inputs and fuzzing: no corpus test or fuzz harness was found in this "
                "checkout.")  # fmt: skip
    parts = [f"`{p}` ({what})" for p, what in found]
    if rob is not None and rob.malformed_state() in ("ok", "failed"):
        return ("This job ran the malformed-file corpus test (table \"Faults, bad input and "
                "fuzzing\" above), not the fuzzers; the whole test suite (`scripts/test.sh`) "
                "runs all of: " + "; ".join(parts) + ".")  # fmt: skip
    return ("Malformed inputs and fuzzing are covered by the test suite (`scripts/test.sh`), "
            "not run by this job: " + "; ".join(parts) + ".")  # fmt: skip


def _n(value) -> str:
    """An integer with thousands separators, '?' when unknown."""
    return "?" if value is None else f"{int(value):,}"


def _malformed_row(rob: Robustness) -> list:
    """[check, measured, verdict] of the malformed-file corpus."""
    name = "malformed files tried / rejected with a named ConfigError"
    state, m = rob.malformed_state(), rob.malformed_info or {}
    if state == "not run":
        return [name, "not run (reproduce.py recorded no malformed-corpus test)", "not run"]
    if state == "skipped":
        return [name, f"skipped: {_esc(str(m['skipped']))}", "skipped"]
    loaders = m.get("loaders") or {}
    cells, total, rejected = [], 0, 0
    for lo, e in loaders.items():
        total += int(e.get("malformed") or 0)
        if e.get("expected_outcomes"):
            rejected += int(e.get("malformed") or 0)
            cells.append(f"{lo} {e['malformed']} / {e['malformed']}")
        else:
            why = "; ".join(e.get("failures") or [])[:200] or "its test did not pass"
            cells.append(f"{lo} {e.get('malformed', '?')} / **?** (**failed**: {_esc(why)})")
    text = ", ".join(cells) if cells else "no loader"
    text += f": {rejected} / {total}"
    valid = sum(int(e.get("valid") or 0) for e in loaders.values())
    if valid:
        text += f" (plus {valid} valid file(s) that loaded as required)"
    cross = [e for e in loaders.values() if e.get("cross_fed") is not None]
    if cross:
        n_cross = sum(int(e["cross_fed"]) for e in cross)
        ok_cross = all(e.get("cross_fed_rejected") for e in cross)
        text += (f"; every file also fed to the other loaders: {n_cross} loads, "
                 + ("all ConfigErrors" if ok_cross else "**not all ConfigErrors**"))  # fmt: skip
    binary = Path(m.get("binary") or "?").name
    text += f". `{binary} --gtest_filter={m.get('filter', '?')}`, {m.get('wall_time_s', 0):.1f} s"
    if state == "failed" and m.get("error"):
        text += f"; **{_esc(str(m['error']))}**"
    return [name, text, "pass" if state == "ok" else "**FAIL**"]


#: Check column of the fuzzing rows: quoted, not run by this job.
FUZZ_ROW = "fuzzing (scripts/test.sh; not run by this job)"


def _fuzz_rows(rob: Robustness) -> list:
    """[check, measured, verdict]: the latest scripts/fuzz.sh summary, quoted with its file and
    time, then one row per loader; one row when there is none."""
    state = rob.fuzz_state()
    where = f"`{rob.fuzz_file}`" if rob.fuzz_file else "(no path in reproduce.py's manifest)"
    if state == "not run":
        return [[FUZZ_ROW, "not run: fuzzing is part of the test suite (`scripts/test.sh` runs "
                 f"`scripts/fuzz.sh`), and there is no fuzz summary {where}", "not run"]]
    if state == "unreadable":
        return [[FUZZ_ROW, f"the latest fuzz summary {where} is unreadable: "
                 f"{_esc(str(rob.fuzz_error))}", "not run"]]  # fmt: skip
    doc = rob.fuzz
    loaders = doc.get("loaders") or []
    total = sum(int(e.get("executions") or 0) for e in loaders)
    rows = [[
        FUZZ_ROW,
        f"quoted from the latest fuzz summary {where} ({rob.fuzz_made}): {_n(total)} "
        f"executions, {doc.get('seconds_per_harness', '?')} s per harness, seed "
        f"{doc.get('seed', '?')}, -fsanitize={doc.get('sanitizers', '?')}; status "
        f"{_esc(str(doc.get('status', '?')))}",
        "pass" if state == "ok" else "**FAIL**",
    ]]  # fmt: skip
    for e in loaders:
        ok = e.get("status") == "ok" and not int(e.get("crashes") or 0)
        secs = e.get("seconds")
        took = (f"{secs:g} s" if isinstance(secs, (int, float)) else
                f"{e.get('wall_time_s', 0):.1f} s wall")  # fmt: skip
        rate = e.get("exec_per_s")
        text = (f"{took}, {_n(e.get('executions'))} executions"
                + (f" ({_n(rate)}/s)" if rate is not None else "")
                + f"; corpus {e.get('seed_corpus_files', '?')} seed files, "
                f"{e.get('new_corpus_files', '?')} new")  # fmt: skip
        if not ok:
            arts = ", ".join(f"`{a}`" for a in e.get("artifacts") or []) or "none"
            text += f"; **{e.get('status')}** (exit status {e.get('exit_code')}; inputs: {arts})"
        rows.append([f"fuzzing `{e.get('loader')}` loader (quoted)", text,
                     "pass" if ok else "**FAIL**"])  # fmt: skip
    return rows


def bad_input_table(rob: Robustness) -> list:
    """The table "Faults, bad input and fuzzing" (lines of markdown), from measured figures
    only: what did not run says so."""
    t = rob.totals()
    n_scen = len({r.scenario for r in rob.faults})
    rows = [[
        "fault scenarios survived",
        f"{t['survived']} of {t['runs']} runs ({n_scen} scenarios x the controllers)",
        "pass" if t["runs"] and t["survived"] == t["runs"] else "**FAIL**",
    ]]  # fmt: skip
    rows.append(_malformed_row(rob))
    rows += _fuzz_rows(rob)
    camp_crashes = t["campaign_failed"] - t["campaign_nonfinite"]
    parts = [f"fault runs {t['crashes']}", f"campaign runs {camp_crashes}"]
    crashes = t["crashes"] + camp_crashes
    if t["malformed_crashed"] is None:
        skipped = rob.malformed_state() == "skipped"
        parts.append(f"malformed corpus {'skipped' if skipped else 'not run'}")
    else:
        parts.append(f"malformed-corpus test {int(t['malformed_crashed'])}")
        crashes += int(t["malformed_crashed"])
    parts.append("fuzzing not run by this job" + (
        "" if t["fuzz_crashes"] is None else
        f" (the quoted summary: {t['fuzz_crashes']} crashing inputs)"))  # fmt: skip
    rows.append(["crashes (must be 0)", f"{crashes} ({', '.join(parts)})",
                 "pass" if crashes == 0 else "**FAIL**"])  # fmt: skip
    nan_ok = t["nonfinite_outputs"] == 0 and t["nonfinite"] == 0 and t["campaign_nonfinite"] == 0
    rows.append([
        "NaN outputs (must be 0)",
        f"{t['nonfinite_outputs']} non-finite values in the commands and estimates ("
        + ", ".join(OUTPUT_COLUMNS) + f") of {t['traces']} fault-run trace.csv files "
        f"({_n(t['output_cells'])} cells); fault runs with a non-finite value in any column or "
        f"in metrics.json: {t['nonfinite']}; campaign runs with non-finite metrics: "
        f"{t['campaign_nonfinite']}",
        "pass" if nan_ok else "**FAIL**",
    ])  # fmt: skip
    return ["### Faults, bad input and fuzzing", "",
            _md_table(["check", "measured", "verdict"], rows)]  # fmt: skip


def campaign_spread(campaign: dict) -> dict:
    """{metric: {controller: values relative to their median - 1 [%]}} for lpv_campaign's
    plotted metrics with a positive median."""
    import lpv_campaign as lc

    out = {}
    for key in lc.PLOTTED:
        for ctrl, e in (campaign.get("controllers") or {}).items():
            m = (e.get("metrics") or {}).get(key) or {}
            vals, med = m.get("values") or [], m.get("median")
            if vals and med:
                out.setdefault(key, {})[ctrl] = [100.0 * (v / med - 1.0) for v in vals]
    return out


def fig_campaign_spread(campaign: dict) -> Optional[plt.Figure]:
    import lpv_campaign as lc

    spread = campaign_spread(campaign)
    if not spread:
        return None
    meta = campaign.get("meta") or {}
    fig, axes = plt.subplots(2, 3, figsize=(12, 7))
    for ax, key in zip(axes.flat, lc.PLOTTED):
        label = lc.METRICS[key][0].replace("\\", "")
        data = spread.get(key)
        if data:
            ax.boxplot(list(data.values()), whis=(5, 95))
            ax.set_xticks(range(1, len(data) + 1), list(data))
            ax.axhline(0.0, color="0.5", lw=0.8)
            lim = max(max(abs(v) for v in d) for d in data.values())
            ax.set_ylim(-1.15 * lim - 1e-6, 1.15 * lim + 1e-6)  # symmetric, nothing clipped
        else:
            ax.text(0.5, 0.5, "null in every run", ha="center", va="center",
                    transform=ax.transAxes)  # fmt: skip
        ax.set_title(label, fontsize=10)
        ax.set_ylabel("value / median - 1 [%]")
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"Campaign on {meta.get('scenario', '?')}, seeds {meta.get('seeds', '?')}: "
                 "spread over the seeds relative to each controller's median\n(box: quartiles, "
                 "whiskers: 5th-95th percentile, circles: beyond)", fontsize=10)  # fmt: skip
    fig.tight_layout()
    return fig


def robustness_section(rob: Optional[Robustness], error: Optional[str], figure: Optional[str],
                       spread_figure: Optional[str] = None) -> list:
    """The report section "Robustness" (lines of markdown)."""
    import lpv_campaign as lc  # same directory; its metric labels and number format

    out = ["", "## Robustness", ""]
    if rob is None:
        out.append(f"Not run ({error})." if error else
                   "Not run (`reproduce.py --no-robustness`).")  # fmt: skip
        out += ["", _bad_input_sentence()]
        return out
    m = rob.manifest
    if m.get("wall_time_s") is not None:
        extra = "".join(f", {label} {m[k]:.1f} s" for k, label in (
            ("malformed_wall_time_s", "malformed-file corpus"),) if m.get(k) is not None)  # fmt: skip
        out.append(
            f"Wall time of the robustness stage: {m['wall_time_s']:.1f} s (fault scenarios "
            f"{m.get('faults_wall_time_s', math.nan):.1f} s, campaign "
            f"{m.get('campaign_wall_time_s', math.nan):.1f} s{extra}; {m.get('jobs', '?')} in "
            "parallel), apart from the paper simulations above."
        )
        out.append("")
    out += bad_input_table(rob) + [""]
    t = rob.totals()
    verdict = "PASS" if rob.ok else "FAIL"
    out.append(
        f"**Totals ({verdict})**: fault runs survived {t['survived']}/{t['runs']}, crashes "
        f"{t['crashes']}, NaN outputs {t['nonfinite']}; campaign runs ok "
        f"{t['campaign_ok']}/{t['campaign_runs']} (failed {t['campaign_failed']}, of which "
        f"non-finite metrics {t['campaign_nonfinite']})"
        + (f"; **campaign error**: {rob.campaign_error}" if rob.campaign_error else "") + "."
    )
    out += [
        "",
        "A run *survived* when lpv_sim finished (exit status 0, `trace.csv` and `metrics.json` "
        "written) and no value in any column of `trace.csv` or in `metrics.json` is NaN or "
        "infinite; a *crash* is a run that did not finish (non-zero exit, signal, timeout or "
        "missing output); a *NaN output* is a finished run with a non-finite value.",
        "",
        "### Fault scenarios",
        "",
        f"Each `config/scenarios/faults/*.yaml` with each controller (seed "
        f"{m.get('fault_seed', 1)}, Kalman pitch, tilt compensation). The expectation is "
        "quoted from the scenario file's comment; `tests/sim/test_faults.cpp` checks it (against "
        "the same run without the fault where it says so). Here: the run's own metrics. "
        "max \\|e1\\| and 'end error' = max(\\|e1\\|, \\|e2\\|) over the last "
        f"{END_WINDOW_S:g} s are taken while the reference runs (v_r0 > 0); 'pitch "
        "re-convergence' (IMU faults) and 'push recovery' (pushes) as in docs/outputs.md; "
        "'non-finite' lists the columns with NaN/inf cells (count). The max Kalman pitch error "
        "is over the whole run: with the paper's q = 0.01 it is dominated by the ramp creases "
        "(about 0.3 rad = 17 deg without any fault), not by the fault itself.",
        "",
    ]
    stops = [r.derived["stop_overshoot_e1"] for r in rob.faults if "stop_overshoot_e1" in r.derived]
    if stops:
        out += [
            f"(After the reference ends, {len(stops)} run(s) go on with v_r0 = 0; the robot "
            f"stops with \\|e1\\| up to {max(stops):.3g} m, not counted in the table.)",
            "",
        ]
    header = ["scenario", "expectation (quoted from the YAML)", "controller", "finished",
              "non-finite values", "max \\|e1\\| [m] (when)", "max \\|e2\\| [m]",
              "max Kalman pitch error [deg]", "pitch re-convergence [s]", "push recovery [s]",
              "end error [m]"]  # fmt: skip
    rows, last = [], None
    for r in rob.faults:
        first = r.scenario != last
        last = r.scenario
        expect = ""
        if first:
            _, e = fault_expectation(r.scenario_file) if r.scenario_file else (None, None)
            expect = _esc(e) if e else "(no expectation stated in the file)"
        rows.append([f"`{r.scenario}`" if first else "", expect, r.controller]
                    + _fault_cells(r))  # fmt: skip
    out.append(_md_table(header, rows) if rows else "No fault run found.")
    failed = [r for r in rob.faults if not r.survived]
    if failed:
        out += ["", "Did not survive:", ""]
        for r in failed:
            why = r.error if not r.finished else (
                "non-finite values: " + ", ".join(f"{c} ({n})" for c, n in
                                                   r.scan.nonfinite_trace.items())
                + (" metrics.json " + ", ".join(r.scan.nonfinite_metrics)
                   if r.scan.nonfinite_metrics else ""))  # fmt: skip
            out.append(f"* **{r.scenario}/{r.controller}**: {_esc(str(why))}")

    out += ["", "### Monte Carlo campaign", ""]
    camp = rob.campaign
    if camp is None:
        out.append(f"**Not available**: {rob.campaign_error}.")
    else:
        meta = camp.get("meta") or {}
        ctrls = camp.get("controllers") or {}
        out.append(
            f"`tools/lpv_campaign.py` on `{meta.get('scenario', '?')}`, seeds "
            f"{meta.get('seeds', '?')}, controllers {', '.join(ctrls)} (default gains, Kalman "
            f"pitch, tilt compensation); perturbations: {meta.get('perturbations') or 'none'}. "
            "The seed changes the IMU noise. Its full output: `"
            + str(Path(m.get("campaign", {}).get("out") or rob.path / "campaign") / "summary.md")
            + "`."
        )
        out += ["", _md_table(["controller", "runs", "ok", "failed"],
                              [[c, e["runs"], e["ok"], e["failed"]] for c, e in ctrls.items()])]  # fmt: skip
        rows, skipped = [], []
        for key, (label, unit) in lc.METRICS.items():
            cells = [(c, (e.get("metrics") or {}).get(key) or {}) for c, e in ctrls.items()]
            if not any(x.get("n") for _, x in cells):
                skipped.append(label)
                continue
            for c, x in cells:
                rows.append([f"{label} [{unit}]", c, x.get("n", 0), x.get("missing", 0),
                             lc._fmt(x.get("median")), lc._fmt(x.get("p95")),
                             lc._fmt(x.get("worst"))])  # fmt: skip
        out += ["", "Distribution over the successful runs (lower is better; 'null' counts runs "
                "whose metric is null, e.g. no recovery within the run):", ""]  # fmt: skip
        out.append(_md_table(["metric", "controller", "n", "null", "median", "95th pct", "worst"],
                             rows))  # fmt: skip
        if skipped:
            out += ["", "Null in every run here (no such event in the scenario): "
                    + ", ".join(s.replace("\\", "") for s in skipped) + "."]  # fmt: skip
        fails = [(c, f) for c, e in ctrls.items() for f in e.get("failures") or []]
        if fails:
            out += ["", "Failed campaign runs:", ""]
            out += [f"* {c} seed {f.get('seed')}: {_esc(str(f.get('error')))}" for c, f in fails]
        spread = campaign_spread(camp)
        if spread:
            worst = max((abs(v), k, c) for k, d in spread.items() for c, vs in d.items()
                        for v in vs)  # fmt: skip
            out += ["", f"Over the seeds, each of the plotted metrics ("
                    + ", ".join(lc.METRICS[k][0].replace("\\", "") for k in spread)
                    + f") stays within {worst[0]:.2g} % of its controller's median (largest: "
                    f"{lc.METRICS[worst[1]][0].replace(chr(92), '')}, {worst[2]}); the "
                    "differences between the controllers are what the first figure shows."]  # fmt: skip
        if figure:
            title = f"Campaign on {meta.get('scenario', '?')}, seeds {meta.get('seeds', '?')}"
            out += ["", f"![{title}]({figure})", "",
                    f"*{title} (lpv_campaign's summary.png): absolute values; box = quartiles, "
                    "whiskers = 5th-95th percentile.*"]  # fmt: skip
        if spread_figure:
            title = "Campaign: spread relative to each controller's median"
            out += ["", f"![{title}]({spread_figure})", "", f"*{title} [%].*"]
    out += ["", "### Bad input", "", _bad_input_sentence(rob)]
    return out


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------

FIGSIZE = (9.0, 6.0)


def _intervals(t: np.ndarray, flag: np.ndarray) -> list:
    """Contiguous [t_start, t_end) intervals where flag is set."""
    on = np.asarray(flag) > 0.5
    if not on.any():
        return []
    d = np.diff(on.astype(int), prepend=0, append=0)
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    return [(float(t[a]), float(t[b]) + dt) for a, b in zip(starts, ends)]


def _mark_disturbance(axes: Iterable, run: Run, label: bool = True) -> None:
    spans = _intervals(run.trace["t"], run.trace["push_active"])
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


def _title(scenario: str, kind: str) -> str:
    ramps, curve, caption = FIGURES[kind]
    paper = ramps if "ramp" in scenario else curve if "curve" in scenario else None
    return f"{scenario}: {caption}" + (f" (cf. paper Fig. {paper})" if paper else "")


def _finish(fig: plt.Figure, axes: list, ncol: int = 3) -> plt.Figure:
    """One legend for the whole figure, below the panels, so it never hides a curve."""
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    rows = math.ceil(len(labels) / ncol) if labels else 0
    bottom = (0.15 + 0.22 * rows) / fig.get_figheight()
    if labels:
        fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize="small", frameon=False)
    fig.tight_layout(rect=(0.0, bottom, 1.0, 1.0))
    return fig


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
    axes[0].set_title(_title(scenario, "path_top") + "\ntilt-compensated, Kalman pitch")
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
    ax.set_title(_title(scenario, "path_3d") + "\ntilt-compensated, Kalman pitch")
    return _finish(fig, [ax], ncol=4)


def fig_feedforward(scenario: str, comp: Run, nocomp: Optional[Run], polytope: tuple) -> plt.Figure:
    fig, (ax, ax2) = _new_figure(2, height=7.0)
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
    # Fit the speed axis to the feedforward and the polytope; transient ground-speed peaks (the
    # push, the start) would squash the interesting part, so they are clipped and noted.
    top = 1.2 * max(polytope[1], float(np.max(tc["v_r"])), float(np.max(tc["v_r0"])))
    bottom = min(0.0, float(np.min(tc["v_r"]))) - 0.05 * top
    ax.set_ylim(bottom, top)
    peaks = [float(np.max(r.trace["ground_speed"])) for r in (comp, nocomp) if r is not None]
    lows = [float(np.min(r.trace["ground_speed"])) for r in (comp, nocomp) if r is not None]
    if max(peaks) > top or min(lows) < bottom:
        ax.text(0.01, 0.97, f"ground speed clipped: range [{min(lows):.2f}, {max(peaks):.2f}] m/s",
                transform=ax.transAxes, va="top", fontsize="small", color="0.3")  # fmt: skip
    ax.set_ylabel("speed [m/s]")
    ax.set_title(
        _title(scenario, "feedforward") + f"\ncontroller {comp.controller.upper()}, " "Kalman pitch"
    )
    ax2.plot(tc["t"], tc["theta_true"] * DEG, "k", lw=1.2, label="true pitch $\\theta$")
    ax2.plot(
        tc["t"],
        tc["theta_hat"] * DEG,
        color="tab:blue",
        lw=1.0,
        ls="--",
        label="$\\hat\\theta$ used for compensation",
    )
    ax2.set_ylabel("pitch [deg]")
    ax2.set_xlabel("time [s]")
    _mark_disturbance([ax, ax2], comp)
    return _finish(fig, [ax, ax2], ncol=2)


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
    ax1.set_title(_title(scenario, "inputs") + "\ntilt-compensated, Kalman pitch")
    _mark_disturbance([ax1, ax2], runs[0])
    return _finish(fig, [ax1, ax2], ncol=6)


def fig_errors(scenario: str, runs: list, detail: bool = False, extra: list = ()) -> plt.Figure:
    """Pose errors per controller. detail: the y-range is fitted to the samples outside the push
    window (push .. DISTURBANCE_WINDOW_AFTER s later) so the small errors while the speed and
    slope vary are visible; the push transient leaves the axes. `extra` runs are drawn dashed."""
    fig, axes = _new_figure(3, height=7.5)
    spans = _intervals(runs[0].trace["t"], runs[0].trace["push_active"])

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
    axes[0].set_title(_title(scenario, "errors_detail" if detail else "errors") + "\n" + sub)
    _mark_disturbance(axes, runs[0])
    return _finish(fig, axes, ncol=3 if extra else 4)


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
    ax1.set_title(_title(scenario, "pitch") + f"\nall estimators side by side in run {run.name}")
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
    ax1.plot(default.trace["t"], default.trace["theta_true"] * DEG, "k", lw=2.2,
             label=f"true pitch ({default.name})", zorder=1)  # fmt: skip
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
        ax1.plot(t, tr["theta_kf"] * DEG, label=f"{name}, {run.name}: RMSE {rmse:.2f} deg, "
                 f"{rmse_late:.2f} deg from {STARTUP_S:g} s", **st)  # fmt: skip
        ax2.plot(t, err, **st)
        ax3.plot(t[late], err[late], **st)
        if late.any():
            late_bulk = max(late_bulk, float(np.percentile(np.abs(err[late]), ZOOM_PERCENTILE)))
            late_max = max(late_max, float(np.max(np.abs(err[late]))))
    for ax in (ax2, ax3):
        ax.axhline(0.0, color="k", lw=0.6)
    for ax in axes:
        ax.axvline(default.trace["t"][0] + STARTUP_S, color="0.4", lw=0.9, ls="--")
    ax1.plot([], [], color="0.4", lw=0.9, ls="--",
             label=f"end of the start-up (t = {STARTUP_S:g} s)")  # fmt: skip
    # Bottom panel: fitted to the bulk of the errors after the start-up, so the small steady-state
    # errors are visible; short transients (the push, speed steps) leave it, as its note says.
    lim = max(late_bulk * 2.0, 0.05)
    ax3.set_ylim(-lim, lim)
    if late_max > lim:
        note = (
            f"y-range: 2x the {ZOOM_PERCENTILE:g}th percentile of |error|; transients up to "
            f"{late_max:.1f} deg are clipped"
        )
        ax3.text(0.01, 0.96, note, transform=ax3.transAxes, va="top", fontsize="small",
                 color="0.3", bbox=dict(fc="white", ec="none", alpha=0.85))  # fmt: skip
    ax1.set_ylabel("pitch $\\theta$ [deg]")
    ax2.set_ylabel("error, whole run [deg]")
    ax3.set_ylabel(f"error from {STARTUP_S:g} s, zoom [deg]")
    ax3.set_xlabel("time [s]")
    ax1.set_title(
        _title(scenario, "calibration") + "\nKalman estimates and their errors (estimate - "
        "true); LPV, tilt-compensated,\none closed-loop run per filter"
    )
    _mark_disturbance(axes, default)
    return _finish(fig, [ax1], ncol=1)


# --------------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------------


def save_figure(fig: plt.Figure, path: Path, dpi: int) -> None:
    try:
        with atomic_output(path, binary=True) as f:
            fig.savefig(f, format="png", dpi=dpi)
    finally:
        plt.close(fig)


def make_figures(coll: Collection, out: Path, polytope: tuple, dpi: int) -> dict:
    """Writes the PNGs; returns {scenario: [(kind, file name)]}. Figures whose runs are missing
    (only possible with --partial) are skipped."""
    written: dict = {}
    for scenario, runs in coll.runs.items():
        comp = [runs[f"{c}-comp-kf"] for c in CONTROLLERS if f"{c}-comp-kf" in runs]
        base = runs.get(BASELINE)
        jobs = []
        if comp:
            jobs += [
                ("path_top", lambda: fig_path_top(scenario, comp)),
                ("path_3d", lambda: fig_path_3d(scenario, comp)),
            ]
        if base is not None:
            jobs.append(
                (
                    "feedforward",
                    lambda: fig_feedforward(scenario, base, runs.get("lpv-nocomp-kf"), polytope),
                )
            )
        if comp:
            nocomp = [runs[n] for n in ("lpv-nocomp-kf",) if n in runs]
            jobs += [
                ("inputs", lambda: fig_inputs(scenario, comp)),
                ("errors", lambda: fig_errors(scenario, comp)),
                ("errors_detail", lambda: fig_errors(scenario, comp, True, nocomp)),
            ]
        if base is not None:
            jobs.append(("pitch", lambda: fig_pitch(scenario, base)))
        cal = runs.get(CALIBRATED_RUN)
        if base is not None and cal is not None:
            jobs.append(("calibration", lambda: fig_calibration(scenario, base, cal)))
        written[scenario] = []
        for kind, make in jobs:
            name = f"{scenario}_{kind}.png"
            save_figure(make(), out / name, dpi)
            written[scenario].append((kind, name))
    return written


def _md_table(header: list, rows: list) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _cell(value, fmt: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return fmt.format(value)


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
    rob_wall = (robustness.manifest.get("wall_time_s") if robustness is not None else None)
    if rob_wall is not None:
        out.append(f"Wall time of the robustness stage (section \"Robustness\"): {rob_wall:.1f} s.")
    out += ["", "## Run design", ""]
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
        "`lpv_calibrate` (see \"Default vs calibrated pitch filter\").\n\n"
        "So 2 scenarios x (6 + 3) = 18 runs, plus the extra ones. Run directory names are "
        "`<controller>-<comp|nocomp>-<estimator>`. Every run also logs all three pitch "
        "estimators side by side (`theta_kf`, `theta_accel`, `theta_gyro`), so the pitch "
        "comparison uses the baseline run; the estimator runs show the closed-loop effect of "
        "feeding each estimate to the compensation."
    )
    gains = m.get("gains")
    if gains:
        out += ["", "Gain files: " + ", ".join(f"{k}: `{v}`" for k, v in gains.items()) + "."]
    out += [
        "",
        f"LPV polytope used in figures: p in [{polytope[0]:g}, {polytope[1]:g}] m/s "
        f"({polytope_source}).",
    ]

    # Verdicts.
    out += ["", "## Claims of the paper", ""]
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
    out.append(
        _md_table(
            ["claim", "verdict", "comparisons"],
            [
                [
                    c.statement,
                    f"**{c.verdict}**",
                    c.tally(),
                ]
                for c in claims
                if c.primary
            ],
        )
    )
    out += ["", "Additional checks (from the paper's text, not the four headline claims):", ""]
    out.append(
        _md_table(
            ["check", "verdict", "comparisons"],
            [
                [
                    c.statement,
                    f"**{c.verdict}**",
                    c.tally(),
                ]
                for c in claims
                if not c.primary
            ],
        )
    )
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

    out += ["", "## Other comparisons (no verdict)", ""]
    out += informational(coll)
    out += calibration_section(coll, calibration, calibration_error, figures)
    out += robustness_section(robustness, robustness_error, *campaign_figures)

    # Metrics table.
    out += ["", "## Metrics of every run", ""]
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
                + [_cell(r.metrics.get(k), f) for k, _, f in TABLE_COLUMNS]
            )
        for name, reason in coll.missing.get(scenario, {}).items():
            rows.append([scenario, name, "**MISSING**", "", ""] + ["–"] * len(TABLE_COLUMNS))
    out.append(_md_table(header, rows))

    # Figures.
    out += ["", "## Figures", ""]
    if not figures:
        out += ["(not written: --no-figures)", ""]
    for scenario, figs in figures.items():
        out += [f"### {scenario}", ""]
        for kind, name in figs:
            if kind == "calibration":
                continue  # embedded in its own section
            out += [f"![{_title(scenario, kind)}]({name})", "", f"*{_title(scenario, kind)}.*", ""]

    # Warnings.
    notes = []
    if robustness is not None:
        t = robustness.totals()
        notes.append(
            f"* Robustness ({'PASS' if robustness.ok else 'FAIL'}): fault runs survived "
            f"{t['survived']}/{t['runs']}, crashes {t['crashes']}, NaN outputs {t['nonfinite']}; "
            f"campaign runs ok {t['campaign_ok']}/{t['campaign_runs']}"
            + (f"; campaign: {robustness.campaign_error}" if robustness.campaign_error else "")
            + f"; non-finite commands/estimates {t['nonfinite_outputs']}; malformed-file corpus "
            + robustness.malformed_state() + "; fuzzing not run by this job"
            + ("" if robustness.fuzz_state() == "not run" else
               f" (latest scripts/fuzz.sh summary, quoted: {robustness.fuzz_state()}"
               + ("" if t["fuzz_crashes"] is None else f", {t['fuzz_crashes']} crashes")
               + (f", {robustness.fuzz_made}" if robustness.fuzz_made else "") + ")")
            + "."
        )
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
    out += ["## Notes", ""]
    out += notes if notes else ["* none"]
    out.append("")
    return "\n".join(out)


def informational(coll: Collection) -> list:
    """Closed-loop effect of the pitch estimator, and our synthesised gain vs the published one."""
    keys = ("rms_e1", "rms_e2", "rms_e3", "rms_e1_undisturbed", "rms_e2_undisturbed",
            "ground_speed_rms_error", "pitch_rmse", "recovery_time")  # fmt: skip
    header = ["scenario", "run"] + [h for k, h, _ in TABLE_COLUMNS if k in keys]
    fmts = [f for k, _, f in TABLE_COLUMNS if k in keys]
    rows = []
    for scenario, runs in coll.runs.items():
        names = [f"lpv-comp-{e}" for e in ESTIMATORS] + [CALIBRATED_RUN, "lpv-ours-comp-kf"]
        for name in (n for n in names if n in runs):
            m = runs[name].metrics
            rows.append([scenario, name] + [_cell(m.get(k), f) for k, f in zip(keys, fmts)])
    if not rows:
        return ["* none (the estimator and lpv-ours runs are absent)"]
    return [
        "The LPV controller with compensation fed by each pitch estimator (`lpv-comp-<estimator>`; "
        "`truth` = the true pitch, the best the compensation can do), and with our synthesised "
        "gain (`lpv-ours-comp-kf`, if run) instead of the published one:",
        "",
        _md_table(header, rows),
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
    text = render_report(coll, claims, written, poly, source, cal, cal_error, rob, rob_error,
                         (camp_fig, spread_fig))  # fmt: skip
    write_text_atomically(out / "report.md", text)
    return claims


def main(argv=None) -> int:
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
