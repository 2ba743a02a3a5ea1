"""The inclination error of an orientation estimate, as the BROAD benchmark defines it.

Definition (D. Laidig, M. Caruso, A. Cereatti, T. Seel, "BROAD - A Benchmark for Robust Inertial
Orientation Estimation", Data 6(7), 2021, doi:10.3390/data6070072, section on error metrics; the
dataset's example_code/broad_utils.py): with unit quaternions q_imu (estimate) and q_opt
(optical reference), both mapping the sensor frame to the earth (ENU) frame,

    q_diff = q_imu * q_opt^-1                         (the error expressed in the earth frame)
    inclination error = 2 acos(sqrt(w^2 + z^2))       of q_diff = (w, x, y, z)  [rad]

i.e. the angle of the part of q_diff that is not a rotation about the vertical: the angle
between the vertical as the estimate and as the reference see it in the sensor frame, whatever
the heading. The RMSE is taken over the samples of the trial's movement phases, ignoring the
samples whose reference is missing (NaN). Re-implemented here from that definition.

Quaternions are numpy arrays (..., 4) ordered (w, x, y, z).
"""

from __future__ import annotations

import numpy as np


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b of (..., 4) arrays (broadcast)."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, float), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """The inverse of unit quaternions."""
    return np.asarray(q, float) * np.array([1.0, -1.0, -1.0, -1.0])


def normalized(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def earth_error_quaternion(q_est: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """q_est * q_ref^-1 of the normalised inputs: the error in the earth frame."""
    return normalized(quat_multiply(normalized(q_est), quat_conjugate(normalized(q_ref))))


def inclination_error(q_diff_earth: np.ndarray) -> np.ndarray:
    """2 acos(sqrt(w^2 + z^2)) of earth-frame error quaternions [rad]."""
    w, z = q_diff_earth[..., 0], q_diff_earth[..., 3]
    return 2.0 * np.arccos(np.clip(np.sqrt(w * w + z * z), 0.0, 1.0))


def inclination_rmse_deg(q_est: np.ndarray, q_ref: np.ndarray, movement: np.ndarray) -> float:
    """RMS of the inclination error over the samples where `movement` is true [deg]; samples
    with a NaN reference (optical markers lost) are left out. A non-finite estimate is not left
    out: it makes the result NaN, so an estimator that fails cannot score better for it."""
    q_ref = np.asarray(q_ref, float)
    use = np.asarray(movement, bool) & np.all(np.isfinite(q_ref), axis=-1)
    err = inclination_error(earth_error_quaternion(np.asarray(q_est, float)[use], q_ref[use]))
    return float(np.rad2deg(np.sqrt(np.mean(err * err))))


def reference_tilt_deg(q: np.ndarray) -> np.ndarray:
    """Angle between the sensor's z axis and the earth's vertical for sensor-to-earth
    quaternions [deg] (above 90: the sensor is upside down)."""
    q = normalized(q)
    x, y = q[..., 1], q[..., 2]
    return np.rad2deg(np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0)))


def quat_from_vertical(up_in_sensor: np.ndarray) -> np.ndarray:
    """A sensor-to-earth quaternion whose earth vertical is `up_in_sensor` (..., 3) (the unit
    vector of earth +z in the sensor frame), with an arbitrary heading: the shortest rotation
    taking that vector to +z. The inclination error does not depend on the heading."""
    g = np.asarray(up_in_sensor, float)
    g = g / np.linalg.norm(g, axis=-1, keepdims=True)
    # u -> v shortest arc: (1 + u.v, u x v) normalised; u = g, v = (0, 0, 1). Upside down
    # (g = -z, where that arc is undefined): half a turn about x.
    q = np.stack([1.0 + g[..., 2], g[..., 1], -g[..., 0], np.zeros_like(g[..., 0])], axis=-1)
    flipped = np.linalg.norm(q, axis=-1) < 1e-9
    q[flipped] = (0.0, 1.0, 0.0, 0.0)
    return normalized(q)


def vertical_from_roll_pitch(roll: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """Earth +z in the sensor frame for roll phi (ZYX, left side up) and pitch theta (nose up,
    the paper's sign, docs/design.md section 2): (sin theta, cos theta sin phi, cos theta cos
    phi)."""
    roll, pitch = np.asarray(roll, float), np.asarray(pitch, float)
    return np.stack(
        [np.sin(pitch), np.cos(pitch) * np.sin(roll), np.cos(pitch) * np.cos(roll)], axis=-1
    )
