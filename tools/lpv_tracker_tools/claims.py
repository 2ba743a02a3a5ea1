"""The claims of the paper (docs/experiments.md) and their explicit decision rules.

Each claim is a list of comparisons between runs of the reproduction matrix (metrics.json plus
the metrics derived here from trace.csv); its verdict is "holds" when every evaluable comparison
passes, "does not hold" when none does, "mixed" otherwise. Differences smaller than the
resolution of a metric are ties.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np

from .project import CONTROLLERS
from .runs import BASELINE, ESTIMATOR_LABEL, Run, intervals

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
    primary: bool = True  # False: an additional check (docs/experiments.md)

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


def derived_metrics(run: Run) -> dict:
    """Metrics computed here from trace.csv (see TRACKING_METRICS and DISTURBANCE_WINDOW_AFTER)."""
    tr = run.trace
    spans = intervals(tr["t"], tr["push_active"])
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
                comps.append(Comparison(s, "recovery_time: no push in this scenario", None))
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


#: The primary claims and the additional checks of docs/experiments.md, in report order.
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
