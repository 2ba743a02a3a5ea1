"""The claims of the paper (docs/experiments.md) and their explicit decision rules.

Each claim is a list of comparisons between runs of the reproduction matrix (metrics.json plus
the metrics derived here from trace.csv), each on the phases of the run the claim is about
(metrics.json "phases", docs/outputs.md "Phases"); its verdict is "holds" when every evaluable
comparison passes, "does not hold" when none does, "mixed" otherwise. Differences smaller than
the practical-significance threshold of a metric are ties.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np

from .project import CONTROLLERS
from .runs import BASELINE, ESTIMATOR_LABEL, Run, intervals

#: One-sided margin of "about as good as": LPV passes when LPV <= (1 + ABOUT_AS_GOOD_MARGIN) *
#: nonlinear (or the two tie); a much better LPV passes and is reported as better.
ABOUT_AS_GOOD_MARGIN = 0.25
SIMILAR_BAND = ABOUT_AS_GOOD_MARGIN  # the former name


#: Practical significance: differences smaller than this are ties (practically equal). It is not
#: a statistical test: 0.5 mm is about 100x the spread over seeds (about 3 um on rms_e2 in the
#: 100-seed campaign, docs/experiments.md), so a smaller difference is reproducible but too small
#: to matter for a robot of this size (0.34 m track) tracking at 0.2-0.5 m/s. A tie does not
#: count as "lower" (an improvement is not supported) but counts as "about as good".
RESOLUTION = {
    "rms_e1": 0.5e-3,  # [m]
    "rms_e2": 0.5e-3,  # [m]
    "rms_e1_undisturbed": 0.5e-3,  # [m]
    "rms_e2_undisturbed": 0.5e-3,  # [m]
    "ground_speed_rms_error": 0.5e-3,  # [m/s]
    "recovery_time": 0.05,  # [s]
}
PRACTICAL_SIGNIFICANCE = RESOLUTION


#: The phases of metrics.json "phases" a claim may be judged on (docs/outputs.md "Phases").
#: "moving" is not one of them: it is the undisturbed driving, the union of MOVING_PHASES,
#: aggregated here (RMS weighted by duration, max of max, sum of times).
MOVING_PHASES = ("slope", "crease", "speed_change", "flat_turn", "flat_straight")
#: Where v_r = v_r0 / cos(theta) moves across the polytope: the v_r0 ramps and the creases.
VARYING_SPEED_PHASES = ("speed_change", "crease")
#: Where the robot is tilted: the constant slopes and the slope changes, judged separately.
TILTED_PHASES = ("slope", "crease")
#: Phases of the LPV vs nonlinear comparison: every undisturbed driving phase and the push.
TRACKING_PHASES = MOVING_PHASES + ("push",)
#: The error metrics compared per phase.
PHASE_ERROR_METRICS = ("rms_e1", "rms_e2")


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
    phase: str = "whole run"  # the phase of the run compared (metrics.json "phases")
    better: Optional[bool] = None  # "about as good": the first run is better beyond a tie


@dataclasses.dataclass
class Claim:
    key: str
    statement: str
    rule: str
    comparisons: list
    primary: bool = True  # False: an additional check (docs/experiments.md)
    quote: str = ""  # the paper's own wording, with its section
    summary: str = ""  # what the claim is judged on, for the conclusion

    def conclusion(self) -> str:
        """One plain-language paragraph: what was compared, how it came out, what it means."""
        ok = [c for c in self.comparisons if c.ok is not None]
        if not ok:
            return f"{self.summary} Nothing could be evaluated (missing runs or phases)."
        passed = [c for c in ok if c.ok and not c.tie]
        failed = [c for c in ok if not c.ok and not c.tie]
        ties = [c for c in ok if c.tie]
        better = [c for c in ok if c.better]
        phases = sorted({c.phase for c in ok}, key=lambda p: [c.phase for c in ok].index(p))
        parts = [self.summary]
        parts.append(
            f"Of {len(ok)} comparisons (phases: {', '.join(phases)}), {len(passed)} passed, "
            f"{len(failed)} failed and {len(ties)} were ties (closer than the practical-"
            "significance threshold)."
        )
        if better:
            parts.append(f"In {len(better)} of them the LPV controller was clearly better.")
        if failed:
            worst = failed[0]
            parts.append(f"For example, {worst.scenario}, {worst.phase}: {worst.text}.")
        words = {
            "holds": "So the claim is supported by these simulations.",
            "does not hold": "So these simulations do not support the claim.",
            "mixed": "So the claim is supported in some phases or scenarios and not in others.",
        }
        parts.append(words.get(self.verdict, ""))
        return " ".join(p for p in parts if p)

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


def _number(v):
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        return None
    return float(v)


def phase_value(m: dict, phase: str, key: str):
    """`key` of one phase of a metrics.json object (m["phases"][phase][key]), or of "moving" (the
    MOVING_PHASES together: RMS metrics weighted by duration, max_* the largest, time_* summed);
    None when absent, null or non-finite."""
    phases = m.get("phases")
    if not isinstance(phases, dict):
        return None
    if phase != "moving":
        p = phases.get(phase)
        return _number(p.get(key)) if isinstance(p, dict) else None
    parts = [
        (p["duration_s"], _number(p.get(key)))
        for p in (phases.get(n) for n in MOVING_PHASES)
        if isinstance(p, dict) and _number(p.get("duration_s"))
    ]
    parts = [(d, v) for d, v in parts if v is not None]
    if not parts:
        return None
    if key.startswith("max_"):
        return max(v for _, v in parts)
    if key.startswith("time_"):
        return sum(v for _, v in parts)
    total = sum(d for d, _ in parts)
    return math.sqrt(sum(d * v * v for d, v in parts) / total)


def _value(metrics: dict, scenario: str, run: str, key: str, phase: Optional[str] = None):
    """A metric value (of `phase` when given), or None when the run is missing or the value is
    null/non-finite."""
    m = metrics.get(scenario, {}).get(run)
    if m is None:
        return None
    return phase_value(m, phase, key) if phase else _number(m.get(key))


def _missing_text(metrics, scenario, runs, key, phase=None) -> str:
    absent = [r for r in runs if r not in metrics.get(scenario, {})]
    where = f"{phase} phase: " if phase else ""
    if absent:
        return f"{where}{key}: not evaluated, run(s) {', '.join(absent)} missing"
    return f"{where}{key}: not evaluated, value is null in {' or '.join(runs)}"


def _res_text(key: str) -> str:
    res, unit = RESOLUTION.get(key, 0.0), UNITS.get(key, "")
    if unit in ("m", "m/s"):
        return f"{res * 1e3:g} m{unit}"
    return f"{res:g} {unit}"


def _tie(a: float, b: float, key: str) -> bool:
    return abs(a - b) < RESOLUTION.get(key, 0.0)


def _has_phase(metrics, s, runs, phase) -> bool:
    """Whether the runs' metrics.json have rows in `phase` (None: no phase, always true)."""
    if phase is None:
        return True
    for r in runs:
        m = metrics.get(s, {}).get(r)
        if m is None:
            return True  # a missing run is reported as such
        phases = m.get("phases")
        if not isinstance(phases, dict):
            return True  # an old metrics.json: reported as null
        names = MOVING_PHASES if phase == "moving" else (phase,)
        if not any(isinstance(phases.get(n), dict) for n in names):
            return False
    return True


def _compare(
    metrics, s, key, run_a, run_b, name_a, name_b, mode: str, phase: Optional[str] = None
) -> Optional[Comparison]:
    """One comparison of `key` (in `phase`, when given) between two runs of scenario s.

    mode "lower": passes when a < b by at least the resolution (a tie fails);
    mode "similar" ("about as good", one-sided): passes when a <= (1 + ABOUT_AS_GOOD_MARGIN) * b
    or when they tie; a clearly lower a passes and is reported as better.
    Returns None when the metric does not apply (null in both runs, e.g. no slope / no push, or
    the scenario has no such phase)."""
    if not _has_phase(metrics, s, (run_a, run_b), phase):
        return None
    a, b = _value(metrics, s, run_a, key, phase), _value(metrics, s, run_b, key, phase)
    runs_present = all(r in metrics.get(s, {}) for r in (run_a, run_b))
    where = phase or "whole run"
    if a is None or b is None:
        if runs_present and a is None and b is None and key.endswith("_undisturbed"):
            return None  # scenario without a push: the whole-run metric already covers it
        return Comparison(
            s, _missing_text(metrics, s, [run_a, run_b], key, phase), None, phase=where
        )
    head = f"{where} phase: {key}: {name_a} {_fmt(a, key)} vs {name_b} {_fmt(b, key)}"
    tie = _tie(a, b, key)
    rel = (a - b) / b if b > 0 else (0.0 if a == b else math.inf)
    if mode == "lower":
        if tie:
            return Comparison(
                s,
                f"{head} (tie: differ by less than {_res_text(key)})",
                False,
                tie=True,
                phase=where,
            )
        word = f"{name_a} lower" if a < b else f"{name_a} not lower"
        rel_text = f", {rel:+.0%}" if b > 0 else ""
        return Comparison(s, f"{head} ({word}{rel_text})", a < b, phase=where)
    if tie:
        note = f"tie: differ by less than {_res_text(key)}"
        return Comparison(s, f"{head} ({note})", True, tie=True, phase=where)
    if a < b:
        return Comparison(
            s, f"{head} ({name_a} better, {rel:+.0%})", True, phase=where, better=True
        )
    ok = rel <= ABOUT_AS_GOOD_MARGIN
    note = (
        f"{name_a} worse by {rel:+.0%}, "
        + ("within" if ok else "beyond")
        + f" the {ABOUT_AS_GOOD_MARGIN:.0%} margin"
    )
    return Comparison(s, f"{head} ({note})", ok, phase=where, better=False)


def _keep(comps: list) -> list:
    return [c for c in comps if c is not None]


_TIE_RULE = (
    f"a difference below {RESOLUTION['rms_e1'] * 1e3:g} mm is a tie (practical significance: "
    "about 100x the spread over seeds)"
)


def claim_lpv_beats_linear(metrics: dict) -> Claim:
    comps = _keep(
        [
            _compare(
                metrics, s, k, "lpv-comp-kf", "linear-comp-kf", "LPV", "linear", "lower", phase
            )
            for s in metrics
            for phase in VARYING_SPEED_PHASES
            for k in PHASE_ERROR_METRICS
        ]
    )
    return Claim(
        "lpv_beats_linear",
        "The LPV controller beats the fixed-gain linear controller when the feedforward speed "
        "varies.",
        f"Runs lpv-comp-kf vs linear-comp-kf on every scenario, on the phases where v_r moves "
        f"across the polytope ({', '.join(VARYING_SPEED_PHASES)}); one comparison per phase and "
        f"metric ({', '.join(PHASE_ERROR_METRICS)}); it passes when LPV's value is lower and "
        f"{_TIE_RULE}, which does not pass.",
        comps,
        quote='"It can be seen that the LPV controller is superior to the linear controller as '
        'the latter is designed considering only a single set of feedforward velocities." '
        "(section 5)",
        summary="This claim is about what happens while the feedforward speed v_r changes: the "
        "speed ramps between segments and the slope changes, where the LPV gain is rescheduled "
        "and the linear one is not.",
    )


def claim_lpv_like_nonlinear(metrics: dict) -> Claim:
    comps = _keep(
        [
            _compare(
                metrics,
                s,
                k,
                "lpv-comp-kf",
                "nonlinear-comp-kf",
                "LPV",
                "nonlinear",
                "similar",
                phase,
            )
            for s in metrics
            for phase in TRACKING_PHASES
            for k in PHASE_ERROR_METRICS
        ]
    )
    return Claim(
        "lpv_like_nonlinear",
        "The LPV controller performs about as well as the nonlinear (Klancar) controller.",
        f"Runs lpv-comp-kf vs nonlinear-comp-kf on every scenario, on each driving phase and the "
        f"push ({', '.join(TRACKING_PHASES)}); one comparison per phase and metric "
        f"({', '.join(PHASE_ERROR_METRICS)}); one-sided: it passes when LPV <= "
        f"(1 + {ABOUT_AS_GOOD_MARGIN:.0%}) x nonlinear or the two tie ({_TIE_RULE}); a much "
        "better LPV passes and is reported as better.",
        comps,
        quote='"The non-linear controller also exhibited similar performance compared to LPV '
        'controller." (section 5)',
        summary="This claim asks whether the LPV controller tracks at least about as well as "
        "the nonlinear one, phase by phase, leaving out the start-up and the stop.",
    )


def _with_vs_without_compensation(metrics: dict, key: str, phases=TILTED_PHASES) -> list:
    """<controller>-comp-kf vs <controller>-nocomp-kf on `key` ('lower' passes), every scenario
    and phase."""
    comps = []
    for s in metrics:
        for phase in phases:
            for c in CONTROLLERS:
                x = _compare(
                    metrics,
                    s,
                    key,
                    f"{c}-comp-kf",
                    f"{c}-nocomp-kf",
                    "with",
                    "without",
                    "lower",
                    phase,
                )
                if x is not None:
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
        "<controller>-nocomp-kf ('without'), on the constant-slope and the crease phases "
        "separately; it passes when ground_speed_rms_error (RMS of the true horizontal "
        "velocity along the heading - v_r0 over the phase) is lower with compensation by at "
        f"least {RESOLUTION[k] * 1e3:g} mm/s (a smaller difference is a tie and does not pass).",
        comps,
        quote='"it is able to keep constant XY -plane velocity (ground speed)." (section 2.1)',
        summary="This claim is about the ground speed on the slopes (where eq. (11) acts on a "
        "constant tilt) and at the slope changes (where the pitch estimate must follow a "
        "change), judged separately.",
    )


def claim_compensation_reduces_lag(metrics: dict) -> Claim:
    k = "rms_e1"
    comps = _with_vs_without_compensation(metrics, k)
    return Claim(
        "compensation_reduces_lag",
        "Tilt compensation reduces the along-track error e1 (without it the feedback has to make "
        "up the v_r0 (1 - cos theta) speed deficit on slopes).",
        "For each controller and scenario, <controller>-comp-kf vs <controller>-nocomp-kf, on "
        "the constant-slope and the crease phases separately; it passes when rms_e1 is lower "
        f"with compensation by at least {RESOLUTION[k] * 1e3:g} mm.",
        comps,
        primary=False,
        quote='"Proposed feedforward law seamlessly compensates for irregularity on terrain as '
        'if the robot were navigating over a perfect plane" (section 2.1)',
        summary="This check asks whether the compensation removes the along-track lag that "
        "a slope causes, on the slopes and at the slope changes.",
    )


def claim_fused_pitch_best(metrics: dict) -> Claim:
    comps = []
    for s in metrics:
        for phase in TILTED_PHASES + ("moving",):
            if not _has_phase(metrics, s, (BASELINE,), phase):
                continue
            kf = _value(metrics, s, BASELINE, "pitch_rmse_kf", phase)
            for other in ("accel", "gyro"):
                key = f"pitch_rmse_{other}"
                o = _value(metrics, s, BASELINE, key, phase)
                if kf is None or o is None:
                    comps.append(
                        Comparison(
                            s,
                            _missing_text(metrics, s, [BASELINE], f"pitch_rmse_kf/{key}", phase),
                            None,
                            phase=phase,
                        )
                    )
                    continue
                comps.append(
                    Comparison(
                        s,
                        f"{phase} phase: Kalman {_fmt(kf, 'pitch_rmse_kf')} "
                        f"({math.degrees(kf):.2f} deg) vs {ESTIMATOR_LABEL[other]} "
                        f"{_fmt(o, key)} ({math.degrees(o):.2f} deg) "
                        f"({'Kalman lower' if kf < o else 'Kalman not lower'})",
                        kf < o,
                        phase=phase,
                    )
                )
    return Claim(
        "fused_pitch_best",
        "The fused (Kalman) pitch estimate beats accelerometer-only and gyro-only estimates.",
        f"In the baseline run {BASELINE} of each scenario (all three estimators run side by side "
        "on the same motion), pitch_rmse_kf vs pitch_rmse_accel and vs pitch_rmse_gyro on the "
        "constant-slope phase, the crease phase and all the undisturbed driving ('moving': "
        f"{', '.join(MOVING_PHASES)}); each comparison passes when the Kalman RMSE is strictly "
        "lower.",
        comps,
        quote='"an inertial measurement unit (IMU) under a sensor fusion model framework is '
        'applied to accurately estimate the actual pitch angle." (section 1)',
        summary="This claim compares the three pitch estimates on the same motion, on the "
        "slopes, at the slope changes and over all the driving without the push and the "
        "start-up.",
    )


def claim_inside_polytope(metrics: dict) -> Claim:
    comps = []
    k = "time_outside_polytope"
    for s in metrics:
        for c in CONTROLLERS:
            run = f"{c}-comp-kf"
            v = _value(metrics, s, run, k, "moving")
            if v is None:
                comps.append(
                    Comparison(
                        s, _missing_text(metrics, s, [run], k, "moving"), None, phase="moving"
                    )
                )
                continue
            comps.append(
                Comparison(s, f"moving phase: {run}: {k} = {_fmt(v, k)}", v == 0.0, phase="moving")
            )
    return Claim(
        "inside_polytope",
        "The compensated feedforward speed stays inside the LPV polytope [p_min, p_max].",
        "Runs <controller>-comp-kf of every scenario, on the undisturbed driving ('moving': "
        f"{', '.join(MOVING_PHASES)}; the push tilts the robot and a start from rest begins "
        "below p_min by construction); passes when time_outside_polytope is 0.",
        comps,
        primary=False,
        quote='"Note that the robot feedforward velocities belong to the polytope of the LPV '
        'controller." (section 5)',
        summary="This check asks whether v_r = v_r0 / cos(theta_hat) stays in [p_min, p_max] "
        "while the robot drives, outside the push.",
    )


def claim_disturbance_rejected(metrics: dict) -> Claim:
    comps = []
    k = "recovery_time"
    for s in metrics:
        for c in CONTROLLERS:
            run = f"{c}-comp-kf"
            if run not in metrics.get(s, {}):
                comps.append(
                    Comparison(s, _missing_text(metrics, s, [run], k, "push"), None, phase="push")
                )
                continue
            if metrics[s][run].get("has_disturbance") is False:
                comps.append(
                    Comparison(
                        s,
                        f"push phase: {run}: not evaluated, no push in this scenario",
                        None,
                        phase="push",
                    )
                )
                continue
            v = _value(metrics, s, run, k)
            text = _fmt(v, k) if v is not None else "null (no recovery)"
            comps.append(
                Comparison(s, f"push phase: {run}: {k} = {text}", v is not None, phase="push")
            )
    return Claim(
        "disturbance_rejected",
        "The pose disturbance is rejected (errors return below 0.02 m / 0.02 rad and stay there).",
        "Runs <controller>-comp-kf of every scenario with a push, on the push phase; passes "
        "when recovery_time is not null.",
        comps,
        primary=False,
        quote='"The model is validated by introducing disturbance on the pose of the robot and '
        'by observing its rejection." (section 6)',
        summary="This check asks whether each controller brings the errors back after the "
        "sideways push.",
    )


def claim_lpv_recovers_faster(metrics: dict) -> Claim:
    comps = []
    for s in metrics:
        for other in ("linear", "nonlinear"):
            run_b = f"{other}-comp-kf"
            if metrics.get(s, {}).get("lpv-comp-kf", {}).get("has_disturbance") is False:
                comps.append(
                    Comparison(
                        s, "push phase: recovery_time: no push in this scenario", None, phase="push"
                    )
                )
                continue
            x = _compare(metrics, s, "recovery_time", "lpv-comp-kf", run_b, "LPV", other, "lower")
            comps.append(
                dataclasses.replace(
                    x, phase="push", text=x.text.replace("whole run phase", "push phase")
                )
            )
    return Claim(
        "lpv_recovers_faster",
        "The LPV controller rejects the disturbance faster (paper, section 6: 'the faster "
        "response of the LPV controller'; it also says the nonlinear one may be tuned to be "
        "faster).",
        "Runs lpv-comp-kf vs linear-comp-kf and vs nonlinear-comp-kf, on the push phase; passes "
        f"when LPV's recovery_time is lower by at least {RESOLUTION['recovery_time']:g} s.",
        comps,
        primary=False,
        quote='"The curves showed the faster response of the LPV controller" (section 6)',
        summary="This check compares how long each controller takes to recover from the push.",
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
