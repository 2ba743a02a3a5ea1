"""Eigenvalue verification of a gain on the inclined-plane model (slope_model.py) over a
(v_r0, theta, omega_r) grid: the figures of verification.py (worst Re, |lambda|, angle and,
with ts, the ZOH spectral radius), computed for A_s - D(theta) B K with K as the controller
applies it (slope_model.applied_gain). include/lpv_tracker/region_verifier.hpp's
verify_slope_region computes the same figures.
"""

from __future__ import annotations

import math
import time
from typing import Optional

import numpy as np

from .model import Region
from .slope_model import applied_gain, row_scales, scaled_b, slope_a_matrices
from .verification import Verification, grid_values


def verify_slope(
    gain,
    region: Region,
    p_range,
    theta_max_deg: float,
    omega_range=(0.0, 0.0),
    omega_command: str = "body-rate",
    n_p: int = 101,
    n_theta: int = 61,
    n_omega: int = 21,
    ts: Optional[float] = None,
) -> Verification:
    """Figures over v_r0 in p_range x theta in [-theta_max, theta_max] x omega_r in omega_range.
    The *_at tuples are (v_r0 [m/s], theta [deg], omega_r [rad/s]); n_omega in the result
    and n_omega count the v_r0 and omega_r values; res.n_theta the theta values."""
    t0 = time.perf_counter()
    vs = grid_values(p_range[0], p_range[1], n_p)
    ths = grid_values(-theta_max_deg, theta_max_deg, n_theta)
    ws = grid_values(omega_range[0], omega_range[1], n_omega)
    vv, tt, ww = (x.ravel() for x in np.meshgrid(vs, ths, ws, indexing="ij"))
    theta = np.radians(tt)
    c, g3, wf = row_scales(theta, omega_command)
    a = slope_a_matrices(vv, ww, wf)
    bd = scaled_b(c, np.broadcast_to(g3, c.shape))
    k = applied_gain(gain, vv, theta)
    ev = np.linalg.eigvals(a - bd @ k)
    re = ev.real.max(axis=1)
    mod = np.abs(ev).max(axis=1)
    ang = np.degrees(np.arctan2(np.abs(ev.imag), -ev.real)).max(axis=1)

    def at(i):
        return (float(vv[i]), float(tt[i]), float(ww[i]))

    ir, im_, ia = int(np.argmax(re)), int(np.argmax(mod)), int(np.argmax(ang))
    res = Verification(
        n_p=len(vs),
        n_omega=len(ws),
        worst_real_part=float(re[ir]),
        worst_real_at=at(ir),
        worst_modulus=float(mod[im_]),
        worst_modulus_at=at(im_),
        worst_angle_deg=float(ang[ia]),
        worst_angle_at=at(ia),
    )
    res.n_theta = len(ths)
    v = res.violations
    if not math.isfinite(res.worst_real_part) or not res.worst_real_part < 0:
        v.append(f"unstable: max Re = {res.worst_real_part:.6g} >= 0")
    if region.strip_h is not None and not res.worst_real_part < region.strip_h:
        v.append(f"strip: max Re = {res.worst_real_part:.6g} >= h = {region.strip_h:g}")
    if region.disk_r is not None and not res.worst_modulus < region.disk_r:
        v.append(f"disk: max |lambda| = {res.worst_modulus:.6g} >= r = {region.disk_r:g}")
    if region.cone_deg is not None and not res.worst_angle_deg < region.cone_deg:
        v.append(f"cone: max angle = {res.worst_angle_deg:.6g} deg >= phi = {region.cone_deg:g}")
    if ts is not None:  # ZOH: expm([[A, DB], [0, 0]] ts) = [[Ad, Bd], [0, I]]
        aug = np.zeros((a.shape[0], 5, 5))
        aug[:, :3, :3] = a
        aug[:, :3, 3:] = bd
        phi = _expm(aug * ts)
        rho = np.abs(np.linalg.eigvals(phi[:, :3, :3] - phi[:, :3, 3:] @ k)).max(axis=1)
        i = int(np.argmax(rho))
        res.ts, res.discrete_spectral_radius, res.discrete_at = float(ts), float(rho[i]), at(i)
        if not rho[i] < 1:
            v.append(f"sampled loop (ZOH, ts={ts:g} s): spectral radius = {rho[i]:.6g} >= 1")
    res.verify_s = time.perf_counter() - t0
    return res


def _expm(m: np.ndarray) -> np.ndarray:
    """Batched matrix exponential: the Taylor series to order 18 when every ||m||_1 <= 0.5
    (remainder below 1e-21; a control period's [[A, DB], [0, 0]] ts is about 0.03), else
    scipy.linalg.expm (which is slow on a large stack)."""
    if np.abs(m).sum(axis=1).max() > 0.5:
        import scipy.linalg  # only here: the report's pole table needs no scipy (issue 18)

        return scipy.linalg.expm(m)
    out = np.broadcast_to(np.eye(m.shape[-1]), m.shape).copy()
    term = out.copy()
    for k in range(1, 19):
        term = term @ m / k
        out += term
    return out


def summary(ver: Verification) -> str:
    def at(op):
        return f"(v_r0={op[0]:.6g} m/s, theta={op[1]:.6g} deg, omega_r={op[2]:.6g} rad/s)"

    s = (
        f"worst Re = {ver.worst_real_part:.6g} 1/s at {at(ver.worst_real_at)}; "
        f"worst |lambda| = {ver.worst_modulus:.6g} 1/s at {at(ver.worst_modulus_at)}; "
        f"worst angle = {ver.worst_angle_deg:.6g} deg at {at(ver.worst_angle_at)}"
    )
    if ver.ts is not None:
        s += (
            f"; ZOH ts={ver.ts:g} s spectral radius = {ver.discrete_spectral_radius:.6g}"
            f" at {at(ver.discrete_at)}"
        )
    return s
