"""Synthetic lpv_sim run directories (docs/outputs.md format) for the report tests.

The trajectory is analytic: a reference driven at a known base speed v_r0(t) over a known pitch
profile theta(t) (a +30 deg ramp, then a -30 deg ramp; the "curve" scenario adds a constant-rate
turn), and the robot pose is the reference displaced by prescribed errors e1, e2, e3 (eq. (6)
inverted). Each controller's error amplitude, the ground-speed error and the estimator noise come
from a profile, so a test knows which claims must hold. Metrics are computed from the generated
trace with the definitions of docs/outputs.md, so trace and metrics.json agree.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

DT = 0.05  # control period [s]
DURATION = 20.0  # [s]
PUSH = (5.0, 5.2)  # disturbance interval [s]
POLYTOPE = (0.2, 0.5)  # [m/s]
SLOPE = math.pi / 6  # [rad]

COLUMNS = [
    "t",
    "x",
    "y",
    "z",
    "psi",
    "theta_true",
    "theta_hat",
    "bias_hat",
    "bias_true",
    "theta_kf",
    "theta_accel",
    "theta_gyro",
    "x_r",
    "y_r",
    "psi_r",
    "v_r0",
    "v_r",
    "omega_r",
    "v_cmd",
    "omega_cmd",
    "e1",
    "e2",
    "e3",
    "p",
    "ground_speed",
    "wheel_left",
    "wheel_right",
    "status",
    "param_clamped",
    "tilt_clamped",
    "outside_polytope",
    "push_active",
]

#: Default profile: LPV best, nonlinear within 20 %, linear twice as bad; compensation removes the
#: ground-speed error and the along-track lag; Kalman beats both single-sensor estimates. All
#: verdicts "holds".
HOLDS = {
    "amplitude": {"lpv": 1.0, "nonlinear": 1.2, "linear": 2.0},  # error scale per controller
    "nocomp_lag": 1.0,  # scale of the along-track lag on slopes without compensation
    "ground_speed_noise": {"comp": 0.002, "nocomp": 0.002},  # [m/s]
    "comp_ground_speed_bias": 0.0,  # extra ground-speed error with compensation [m/s]
    "pitch_noise": {"kf": 0.003, "accel": 0.03},  # white noise std [rad]
    "gyro_bias": 0.005,  # integrated gyro bias -> drift [rad/s]
}

#: Everything reversed: linear best, nonlinear far better, compensation makes it worse, Kalman
#: noisier than both others. All four headline verdicts "does not hold".
FAILS = {
    "amplitude": {"lpv": 1.0, "nonlinear": 0.3, "linear": 0.5},
    "nocomp_lag": 0.0,
    "ground_speed_noise": {"comp": 0.002, "nocomp": 0.002},
    "comp_ground_speed_bias": 0.2,
    "pitch_noise": {"kf": 0.05, "accel": 0.01},
    "gyro_bias": 0.0001,
}


#: The pitch filter's tuning logged in metrics.json: the paper's q, R = (0.15 / 9.81)^2 [rad^2].
DEFAULT_KALMAN = {"q": 0.01, "r": 2.34e-4}

#: A calibration (lpv_calibrate's YAML, see write_calibration) and the lpv-comp-kfcal profiles:
CALIBRATION = {
    "q": 5.4e-8,
    "r": 2.29e-4,
    "initial_bias": -0.0148,
    "se": {"q": 3.0e-8, "r": 4.3e-6, "initial_bias": 4.4e-4},
    "nis_mean": 1.0012,
    "nis_bounds_95": [0.9639, 1.0367],
}
_CAL_KALMAN = {"q": CALIBRATION["q"], "r": CALIBRATION["r"]}
#: calibrated filter 3x less noisy than the baseline's (0.003 rad), tracking 20 % better: the
#: calibrated filter is better on every measure.
CALIBRATED_BETTER = {
    **HOLDS,
    "amplitude": {"lpv": 0.8},
    "pitch_noise": {"kf": 0.001, "accel": 0.03},
    "kalman": _CAL_KALMAN,
}
#: calibrated filter 3x noisier, tracking 50 % worse: the default filter is better.
CALIBRATED_WORSE = {
    **HOLDS,
    "amplitude": {"lpv": 1.5},
    "pitch_noise": {"kf": 0.009, "accel": 0.03},
    "kalman": _CAL_KALMAN,
}
#: less noise but a slowly forgotten start-up error 0.05 exp(-t / 1 s) rad: better from 5 s on,
#: worse before and over the whole run (0.05 / sqrt(40) = 0.0079 rad > 0.003 rad): mixed.
CALIBRATED_MIXED = {**CALIBRATED_BETTER, "amplitude": {"lpv": 1.0}, "kf_startup": 0.05}


def _amplitude(profile: dict, scenario: str, controller: str) -> float:
    a = profile["amplitude"].get(controller, profile["amplitude"].get("lpv", 1.0))
    return float(a[scenario] if isinstance(a, dict) else a)


def make_trace(
    scenario: str, controller: str, compensated: bool, estimator: str, profile: dict, seed: int = 1
) -> dict:
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, DURATION, DT)
    n = len(t)
    # Pitch: +30 deg ramp on [3, 8] s, -30 deg ramp on [12, 16] s, 1 s smooth transitions.
    ramp = lambda a, b: np.clip(t - a, 0, 1) - np.clip(t - b, 0, 1)  # noqa: E731
    theta = SLOPE * (ramp(3.0, 7.0) - ramp(12.0, 15.0))
    v_r0 = np.where(t < 10.0, 0.3, 0.4)  # base ground speed [m/s]
    omega_r = np.where((t > 8.0) & (t < 14.0), 0.2, 0.0) if "curve" in scenario else np.zeros(n)
    psi_r = np.concatenate([[0.0], np.cumsum(omega_r[:-1] * DT)])
    x_r = np.concatenate([[0.0], np.cumsum((v_r0 * np.cos(psi_r))[:-1] * DT)])
    y_r = np.concatenate([[0.0], np.cumsum((v_r0 * np.sin(psi_r))[:-1] * DT)])
    z_r = np.concatenate([[0.0], np.cumsum((v_r0 * np.tan(theta))[:-1] * DT)])
    v_r = v_r0 / np.cos(theta) if compensated else v_r0.copy()  # eq. (11)

    # Errors: a slow oscillation plus a decaying step after the push, scaled per controller.
    a = _amplitude(profile, scenario, controller)
    after = np.where(t >= PUSH[1], np.exp(-(t - PUSH[1]) / 0.8), 0.0)
    e1 = a * (0.004 * np.sin(0.7 * t) + 0.03 * after)
    if not compensated:  # the feedback (gain ~2.85 1/s) makes up the v_r0 (1 - cos theta) deficit
        e1 = e1 + profile.get("nocomp_lag", 0.0) * v_r0 * (1.0 - np.cos(theta)) / 2.85
    e2 = a * (0.006 * np.sin(0.5 * t + 0.3) + 0.05 * after)
    e3 = a * (0.005 * np.sin(0.4 * t) + 0.04 * after)
    psi = psi_r - e3
    # eq. (6) inverted: [x_r - x, y_r - y] = R(psi) [e1, e2].
    x = x_r - (np.cos(psi) * e1 - np.sin(psi) * e2)
    y = y_r - (np.sin(psi) * e1 + np.cos(psi) * e2)

    gs_noise = profile["ground_speed_noise"]["comp" if compensated else "nocomp"]
    ground = v_r0 if compensated else v_r0 * np.cos(theta)
    ground = ground + gs_noise * rng.standard_normal(n)
    if compensated:
        ground = ground + profile["comp_ground_speed_bias"]

    pn = profile["pitch_noise"]
    theta_kf = theta + pn["kf"] * rng.standard_normal(n)
    theta_kf = theta_kf + profile.get("kf_startup", 0.0) * np.exp(-t / 1.0)
    theta_accel = theta + pn["accel"] * rng.standard_normal(n)
    theta_gyro = theta + profile["gyro_bias"] * t
    theta_hat = {"kf": theta_kf, "accel": theta_accel, "gyro": theta_gyro, "truth": theta}[
        estimator
    ]

    outside = ((v_r < POLYTOPE[0]) | (v_r > POLYTOPE[1])).astype(float)
    push = ((t >= PUSH[0]) & (t < PUSH[1])).astype(float)
    zeros = np.zeros(n)
    return {
        "t": t,
        "x": x,
        "y": y,
        "z": z_r,
        "psi": psi,
        "theta_true": theta,
        "theta_hat": theta_hat,
        "bias_hat": zeros + profile["gyro_bias"],
        "bias_true": zeros + profile["gyro_bias"],
        "theta_kf": theta_kf,
        "theta_accel": theta_accel,
        "theta_gyro": theta_gyro,
        "x_r": x_r,
        "y_r": y_r,
        "psi_r": psi_r,
        "v_r0": v_r0,
        "v_r": v_r,
        "omega_r": omega_r,
        "v_cmd": v_r * np.cos(e3) + 2.0 * e1,
        "omega_cmd": omega_r + 10.0 * e2 + 3.0 * e3,
        "e1": e1,
        "e2": e2,
        "e3": e3,
        "p": np.clip(v_r, *POLYTOPE),
        "ground_speed": ground,
        "wheel_left": v_r / 0.05,
        "wheel_right": v_r / 0.05,
        "status": zeros,
        "param_clamped": outside,
        "tilt_clamped": zeros,
        "outside_polytope": outside,
        "push_active": push,
    }


def rms(v) -> float:
    return float(np.sqrt(np.mean(np.square(v))))


def fixture_phases(scenario: str) -> list:
    """[(t0, t1, phase)] of the fixture trajectory, as lpv_sim's phase splitter would cut it
    (docs/outputs.md "Phases"): the creases are the 1 s pitch transitions, the speed change the
    v_r0 step at 10 s (+-0.5 s), the push 5.0-5.2 s plus 1 s; on "curve" the turn (8-14 s) is a
    flat turn where it is not tilted."""
    turn = "flat_turn" if "curve" in scenario else "flat_straight"
    return [
        (0.0, 2.0, "startup"),
        (2.0, 3.0, "flat_straight"),
        (3.0, 4.0, "crease"),
        (4.0, 5.0, "slope"),
        (5.0, 6.2, "push"),
        (6.2, 7.0, "slope"),
        (7.0, 8.0, "crease"),
        (8.0, 9.5, turn),
        (9.5, 10.5, "speed_change"),
        (10.5, 12.0, turn),
        (12.0, 13.0, "crease"),
        (13.0, 15.0, "slope"),
        (15.0, 16.0, "crease"),
        (16.0, 19.0, "flat_straight"),
        (19.0, DURATION, "stop"),
    ]


PHASE_NAMES = (
    "startup",
    "slope",
    "crease",
    "speed_change",
    "flat_turn",
    "flat_straight",
    "push",
    "stop",
    "after_stop",
)


def phase_metrics(tr: dict, scenario: str) -> dict:
    """metrics.json "phases" of the fixture trace (the keys of docs/outputs.md)."""
    t = tr["t"]
    out = {}
    for name in PHASE_NAMES:
        sel = np.zeros(len(t), dtype=bool)
        for t0, t1, p in fixture_phases(scenario):
            if p == name:
                sel |= (t >= t0 - 1e-9) & (t < t1 - 1e-9)
        if not sel.any():
            out[name] = None
            continue
        moving = sel & (tr["v_r0"] > 0)
        err = lambda k: tr[k][sel] - tr["theta_true"][sel]  # noqa: E731
        out[name] = {
            "duration_s": float(sel.sum() * DT),
            "rms_e1": rms(tr["e1"][sel]),
            "rms_e2": rms(tr["e2"][sel]),
            "rms_e3": rms(tr["e3"][sel]),
            "max_abs_e1": float(np.max(np.abs(tr["e1"][sel]))),
            "max_abs_e2": float(np.max(np.abs(tr["e2"][sel]))),
            "max_abs_e3": float(np.max(np.abs(tr["e3"][sel]))),
            "ground_speed_rms_error": (
                rms((tr["ground_speed"] - tr["v_r0"])[moving]) if moving.any() else None
            ),
            "pitch_rmse": rms(err("theta_hat")),
            "pitch_rmse_kf": rms(err("theta_kf")),
            "pitch_rmse_accel": rms(err("theta_accel")),
            "pitch_rmse_gyro": rms(err("theta_gyro")),
            "pitch_rmse_incl": rms(err("theta_kf")),
            "max_abs_pitch_error_kf": float(np.max(np.abs(err("theta_kf")))),
            "time_outside_polytope": float(np.sum(tr["outside_polytope"][sel]) * DT),
        }
    return out


def metrics_from_trace(tr: dict, meta: dict, scenario: str = "paper_ramps") -> dict:
    """The metrics of docs/outputs.md, computed from the trace."""
    t = tr["t"]
    slope = np.abs(tr["theta_true"]) > math.radians(2.0)
    ok = (np.abs(tr["e1"]) < 0.02) & (np.abs(tr["e2"]) < 0.02) & (np.abs(tr["e3"]) < 0.02)
    end = PUSH[1]
    bad_after = np.flatnonzero((t >= end) & ~ok)
    if bad_after.size == 0:
        recovery = 0.0
    elif bad_after[-1] + 1 < len(t):
        recovery = float(t[bad_after[-1] + 1] - end)
    else:
        recovery = None
    wall = 0.01
    duration = float(t[-1] + DT)
    return {
        **meta,
        "duration_s": duration,
        "rms_e1": rms(tr["e1"]),
        "rms_e2": rms(tr["e2"]),
        "rms_e3": rms(tr["e3"]),
        "max_abs_e2": float(np.max(np.abs(tr["e2"]))),
        "ground_speed_rms_error": (
            rms((tr["ground_speed"] - tr["v_r0"])[slope]) if slope.any() else None
        ),
        "pitch_rmse": rms(tr["theta_hat"] - tr["theta_true"]),
        "pitch_rmse_kf": rms(tr["theta_kf"] - tr["theta_true"]),
        "pitch_rmse_accel": rms(tr["theta_accel"] - tr["theta_true"]),
        "pitch_rmse_gyro": rms(tr["theta_gyro"] - tr["theta_true"]),
        "time_outside_polytope": float(np.sum(tr["outside_polytope"]) * DT),
        "recovery_time": recovery,
        "wall_time_s": wall,
        "real_time_factor": duration / wall,
        "reference_end": duration,
        "metric_span_s": duration,
        "phase_intervals": [list(p) for p in fixture_phases(scenario)],
        "phases": phase_metrics(tr, scenario),
    }


def write_run(
    run_dir: Path,
    scenario: str,
    controller: str,
    compensated: bool,
    estimator: str,
    profile: dict = HOLDS,
    seed: int = 1,
    drop_column: str | None = None,
) -> dict:
    """Writes trace.csv, imu.csv and metrics.json into run_dir; returns the metrics."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    tr = make_trace(scenario, controller, compensated, estimator, profile, seed)
    meta = {
        "scenario": scenario,
        "controller": controller,
        "estimator": estimator,
        "tilt_compensation": compensated,
        "pose_source": "truth",
        "seed": seed,
        "kalman_q": profile.get("kalman", DEFAULT_KALMAN)["q"],
        "kalman_r": profile.get("kalman", DEFAULT_KALMAN)["r"],
    }
    metrics = metrics_from_trace(tr, meta, scenario)
    cols = [c for c in COLUMNS if c != drop_column]
    data = np.column_stack([tr[c] for c in cols])
    np.savetxt(
        run_dir / "trace.csv", data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g"
    )
    n = len(tr["t"])
    g = 9.81
    imu = np.column_stack(
        [
            tr["t"],
            g * np.sin(tr["theta_true"]),
            np.zeros(n),
            g * np.cos(tr["theta_true"]),
            np.zeros(n),
            -np.gradient(tr["theta_true"], DT),
            tr["omega_r"],
        ]
    )
    np.savetxt(
        run_dir / "imu.csv",
        imu,
        delimiter=",",
        header="t,ax,ay,az,gx,gy,gz",
        comments="",
        fmt="%.9g",
    )
    with open(run_dir / "metrics.json", "w", encoding="utf-8") as f:
        json.dump(metrics, f, indent=2)
    return metrics


DESIGN = [(c, m, "kf") for c in ("lpv", "nonlinear", "linear") for m in (True, False)] + [
    ("lpv", True, e) for e in ("accel", "gyro", "truth")
]


def run_name(controller: str, compensated: bool, estimator: str) -> str:
    return f"{controller}-{'comp' if compensated else 'nocomp'}-{estimator}"


def write_calibration(path: Path, cal: dict = CALIBRATION) -> Path:
    """A calibration YAML in lpv_calibrate's format (config/calibration/example.yaml)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lo, hi = cal["nis_bounds_95"]
    path.write_text(
        "kalman:\n"
        f"  q: {cal['q']!r}\n  r: {cal['r']!r}\n  initial_bias: {cal['initial_bias']!r}\n"
        "standard_errors:\n" + "".join(f"  {k}: {v!r}\n" for k, v in cal["se"].items()) + "fit:\n"
        f"  log_likelihood: 16049.1\n  nis_mean: {cal['nis_mean']!r}\n"
        f"  nis_bounds_95: [{lo!r}, {hi!r}]\n"
        f"  nis_consistent: {'true' if lo <= cal['nis_mean'] <= hi else 'false'}\n"
        "  samples: 5799\n  converged: true\n  identified: true\n"
    )
    return path


def write_matrix(
    runs_dir: Path,
    profile: dict = HOLDS,
    scenarios=("paper_ramps", "paper_curve"),
    extra_ours: bool = False,
    calibrated: dict | None = None,
) -> list:
    """The 2 x 9 design (plus lpv-ours-comp-kf; plus lpv-comp-kfcal with the `calibrated` profile
    and RUNS/../calibration/calibration.yaml); returns [(scenario, run name)]."""
    written = []
    for s in scenarios:
        design = DESIGN + ([("lpv-ours", True, "kf")] if extra_ours else [])
        for i, (c, m, e) in enumerate(design):
            name = run_name(c, m, e)
            write_run(Path(runs_dir) / s / name, s, c, m, e, profile, seed=1 + i)
            written.append((s, name))
        if calibrated is not None:
            # Same seed as the baseline lpv-comp-kf: only the profile differs.
            write_run(Path(runs_dir) / s / "lpv-comp-kfcal", s, "lpv", True, "kf", calibrated, 1)
            written.append((s, "lpv-comp-kfcal"))
    if calibrated is not None:
        write_calibration(Path(runs_dir).parent / "calibration" / "calibration.yaml")
    return written


FAKE_SIM = r'''#!{python}
"""Fake lpv_sim for the reproduce.py tests: writes synthetic outputs, or fails on request."""
import argparse, json, os, sys
sys.path.insert(0, {fixtures_dir!r})
import report_fixtures as rf

ap = argparse.ArgumentParser()
ap.add_argument("--scenario", required=True)
ap.add_argument("--controller", default="lpv", choices=["lpv", "nonlinear", "linear"])
ap.add_argument("--out", required=True)
ap.add_argument("--gains")
ap.add_argument("--estimator", default="kf", choices=["kf", "accel", "gyro", "truth"])
ap.add_argument("--no-tilt-compensation", action="store_true")
ap.add_argument("--pose-source", default="truth")
ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--duration", type=float)
ap.add_argument("--physics-dt", type=float)
ap.add_argument("--calibration")
ap.add_argument("--body-rate", action="store_true")
ap.add_argument("--wheel-slope", action="store_true")
ap.add_argument("--governor", choices=["on", "off"])
ap.add_argument("-q", "--quiet", action="store_true")
a = ap.parse_args()
name = rf.run_name(a.controller, not a.no_tilt_compensation, a.estimator)
scenario = os.path.splitext(os.path.basename(a.scenario))[0]
if not os.path.isfile(a.scenario):
    sys.exit(f"lpv_sim: cannot open scenario {{a.scenario}}")
if os.environ.get("FAKE_SIM_FAIL") == f"{{scenario}}/{{name}}" or (
        os.environ.get("FAKE_SIM_FAIL_SEED") == str(a.seed) and a.quiet):  # campaign runs: -q
    print("lpv_sim: physics blow-up at t = 3.25 s (non-finite chassis state)", file=sys.stderr)
    sys.exit(3)
if name == "lpv-comp-gyro":
    print(f"lpv_sim: warning: {{a.scenario}}: fake warning for the report", file=sys.stderr)
profile = rf.HOLDS
if "FAKE_SIM_PROFILE" in os.environ:
    profile = json.loads(os.environ["FAKE_SIM_PROFILE"])
if a.calibration:
    import yaml
    with open(a.calibration) as f:
        k = yaml.safe_load(f)["kalman"]
    profile = dict(rf.CALIBRATED_BETTER, kalman={{"q": k["q"], "r": k["r"]}})
compensated = not a.no_tilt_compensation
rf.write_run(a.out, scenario, a.controller, compensated, a.estimator, profile, a.seed)
if os.environ.get("FAKE_SIM_NAN") == f"{{scenario}}/{{name}}":
    rf.set_trace_cell(os.path.join(a.out, "trace.csv"), "wheel_right", 7, "-nan")
with open(os.path.join(a.out, "argv.json"), "w") as f:
    json.dump(sys.argv[1:], f)
'''


FAKE_CALIBRATE = r'''#!{python}
"""Fake lpv_calibrate for the reproduce.py tests: writes the fixture calibration, or fails."""
import argparse, json, os, sys
sys.path.insert(0, {fixtures_dir!r})
import report_fixtures as rf

ap = argparse.ArgumentParser()
ap.add_argument("--imu", required=True)
ap.add_argument("--out", required=True)
ap.add_argument("--skip", type=float, default=0.0)
a = ap.parse_args()
with open(os.path.join(os.path.dirname(a.out), "lpv_calibrate_argv.json"), "w") as f:
    json.dump(sys.argv[1:], f)
if not os.path.isfile(a.imu):
    sys.exit(f"lpv_calibrate: error: {{a.imu}}: cannot open")
if os.environ.get("FAKE_CAL_FAIL"):
    print(f"lpv_calibrate: error: {{a.imu}}: q and R are not separated (fake)", file=sys.stderr)
    print(f"lpv_calibrate: {{a.out}} not written (--force writes it anyway)", file=sys.stderr)
    sys.exit(3)
print(f"{{a.imu}}: 5799 samples, Ts = 0.01 s")
print(f"lpv_calibrate: warning: {{a.imu}}: fake warning for the report", file=sys.stderr)
rf.write_calibration(a.out)
'''


def write_fake_calibrate(path: Path, python: str) -> Path:
    path = Path(path)
    path.write_text(
        FAKE_CALIBRATE.format(python=python, fixtures_dir=str(Path(__file__).resolve().parent))
    )
    os.chmod(path, 0o755)
    return path


def write_fake_sim(path: Path, python: str) -> Path:
    path = Path(path)
    path.write_text(
        FAKE_SIM.format(python=python, fixtures_dir=str(Path(__file__).resolve().parent))
    )
    os.chmod(path, 0o755)
    return path


# ---------------------------------------------------------------------------------------------
# The robustness stage: fault runs (OUT/robustness/faults/<scenario>/<controller>/), its
# manifest and a campaign summary written by tools/lpv_campaign.py itself
# ---------------------------------------------------------------------------------------------

#: Two fault scenarios: (comment block, metrics.json additions). The dropout has an IMU fault
#: (pitch re-convergence), the push a disturbance (recovery time, from the trace's push).
FAULTS = {
    "imu_dropout": (
        "# Fault: IMU dropout for 2 s.\n# Expectation: the estimators coast, |e1| < 5 cm, and\n"
        "# the pitch re-converges within 4 s.\n",
        {
            "imu_faults": 1,
            "imu_gaps": 1,
            "pitch_reconvergence_time": 0.31,
            "max_abs_pitch_error_kf": 0.3125,
        },
    ),
    "big_push": (
        "# Fault: a 90 N push.\n# Expectation: no NaN, recovery within 6 s.\n",
        {
            "imu_faults": 0,
            "imu_gaps": 0,
            "pitch_reconvergence_time": None,
            "max_abs_pitch_error_kf": 0.6981,
        },
    ),
}
FAULT_CONTROLLERS = ("lpv", "nonlinear", "linear")


def set_trace_cell(trace: Path, column: str, row: int, text: str) -> None:
    """Replaces one cell of a trace.csv (row 0 = the first data row) by `text`, e.g. 'nan'."""
    lines = Path(trace).read_text().splitlines()
    col = lines[0].split(",").index(column)
    cells = lines[1 + row].split(",")
    cells[col] = text
    lines[1 + row] = ",".join(cells)
    Path(trace).write_text("\n".join(lines) + "\n")


def write_robustness(
    root: Path,
    nan: tuple = None,
    failed: tuple = None,
    campaign_seeds: int = 4,
    campaign_fail_seed: int = None,
    fuzz: str = "ok",
    fuzz_crash: str = None,
    malformed: str = "ok",
    malformed_fail: str = None,
) -> Path:
    """ROOT/robustness as reproduce.py writes it, for FAULTS x FAULT_CONTROLLERS; `nan` =
    (scenario, controller, column) gets one NaN cell in its trace.csv; `failed` = (scenario,
    controller) did not finish (no directory, an error in the manifest); the campaign's run
    files follow the fake of test_campaign.py and its summary is lpv_campaign.write_summary's
    (a failed run for seed `campaign_fail_seed` of every controller). `fuzz`: "ok" (the manifest
    points to ROOT/fuzz-build/fuzz-run/summary.json, fuzz_summary() as scripts/fuzz.sh writes it,
    finished FUZZ_FINISHED), "missing" (it points there, no file) or None (no manifest entry).
    `malformed`: "ok" (malformed_entry()), "skipped" or None (no manifest entry); `fuzz_crash` /
    `malformed_fail`: the loader that crashed / failed."""
    rob = Path(root) / "robustness"
    entries = _write_fault_runs(Path(root), rob, nan, failed)
    camp = _write_campaign(rob, campaign_seeds, campaign_fail_seed)
    failed_runs = 0 if campaign_fail_seed is None else len(FAULT_CONTROLLERS)
    manifest = {
        "jobs": 2,
        "fault_seed": 1,
        "faults_wall_time_s": 4.8,
        "campaign_wall_time_s": 91.5,
        "wall_time_s": 96.3,
        "faults": entries,
        "campaign": {
            "ok": failed_runs == 0,
            "out": str(camp),
            "returncode": 1 if failed_runs else 0,
            "runs": campaign_seeds * 3,
            "failed": failed_runs,
            "error": "lpv_campaign exited with status 1" if failed_runs else None,
        },
    }
    _add_bad_input(manifest, Path(root), fuzz, fuzz_crash, malformed, malformed_fail)
    (rob / "manifest.json").write_text(json.dumps(manifest, indent=2))
    return rob


def _write_fault_runs(root: Path, rob: Path, nan, failed) -> list:
    """write_robustness's fault runs (ROOT/robustness/faults/S/C) and their manifest entries."""
    scen_dir = root / "fault_scenarios"
    scen_dir.mkdir(parents=True, exist_ok=True)
    entries = []
    for s, (comment, extra) in FAULTS.items():
        sc_file = scen_dir / f"{s}.yaml"
        sc_file.write_text(comment + "robot: robot.yaml\nduration: 20.0\n")
        for c in FAULT_CONTROLLERS:
            run_dir = rob / "faults" / s / c
            entry = {
                "scenario": s,
                "scenario_file": str(sc_file),
                "controller": c,
                "seed": 1,
                "finished": True,
                "ok": True,
                "error": None,
                "run_dir": str(run_dir),
            }
            if failed == (s, c):
                entry.update(
                    finished=False,
                    ok=False,
                    returncode=3,
                    error="lpv_sim exited with status 3; stderr: lpv_sim: physics "
                    "blow-up at t = 3.25 s",
                )
                entries.append(entry)
                continue
            write_run(run_dir, s, c, True, "kf")
            m = json.loads((run_dir / "metrics.json").read_text())
            m.update(extra)
            (run_dir / "metrics.json").write_text(json.dumps(m, indent=2))
            if nan is not None and nan[:2] == (s, c):
                set_trace_cell(run_dir / "trace.csv", nan[2], 7, "nan")
                entry["ok"] = False
            entries.append(entry)
    return entries


def _write_campaign(rob: Path, campaign_seeds: int, campaign_fail_seed) -> Path:
    """write_robustness's campaign: run files as test_campaign.py's fake, the real summary."""
    from lpv_tracker_tools import campaign_stats
    from lpv_tracker_tools.atomic_file import write_text_atomically

    camp = rob / "campaign"
    for seed in range(1, campaign_seeds + 1):
        for k, c in enumerate(FAULT_CONTROLLERS, 1):
            res = {
                "controller": c,
                "seed": seed,
                "perturbation": {},
                "status": "ok",
                "metrics": {
                    "rms_e1": 0.001 * k * seed,
                    "rms_e2": 0.002 * k,
                    "max_abs_e2": 0.1 * k,
                    "recovery_time": 1.0 + k,
                    "pitch_reconvergence_time": None,
                },
            }
            if seed == campaign_fail_seed:
                res = {
                    "controller": c,
                    "seed": seed,
                    "status": "failed",
                    "error": "lpv_sim: physics blow-up (fake)",
                }
            write_text_atomically(camp / "runs" / c / f"seed_{seed:06d}.json", json.dumps(res))
    meta = {
        "scenario": "paper_ramps",
        "seeds": f"1..{campaign_seeds}",
        "controllers": list(FAULT_CONTROLLERS),
        "perturbations": "",
        "command": "lpv_campaign.py (fixture)",
    }
    campaign_stats.write_summary(camp, meta, no_plot=False)
    return camp


def _add_bad_input(manifest: dict, root: Path, fuzz, fuzz_crash, malformed, malformed_fail):
    """write_robustness's malformed-corpus and fuzz entries (and the fuzz summary file)."""
    if malformed == "skipped":
        manifest["malformed"] = {
            "skipped": "/b/tests/lpv_io_tests is not built",
            "ok": False,
            "loaders": {},
            "wall_time_s": 0.0,
        }
    elif malformed is not None:
        manifest["malformed"] = malformed_entry(malformed_fail)
    summary = root / "fuzz-build" / "fuzz-run" / "summary.json"
    if summary.exists():
        summary.unlink()
    if fuzz == "ok":
        write_fuzz_summary(summary, fuzz_summary(10, fuzz_crash))
    if fuzz is not None:
        manifest["fuzz"] = {
            "run_by_this_job": False,
            "summary_file": str(summary),
            "exists": summary.is_file(),
        }


# ---------------------------------------------------------------------------------------------
# Bad input: a fake lpv_io_tests (gtest JSON output of the malformed-corpus tests) and
# scripts/fuzz.sh's summary.json (BUILD/fuzz-run/summary.json, which the report quotes)
# ---------------------------------------------------------------------------------------------

LOADERS = ("gain", "robot", "scenario", "calibration")

FAKE_IO_TESTS = r'''#!{python}
"""Fake lpv_io_tests: the malformed-corpus tests in gtest's JSON format. FAKE_IO_FAIL=LOADER
fails that loader's EveryFileGivesTheExpectedConfigError; FAKE_IO_CRASH=1 aborts."""
import json, os, sys
loaders = {loaders!r}
filt = next(a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("--gtest_filter="))
out = next(a.split(":", 1)[1] for a in sys.argv[1:] if a.startswith("--gtest_output=json:"))
with open(os.path.join(os.path.dirname(out), "fake_io_argv.json"), "w") as f:
    json.dump(sys.argv[1:], f)
if os.environ.get("FAKE_IO_CRASH"):
    os.abort()
fail = os.environ.get("FAKE_IO_FAIL")
tests = []
for name in ("EveryFileGivesTheExpectedConfigError", "CoversEveryCategory",
             "OtherLoadersGiveOnlyConfigErrors"):
    for lo in loaders:
        t = {{"name": f"{{name}}/{{lo}}", "value_param": f'"{{lo}}"', "status": "RUN",
             "result": "COMPLETED", "classname": "Loaders/MalformedCorpus"}}
        if fail == lo and name.startswith("Every"):
            t["failures"] = [{{"failure": "test_malformed_corpus.cpp:123\nValue of: failure.empty()"
                              "\n  Actual: false\nhuge_x.yaml: loaded, expected a ConfigError on "
                              "'x'", "type": ""}}]
        tests.append(t)
doc = {{"tests": len(tests) + 1, "failures": int(bool(fail)), "name": "AllTests", "testsuites": [
    {{"name": "MalformedCorpus", "testsuite": [{{"name": "MissingFileAndDirectoryAreConfigErrors",
                                               "status": "RUN", "result": "COMPLETED"}}]}},
    {{"name": "Loaders/MalformedCorpus", "testsuite": tests}}]}}
with open(out, "w") as f:
    json.dump(doc, f)
print(f"[  PASSED  ] {{len(tests) + 1 - bool(fail)}} tests.")
sys.exit(1 if fail else 0)
'''


def write_fake_io_tests(path: Path, python: str) -> Path:
    path = Path(path)
    path.write_text(FAKE_IO_TESTS.format(python=python, loaders=LOADERS))
    os.chmod(path, 0o755)
    return path


def corpus_counts(corpus: Path) -> dict:
    """{loader: (files, valid)} of a corpus, counted here independently of reproduce.py."""
    out = {}
    for lo in LOADERS:
        files = [f for f in (Path(corpus) / lo).iterdir() if f.is_file()]
        valid = sum(f.read_bytes().split(b"\n", 1)[0] == b"# expect: ok" for f in files)
        out[lo] = (len(files), valid)
    return out


#: finished_utc of fuzz_summary().
FUZZ_FINISHED = "2026-03-04T05:06:07Z"


def write_fuzz_summary(path: Path, doc: dict) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2))
    return path


def fuzz_summary(seconds: int = 10, crash: str = None) -> dict:
    """fuzz.sh's summary.json for LOADERS (loader i: 1000 (i + 1) exec/s); `crash` = a loader
    whose harness crashed after 1234 executions."""
    entries = []
    for i, lo in enumerate(LOADERS):
        bad = crash == lo
        entries.append(
            {
                "loader": lo,
                "harness": f"fuzz_{lo}_file",
                "status": "crash" if bad else "ok",
                "exit_code": 1 if bad else 0,
                "seconds": None if bad else seconds + 1,
                "wall_time_s": 0.5 if bad else seconds + 1.3,
                "executions": 1234 if bad else 1000 * (i + 1) * (seconds + 1),
                "exec_per_s": 1000 * (i + 1),
                "seed_corpus_files": 10 + i,
                "new_corpus_files": 2 * i,
                "crashes": 1 if bad else 0,
                "artifacts": ["crash-deadbeef"] if bad else [],
                "log": f"/x/{lo}/log",
            }
        )
    return {
        "tool": "scripts/fuzz.sh",
        "status": "failed" if crash else "ok",
        "finished_utc": FUZZ_FINISHED,
        "commit": "abc1234",
        "seconds_per_harness": seconds,
        "seed": 1,
        "sanitizers": "fuzzer,address,undefined",
        "max_len": 8192,
        "timeout_s": 10,
        "rss_limit_mb": 2048,
        "build": "/x",
        "loaders": entries,
    }


def malformed_entry(fail: str = None) -> dict:
    """reproduce.py's manifest entry of the malformed-corpus test on a corpus of LOADERS with
    10 + i malformed and 1 valid file each; `fail` = a loader whose test failed."""
    loaders = {}
    for i, lo in enumerate(LOADERS):
        loaders[lo] = {
            "files": 11 + i,
            "malformed": 10 + i,
            "valid": 1,
            "cross_fed": sum(11 + j for j in range(len(LOADERS)) if j != i),
            "expected_outcomes": fail != lo,
            "cross_fed_rejected": True,
            "categories_covered": True,
            "failures": ["huge_x.yaml: loaded, expected a ConfigError on 'x'"]
            if fail == lo
            else [],
        }
    return {
        "binary": "/b/tests/lpv_io_tests",
        "filter": "Loaders/MalformedCorpus.*:MalformedCorpus.*",
        "returncode": 1 if fail else 0,
        "wall_time_s": 0.4,
        "skipped": None,
        "ok": not fail,
        "crashed": False,
        "error": f"lpv_io_tests exited with status 1; failed: {fail}" if fail else None,
        "loaders": loaders,
        "tests": 13,
        "failed_tests": [f"Loaders/MalformedCorpus.EveryFileGivesTheExpectedConfigError/{fail}"]
        if fail
        else [],
    }


# ---------------------------------------------------------------------------------------------
# Plain runs with prescribed columns (the sections "Estimators" and "Slopes")
# ---------------------------------------------------------------------------------------------


def write_plain_run(run_dir: Path, columns: dict, metrics: dict = None) -> Path:
    """A run directory whose trace.csv has every column the report requires (zeros) plus, or
    overridden by, `columns` (equal-length arrays, "t" among them), and a metrics.json with
    every required key (null) plus `metrics`."""
    from lpv_tracker_tools.runs import METRIC_KEYS, TRACE_COLUMNS

    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    n = len(columns["t"])
    cols = {c: np.zeros(n) for c in TRACE_COLUMNS}
    cols.update({k: np.asarray(v, dtype=float) for k, v in columns.items()})
    names = list(cols)
    np.savetxt(
        run_dir / "trace.csv",
        np.column_stack([cols[c] for c in names]),
        delimiter=",",
        header=",".join(names),
        comments="",
        fmt="%.12g",
    )
    doc = {k: None for k in METRIC_KEYS}
    doc.update(metrics or {})
    (run_dir / "metrics.json").write_text(json.dumps(doc))
    return run_dir
