"""Eigenvalue re-verification of a gain schedule on a dense (p, omega_r) grid.

Figures over all grid points and closed-loop poles lambda of A(p, omega_r) - B K(p), the same
as include/lpv_tracker/region_verifier.hpp computes:
  worst_real_part = max Re(lambda)                                    [1/s]
  worst_modulus   = max |lambda|                                      [1/s]
  worst_angle_deg = max atan2(|Im(lambda)|, -Re(lambda)) in degrees   [deg]
                    (0 for a stable real pole, 90 on the imaginary axis, 180 unstable real)
  discrete_spectral_radius (with a control period ts): max over the grid of the spectral
    radius of Ad - Bd K(p), the zero-order-hold discretisation of the loop at period ts
    (Ad = expm(A ts), Bd = int_0^ts expm(A s) ds B).
Constraints are strict: max Re < h, max |lambda| < r, max angle < phi, and always max Re < 0
(a disk alone contains unstable poles), and spectral radius < 1 when ts is given.
K(p) is clamped into the schedule's [p_min, p_max], as GainSchedule::at does.
The grid matches VerificationGrid: n values spanning [a, b], p_i = a + (b - a) i / (n - 1),
the last one exactly b; one value when a == b.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .model import B, Region, a_matrices, gain_at


def grid_values(a: float, b: float, n: int) -> np.ndarray:
    if n <= 1 or a == b:
        return np.array([float(a)])
    i = np.arange(n, dtype=float)
    v = a + (b - a) * i / (n - 1)
    v[-1] = b
    return v


@dataclass
class Verification:
    n_p: int
    n_omega: int
    worst_real_part: float
    worst_real_at: tuple
    worst_modulus: float
    worst_modulus_at: tuple
    worst_angle_deg: float
    worst_angle_at: tuple
    ts: Optional[float] = None
    discrete_spectral_radius: Optional[float] = None
    discrete_at: Optional[tuple] = None
    violations: list = field(default_factory=list)
    verify_s: float = 0.0

    @property
    def passed(self) -> bool:
        return not self.violations

    def summary(self) -> str:
        def at(op):
            return f"(p={op[0]:.6g} m/s, omega_r={op[1]:.6g} rad/s)"

        s = (
            f"worst Re = {self.worst_real_part:.6g} 1/s at {at(self.worst_real_at)}; "
            f"worst |lambda| = {self.worst_modulus:.6g} 1/s at {at(self.worst_modulus_at)}; "
            f"worst angle = {self.worst_angle_deg:.6g} deg at {at(self.worst_angle_at)}"
        )
        if self.ts is not None:
            s += (
                f"; ZOH ts={self.ts:g} s spectral radius = {self.discrete_spectral_radius:.6g}"
                f" at {at(self.discrete_at)}"
            )
        return s


def verify(
    k0: np.ndarray,
    k1: np.ndarray,
    schedule_range,
    region: Region,
    p_range,
    omega_range,
    n_p: int = 101,
    n_omega: int = 21,
    ts: Optional[float] = None,
) -> Verification:
    """Evaluates the figures on n_p x n_omega points of p_range x omega_range (n_omega is 1 when
    the omega range is a single value). schedule_range = (p_min, p_max) of the gain file."""
    t0 = time.perf_counter()
    ps = grid_values(p_range[0], p_range[1], n_p)
    ws = grid_values(omega_range[0], omega_range[1], n_omega)
    pp, ww = np.meshgrid(ps, ws, indexing="ij")
    pp, ww = pp.ravel(), ww.ravel()
    k = gain_at(np.asarray(k0), np.asarray(k1), schedule_range[0], schedule_range[1], pp)
    a = a_matrices(pp, ww)
    acl = a - B[None, :, :] @ k
    ev = np.linalg.eigvals(acl)
    re = ev.real.max(axis=1)
    mod = np.abs(ev).max(axis=1)
    ang = np.degrees(np.arctan2(np.abs(ev.imag), -ev.real)).max(axis=1)
    ir, im_, ia = int(np.argmax(re)), int(np.argmax(mod)), int(np.argmax(ang))
    res = Verification(
        n_p=len(ps),
        n_omega=len(ws),
        worst_real_part=float(re[ir]),
        worst_real_at=(float(pp[ir]), float(ww[ir])),
        worst_modulus=float(mod[im_]),
        worst_modulus_at=(float(pp[im_]), float(ww[im_])),
        worst_angle_deg=float(ang[ia]),
        worst_angle_at=(float(pp[ia]), float(ww[ia])),
    )
    v = res.violations
    if not math.isfinite(res.worst_real_part) or not res.worst_real_part < 0:
        v.append(f"unstable: max Re = {res.worst_real_part:.6g} >= 0")
    if region.strip_h is not None and not res.worst_real_part < region.strip_h:
        v.append(f"strip: max Re = {res.worst_real_part:.6g} >= h = {region.strip_h:g}")
    if region.disk_r is not None and not res.worst_modulus < region.disk_r:
        v.append(f"disk: max |lambda| = {res.worst_modulus:.6g} >= r = {region.disk_r:g}")
    if region.cone_deg is not None and not res.worst_angle_deg < region.cone_deg:
        v.append(f"cone: max angle = {res.worst_angle_deg:.6g} deg >= phi = {region.cone_deg:g}")
    if ts is not None:
        # ZOH: expm([[A, B], [0, 0]] ts) = [[Ad, Bd], [0, I]].
        n = a.shape[0]
        aug = np.zeros((n, 5, 5))
        aug[:, :3, :3] = a
        aug[:, :3, 3:] = B
        import scipy.linalg  # only here: the report's pole table needs no scipy (issue 18)

        phi = scipy.linalg.expm(aug * ts)
        acl_d = phi[:, :3, :3] - phi[:, :3, 3:] @ k
        rho = np.abs(np.linalg.eigvals(acl_d)).max(axis=1)
        i = int(np.argmax(rho))
        res.ts = float(ts)
        res.discrete_spectral_radius = float(rho[i])
        res.discrete_at = (float(pp[i]), float(ww[i]))
        if not rho[i] < 1:
            v.append(f"sampled loop (ZOH, ts={ts:g} s): spectral radius = {rho[i]:.6g} >= 1")
    res.verify_s = time.perf_counter() - t0
    return res
