"""Reference inclination estimators of lpv-broad-eval, run in Python on the converted IMU data
(FLU-like sensor frame, specific force [m/s^2], rate [rad/s], docs/design.md section 2):

- accelerometer alone: the vertical is a / |a| at every sample;
- a complementary filter with one time constant tau [s]: the vertical in the sensor frame is
  turned by the gyro (d g / dt = -omega x g, exact rotation over each step) and then pulled
  towards a / |a| by the fraction dt / (tau + dt);
- VQF in 6D mode (gyro + accelerometer; Laidig and Seel, Information Fusion 91, 2023), the
  PyPI package `vqf`, its causal (online) filter with default parameters.

Each returns sensor-to-earth quaternions (N, 4) (w, x, y, z) with an arbitrary heading.
"""

from __future__ import annotations

import math

import numpy as np

from .inclination_metric import quat_from_vertical


def accelerometer_alone(acc: np.ndarray) -> np.ndarray:
    return quat_from_vertical(acc)


def complementary_vertical(gyr: np.ndarray, acc: np.ndarray, dt: float, tau: float) -> np.ndarray:
    """The vertical (N, 3) of the one-time-constant complementary filter (module docstring),
    started from the first accelerometer sample."""
    k = dt / (tau + dt)
    out = np.empty_like(acc, dtype=float)
    a0 = acc[0]
    n0 = math.sqrt(a0[0] ** 2 + a0[1] ** 2 + a0[2] ** 2)
    gx, gy, gz = a0[0] / n0, a0[1] / n0, a0[2] / n0
    for i in range(len(acc)):
        wx, wy, wz = gyr[i]
        angle = math.sqrt(wx * wx + wy * wy + wz * wz) * dt
        if angle > 0.0:  # Rodrigues: rotate g by `angle` about -omega / |omega|
            ux, uy, uz = -wx * dt / angle, -wy * dt / angle, -wz * dt / angle
            c, s = math.cos(angle), math.sin(angle)
            dot = ux * gx + uy * gy + uz * gz
            cx, cy, cz = uy * gz - uz * gy, uz * gx - ux * gz, ux * gy - uy * gx
            gx, gy, gz = (
                gx * c + cx * s + ux * dot * (1 - c),
                gy * c + cy * s + uy * dot * (1 - c),
                gz * c + cz * s + uz * dot * (1 - c),
            )
        ax, ay, az = acc[i]
        na = math.sqrt(ax * ax + ay * ay + az * az)
        if na > 1.0:  # a usable accelerometer sample [m/s^2] (the estimators' rule)
            gx += k * (ax / na - gx)
            gy += k * (ay / na - gy)
            gz += k * (az / na - gz)
        ng = math.sqrt(gx * gx + gy * gy + gz * gz)
        gx, gy, gz = gx / ng, gy / ng, gz / ng
        out[i] = (gx, gy, gz)
    return out


def complementary(gyr: np.ndarray, acc: np.ndarray, dt: float, tau: float) -> np.ndarray:
    return quat_from_vertical(complementary_vertical(gyr, acc, dt, tau))


def vqf_6d(gyr: np.ndarray, acc: np.ndarray, dt: float) -> np.ndarray:
    """VQF's 6D quaternion (online filter, default parameters)."""
    from vqf import VQF  # imported here: the rest of the tools work without it

    f = VQF(dt)
    out = f.updateBatch(np.ascontiguousarray(gyr, float), np.ascontiguousarray(acc, float))
    return np.asarray(out["quat6D"], float)
