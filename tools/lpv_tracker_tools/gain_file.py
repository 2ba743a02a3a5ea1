"""Gain files (docs/design.md section 6): strict reading and atomic writing.

Layout (all numbers SI; the C++ loader src/io/gain_file.cpp accepts exactly this):

  # free comment lines (kept by lpv_synth.py --check FILE --out FILE)
  source: lpv_synth | published | ...      optional string: where the gain comes from
  p_min: 0.2                               required [m/s], finite, p_min <= p_max
  p_max: 0.5                               required [m/s]
  K0: [[k, k, k], [k, k, k]]               required 2x3, rows (v, omega), cols (e1, e2, e3)
  K1: [[k, k, k], [k, k, k]]               required 2x3 [per m/s]; all zero for a fixed gain
  region: {strip_h: -1.7, disk_r: 5.0, cone_deg: 25.0}
                                           required; all three keys present, null = not
                                           imposed, at least one non-null
  omega_range: [0.0, 0.0]                  optional [rad/s] (default [0, 0]) robustness range
  design: {objective: feasibility, margin: 0.0001}          optional / null
  certificate: {W: 3x3, Y0: 2x3, Y1: 2x3}                   optional / null (null = published)
  verification: {n_p, n_omega, worst_real_part, worst_modulus, worst_angle_deg, ts,
                 discrete_spectral_radius}                   optional / null; ts and the radius
                                                             are null without a ZOH check
  solver: {name: CLARABEL, version: 0.11.1}                 optional / null
  timing: {solve_s: 0.05, verify_s: 0.002}                  optional / null; entries may be null

Unknown keys at any level are errors (they are usually typos).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np
import yaml

from .atomic_file import write_text_atomically
from .model import Region

REQUIRED_KEYS = ("p_min", "p_max", "K0", "K1", "region")
OPTIONAL_KEYS = (
    "source",
    "omega_range",
    "design",
    "certificate",
    "verification",
    "solver",
    "timing",
)
KEY_ORDER = (
    "source",
    "p_min",
    "p_max",
    "K0",
    "K1",
    "region",
    "omega_range",
    "design",
    "certificate",
    "verification",
    "solver",
    "timing",
)
REGION_KEYS = ("strip_h", "disk_r", "cone_deg")
DESIGN_KEYS = ("objective", "margin")
CERTIFICATE_SHAPES = {"W": (3, 3), "Y0": (2, 3), "Y1": (2, 3)}
VERIFICATION_KEYS = (
    "n_p",
    "n_omega",
    "worst_real_part",
    "worst_modulus",
    "worst_angle_deg",
    "ts",
    "discrete_spectral_radius",
)
SOLVER_KEYS = ("name", "version")
TIMING_KEYS = ("solve_s", "verify_s")


class GainFileError(Exception):
    """A gain file is unusable; the message reads "FILE: KEY.PATH: reason"."""

    def __init__(self, path: str, key: str, reason: str):
        super().__init__(f"{path}: {key + ': ' if key else ''}{reason}")
        self.path, self.key, self.reason = path, key, reason


@dataclass
class GainFile:
    p_min: float
    p_max: float
    k0: np.ndarray
    k1: np.ndarray
    region: Region
    omega_range: tuple = (0.0, 0.0)
    source: Optional[str] = None
    design: Optional[dict] = None
    certificate: Optional[dict] = None  # {"W": ndarray, "Y0": ..., "Y1": ...}
    verification: Optional[dict] = None
    solver: Optional[dict] = None
    timing: Optional[dict] = None
    header: list = field(default_factory=list)  # leading comment lines, without "# "


# ---------------------------------------------------------------------------------- reading
class _Reader:
    def __init__(self, path: str):
        self.path = path

    def fail(self, key: str, reason: str):
        raise GainFileError(self.path, key, reason)

    def number(self, value: Any, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"expected a number, got {value!r}")
        if not math.isfinite(float(value)):
            self.fail(key, "not a finite number")
        return float(value)

    def opt_number(self, value: Any, key: str) -> Optional[float]:
        return None if value is None else self.number(value, key)

    def integer(self, value: Any, key: str, minimum: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key, f"expected an integer, got {value!r}")
        if value < minimum:
            self.fail(key, f"must be >= {minimum}, got {value}")
        return int(value)

    def string(self, value: Any, key: str) -> str:
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {value!r}")
        return value

    def matrix(self, value: Any, key: str, shape: tuple) -> np.ndarray:
        rows, cols = shape
        if not isinstance(value, list) or len(value) != rows:
            self.fail(key, f"expected a {rows}x{cols} nested list ({rows} rows)")
        out = np.zeros(shape)
        for i, row in enumerate(value):
            if not isinstance(row, list) or len(row) != cols:
                self.fail(f"{key}[{i}]", f"expected a list of {cols} numbers")
            for j, x in enumerate(row):
                out[i, j] = self.number(x, f"{key}[{i}][{j}]")
        return out

    def mapping(self, value: Any, key: str, allowed: tuple, required: tuple) -> dict:
        if not isinstance(value, dict):
            self.fail(key, f"expected a mapping with keys {', '.join(allowed)}")
        for k in value:
            if k not in allowed:
                self.fail(
                    f"{key}.{k}" if key else str(k), f"unknown key (allowed: {', '.join(allowed)})"
                )
        for k in required:
            if k not in value:
                self.fail(f"{key}.{k}" if key else k, "missing key")
        return value


def read_header(text: str) -> list:
    header = []
    for line in text.splitlines():
        if line.startswith("#"):
            header.append(line[1:].removeprefix(" "))
        elif line.strip():
            break
    return header


def load(path: str) -> GainFile:
    """Reads and validates a gain file; raises GainFileError naming the file and key."""
    r = _Reader(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as exc:
        r.fail("", f"cannot read: {exc.strerror}")
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        r.fail("", f"not valid YAML: {str(exc).splitlines()[0]}")
    if not isinstance(doc, dict):
        r.fail("", "expected a YAML mapping at the top level")
    r.mapping(doc, "", REQUIRED_KEYS + OPTIONAL_KEYS, REQUIRED_KEYS)

    p_min = r.number(doc["p_min"], "p_min")
    p_max = r.number(doc["p_max"], "p_max")
    if p_min > p_max:
        r.fail("p_max", f"p_min = {p_min:g} > p_max = {p_max:g}")
    k0 = r.matrix(doc["K0"], "K0", (2, 3))
    k1 = r.matrix(doc["K1"], "K1", (2, 3))

    reg = r.mapping(doc["region"], "region", REGION_KEYS, REGION_KEYS)
    region = Region(*(r.opt_number(reg[k], f"region.{k}") for k in REGION_KEYS))
    for fld, msg in region.problems():
        r.fail("region" if fld == "region" else f"region.{fld}", msg)

    omega_range = (0.0, 0.0)
    if doc.get("omega_range") is not None:
        om = doc["omega_range"]
        if not isinstance(om, list) or len(om) != 2:
            r.fail("omega_range", "expected a list of 2 numbers [min, max]")
        omega_range = (r.number(om[0], "omega_range[0]"), r.number(om[1], "omega_range[1]"))
        if omega_range[0] > omega_range[1]:
            r.fail("omega_range", "min > max")

    gf = GainFile(
        p_min=p_min,
        p_max=p_max,
        k0=k0,
        k1=k1,
        region=region,
        omega_range=omega_range,
        header=read_header(text),
    )
    if doc.get("source") is not None:
        gf.source = r.string(doc["source"], "source")
    if doc.get("design") is not None:
        d = r.mapping(doc["design"], "design", DESIGN_KEYS, DESIGN_KEYS)
        gf.design = {
            "objective": r.string(d["objective"], "design.objective"),
            "margin": r.number(d["margin"], "design.margin"),
        }
    if doc.get("certificate") is not None:
        c = r.mapping(
            doc["certificate"], "certificate", tuple(CERTIFICATE_SHAPES), tuple(CERTIFICATE_SHAPES)
        )
        gf.certificate = {
            k: r.matrix(c[k], f"certificate.{k}", s) for k, s in CERTIFICATE_SHAPES.items()
        }
    if doc.get("verification") is not None:
        v = r.mapping(doc["verification"], "verification", VERIFICATION_KEYS, VERIFICATION_KEYS)
        gf.verification = {
            "n_p": r.integer(v["n_p"], "verification.n_p", 1),
            "n_omega": r.integer(v["n_omega"], "verification.n_omega", 1),
            **{
                k: r.number(v[k], f"verification.{k}")
                for k in ("worst_real_part", "worst_modulus", "worst_angle_deg")
            },
            **{
                k: r.opt_number(v[k], f"verification.{k}")
                for k in ("ts", "discrete_spectral_radius")
            },
        }
    if doc.get("solver") is not None:
        s = r.mapping(doc["solver"], "solver", SOLVER_KEYS, SOLVER_KEYS)
        gf.solver = {
            k: r.string(
                str(s[k])
                if k == "version" and isinstance(s[k], (int, float)) and not isinstance(s[k], bool)
                else s[k],
                f"solver.{k}",
            )
            for k in SOLVER_KEYS
        }
    if doc.get("timing") is not None:
        t = r.mapping(doc["timing"], "timing", TIMING_KEYS, TIMING_KEYS)
        gf.timing = {k: r.opt_number(t[k], f"timing.{k}") for k in TIMING_KEYS}
    return gf


# ---------------------------------------------------------------------------------- writing
def fmt_number(x: Optional[float]) -> str:
    """Round-trip (17 significant digits) text that both PyYAML (YAML 1.1) and yaml-cpp read as
    a float: always a '.' in the mantissa ("1.0e-05", not "1e-05")."""
    if x is None:
        return "null"
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"refusing to write a non-finite number {x!r}")
    s = repr(x)
    if "e" in s:
        mant, exp = s.split("e")
        if "." not in mant:
            mant += ".0"
        s = f"{mant}e{exp}"
    elif "." not in s:
        s += ".0"
    return s


def _fmt_matrix(m) -> str:
    return (
        "["
        + ", ".join("[" + ", ".join(fmt_number(x) for x in row) + "]" for row in np.asarray(m))
        + "]"
    )


def _fmt_str(s: Optional[str]) -> str:
    if s is None:
        return "null"
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def dumps(gf: GainFile) -> str:
    lines = [("# " + h).rstrip() for h in gf.header]
    lines.append(f"source: {_fmt_str(gf.source)}")
    lines.append(f"p_min: {fmt_number(gf.p_min)}  # [m/s]")
    lines.append(f"p_max: {fmt_number(gf.p_max)}  # [m/s]")
    lines.append(f"K0: {_fmt_matrix(gf.k0)}")
    lines.append(f"K1: {_fmt_matrix(gf.k1)}  # [per m/s]")
    reg = gf.region
    lines.append("region:  # D-region; null = not imposed")
    lines.append(f"  strip_h: {fmt_number(reg.strip_h)}  # [1/s] eq. (17)")
    lines.append(f"  disk_r: {fmt_number(reg.disk_r)}  # [1/s] eq. (19)")
    lines.append(f"  cone_deg: {fmt_number(reg.cone_deg)}  # [deg] eq. (18)")
    lines.append(
        f"omega_range: [{fmt_number(gf.omega_range[0])}, {fmt_number(gf.omega_range[1])}]"
        "  # [rad/s]"
    )
    if gf.design is None:
        lines.append("design: null")
    else:
        lines.append("design:")
        lines.append(f"  objective: {_fmt_str(gf.design['objective'])}")
        lines.append(f"  margin: {fmt_number(gf.design['margin'])}")
    if gf.certificate is None:
        lines.append("certificate: null")
    else:
        lines.append("certificate:  # W > 0, Y0, Y1 with K0 = Y0 W^-1, K1 = Y1 W^-1")
        for k in CERTIFICATE_SHAPES:
            lines.append(f"  {k}: {_fmt_matrix(gf.certificate[k])}")
    if gf.verification is None:
        lines.append("verification: null")
    else:
        v = gf.verification
        lines.append(
            "verification:  # eigenvalues of A(p, omega_r) - B K(p) on an n_p x n_omega grid"
        )
        lines.append(f"  n_p: {int(v['n_p'])}")
        lines.append(f"  n_omega: {int(v['n_omega'])}")
        lines.append(f"  worst_real_part: {fmt_number(v['worst_real_part'])}  # [1/s]")
        lines.append(f"  worst_modulus: {fmt_number(v['worst_modulus'])}  # [1/s]")
        lines.append(f"  worst_angle_deg: {fmt_number(v['worst_angle_deg'])}  # [deg]")
        lines.append(f"  ts: {fmt_number(v['ts'])}  # [s] ZOH control period")
        lines.append(f"  discrete_spectral_radius: {fmt_number(v['discrete_spectral_radius'])}")
    if gf.solver is None:
        lines.append("solver: null")
    else:
        lines.append(
            f"solver: {{name: {_fmt_str(gf.solver['name'])}, "
            f"version: {_fmt_str(gf.solver['version'])}}}"
        )
    if gf.timing is None:
        lines.append("timing: null")
    else:
        lines.append(
            f"timing: {{solve_s: {fmt_number(gf.timing['solve_s'])}, "
            f"verify_s: {fmt_number(gf.timing['verify_s'])}}}  # [s]"
        )
    return "\n".join(lines) + "\n"


def write_atomic(path: str, text: str) -> None:
    """Writes text to path atomically and durably (fsync before the rename)."""
    write_text_atomically(path, text, durable=True)
