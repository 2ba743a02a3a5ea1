"""Linearised tracking-error model on an inclined plane (docs/design.md section 3.10).

The robot drives on a plane pitched by theta along its heading (zero roll), the controller is
eq. (8) with the feedforward of eq. (11) (tilt mode feedforward_only) and K = K(q). The error of
eq. (6) is measured in the horizontal XY plane; linearised about e = 0:

  e' = A_s e - D(theta) B K(q) e,   c = cos(theta), d = 1 / cos(theta)
  A_s = [[0, w_g, 0], [-w_g, 0, v_r0], [0, 0, 0]]      v_r0 = the reference's ground speed [m/s]
  D(theta) = diag(c, 1, g3)                          (the middle entry meets B's zero row)

  omega_command "body-rate" (today's core: omega is sent as the body z rate, psi' = omega / c):
      w_g = omega_r / c, g3 = 1 / c;
  omega_command "yaw-rate" (omega converted to the body rate omega_z = psi' c before sending):
      w_g = omega_r, g3 = 1.

Gains: a one-parameter schedule K(p) = K0 + p K1 is applied at p = v_r0 / c (eq. 11, clamped
to [p_min, p_max]); the slope-aware schedule K(v_r0, c) = K0 + v_r0 K1 + c K2 at (v_r0, c),
each clamped into its range ([p_min, p_max] and [cos(theta_max), 1]).
"""

from __future__ import annotations

import math

import numpy as np

OMEGA_COMMANDS = ("body-rate", "yaw-rate")


def row_scales(theta: np.ndarray, omega_command: str) -> tuple:
    """(c, g3, w_factor) arrays: the factors on B's rows 1 and 3 and on omega_r in A_s."""
    c = np.cos(np.asarray(theta, dtype=float))
    if omega_command == "body-rate":
        return c, 1.0 / c, 1.0 / c
    if omega_command == "yaw-rate":
        one = np.ones_like(c)
        return c, one, one
    raise ValueError(f"unknown omega_command {omega_command!r}")


def slope_a_matrices(v_r0: np.ndarray, omega_r: np.ndarray, w_factor: np.ndarray) -> np.ndarray:
    """Stack of A_s, shape (n, 3, 3)."""
    v_r0 = np.asarray(v_r0, dtype=float)
    n = v_r0.shape[0]
    wg = np.broadcast_to(np.asarray(omega_r, dtype=float) * w_factor, (n,))
    a = np.zeros((n, 3, 3))
    a[:, 0, 1] = wg
    a[:, 1, 0] = -wg
    a[:, 1, 2] = v_r0
    return a


def scaled_b(c: np.ndarray, g3: np.ndarray) -> np.ndarray:
    """Stack of D(theta) B, shape (n, 3, 2)."""
    c = np.asarray(c, dtype=float)
    b = np.zeros((c.shape[0], 3, 2))
    b[:, 0, 0] = c
    b[:, 2, 1] = g3
    return b


def applied_gain(gain, v_r0: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The K the controller applies at (v_r0, theta), shape (n, 2, 3); gain has k0, k1, p_min,
    p_max and, when slope-aware, k2 and theta_max_deg (else k2 is None)."""
    v_r0 = np.asarray(v_r0, dtype=float)
    c = np.cos(np.asarray(theta, dtype=float))
    k0, k1 = np.asarray(gain.k0), np.asarray(gain.k1)
    if getattr(gain, "k2", None) is None:
        p = np.clip(v_r0 / c, gain.p_min, gain.p_max)  # eq. (11), GainSchedule::at
        return k0[None] + p[:, None, None] * k1[None]
    c_min = math.cos(math.radians(gain.theta_max_deg))
    p1 = np.clip(v_r0, gain.p_min, gain.p_max)
    p2 = np.clip(c, c_min, 1.0)
    k2 = np.asarray(gain.k2)
    return k0[None] + p1[:, None, None] * k1[None] + p2[:, None, None] * k2[None]


def closed_loops(gain, v_r0, theta, omega_r, omega_command: str) -> np.ndarray:
    """A_s - D(theta) B K at every point (1-D arrays of equal length, or omega_r scalar)."""
    c, g3, wf = row_scales(theta, omega_command)
    a = slope_a_matrices(v_r0, omega_r, wf)
    return a - scaled_b(c, np.broadcast_to(g3, c.shape)) @ applied_gain(gain, v_r0, theta)
