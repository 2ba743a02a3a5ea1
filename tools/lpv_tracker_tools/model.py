"""Linearised tracking-error model, eq. (10)/(12), and the D-region of section 3.1."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

# Input matrix of eq. (10): inputs (v_v, v_omega) act on e1' and e3'.
B = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])


def a_matrix(p: float, omega_r: float = 0.0) -> np.ndarray:
    """A(p, omega_r) of eq. (10)/(12); p = compensated feedforward speed v_r [m/s],
    omega_r = feedforward yaw rate [rad/s]."""
    return np.array([[0.0, omega_r, 0.0], [-omega_r, 0.0, p], [0.0, 0.0, 0.0]])


def a_matrices(p: np.ndarray, omega_r: np.ndarray) -> np.ndarray:
    """Stack of A(p_i, omega_i), shape (n, 3, 3), for 1-D arrays p and omega_r of length n."""
    n = p.shape[0]
    a = np.zeros((n, 3, 3))
    a[:, 0, 1] = omega_r
    a[:, 1, 0] = -omega_r
    a[:, 1, 2] = p
    return a


@dataclass(frozen=True)
class Region:
    """D-region: intersection of the constraints given (None = not imposed).

    strip_h  [1/s]  all poles left of Re = h, h < 0             (eq. 17)
    disk_r   [1/s]  all poles inside |lambda| < r, r > 0         (eq. 19)
    cone_deg [deg]  all poles within +-phi of the negative real axis, 0 < phi < 90 (eq. 18)
    """

    strip_h: Optional[float] = None
    disk_r: Optional[float] = None
    cone_deg: Optional[float] = None

    def problems(self) -> list[tuple[str, str]]:
        """(field, message) for each invalid field; empty when valid."""
        out = []
        if self.strip_h is None and self.disk_r is None and self.cone_deg is None:
            out.append(("region", "give at least one of strip, disk, cone"))
        if self.strip_h is not None and not (math.isfinite(self.strip_h) and self.strip_h < 0):
            out.append(("strip_h", f"must be finite and < 0 [1/s], got {self.strip_h!r}"))
        if self.disk_r is not None and not (math.isfinite(self.disk_r) and self.disk_r > 0):
            out.append(("disk_r", f"must be finite and > 0 [1/s], got {self.disk_r!r}"))
        if self.cone_deg is not None and not (
            math.isfinite(self.cone_deg) and 0 < self.cone_deg < 90
        ):
            out.append(("cone_deg", f"must be in (0, 90) [deg], got {self.cone_deg!r}"))
        return out

    def describe(self) -> str:
        parts = []
        if self.strip_h is not None:
            parts.append(f"strip Re < {self.strip_h:g}")
        if self.disk_r is not None:
            parts.append(f"disk |lambda| < {self.disk_r:g}")
        if self.cone_deg is not None:
            parts.append(f"cone {self.cone_deg:g} deg")
        return ", ".join(parts) if parts else "(none)"

    def obviously_empty(self) -> bool:
        """True when the strip lies entirely outside the disk (no point satisfies both)."""
        return self.strip_h is not None and self.disk_r is not None and self.disk_r <= -self.strip_h


def gain_at(
    k0: np.ndarray, k1: np.ndarray, p_min: float, p_max: float, p: np.ndarray
) -> np.ndarray:
    """K(p) = K0 + p_used K1 with p clamped into [p_min, p_max], as the C++ GainSchedule::at
    applies it. p: 1-D array [m/s]; returns shape (n, 2, 3)."""
    p_used = np.clip(np.asarray(p, dtype=float), p_min, p_max)
    return k0[None, :, :] + p_used[:, None, None] * k1[None, :, :]
