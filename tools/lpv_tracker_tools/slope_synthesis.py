"""Slope-aware D-stability synthesis (docs/design.md section 3.10): the gain
K(v_r0, c) = K0 + v_r0 K1 + c K2, c = cos(theta), for the inclined-plane model of slope_model.py.

With W common and Y(v_r0, c) = Y0 + v_r0 Y1 + c Y2, Y2 = [0; y2] (K2's v row is zero), the
region LMIs of synthesis.region_lmis use

  M = A_s(v_r0, omega_r) W - [c (Y0 + v_r0 Y1)_v ; 0 ; row3]
  body-rate: row3 = d (Y0 + v_r0 Y1)_omega + y2, omega_r d in A_s   (d c = 1 on the model)
  yaw-rate:  row3 = (Y0 + v_r0 Y1)_omega + c y2,  omega_r in A_s

M is affine in (c, d) for fixed (v_r0, omega_r), and affine in v_r0 and in omega_r separately,
so lambda_max of each LMI is convex along each group and its maximum over the product set is
at a vertex. The set of (c, d) = (cos theta, 1 / cos theta), |theta| <= theta_max, is the convex
curve d = 1 / c on [c_m, 1], c_m = cos(theta_max), which lies in the triangle of its chord and
its two end tangents: (c_m, 1 / c_m), (1, 1), (2 c_m / (1 + c_m), 2 / (1 + c_m)). So the LMIs at
the 2 x 3 (v_r0, triangle) vertices (x 2 with an omega_r range) hold on every slope in the
range. With yaw-rate only c appears: 2 x 2 vertices.
"""

from __future__ import annotations

import math
import time

import cvxpy as cp
import numpy as np

from .model import Region, a_matrix
from .synthesis import (
    Design,
    SynthesisError,
    _affine,
    _matrix,
    _solve,
    region_lmis,
    solver_version,
)

_IU = np.triu_indices(3)
N_X = 21  # W upper triangle (6), Y0 (6), Y1 (6), y2 (3)


def slope_vertices(theta_max_deg: float, omega_command: str) -> list:
    """(c, d) vertices of the polytope that holds (cos theta, 1 / cos theta)."""
    cm = math.cos(math.radians(theta_max_deg))
    if omega_command == "yaw-rate":
        return [(cm, 1.0), (1.0, 1.0)]
    return [(cm, 1.0 / cm), (1.0, 1.0), (2.0 * cm / (1.0 + cm), 2.0 / (1.0 + cm))]


def vertices(p_range, omega_range, theta_max_deg, omega_command):
    """(v_r0, omega_r, c, d) vertices."""
    ps = sorted(set(float(x) for x in p_range))
    ws = sorted(set(float(x) for x in omega_range))
    return [
        (p, w, c, d)
        for p in ps
        for w in ws
        for c, d in slope_vertices(theta_max_deg, omega_command)
    ]


def unpack(x):
    x = np.asarray(x, dtype=float)
    w = np.zeros((3, 3))
    w[_IU] = x[:6]
    w = w + w.T - np.diag(np.diag(w))
    y2 = np.zeros((2, 3))
    y2[1] = x[18:21]
    return w, x[6:12].reshape(2, 3), x[12:18].reshape(2, 3), y2


def m_matrix(w, y0, y1, y2, v, om, c, d, omega_command):
    """M of the module docstring at one vertex."""
    y = y0 + v * y1
    by = np.zeros((3, 3))
    by[0] = c * y[0]
    if omega_command == "body-rate":
        by[2] = d * y[1] + y2[1]
        a = a_matrix(v, om * d)
    else:
        by[2] = y[1] + c * y2[1]
        a = a_matrix(v, om)
    return a @ w - by


def _blocks(region, verts, omega_command):
    def fun(x):
        w, y0, y1, y2 = unpack(x)
        out = []
        for v, om, c, d in verts:
            m = m_matrix(w, y0, y1, y2, v, om, c, d, omega_command)
            out += [lmi for _, lmi in region_lmis(region, w, m)]
        out.append(np.eye(3) - w)  # normalisation W >= I
        return out

    return fun


def synthesise_slope(
    p_range,
    omega_range,
    theta_max_deg: float,
    region: Region,
    omega_command: str = "body-rate",
    solver: str = "CLARABEL",
    margin: float = 1e-4,
) -> Design:
    """Feasibility design over v_r0 in p_range (p_min < p_max), omega_r in omega_range and
    |theta| <= theta_max_deg; returns a Design whose k2 / y2 attributes hold K2 / Y2."""
    t0 = time.perf_counter()
    verts = vertices(p_range, omega_range, theta_max_deg, omega_command)
    x = cp.Variable(N_X, name="x")
    parts = _affine(_blocks(region, verts, omega_command), N_X)
    cons = []
    for k, (f_mat, f0, m) in enumerate(parts):
        last = k == len(parts) - 1
        cons.append(_matrix(x, f_mat, f0, m) << (0 if last else -margin * np.eye(m)))
    status = _solve(cp.Problem(cp.Minimize(0), cons), solver)
    if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        raise SynthesisError("infeasible", f"LMIs infeasible (solver status {status})")
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or x.value is None:
        raise SynthesisError("solver", f"solver {solver} returned status {status}")
    w, y0, y1, y2 = unpack(x.value)
    wi = np.linalg.inv(w)
    cm = math.cos(math.radians(theta_max_deg))
    k0, k1, k2 = y0 @ wi, y1 @ wi, y2 @ wi
    norm = max(np.linalg.norm(k0 + p * k1 + c * k2, 2) for p in set(p_range) for c in (cm, 1.0))
    design = Design(
        k0=k0,
        k1=k1,
        w=w,
        y0=y0,
        y1=y1,
        solver_name=solver,
        solver_version=solver_version(solver),
        status=status,
        solve_s=time.perf_counter() - t0,
        gain_norm=float(norm),
    )
    design.k2, design.y2 = k2, y2
    design.vertices = len(verts)
    if status == cp.OPTIMAL_INACCURATE:
        design.notes.append("solver reported optimal_inaccurate (the checks decide)")
    return design


def certificate_max_eig(
    region: Region, p_range, omega_range, theta_max_deg, omega_command, w, y0, y1, y2
) -> tuple:
    """Largest eigenvalue over every vertex LMI and -lambda_min(W) (< 0: the certificate holds),
    and where it is attained."""
    worst, where = -float(np.linalg.eigvalsh(w)[0]), "W > 0"
    for v, om, c, d in vertices(p_range, omega_range, theta_max_deg, omega_command):
        m = m_matrix(w, y0, y1, y2, v, om, c, d, omega_command)
        for name, lmi in region_lmis(region, w, m):
            e = float(np.linalg.eigvalsh(lmi)[-1])
            if e > worst:
                worst = e
                where = f"{name} LMI at v_r0={v:g}, omega_r={om:g}, c={c:.6g}, d={d:.6g}"
    return worst, where
