"""The physics campaign's draws (tools/lpv_campaign.py --physics, issue 17 part 5): one
perturbed world per seed, the plant's robot, terrain, IMU and start pose drawn uniformly within
the documented ranges of PHYSICS_RANGES, while the controllers keep the nominal robot model.

What the controller side assumes stays nominal: lpv_sim gets the nominal wheel radius and track
(--model-wheel-radius, --model-track: the command -> wheel speed conversion and the odometry)
and the nominal Kalman R (--kalman-r, eq. 25, from the scenario's nominal accelerometer noise).
The mounting error, the IMU biases, the mass, its centre, the friction, the torque limit, the
slopes and the start pose are not known to any controller in the first place.

Every value is drawn from a generator seeded by the seed alone (so every controller meets the
same world, and a seed always gives the same world), in the fixed order of PHYSICS_RANGES.
"""

from __future__ import annotations

import copy
import random

from . import campaign

#: name -> (low, high, unit, what). Factors ("_scale") multiply the nominal value; the others add
#: to it. Ranges: manufacturing and loading tolerances of a small robot like config/robots/
#: default.yaml, a consumer MEMS IMU mounted by hand, and the scenario's terrain within +-10 %.
PHYSICS_RANGES = {
    "mass_scale": (0.8, 1.3, "1", "chassis mass factor (payload)"),
    "com_dx": (-0.02, 0.02, "m", "chassis centre of mass, forward shift"),
    "com_dz": (-0.01, 0.015, "m", "chassis centre of mass, upward shift"),
    "wheel_radius_scale": (0.97, 1.03, "1", "true wheel radius / nominal (tyre wear, load)"),
    "track_scale": (0.97, 1.03, "1", "true wheel track / nominal (contact patch)"),
    "friction_scale": (0.85, 1.1, "1", "terrain and tyre friction factor"),
    "torque_scale": (0.7, 1.2, "1", "motor torque limit factor (battery, temperature)"),
    "mount_roll_deg": (-2.0, 2.0, "deg", "IMU mounting error, roll"),
    "mount_pitch_deg": (-2.0, 2.0, "deg", "IMU mounting error, pitch"),
    "mount_yaw_deg": (-2.0, 2.0, "deg", "IMU mounting error, yaw"),
    "imu_noise_scale": (0.5, 2.0, "1", "accelerometer and gyro noise std factor"),
    "accel_bias_x": (-0.1, 0.1, "m/s^2", "accelerometer bias added, x"),
    "accel_bias_y": (-0.1, 0.1, "m/s^2", "accelerometer bias added, y"),
    "accel_bias_z": (-0.1, 0.1, "m/s^2", "accelerometer bias added, z"),
    "gyro_bias_x": (-0.01, 0.01, "rad/s", "initial gyro bias added, x"),
    "gyro_bias_y": (-0.015, 0.015, "rad/s", "initial gyro bias added, y (pitch axis)"),
    "gyro_bias_z": (-0.01, 0.01, "rad/s", "initial gyro bias added, z"),
    "slope_scale": (0.9, 1.1, "1", "every terrain slope factor"),
    "offset_x": (-0.05, 0.05, "m", "start pose offset, forward"),
    "offset_y": (-0.05, 0.05, "m", "start pose offset, left"),
    "offset_psi_deg": (-5.0, 5.0, "deg", "start pose offset, heading"),
}

#: lpv_sim's kalman_r_from_accel_noise (src/sim/wiring.cpp): R = (sigma_a / g)^2, g = 9.81.
_G = 9.81


def draw_physics(seed: int) -> dict:
    """One world: every PHYSICS_RANGES entry uniform in [low, high] (module doc)."""
    rng = random.Random(f"lpv_campaign:physics:{seed}")
    return {name: lo + (hi - lo) * rng.random() for name, (lo, hi, _, _) in PHYSICS_RANGES.items()}


def apply_physics(scenario: dict, robot: dict, d: dict) -> tuple:
    """Perturbed deep copies of the scenario and robot mappings for the draw `d`."""
    base = {k: d[k] for k in ("slope_scale", "friction_scale", "imu_noise_scale", "mass_scale")}
    sc, rb = campaign.perturb_scenario(scenario, robot, base)
    com = [float(c) for c in rb["chassis"]["com"]]
    rb["chassis"]["com"] = [com[0] + d["com_dx"], com[1], com[2] + d["com_dz"]]
    w = rb["wheels"]
    w["radius"] = float(w["radius"]) * d["wheel_radius_scale"]
    w["track"] = float(w["track"]) * d["track_scale"]
    w["max_torque"] = float(w["max_torque"]) * d["torque_scale"]
    imu = sc["imu"]
    mount = [float(m) for m in imu.get("mounting_deg", [0.0, 0.0, 0.0])]
    imu["mounting_deg"] = [
        mount[0] + d["mount_roll_deg"],
        mount[1] + d["mount_pitch_deg"],
        mount[2] + d["mount_yaw_deg"],
    ]
    ab = [float(b) for b in imu["accel_bias"]]
    imu["accel_bias"] = [
        ab[0] + d["accel_bias_x"],
        ab[1] + d["accel_bias_y"],
        ab[2] + d["accel_bias_z"],
    ]
    gb = [float(b) for b in imu["gyro_bias"]]
    imu["gyro_bias"] = [
        gb[0] + d["gyro_bias_x"],
        gb[1] + d["gyro_bias_y"],
        gb[2] + d["gyro_bias_z"],
    ]
    off = copy.deepcopy(sc.get("initial_offset") or {})
    sc["initial_offset"] = {
        "x": float(off.get("x", 0.0)) + d["offset_x"],
        "y": float(off.get("y", 0.0)) + d["offset_y"],
        "psi_deg": float(off.get("psi_deg", 0.0)) + d["offset_psi_deg"],
    }
    return sc, rb


def nominal_controller_args(scenario: dict, robot: dict) -> list:
    """lpv_sim options that keep the controller side on the nominal (unperturbed) robot and
    IMU noise: wheel radius, track and the Kalman R of eq. (25)."""
    r = (float(scenario["imu"]["accel_noise_std"]) / _G) ** 2
    return [
        "--model-wheel-radius",
        repr(float(robot["wheels"]["radius"])),
        "--model-track",
        repr(float(robot["wheels"]["track"])),
        "--kalman-r",
        repr(max(r, 1e-8)),
    ]


def ranges_table() -> list:
    """Markdown rows (name, range, unit, what) of PHYSICS_RANGES, for summaries and docs."""
    return [
        [name, f"[{lo:g}, {hi:g}]", unit, what]
        for name, (lo, hi, unit, what) in PHYSICS_RANGES.items()
    ]
