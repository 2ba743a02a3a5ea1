"""Polytopic D-stability gain synthesis (paper section 3, docs/design.md section 3).

Find W = W^T > 0, Y0, Y1 (Y(p) = Y0 + p Y1) such that at every vertex (p, omega_r) of the
box [p_min, p_max] x [omega_min, omega_max], with M = A(p, omega_r) W - B Y(p):

  strip, eq. (17): M + M^T - 2 h W                                   < 0
  cone,  eq. (18): [[sin(phi)(M + M^T), cos(phi)(M - M^T)],
                    [cos(phi)(M^T - M), sin(phi)(M + M^T)]]          < 0
  disk,  eq. (19): [[-r W, M^T], [M, -r W]]                          < 0
  eq. (16) M + M^T < 0 (open left half-plane) when neither strip nor cone is given: the disk
  alone contains unstable poles.

Then K0 = Y0 W^-1, K1 = Y1 W^-1. M is affine in (p, omega_r) and W is common, so the LMIs at the
vertices hold on the whole box (convexity), hence the region holds for every p in the range.

Strict inequalities. The LMIs are homogeneous in (W, Y): any strictly feasible point can be
scaled so that W >= I, so we impose the normalisation W >= I (which also gives W > 0, eq. 15)
and each region LMI as "<= -margin I". With W >= I, margin m moves the certified pole bound
inwards by at least m / (2 lambda_max(W)) (strip) -- small, but it keeps the returned point
strictly inside despite the solver's tolerance. The eigenvalue verification decides anyway.

Objectives.
  feasibility: minimise 0, as the paper does (YALMIP + SeDuMi): the gain is whatever interior
    point the solver returns.
  min-gain: minimise g = max over p in [p_min, p_max] of ||K(p)||_2 (spectral norm, the largest
    wheel-command amplification of a tracking error), a non-convex function of (W, Y). We use
    the convex-concave procedure: since W^2 >= L_k(W) = W_k W + W W_k - W_k^2 (as
    (W - W_k)^2 >= 0), the LMI [[t I, Y(p)], [Y(p)^T, L_k(W)]] >= 0 at both p vertices implies
    K(p) K(p)^T = Y W^-2 Y^T <= Y L_k^-1 Y^T <= t I, i.e. ||K(p)||_2^2 <= t for all p in the
    range (affine in p). Minimising t with W_k = the previous W is convex; the previous point
    stays feasible with t = its own max ||K||^2, so g decreases monotonically (towards a
    local minimum: the problem is not convex). It starts from the feasibility solution and
    stops when an iteration lowers g by less than 0.1 %. An iterate is kept only if its exact g
    (||K(p)||_2 is convex in p, so its maximum is at p_min or p_max) is lower.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from importlib import metadata

import cvxpy as cp
import numpy as np

from .model import B, Region, a_matrix


class SynthesisError(Exception):
    """Synthesis did not produce a gain. kind is 'infeasible' or 'solver'."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind


@dataclass
class Design:
    k0: np.ndarray  # 2x3
    k1: np.ndarray  # 2x3 [per m/s]
    w: np.ndarray  # 3x3 certificate W
    y0: np.ndarray  # 2x3
    y1: np.ndarray  # 2x3
    solver_name: str
    solver_version: str
    status: str
    solve_s: float  # wall time: model build + canonicalisation + solver (+ CCP iterations) [s]
    iterations: int = 1  # convex problems solved
    gain_norm: float = 0.0  # max over p in [p_min, p_max] of ||K(p)||_2 (at a vertex: convex in p)
    notes: list = field(default_factory=list)


def vertices(p_range, omega_range):
    """Distinct vertices of the (p, omega_r) box."""
    ps = sorted(set(float(x) for x in p_range))
    ws = sorted(set(float(x) for x in omega_range))
    return [(p, w) for p in ps for w in ws]


def _sym(x):
    return (x + x.T) / 2


def region_lmis(region: Region, w_mat: np.ndarray, m: np.ndarray):
    """[(name, matrix)] of the region's LMIs (each must be < 0) for M = m, W = w_mat (numpy)."""
    s = m + m.T
    out = []
    if region.strip_h is not None:  # eq. (17)
        out.append(("strip", _sym(s - 2.0 * region.strip_h * w_mat)))
    if region.cone_deg is not None:  # eq. (18)
        phi = math.radians(region.cone_deg)
        sn, cs = math.sin(phi), math.cos(phi)
        out.append(("cone", _sym(np.block([[sn * s, cs * (m - m.T)], [cs * (m.T - m), sn * s]]))))
    if region.disk_r is not None:  # eq. (19)
        r = region.disk_r
        out.append(("disk", _sym(np.block([[-r * w_mat, m.T], [m, -r * w_mat]]))))
    if region.strip_h is None and region.cone_deg is None:  # eq. (16)
        out.append(("lyapunov", _sym(s)))
    return out


def solver_version(name: str) -> str:
    for dist in (name.lower(), name.lower().replace("_", "-")):
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            pass
    return "unknown"


def _solve(problem: cp.Problem, solver: str):
    try:
        with warnings.catch_warnings():  # "inaccurate" is reported as a status and a note
            warnings.simplefilter("ignore")
            problem.solve(solver=solver)
    except cp.error.SolverError as exc:
        raise SynthesisError("solver", f"solver {solver} failed: {exc}") from exc
    except Exception as exc:  # cvxpy raises plain errors for unsupported cones etc.
        raise SynthesisError("solver", f"solver {solver} failed: {exc}") from exc
    return problem.status


# Decision vector x = [upper triangle of W (6), Y0 row-major (6), Y1 row-major (6, scheduled
# only)]. Every LMI is affine in x; we build it numerically as F x + f (F from unit vectors) so
# that cvxpy compiles one affine map per LMI instead of an expression tree (4x faster).
_IU = np.triu_indices(3)


def _unpack(x, scheduled: bool):
    x = np.asarray(x, dtype=float)
    w = np.zeros((3, 3))
    w[_IU] = x[:6]
    w = w + w.T - np.diag(np.diag(w))
    y0 = x[6:12].reshape(2, 3)
    y1 = x[12:18].reshape(2, 3) if scheduled else np.zeros((2, 3))
    return w, y0, y1


def _affine(fun, n: int):
    """[(F, f, m)] with fun(x)[k] = reshape(F x + f, (m, m)) for fun affine in x (length n)."""
    base = fun(np.zeros(n))
    unit = [fun(e) for e in np.eye(n)]
    out = []
    for k, f0 in enumerate(base):
        cols = [(u[k] - f0).ravel(order="F") for u in unit]
        out.append((np.stack(cols, axis=1), f0.ravel(order="F"), f0.shape[0]))
    return out


def _matrix(x_var, f_mat, f0, m):
    return cp.reshape(f_mat @ x_var + f0, (m, m), order="F")


def _region_blocks(region, verts, scheduled):
    """fun(x) -> the region LMI matrices (each < 0) at every vertex, then I - W (<= 0)."""

    def fun(x):
        w, y0, y1 = _unpack(x, scheduled)
        out = []
        for p, om in verts:
            m = a_matrix(p, om) @ w - B @ (y0 + p * y1)
            out += [lmi for _, lmi in region_lmis(region, w, m)]
        out.append(np.eye(3) - w)  # normalisation W >= I (implies eq. 15)
        return out

    return fun


def _gain_blocks(w_k, p_values, scheduled):
    """fun(x) -> [[0, Y(p)], [Y(p)^T, L_k(W)]] per p, L_k(W) = W_k W + W W_k - W_k^2 (CCP)."""

    def fun(x):
        w, y0, y1 = _unpack(x, scheduled)
        lin = w_k @ w + w @ w_k - w_k @ w_k
        lin = (lin + lin.T) / 2
        return [
            np.block([[np.zeros((2, 2)), y0 + p * y1], [(y0 + p * y1).T, lin]]) for p in p_values
        ]

    return fun


def synthesise(
    p_range,
    omega_range,
    region: Region,
    objective: str = "feasibility",
    solver: str = "CLARABEL",
    margin: float = 1e-4,
    max_iterations: int = 30,
    rel_tol: float = 1e-3,
) -> Design:
    """Solves the LMIs of the module docstring. p_range = (p_min, p_max) [m/s],
    omega_range = (w_min, w_max) [rad/s]. p_min == p_max gives a fixed gain with Y1 = K1 = 0."""
    if objective not in ("feasibility", "min-gain"):
        raise ValueError(f"unknown objective {objective!r}")
    t0 = time.perf_counter()
    p_min, p_max = float(p_range[0]), float(p_range[1])
    scheduled = p_max > p_min
    x = cp.Variable(18 if scheduled else 12, name="x")
    cons = _region_constraints(x, region, (p_min, p_max), omega_range, scheduled, margin)
    status = _solve(cp.Problem(cp.Minimize(0), cons), solver)
    if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        raise SynthesisError("infeasible", f"LMIs infeasible (solver status {status})")
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or x.value is None:
        raise SynthesisError("solver", f"solver {solver} returned status {status}")
    p_values = sorted({p_min, p_max})
    x_val = np.array(x.value)
    best, notes, iterations = _max_gain_norm(x_val, scheduled, p_values), [], 1
    if objective == "min-gain":
        x_val, best, status, iterations = _minimise_gain(
            x,
            cons,
            x_val,
            best,
            status,
            scheduled,
            p_values,
            solver,
            max_iterations,
            rel_tol,
            notes,
        )
    if status == cp.OPTIMAL_INACCURATE:
        notes.append(
            "solver reported optimal_inaccurate (the certificate and eigenvalue checks decide)"
        )
    w_val, y0_val, y1_val = _unpack(x_val, scheduled)
    w_inv = np.linalg.inv(w_val)
    return Design(
        k0=y0_val @ w_inv,
        k1=y1_val @ w_inv if scheduled else np.zeros((2, 3)),
        w=w_val,
        y0=y0_val,
        y1=y1_val,
        solver_name=solver,
        solver_version=solver_version(solver),
        status=status,
        solve_s=time.perf_counter() - t0,
        iterations=iterations,
        gain_norm=best,
        notes=notes,
    )


def _region_constraints(x, region: Region, p_range, omega_range, scheduled: bool, margin: float):
    """The region LMIs at every vertex, each <= -margin I; the last block (I - W <= 0) <= 0."""
    parts = _affine(_region_blocks(region, vertices(p_range, omega_range), scheduled), x.size)
    cons = []
    for k, (f_mat, f0, m) in enumerate(parts):
        last = k == len(parts) - 1  # I - W <= 0, no margin needed
        cons.append(_matrix(x, f_mat, f0, m) << (0 if last else -margin * np.eye(m)))
    return cons


def _max_gain_norm(xv, scheduled: bool, p_values) -> float:
    """max over p in p_values of ||K(p)||_2 of the point xv."""
    w, y0, y1 = _unpack(xv, scheduled)
    wi = np.linalg.inv(w)
    return max(np.linalg.norm((y0 + p * y1) @ wi, 2) for p in p_values)


def _minimise_gain(
    x, cons, x_val, best, status, scheduled, p_values, solver, max_iterations, rel_tol, notes
) -> tuple:
    """The min-gain iteration (convex-concave, linearised at the last W) from the feasible point
    x_val; returns (x_val, gain norm, solver status, problems solved) of the accepted point and
    appends to notes why it stopped early."""
    iterations = 1
    t = cp.Variable(nonneg=True, name="t")
    t_block = np.zeros((5, 5))
    t_block[:2, :2] = np.eye(2)
    for _ in range(max_iterations):
        w_k = _unpack(x_val, scheduled)[0]
        ccp_cons = list(cons)
        for f_mat, f0, m in _affine(_gain_blocks(w_k, p_values, scheduled), x.size):
            ccp_cons.append(_matrix(x, f_mat, f0, m) + t * t_block >> 0)
        new_status = _solve(cp.Problem(cp.Minimize(t), ccp_cons), solver)
        iterations += 1
        if new_status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or x.value is None:
            notes.append(f"min-gain iteration stopped: solver status {new_status}")
            break
        cand = np.array(x.value)
        g = _max_gain_norm(cand, scheduled, p_values)
        if not g < best:  # solver noise: keep the previous point
            break
        improved = (best - g) / best
        x_val, best, status = cand, g, new_status
        if improved < rel_tol:
            break
    else:
        notes.append(f"min-gain stopped after {max_iterations} iterations")
    return x_val, best, status, iterations


def certificate_max_eig(region: Region, p_range, omega_range, w, y0, y1) -> tuple[float, str]:
    """Residual check of a certificate: the largest eigenvalue over all vertex LMIs (must be
    < 0) together with -lambda_min(W) (W > 0), and which LMI attains it."""
    worst = -float(np.linalg.eigvalsh(w)[0])
    where = "W > 0"
    for p, om in vertices(p_range, omega_range):
        m = a_matrix(p, om) @ w - B @ (y0 + p * y1)
        for name, lmi in region_lmis(region, w, m):
            e = float(np.linalg.eigvalsh(lmi)[-1])
            if e > worst:
                worst, where = e, f"{name} LMI at p={p:g}, omega_r={om:g}"
    return worst, where
