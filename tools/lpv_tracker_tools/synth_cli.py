"""lpv_synth: LPV gain synthesis by polytopic D-stability LMIs (paper section 3, eqs. 15-19).

Designs K(p) = K0 + p K1 for the linearised tracking-error model of eq. (10)/(12), with p the
compensated feedforward speed v_r, so that the closed-loop poles of A(p, omega_r) - B K(p) lie
in a D-region (strip / disk / cone) for every p in [PMIN, PMAX] (and every omega_r in
[WMIN, WMAX] with --omega-range); re-verifies the result by eigenvalues on a dense grid; writes
a gain file (docs/design.md section 6) atomically. With --check FILE it verifies an existing gain
file instead. The maths and the objectives are described in tools/lpv_tracker_tools/synthesis.py.
"""

from __future__ import annotations

import argparse
import math
import os
import shlex
import sys
from typing import Optional

from .cli import UserError, user_errors

EXIT_OK, EXIT_VERIFY, EXIT_USAGE, EXIT_INFEASIBLE, EXIT_SOLVER = 0, 1, 2, 3, 4
PROG = "lpv_synth.py"

EPILOG = """\
exit status:
  0  designed and verified (file written), or --check: the gain holds the region
  1  verification failed (design: nothing written; --check: the gain violates the region)
  2  bad arguments, or an unreadable / malformed --check file
  3  the LMIs are infeasible (no common W for this region and range)
  4  solver failure (error, or a status other than optimal / infeasible)
Errors are one line on stderr; no output file is written unless the exit status is 0.

examples:
  # the paper's design: h = -1.7, r = 5, phi = 25 deg, p in [0.2, 0.5] m/s
  %(prog)s --p-range 0.2 0.5 --strip -1.7 --disk 5 --cone-deg 25 --out config/gains/paper_lpv.yaml
  # a fixed gain at 0.35 m/s (the linear baseline; K1 = 0)
  %(prog)s --p-range 0.35 0.35 --strip -1.7 --disk 5 --cone-deg 25 --objective min-gain \
      --out lin.yaml
  # robust to omega_r in [-0.5, 0.5] rad/s, checked for a 20 ms ZOH control loop
  %(prog)s --p-range 0.2 0.5 --omega-range -0.5 0.5 --strip -1.7 --disk 5 --cone-deg 25 --ts 0.02
  # slope-aware: K = K0 + v_r0 K1 + cos(theta) K2 for |theta| <= 30 deg
  %(prog)s --p-range 0.2 0.5 --theta-max 30 --strip -1.7 --disk 5 --cone-deg 25 --out slope.yaml
  # the paper's gain on the inclined-plane model up to 30 deg (exits 1: it leaves the region)
  %(prog)s --check config/gains/paper.yaml --theta-max 30
  # verify the paper's published gain against a tighter disk (exits 1)
  %(prog)s --check config/gains/paper.yaml --disk 4 --strip -1.7 --cone-deg 25
"""


class UsageError(UserError):
    pass


#: Largest verification grid (N x M points) a gain file may record: src/io/gain_file.cpp.
MAX_GRID_POINTS = 100000


def _finite(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return x


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog=PROG,
        description=__doc__.split("\n\n")[0] + "\n\n" + __doc__.split("\n\n")[1],
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _add_range_and_region(ap)
    _add_design(ap)
    _add_verification_and_files(ap)
    return ap


def _add_range_and_region(ap: argparse.ArgumentParser) -> None:
    g = ap.add_argument_group("operating range")
    g.add_argument(
        "--p-range",
        nargs=2,
        type=_finite,
        metavar=("PMIN", "PMAX"),
        help="scheduling range of p = compensated feedforward speed v_r [m/s]; "
        "PMIN == PMAX designs a fixed gain (K1 = 0). Required to design; with "
        "--check defaults to the file's [p_min, p_max]",
    )
    g.add_argument(
        "--omega-range",
        nargs=2,
        type=_finite,
        metavar=("WMIN", "WMAX"),
        help="robustness range of the feedforward yaw rate omega_r [rad/s]: the LMIs "
        "hold at every (p, omega_r) vertex, the gain is scheduled on p only. "
        "Default: omega_r = 0 as in the paper (with --check: the file's range)",
    )
    g.add_argument(
        "--theta-max",
        type=_finite,
        metavar="DEG",
        help="slope range |theta| <= DEG [deg], 0 < DEG < 90: design the slope-aware gain "
        "K = K0 + v_r0 K1 + cos(theta) K2 on the inclined-plane error model "
        "(docs/design.md section 3.10; --p-range is then the range of the reference's "
        "ground speed v_r0), its LMIs at every (v_r0, omega_r, slope) vertex; with "
        "--check: verify the file's gain on that model (default: the file's slope range, "
        "none for a one-parameter gain)",
    )
    g.add_argument(
        "--omega-command",
        choices=("body-rate", "yaw-rate"),
        default=None,
        help="with --theta-max: how the controller's omega reaches the robot. body-rate "
        "(default, today's core): sent as the body z rate, so the ground yaw rate is "
        "omega / cos(theta); yaw-rate: converted to the body rate first",
    )
    g = ap.add_argument_group("D-region (any non-empty subset; eqs. 17-19)")
    g.add_argument(
        "--strip", type=_finite, metavar="H", help="poles left of Re = H [1/s], H < 0 (eq. 17)"
    )
    g.add_argument(
        "--disk",
        type=_finite,
        metavar="R",
        help="poles inside the disk |lambda| < R [1/s] centred at 0, R > 0 (eq. 19)",
    )
    g.add_argument(
        "--cone-deg",
        type=_finite,
        metavar="PHI",
        help="poles within +-PHI [deg] of the negative real axis, 0 < PHI < 90 "
        "(eq. 18; damping ratio >= cos(PHI))",
    )


def _add_design(ap: argparse.ArgumentParser) -> None:
    g = ap.add_argument_group("design")
    g.add_argument(
        "--objective",
        choices=("feasibility", "min-gain"),
        default=None,
        help="feasibility (default): any solution, as the paper (the solver's interior "
        "point). min-gain: minimise max over p of the spectral norm ||K(p)||_2 "
        "(largest wheel-command amplification of a tracking error, [m/s per m] "
        "and [rad/s per m or rad]) by a convex-concave sequence of LMI problems "
        "started at the feasibility solution (a local minimum)",
    )
    g.add_argument(
        "--solver",
        default=None,
        metavar="NAME",
        help="cvxpy SDP solver (default CLARABEL; e.g. SCS, MOSEK if installed)",
    )
    g.add_argument(
        "--margin",
        type=_finite,
        default=None,
        metavar="EPS",
        help="strictness margin: each LMI '< 0' is solved as '<= -EPS I' with W >= I "
        "(dimensionless, default 1e-4); poles then sit at least about "
        "EPS / (2 lambda_max(W)) [1/s] inside the strip. Keep it well above the "
        "solver's tolerance (about 1e-8 for Clarabel): the certificate's LMIs are "
        "re-checked and a violated one fails verification",
    )


def _add_verification_and_files(ap: argparse.ArgumentParser) -> None:
    g = ap.add_argument_group("verification")
    g.add_argument(
        "--grid",
        type=int,
        default=101,
        metavar="N",
        help="number of p values [-] spanning the p range, both ends included (default 101, >= 2)",
    )
    g.add_argument(
        "--grid-omega",
        type=int,
        default=21,
        metavar="M",
        help="number of omega_r values [-] spanning the omega range when it is not a "
        "single value (default 21, >= 2)",
    )
    g.add_argument(
        "--grid-theta",
        type=int,
        default=61,
        metavar="T",
        help="with --theta-max: number of theta values [-] spanning [-DEG, DEG] (default 61, >= 2)",
    )
    g.add_argument(
        "--ts",
        type=_finite,
        metavar="SECONDS",
        help="also check the sampled-data loop: zero-order hold at this control "
        "period [s] (> 0); fails if the discrete spectral radius is >= 1",
    )
    g = ap.add_argument_group("files")
    g.add_argument(
        "--out",
        metavar="FILE",
        help="write the gain file (YAML, atomically: temporary file + rename). With "
        "--check: rewrite the checked file's gain with fresh verification figures "
        "(the file's own p range; its leading comment lines are kept)",
    )
    g.add_argument(
        "--check",
        metavar="FILE",
        help="verify an existing gain file against the given region and ranges "
        "(defaults: the file's; region options, if any, replace the file's whole "
        "region) instead of designing; exit 0 if it holds, 1 if not. K(p) is "
        "clamped to the file's [p_min, p_max] as the controller applies it",
    )
    g.add_argument(
        "--comment",
        action="append",
        default=[],
        metavar="TEXT",
        help="a comment line for the top of --out (repeatable)",
    )


def _region_from_args(args):
    from .model import Region

    return Region(args.strip, args.disk, args.cone_deg)


def _validate(ap: argparse.ArgumentParser, args) -> None:
    from .model import Region

    if args.p_range is not None and args.p_range[0] > args.p_range[1]:
        ap.error(f"argument --p-range: PMIN = {args.p_range[0]:g} > PMAX = {args.p_range[1]:g}")
    if args.omega_range is not None and args.omega_range[0] > args.omega_range[1]:
        ap.error(
            f"argument --omega-range: WMIN = {args.omega_range[0]:g} > "
            f"WMAX = {args.omega_range[1]:g}"
        )
    names = {"strip_h": "--strip", "disk_r": "--disk", "cone_deg": "--cone-deg"}
    region = _region_from_args(args)
    given = any(x is not None for x in (args.strip, args.disk, args.cone_deg))
    for fld, msg in Region(*(region.strip_h, region.disk_r, region.cone_deg)).problems():
        if fld == "region":
            if args.check is None:
                ap.error("no D-region: give at least one of --strip, --disk, --cone-deg")
            continue
        if given:
            ap.error(f"argument {names[fld]}: {msg}")
    if args.grid < 2:
        ap.error(f"argument --grid: N must be >= 2, got {args.grid}")
    if args.grid_omega < 2:
        ap.error(f"argument --grid-omega: M must be >= 2, got {args.grid_omega}")
    if args.theta_max is not None and not 0 < args.theta_max < 90:
        ap.error(f"argument --theta-max: DEG must be in (0, 90), got {args.theta_max:g}")
    if args.grid_theta < 2:
        ap.error(f"argument --grid-theta: T must be >= 2, got {args.grid_theta}")
    if args.omega_command is not None and args.theta_max is None and args.check is None:
        ap.error("argument --omega-command: only with --theta-max")
    if args.theta_max is not None and args.check is None:
        if args.p_range is not None and not args.p_range[0] < args.p_range[1]:
            ap.error("argument --p-range: the slope-aware design needs PMIN < PMAX")
        if args.objective not in (None, "feasibility"):
            ap.error("argument --objective: the slope-aware design supports feasibility only")
    if args.ts is not None and not args.ts > 0:
        ap.error(f"argument --ts: SECONDS must be > 0, got {args.ts:g}")
    if args.margin is not None and not args.margin > 0:
        ap.error(f"argument --margin: EPS must be > 0, got {args.margin:g}")
    if args.check is None:
        if args.p_range is None:
            ap.error("argument --p-range: required to design (or give --check FILE)")
        omega_range = args.omega_range if args.omega_range is not None else (0.0, 0.0)
        n_p = args.grid if args.p_range[0] < args.p_range[1] else 1
        n_theta = args.grid_theta if args.theta_max is not None else None
        problem = _grid_problem(n_p, _n_omega(omega_range, args.grid_omega), n_theta)
        if problem:
            ap.error(problem)
    else:
        for opt, val in (
            ("--objective", args.objective),
            ("--solver", args.solver),
            ("--margin", args.margin),
        ):
            if val is not None:
                ap.error(f"argument {opt}: not allowed with --check (nothing is designed)")
        if args.out is not None and args.p_range is not None:
            ap.error(
                "argument --p-range: not allowed with --check and --out (the file is "
                "re-verified on its own [p_min, p_max])"
            )
    if args.solver is not None:
        import cvxpy as cp

        if args.solver.upper() not in cp.installed_solvers():
            ap.error(
                f"argument --solver: {args.solver} is not installed "
                f"(installed: {', '.join(cp.installed_solvers())})"
            )
        args.solver = args.solver.upper()
    if args.out is not None:
        d = os.path.dirname(os.path.abspath(args.out))
        if not os.path.isdir(d):
            ap.error(f"argument --out: directory {d} does not exist")
        if os.path.isdir(args.out):
            ap.error(f"argument --out: {args.out} is a directory")


def _print_gain(k0, k1, scheduled: bool) -> None:
    import numpy as np

    with np.printoptions(precision=4, suppress=True):
        print(f"K0 = {np.array2string(k0, separator=', ')}".replace("\n", ""))
        if scheduled:
            print(f"K1 = {np.array2string(k1, separator=', ')}  [per m/s]".replace("\n", ""))


def _n_omega(omega_range, m: int) -> int:
    return 1 if omega_range[0] == omega_range[1] else m


def _grid_problem(n_p: int, n_omega: int, n_theta: Optional[int] = None) -> Optional[str]:
    """The argument error for a verification grid beyond the gain loaders' limit (the grid a
    written file records), else None. n_p and n_omega as verified: 1 for a single value."""
    points = n_p * n_omega * (n_theta or 1)
    if points <= MAX_GRID_POINTS:
        return None
    sizes = f"N x M = {n_p} x {n_omega}"
    if n_theta is not None:
        sizes = f"N x M x T = {n_p} x {n_omega} x {n_theta}"
    return (
        f"argument --grid: {sizes} must be <= {MAX_GRID_POINTS} grid points (the gain loaders' "
        "limit; M is 1 for a single omega_r, N for a single p)"
    )


def _verification_dict(ver) -> dict:
    return {
        "n_p": ver.n_p,
        "n_omega": ver.n_omega,
        "worst_real_part": ver.worst_real_part,
        "worst_modulus": ver.worst_modulus,
        "worst_angle_deg": ver.worst_angle_deg,
        "ts": ver.ts,
        "discrete_spectral_radius": ver.discrete_spectral_radius,
    }


def run_check(args) -> int:
    from . import gain_file

    try:
        gf = gain_file.load(args.check)
    except gain_file.GainFileError as exc:
        raise UsageError(str(exc))
    from .verification import verify  # only once the file is good (a fast error)

    if args.theta_max is not None or gf.slope is not None:
        return _run_check_slope(args, gf)
    given = any(x is not None for x in (args.strip, args.disk, args.cone_deg))
    region = _region_from_args(args) if given else gf.region
    p_range = tuple(args.p_range) if args.p_range is not None else (gf.p_min, gf.p_max)
    omega_range = tuple(args.omega_range) if args.omega_range is not None else gf.omega_range
    n_p = 1 if p_range[0] == p_range[1] else args.grid
    problem = _grid_problem(n_p, _n_omega(omega_range, args.grid_omega))
    if problem:
        raise UsageError(problem)
    ver = verify(
        gf.k0,
        gf.k1,
        (gf.p_min, gf.p_max),
        region,
        p_range,
        omega_range,
        n_p,
        _n_omega(omega_range, args.grid_omega),
        args.ts,
    )
    where = (
        f"{region.describe()} on p in [{p_range[0]:g}, {p_range[1]:g}] m/s x omega_r in "
        f"[{omega_range[0]:g}, {omega_range[1]:g}] rad/s ({ver.n_p} x {ver.n_omega} grid)"
    )
    if not ver.passed:
        print(f"FAIL: {args.check}: {'; '.join(ver.violations)} -- {where}; {ver.summary()}")
        return EXIT_VERIFY
    print(f"PASS: {args.check}: {where}; {ver.summary()}")
    if args.out is not None:
        gf.region = region
        gf.omega_range = omega_range
        gf.verification = _verification_dict(ver)
        gf.timing = {"solve_s": (gf.timing or {}).get("solve_s"), "verify_s": ver.verify_s}
        if args.comment:
            gf.header = list(args.comment)
        gain_file.write_atomic(args.out, gain_file.dumps(gf))
        print(f"wrote {args.out}")
    return EXIT_OK


def _run_check_slope(args, gf) -> int:
    """--check on the inclined-plane model (a slope-aware file, or --theta-max)."""
    from . import gain_file
    from .slope_verification import summary, verify_slope

    given = any(x is not None for x in (args.strip, args.disk, args.cone_deg))
    region = _region_from_args(args) if given else gf.region
    p_range = tuple(args.p_range) if args.p_range is not None else (gf.p_min, gf.p_max)
    omega_range = tuple(args.omega_range) if args.omega_range is not None else gf.omega_range
    theta_max = args.theta_max if args.theta_max is not None else gf.theta_max_deg
    command = args.omega_command or (gf.slope or {}).get("omega_command", "body-rate")
    n_p = 1 if p_range[0] == p_range[1] else args.grid
    problem = _grid_problem(n_p, _n_omega(omega_range, args.grid_omega), args.grid_theta)
    if problem:
        raise UsageError(problem)
    ver = verify_slope(
        gf,
        region,
        p_range,
        theta_max,
        omega_range,
        command,
        n_p,
        args.grid_theta,
        _n_omega(omega_range, args.grid_omega),
        args.ts,
    )
    where = (
        f"{region.describe()} on the inclined-plane model ({command}), v_r0 in "
        f"[{p_range[0]:g}, {p_range[1]:g}] m/s x |theta| <= {theta_max:g} deg x omega_r in "
        f"[{omega_range[0]:g}, {omega_range[1]:g}] rad/s ({ver.n_p} x {ver.n_theta} x "
        f"{ver.n_omega} grid)"
    )
    if not ver.passed:
        print(f"FAIL: {args.check}: {'; '.join(ver.violations)} -- {where}; {summary(ver)}")
        return EXIT_VERIFY
    print(f"PASS: {args.check}: {where}; {summary(ver)}")
    if args.out is not None:
        if gf.slope is None:
            raise UsageError("--out with --theta-max: only a slope-aware file is rewritten")
        gf.region, gf.omega_range = region, omega_range
        gf.slope["n_theta"] = ver.n_theta
        gf.verification = _verification_dict(ver)
        gf.timing = {"solve_s": (gf.timing or {}).get("solve_s"), "verify_s": ver.verify_s}
        if args.comment:
            gf.header = list(args.comment)
        gain_file.write_atomic(args.out, gain_file.dumps(gf))
        print(f"wrote {args.out}")
    return EXIT_OK


def run_design_slope(args, argv) -> int:
    """--theta-max: the slope-aware design, its certificate and its grid check."""
    import time

    from . import gain_file
    from .slope_synthesis import certificate_max_eig, synthesise_slope
    from .slope_verification import summary, verify_slope
    from .synthesis import SynthesisError

    region = _region_from_args(args)
    p_range = tuple(args.p_range)
    omega_range = tuple(args.omega_range) if args.omega_range is not None else (0.0, 0.0)
    solver = args.solver or "CLARABEL"
    margin = args.margin if args.margin is not None else 1e-4
    command = args.omega_command or "body-rate"
    try:
        design = synthesise_slope(
            p_range, omega_range, args.theta_max, region, command, solver, margin
        )
    except SynthesisError as exc:
        return _synthesis_failed(exc, region, p_range, omega_range, args.theta_max)
    t0 = time.perf_counter()
    cert_eig, cert_where = certificate_max_eig(
        region,
        p_range,
        omega_range,
        args.theta_max,
        command,
        design.w,
        design.y0,
        design.y1,
        design.y2,
    )
    slope = {
        "theta_max_deg": args.theta_max,
        "omega_command": command,
        "n_theta": args.grid_theta,
        "K2": design.k2,
        "Y2": design.y2,
    }
    gf = gain_file.GainFile(
        p_min=p_range[0],
        p_max=p_range[1],
        k0=design.k0,
        k1=design.k1,
        region=region,
        omega_range=omega_range,
        source="lpv_synth",
        design={"objective": "feasibility", "margin": margin},
        certificate={"W": design.w, "Y0": design.y0, "Y1": design.y1},
        solver={"name": solver, "version": design.solver_version},
        header=list(args.comment) + [f"Generated by: {_command_line(argv)}"],
        slope=slope,
    )
    ver = verify_slope(
        gf,
        region,
        p_range,
        args.theta_max,
        omega_range,
        command,
        args.grid,
        args.grid_theta,
        _n_omega(omega_range, args.grid_omega),
        args.ts,
    )
    verify_s = time.perf_counter() - t0
    print(
        f"slope-aware feasibility design, {region.describe()}, v_r0 in [{p_range[0]:g}, "
        f"{p_range[1]:g}] m/s, |theta| <= {args.theta_max:g} deg, omega_r in "
        f"[{omega_range[0]:g}, {omega_range[1]:g}] rad/s, {command}: {design.vertices} "
        f"vertices; solver {solver} {design.solver_version}: {design.status}"
    )
    _print_gain(design.k0, design.k1, True)
    _print_k2(design.k2)
    print(f"max over the vertices of ||K||_2 = {design.gain_norm:.6g}")
    print(summary(ver))
    print(f"certificate: largest LMI eigenvalue {cert_eig:.3g} ({cert_where})")
    print(
        f"timing: solve {design.solve_s * 1e3:.1f} ms, verify {verify_s * 1e3:.1f} ms, "
        f"total {(design.solve_s + verify_s) * 1e3:.1f} ms"
    )
    for note in design.notes:
        print(f"note: {note}")
    failure = _verification_failure(ver, cert_eig, cert_where)
    if failure:
        print(f"{PROG}: verification failed: {failure}; nothing written", file=sys.stderr)
        return EXIT_VERIFY
    if args.out is not None:
        gf.verification = _verification_dict(ver)
        gf.timing = {"solve_s": design.solve_s, "verify_s": verify_s}
        gain_file.write_atomic(args.out, gain_file.dumps(gf))
        print(f"wrote {args.out}")
    return EXIT_OK


def _print_k2(k2) -> None:
    import numpy as np

    with np.printoptions(precision=4, suppress=True):
        text = np.array2string(k2, separator=", ")
        print(f"K2 = {text}  [per unit cos(theta)]".replace("\n", ""))


def _command_line(argv) -> str:
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
            continue
        if a == "--comment":
            skip = True
            continue
        if a.startswith("--comment="):
            continue
        out.append(shlex.quote(a))
    return " ".join(["tools/lpv_synth.py"] + out)


def _synthesis_failed(
    exc, region, p_range: tuple, omega_range: tuple, theta_max: Optional[float] = None
) -> int:
    """The one line on stderr for an infeasible design or a solver failure (theta_max [deg]: the
    slope-aware design's range); its exit status."""
    if exc.kind != "infeasible":
        print(f"{PROG}: solver failure: {exc}; nothing written", file=sys.stderr)
        return EXIT_SOLVER
    hint = ""
    if region.obviously_empty():
        hint = (
            f" (the region is empty: the strip Re < {region.strip_h:g} lies outside "
            f"the disk of radius {region.disk_r:g})"
        )
    elif p_range[0] <= 0 <= p_range[1]:
        hint = " (p = 0 is in the range: there the e2 pole at 0 is uncontrollable)"
    print(
        f"{PROG}: infeasible: no gain places the poles in {region.describe()} for p in "
        f"[{p_range[0]:g}, {p_range[1]:g}] m/s, omega_r in [{omega_range[0]:g}, "
        f"{omega_range[1]:g}] rad/s"
        + (f", |theta| <= {theta_max:g} deg" if theta_max is not None else "")
        + f": {exc}{hint}; nothing written",
        file=sys.stderr,
    )
    return EXIT_INFEASIBLE


def _verification_failure(ver, cert_eig: float, cert_where: str) -> str:
    """Why a design must not be written ("" if it may): its LMI certificate or its checks."""
    if not cert_eig < 0:
        return f"the certificate violates the {cert_where} (largest eigenvalue {cert_eig:.3g} >= 0)"
    if not ver.passed:
        return "; ".join(ver.violations)
    return ""


def _print_design(design, scheduled: bool, ver, cert_eig: float, cert_where: str, verify_s) -> None:
    """The gain, its norm, the verification, the certificate, the timing and the notes."""
    _print_gain(design.k0, design.k1, scheduled)
    print(f"max over p of ||K(p)||_2 = {design.gain_norm:.6g}")
    print(ver.summary())
    print(f"certificate: largest LMI eigenvalue {cert_eig:.3g} ({cert_where})")
    print(
        f"timing: solve {design.solve_s * 1e3:.1f} ms, verify {verify_s * 1e3:.1f} ms, "
        f"total {(design.solve_s + verify_s) * 1e3:.1f} ms"
    )
    for note in design.notes:
        print(f"note: {note}")


def run_design(args, argv) -> int:
    import time

    from . import gain_file
    from .synthesis import SynthesisError, certificate_max_eig, synthesise
    from .verification import verify

    region = _region_from_args(args)
    p_range = tuple(args.p_range)
    omega_range = tuple(args.omega_range) if args.omega_range is not None else (0.0, 0.0)
    objective = args.objective or "feasibility"
    solver = args.solver or "CLARABEL"
    margin = args.margin if args.margin is not None else 1e-4
    scheduled = p_range[1] > p_range[0]
    try:
        design = synthesise(p_range, omega_range, region, objective, solver, margin)
    except SynthesisError as exc:
        return _synthesis_failed(exc, region, p_range, omega_range)

    t0 = time.perf_counter()
    cert_eig, cert_where = certificate_max_eig(
        region, p_range, omega_range, design.w, design.y0, design.y1
    )
    n_p = 1 if not scheduled else args.grid
    ver = verify(
        design.k0,
        design.k1,
        p_range,
        region,
        p_range,
        omega_range,
        n_p,
        _n_omega(omega_range, args.grid_omega),
        args.ts,
    )
    verify_s = time.perf_counter() - t0

    print(
        f"{objective} design, {region.describe()}, p in [{p_range[0]:g}, {p_range[1]:g}] m/s, "
        f"omega_r in [{omega_range[0]:g}, {omega_range[1]:g}] rad/s; solver {solver} "
        f"{design.solver_version}: {design.status}, {design.iterations} problem(s)"
    )
    _print_design(design, scheduled, ver, cert_eig, cert_where, verify_s)
    failure = _verification_failure(ver, cert_eig, cert_where)
    if failure:
        print(f"{PROG}: verification failed: {failure}; nothing written", file=sys.stderr)
        return EXIT_VERIFY
    if args.out is not None:
        gf = gain_file.GainFile(
            p_min=p_range[0],
            p_max=p_range[1],
            k0=design.k0,
            k1=design.k1,
            region=region,
            omega_range=omega_range,
            source="lpv_synth",
            design={"objective": objective, "margin": margin},
            certificate={"W": design.w, "Y0": design.y0, "Y1": design.y1},
            verification=_verification_dict(ver),
            solver={"name": solver, "version": design.solver_version},
            timing={"solve_s": design.solve_s, "verify_s": verify_s},
            header=list(args.comment) + [f"Generated by: {_command_line(argv)}"],
        )
        gain_file.write_atomic(args.out, gain_file.dumps(gf))
        print(f"wrote {args.out}")
    return EXIT_OK


@user_errors(PROG)
def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = build_parser()
    args = ap.parse_args(argv)
    _validate(ap, args)
    try:
        if args.check is not None:
            return run_check(args)
        if args.theta_max is not None:
            return run_design_slope(args, argv)
        return run_design(args, argv)
    except UsageError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
