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
  slope: {theta_max_deg: 30.0, omega_command: body-rate, n_theta: 61, K2: 2x3, Y2: 2x3 | null}
                                           optional / null: the slope-aware two-parameter
                                           schedule K = K0 + v_r0 K1 + cos(theta) K2 with
                                           v_r0 in [p_min, p_max], cos(theta) in
                                           [cos(theta_max), 1] (0 < theta_max_deg < 90),
                                           checked on the inclined-plane model of
                                           slope_model.py (omega_command body-rate | yaw-rate)
                                           over n_theta (>= 2) values of theta; Y2 (with a
                                           certificate) = K2 W; absent = K(p), p = v_r

Unknown keys at any level are errors (they are usually typos).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import yaml

from .atomic_file import write_text_atomically
from .bounded_file import MAX_CONFIG_BYTES, describe_yaml_error, read_text
from .cli import UserError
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
    "slope",
)
SLOPE_KEYS = ("theta_max_deg", "omega_command", "n_theta", "K2", "Y2")
OMEGA_COMMANDS = ("body-rate", "yaw-rate")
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
#: Largest re-verification grid (n_p x n_omega points) a file may record (kMaxGridPoints).
MAX_GRID_POINTS = 100000
#: K W = Y must hold to this relative tolerance for a certificate to belong to the gain.
CERTIFICATE_REL_TOL = 1e-6


class GainFileError(UserError):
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
    # {"theta_max_deg", "omega_command", "n_theta", "K2", "Y2"} of a slope-aware schedule
    slope: Optional[dict] = None

    @property
    def k2(self) -> Optional[np.ndarray]:
        return None if self.slope is None else self.slope["K2"]

    @property
    def theta_max_deg(self) -> float:
        return 0.0 if self.slope is None else self.slope["theta_max_deg"]


# ---------------------------------------------------------------------------------- reading
# The YAML is read as yaml-cpp reads it (the C++ loader is the reference, and it is fuzzed):
# the node tree of the first document (yaml.compose, no construction), so that a duplicate key is
# an error, a quoted scalar is a string, `!!str 0.2` still converts to a number, 1e300 is a
# number (YAML 1.1 wants a dot), and numbers and integers are converted by C++ stream rules.
_NULL_TEXT = ("", "~", "null", "Null", "NULL")
#: A number as `std::istream >> double` reads it (no inf/nan words, no digit separators).
_CPP_DOUBLE = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
#: An int as `std::istream >> int` reads it with the base from the prefix (yaml-cpp unsets dec):
#: 0x hex, 0 octal, else decimal.
_CPP_INT = re.compile(r"[+-]?(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)")
_YAML_INF = (".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF")
_YAML_NAN = (".nan", ".NaN", ".NAN")


class _NodeLoader(yaml.SafeLoader):
    """Composes nodes and marks each scalar as yaml-cpp sees it: `cpp_null` (a plain, untagged
    ~ / null / Null / NULL / empty) and `cpp_string` (yaml-cpp's tag "!": quoted or block
    scalars without a tag, or the tag "!" itself)."""

    def compose_scalar_node(self, anchor):
        event = self.peek_event()
        node = super().compose_scalar_node(anchor)
        node.cpp_null = event.tag is None and event.style is None and event.value in _NULL_TEXT
        node.cpp_string = event.tag == "!" or (event.tag is None and event.style is not None)
        return node


def _cpp_double(text: str) -> Optional[float]:
    """The value yaml-cpp's as<double>() gives the scalar text, or None where it throws."""
    if _CPP_DOUBLE.fullmatch(text):
        x = float(text)
        return x if math.isfinite(x) else None  # an overflow sets failbit in C++
    if text in _YAML_INF:
        return -math.inf if text.startswith("-") else math.inf
    if text in _YAML_NAN:
        return math.nan
    return None


def _cpp_int(text: str) -> Optional[int]:
    """The value yaml-cpp's as<int>() gives the scalar text, or None where it throws."""
    if not _CPP_INT.fullmatch(text):
        return None
    sign, digits = (-1, text[1:]) if text[0] == "-" else (1, text.lstrip("+"))
    base = 16 if digits[:2].lower() == "0x" else (8 if digits.startswith("0") else 10)
    value = sign * int(digits, base)
    return value if -(2**31) <= value < 2**31 else None


def _child(parent: str, key: str) -> str:
    return f"{parent}.{key}" if parent else key


class _Reader:
    """The checks of src/io/gain_file.cpp's Reader, on yaml nodes; each failure raises
    GainFileError(path, key, reason)."""

    def __init__(self, path: str):
        self.path = path

    def fail(self, key: str, reason: str):
        raise GainFileError(self.path, key, reason)

    @staticmethod
    def is_scalar(node) -> bool:
        return isinstance(node, yaml.ScalarNode) and not node.cpp_null

    @staticmethod
    def present(fields: dict, key: str) -> bool:
        node = fields.get(key)
        return node is not None and not (isinstance(node, yaml.ScalarNode) and node.cpp_null)

    def mapping(self, node, key: str, required: tuple, optional: tuple = ()) -> dict:
        """{name: node} of a mapping whose keys are all in required + optional, with every
        required key present and no key twice."""
        allowed = required + optional
        if not isinstance(node, yaml.MappingNode):
            self.fail(key, f"expected a mapping with keys {', '.join(allowed)}")
        fields = {}
        for k, v in node.value:
            if not self.is_scalar(k):
                self.fail(key, "a key is not a plain name")
            if k.value not in allowed:
                self.fail(_child(key, k.value), f"unknown key (allowed: {', '.join(allowed)})")
            if k.value in fields:
                self.fail(_child(key, k.value), "duplicate key")
            fields[k.value] = v
        for k in required:
            if k not in fields:
                self.fail(_child(key, k), "missing key")
        return fields

    def number(self, node, key: str) -> float:
        if not self.is_scalar(node):
            self.fail(key, "expected a number")
        if node.cpp_string:
            self.fail(key, f"expected a number, got the string '{node.value}'")
        x = _cpp_double(node.value)
        if x is None:
            self.fail(key, f"expected a number, got '{node.value}'")
        if not math.isfinite(x):
            self.fail(key, "not a finite number")
        return x

    def opt_number(self, node, key: str) -> Optional[float]:
        return (
            None if isinstance(node, yaml.ScalarNode) and node.cpp_null else self.number(node, key)
        )

    def integer(self, node, key: str, minimum: int) -> int:
        if not self.is_scalar(node) or node.cpp_string:
            self.fail(key, "expected an integer")
        v = _cpp_int(node.value)
        if v is None:
            self.fail(key, f"expected an integer, got '{node.value}'")
        if v < minimum:
            self.fail(key, f"must be >= {minimum}, got {v}")
        return v

    def string(self, node, key: str) -> str:
        """Any scalar's text (as yaml-cpp's Scalar(): `source: 12` is "12")."""
        if not self.is_scalar(node):
            self.fail(key, "expected a string")
        return node.value

    def matrix(self, node, key: str, shape: tuple) -> np.ndarray:
        rows, cols = shape
        if not isinstance(node, yaml.SequenceNode) or len(node.value) != rows:
            self.fail(key, f"expected a {rows}x{cols} nested list ({rows} rows)")
        out = np.zeros(shape)
        for i, row in enumerate(node.value):
            if not isinstance(row, yaml.SequenceNode) or len(row.value) != cols:
                self.fail(f"{key}[{i}]", f"expected a list of {cols} numbers")
            for j, x in enumerate(row.value):
                out[i, j] = self.number(x, f"{key}[{i}][{j}]")
        return out


def read_header(text: str) -> list:
    header = []
    for line in text.splitlines():
        if line.startswith("#"):
            header.append(line[1:].removeprefix(" "))
        elif line.strip():
            break
    return header


def _document(r: _Reader, text: str):
    """The node of the first YAML document of text (None when there is none)."""
    try:
        loader = _NodeLoader(text)  # checks the characters
        try:
            return loader.get_node() if loader.check_node() else None
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        r.fail("", describe_yaml_error(exc))
    except RecursionError:
        r.fail("", "not valid YAML: nested too deeply")


def _schedule(r: _Reader, doc: dict, header: list) -> GainFile:
    """The required part: [p_min, p_max], K0, K1, the region; and omega_range."""
    p_min = r.number(doc["p_min"], "p_min")
    p_max = r.number(doc["p_max"], "p_max")
    if p_min > p_max:
        r.fail("p_max", f"p_min = {p_min:g} > p_max = {p_max:g}")
    k0 = r.matrix(doc["K0"], "K0", (2, 3))
    k1 = r.matrix(doc["K1"], "K1", (2, 3))
    reg = r.mapping(doc["region"], "region", REGION_KEYS)
    region = Region(*(r.opt_number(reg[k], f"region.{k}") for k in REGION_KEYS))
    for fld, msg in region.problems():
        r.fail("region" if fld == "region" else f"region.{fld}", msg)
    omega_range = (0.0, 0.0)
    if r.present(doc, "omega_range"):
        om = doc["omega_range"]
        if not isinstance(om, yaml.SequenceNode) or len(om.value) != 2:
            r.fail("omega_range", "expected a list of 2 numbers [min, max] [rad/s]")
        omega_range = tuple(r.number(x, f"omega_range[{i}]") for i, x in enumerate(om.value))
        if omega_range[0] > omega_range[1]:
            r.fail("omega_range", "min > max")
    return GainFile(p_min, p_max, k0, k1, region, omega_range=omega_range, header=header)


def _certificate(r: _Reader, node, gf: GainFile) -> dict:
    """W, Y0, Y1: W symmetric positive definite, K0 W = Y0 and K1 W = Y1 (relative 1e-6)."""
    c = r.mapping(node, "certificate", tuple(CERTIFICATE_SHAPES))
    cert = {k: r.matrix(c[k], f"certificate.{k}", s) for k, s in CERTIFICATE_SHAPES.items()}
    w = cert["W"]
    wscale = float(np.abs(w).max())
    if np.abs(w - w.T).max() > 1e-9 * wscale:
        r.fail("certificate.W", "not symmetric")
    try:
        np.linalg.cholesky(w)
    except np.linalg.LinAlgError:
        r.fail("certificate.W", "not positive definite")
    for key, label, k in (("Y0", "K0 W != Y0", gf.k0), ("Y1", "K1 W != Y1", gf.k1)):
        y = cert[key]
        scale = max(float(np.abs(y).max()), float(np.abs(k).max()) * wscale)
        if np.abs(k @ w - y).max() > CERTIFICATE_REL_TOL * scale:
            r.fail(f"certificate.{key}", f"does not match the gain ({label})")
    return cert


def _verification(r: _Reader, node) -> dict:
    """The recorded re-verification: a grid of at most MAX_GRID_POINTS, its figures."""
    v = r.mapping(node, "verification", VERIFICATION_KEYS)
    out = {
        "n_p": r.integer(v["n_p"], "verification.n_p", 1),
        "n_omega": r.integer(v["n_omega"], "verification.n_omega", 1),
    }
    n_p, n_omega = out["n_p"], out["n_omega"]
    if n_p > MAX_GRID_POINTS:
        r.fail("verification.n_p", f"must be <= {MAX_GRID_POINTS}, got {n_p}")
    if n_p * n_omega > MAX_GRID_POINTS:
        r.fail(
            "verification.n_omega",
            f"n_p x n_omega must be <= {MAX_GRID_POINTS} grid points, got {n_p} x {n_omega}",
        )
    for k in ("worst_real_part", "worst_modulus", "worst_angle_deg"):
        out[k] = r.number(v[k], f"verification.{k}")
    for k in ("ts", "discrete_spectral_radius"):
        out[k] = r.opt_number(v[k], f"verification.{k}")
    if (out["ts"] is None) != (out["discrete_spectral_radius"] is None):
        r.fail("verification.discrete_spectral_radius", "must be given exactly when ts is")
    return out


def _optional_sections(r: _Reader, doc: dict, gf: GainFile) -> None:
    """source, design, certificate, verification, solver, timing (each optional / null)."""
    if r.present(doc, "source"):
        gf.source = r.string(doc["source"], "source")
    if r.present(doc, "design"):
        d = r.mapping(doc["design"], "design", DESIGN_KEYS)
        gf.design = {
            "objective": r.string(d["objective"], "design.objective"),
            "margin": r.number(d["margin"], "design.margin"),
        }
    if r.present(doc, "certificate"):
        gf.certificate = _certificate(r, doc["certificate"], gf)
    if r.present(doc, "verification"):
        gf.verification = _verification(r, doc["verification"])
    if r.present(doc, "solver"):
        s = r.mapping(doc["solver"], "solver", SOLVER_KEYS)
        gf.solver = {k: r.string(s[k], f"solver.{k}") for k in SOLVER_KEYS}
    if r.present(doc, "timing"):
        t = r.mapping(doc["timing"], "timing", TIMING_KEYS)
        gf.timing = {k: r.opt_number(t[k], f"timing.{k}") for k in TIMING_KEYS}
    if r.present(doc, "slope"):
        gf.slope = _slope(r, doc["slope"], gf)


def _slope(r: _Reader, node, gf: GainFile) -> dict:
    """The slope section: theta_max_deg in (0, 90), omega_command, n_theta >= 2, K2 and Y2
    (null, or K2 W = Y2 when the file has a certificate)."""
    s = r.mapping(node, "slope", SLOPE_KEYS)
    out = {"theta_max_deg": r.number(s["theta_max_deg"], "slope.theta_max_deg")}
    if not 0 < out["theta_max_deg"] < 90:
        r.fail("slope.theta_max_deg", f"must be in (0, 90) [deg], got {out['theta_max_deg']:g}")
    out["omega_command"] = r.string(s["omega_command"], "slope.omega_command")
    if out["omega_command"] not in OMEGA_COMMANDS:
        r.fail("slope.omega_command", f"must be one of {', '.join(OMEGA_COMMANDS)}")
    out["n_theta"] = r.integer(s["n_theta"], "slope.n_theta", 2)
    n_p, n_omega = verification_grid(gf)
    if n_p * n_omega * out["n_theta"] > MAX_GRID_POINTS:
        r.fail("slope.n_theta", f"n_p x n_omega x n_theta must be <= {MAX_GRID_POINTS}")
    out["K2"] = r.matrix(s["K2"], "slope.K2", (2, 3))
    # D(theta) B K scales the v row by cos(theta): a scheduled v row would add cos^2 K2, which
    # the affine LMIs do not cover (docs/design.md section 3.10); as the C++ loader.
    if np.any(out["K2"][0] != 0.0):
        r.fail(
            "slope.K2",
            "row 0 (the v row) must be zero: only omega is scheduled on cos(theta) "
            "(docs/design.md section 3.10), got " + ", ".join(f"{x:g}" for x in out["K2"][0]),
        )
    out["Y2"] = None
    if r.present(s, "Y2"):
        out["Y2"] = r.matrix(s["Y2"], "slope.Y2", (2, 3))
        if np.any(out["Y2"][0] != 0.0):
            r.fail("slope.Y2", "row 0 (the v row) must be zero, as K2's (Y2 = K2 W)")
    if (out["Y2"] is None) != (gf.certificate is None):
        r.fail("slope.Y2", "must be given exactly when the file has a certificate")
    if out["Y2"] is not None:
        w = gf.certificate["W"]
        scale = max(
            float(np.abs(out["Y2"]).max()), float(np.abs(out["K2"]).max()) * float(np.abs(w).max())
        )
        if np.abs(out["K2"] @ w - out["Y2"]).max() > CERTIFICATE_REL_TOL * scale:
            r.fail("slope.Y2", "does not match the gain (K2 W != Y2)")
    return out


def verification_grid(gf: GainFile) -> tuple:
    """(n_p, n_omega) the loader re-verifies on: the file's recorded grid, else 101 x 21; one
    value along a range that is a single point (src/io/gain_file.cpp)."""
    rec = gf.verification or {}
    n_p = 1 if gf.p_min == gf.p_max else rec.get("n_p", 101)
    n_omega = 1 if gf.omega_range[0] == gf.omega_range[1] else rec.get("n_omega", 21)
    return n_p, n_omega


def _grid(r: _Reader, gf: GainFile) -> None:
    n_p, n_omega = verification_grid(gf)
    if gf.p_min != gf.p_max and n_p < 2:
        r.fail("verification.n_p", "must be >= 2 for a p range")
    if gf.omega_range[0] != gf.omega_range[1] and n_omega < 2:
        r.fail("verification.n_omega", "must be >= 2 for an omega range")


def load(path: str) -> GainFile:
    """Reads and validates a gain file as src/io/gain_file.cpp's parse does (without the
    re-verification: load_verified); raises GainFileError naming the file and key."""
    r = _Reader(path)
    try:
        text = read_text(path, MAX_CONFIG_BYTES)
    except UserError as exc:
        r.fail("", str(exc).removeprefix(f"{path}: "))
    node = _document(r, text)
    if not isinstance(node, yaml.MappingNode):
        r.fail("", "expected a YAML mapping at the top level")
    doc = r.mapping(node, "", REQUIRED_KEYS, OPTIONAL_KEYS)
    gf = _schedule(r, doc, read_header(text))
    _optional_sections(r, doc, gf)
    _grid(r, gf)
    return gf


def load_verified(path: str) -> GainFile:
    """load(), then what the C++ loader (load_gain_file, without allow_unverified) also refuses:
    a gain whose closed-loop poles leave its own region on its grid (verification_grid; key
    "region"), or a certificate whose LMIs do not hold (key "certificate")."""
    from .synthesis import certificate_max_eig
    from .verification import verify

    gf = load(path)
    n_p, n_omega = verification_grid(gf)
    p_range = (gf.p_min, gf.p_max)
    if gf.slope is not None:
        return _load_verified_slope(path, gf, n_p, n_omega)
    ver = verify(gf.k0, gf.k1, p_range, gf.region, p_range, gf.omega_range, n_p, n_omega)
    if not ver.passed:
        raise GainFileError(
            path,
            "region",
            f"gain fails re-verification on a {ver.n_p} x {ver.n_omega} grid: "
            f"{'; '.join(ver.violations)}",
        )
    if gf.certificate is not None:
        c = gf.certificate
        eig, where = certificate_max_eig(
            gf.region, p_range, gf.omega_range, c["W"], c["Y0"], c["Y1"]
        )
        if not eig < 0:
            raise GainFileError(
                path,
                "certificate",
                f"the certificate does not satisfy its LMIs (largest eigenvalue {eig:g} >= 0, "
                f"{where})",
            )
    return gf


def _load_verified_slope(path: str, gf: GainFile, n_p: int, n_omega: int) -> GainFile:
    """load_verified for a slope-aware gain: the inclined-plane model on the file's grid and
    the certificate at every (v_r0, omega_r, slope) vertex."""
    from .slope_synthesis import certificate_max_eig
    from .slope_verification import verify_slope

    s, p_range = gf.slope, (gf.p_min, gf.p_max)
    ver = verify_slope(
        gf,
        gf.region,
        p_range,
        s["theta_max_deg"],
        gf.omega_range,
        s["omega_command"],
        n_p,
        s["n_theta"],
        n_omega,
    )
    if not ver.passed:
        raise GainFileError(
            path,
            "region",
            f"gain fails re-verification on the inclined-plane model ({ver.n_p} x "
            f"{ver.n_theta} x {ver.n_omega} grid): {'; '.join(ver.violations)}",
        )
    if gf.certificate is not None:
        c = gf.certificate
        eig, where = certificate_max_eig(
            gf.region,
            p_range,
            gf.omega_range,
            s["theta_max_deg"],
            s["omega_command"],
            c["W"],
            c["Y0"],
            c["Y1"],
            s["Y2"],
        )
        if not eig < 0:
            raise GainFileError(
                path,
                "certificate",
                f"the certificate does not satisfy its LMIs (largest eigenvalue {eig:g} >= 0, "
                f"{where})",
            )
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
    if gf.slope is not None:
        s = gf.slope
        lines.append("slope:  # K = K0 + v_r0 K1 + cos(theta) K2 (docs/design.md section 3.10)")
        lines.append(f"  theta_max_deg: {fmt_number(s['theta_max_deg'])}  # [deg]")
        lines.append(f"  omega_command: {_fmt_str(s['omega_command'])}")
        lines.append(f"  n_theta: {int(s['n_theta'])}")
        lines.append(f"  K2: {_fmt_matrix(s['K2'])}  # [per unit cos(theta)]")
        y2 = "null" if s["Y2"] is None else _fmt_matrix(s["Y2"])
        lines.append(f"  Y2: {y2}  # K2 = Y2 W^-1")
    return "\n".join(lines) + "\n"


def write_atomic(path: str, text: str) -> None:
    """Writes text to path atomically and durably (fsync before the rename)."""
    write_text_atomically(path, text, durable=True)
