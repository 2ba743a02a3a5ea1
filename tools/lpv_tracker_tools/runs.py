"""Run directories of lpv_sim: the run-name grammar, the one reader of trace.csv, and loading
the runs of a reproduction (docs/outputs.md).

A run directory is RUNS/<scenario>/<controller>-<comp|nocomp>-<estimator>/ holding trace.csv and
metrics.json; tools/reproduce.py writes the one-factor-at-a-time design ``DESIGN`` around
``BASELINE`` plus the ``EXTRA_RUNS``, and RUNS/manifest.json.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import threading
import warnings
from pathlib import Path
from typing import Optional

import numpy as np

from . import bounded_file
from .cli import UserError
from .metrics_file import decoded
from .project import CONTROLLERS, ESTIMATORS

# --------------------------------------------------------------------------------------------
# Run names
# --------------------------------------------------------------------------------------------

#: The baseline rerun with the pitch filter calibrated by lpv_calibrate (lpv_sim --calibration):
#: its estimator part of the run name.
CALIBRATED = "kfcal"
#: Controller label of the LPV controller with our own synthesised gain (tools/lpv_synth.py).
OURS = "lpv-ours"


def run_name(label: str, compensated: bool, estimator: str) -> str:
    """'<controller label>-<comp|nocomp>-<estimator>'."""
    return f"{label}-{'comp' if compensated else 'nocomp'}-{estimator}"


def parse_run_name(name: str) -> Optional[tuple]:
    """'<controller>-<comp|nocomp>-<estimator>' -> (controller, compensated, estimator); the
    estimator 'kfcal' is the Kalman filter with the calibrated parameters."""
    parts = name.split("-")
    if (
        len(parts) < 3
        or parts[-2] not in ("comp", "nocomp")
        or parts[-1] not in ESTIMATORS + (CALIBRATED,)
    ):
        return None
    controller = "-".join(parts[:-2])
    if not controller:
        return None
    return controller, parts[-2] == "comp", parts[-1]


#: The one-factor-at-a-time design around BASELINE, (controller, compensated, estimator): the
#: three controllers with and without tilt compensation (Kalman pitch), then the LPV controller
#: with compensation and each other pitch estimator.
DESIGN = tuple(
    [(c, comp, "kf") for c in CONTROLLERS for comp in (True, False)]
    + [("lpv", True, e) for e in ESTIMATORS if e != "kf"]
)
DESIGN_RUNS = tuple(run_name(*d) for d in DESIGN)
BASELINE = run_name("lpv", True, "kf")
CALIBRATED_RUN = run_name("lpv", True, CALIBRATED)
#: optional runs: the LPV controller with our own synthesised gain (tools/lpv_synth.py), and
#: the calibrated baseline.
EXTRA_RUNS = (run_name(OURS, True, "kf"), CALIBRATED_RUN)

ESTIMATOR_LABEL = {
    "kf": "Kalman",
    "accel": "accelerometer only",
    "gyro": "gyro only",
    "truth": "true pitch",
    CALIBRATED: "Kalman, calibrated",
}


DEG = 180.0 / math.pi


# --------------------------------------------------------------------------------------------
# Reading a run (the interface with lpv_sim, docs/outputs.md)
# --------------------------------------------------------------------------------------------


class ReportError(UserError):
    """A problem with the input runs; the message names the directory, file or column."""


def _read_text(path: Path, limit: int) -> str:
    """bounded_file.read_text(), its refusals as ReportError."""
    try:
        return bounded_file.read_text(path, limit)
    except UserError as exc:
        raise ReportError(str(exc)) from None


class MissingRunFile(ReportError):
    """trace.csv or metrics.json of a run does not exist (a failed or absent run)."""


#: trace.csv columns this report reads; a run lacking any of them is an error.
TRACE_COLUMNS = (
    "t",
    "x",
    "y",
    "z",
    "psi",
    "theta_true",
    "theta_hat",
    "theta_kf",
    "theta_accel",
    "theta_gyro",
    "x_r",
    "y_r",
    "psi_r",
    "v_r0",
    "v_r",
    "omega_r",
    "v_cmd",
    "omega_cmd",
    "e1",
    "e2",
    "e3",
    "p",
    "ground_speed",
    "outside_polytope",
    "push_active",
)


#: metrics.json keys this report reads (a value may be null, the key must be there).
METRIC_KEYS = (
    "rms_e1",
    "rms_e2",
    "rms_e3",
    "max_abs_e2",
    "ground_speed_rms_error",
    "pitch_rmse",
    "pitch_rmse_kf",
    "pitch_rmse_accel",
    "pitch_rmse_gyro",
    "time_outside_polytope",
    "recovery_time",
    "wall_time_s",
    "real_time_factor",
)


@dataclasses.dataclass
class Trace:
    """A trace.csv as read: every column numeric (docs/outputs.md), NaN where a cell is not a
    number or is missing."""

    path: Path
    header: tuple
    columns: dict  # name -> np.ndarray
    rows: int
    malformed: Optional[str] = None  # first cell that is not a number or row of the wrong length

    @property
    def nonfinite(self) -> dict:
        """{column: number of cells that are not a finite number}, only columns that have any."""
        bad = {name: int(np.count_nonzero(~np.isfinite(v))) for name, v in self.columns.items()}
        return {name: n for name, n in bad.items() if n}


#: Traces read ahead by preload_trace(): resolved path -> (the file's identity when it was
#: read, Trace); read_trace() takes each one once, if the file has not changed since.
_PRELOADED: dict = {}
_PRELOAD_LOCK = threading.Lock()


def _identity(path: Path) -> tuple:
    """What says the file is still the one that was read: inode, size, modification time."""
    st = path.stat()
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


def preload_trace(path: Path) -> None:
    """Reads `path` now (reproduce.py: in the simulation pool's thread, as soon as its run has
    ended, while the other runs go on) for a later read_trace() of the same, unchanged file.
    Never raises: a file that cannot be read is read (and its error raised) by read_trace()."""
    try:
        before = _identity(path)
        trace = _read_trace_file(path)
        if _identity(path) != before:
            return
    except (OSError, UserError):
        return
    with _PRELOAD_LOCK:
        _PRELOADED[path.resolve()] = (before, trace)


def _take_preloaded(path: Path) -> Optional[Trace]:
    """The preloaded Trace of `path` (removed from the cache), if the file is unchanged."""
    with _PRELOAD_LOCK:
        if not _PRELOADED:
            return None
        try:
            entry = _PRELOADED.pop(path.resolve(), None)
            return entry[1] if entry is not None and entry[0] == _identity(path) else None
        except OSError:
            return None


def read_trace(path: Path) -> Trace:
    """The one reader of trace.csv. Tolerant: a cell that is not a number (or is missing from a
    short row) is NaN and `malformed` says where the first one is; load_trace() is the strict
    use. Raises MissingRunFile when the file does not exist, ReportError without a header. A
    trace preload_trace() read ahead is returned instead of reading the unchanged file again."""
    preloaded = _take_preloaded(path)
    if preloaded is not None:
        return dataclasses.replace(preloaded, path=path)
    return _read_trace_file(path)


def clear_preloaded() -> None:
    """Drops the traces preload_trace() read that nobody took."""
    with _PRELOAD_LOCK:
        _PRELOADED.clear()


def _read_trace_file(path: Path) -> Trace:
    """read_trace() from the file."""
    if not path.exists():
        raise MissingRunFile(f"missing file {path}")
    text = _read_text(path, bounded_file.MAX_RECORDING_BYTES)
    header = tuple(c.strip() for c in next(csv.reader(io.StringIO(text, newline="")), []))
    if not header or not all(header):
        raise ReportError(f"{path}: no header row")
    try:  # the fast path: a clean numeric CSV
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data"
            data = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2, comments=None)
    except ValueError:
        data = None
    if data is not None and data.shape[0] > 0 and data.shape[1] == len(header):
        return Trace(path, header, {c: data[:, i] for i, c in enumerate(header)}, data.shape[0])
    return _read_trace_cells(path, text, header)


def _read_trace_cells(path: Path, text: str, header: tuple) -> Trace:
    """read_trace() cell by cell, for a file that is not a clean numeric CSV."""
    values = [[] for _ in header]
    malformed = None
    reader = csv.reader(io.StringIO(text, newline=""))
    next(reader, None)
    for row in reader:
        if not row:
            continue
        if len(row) != len(header) and malformed is None:
            malformed = (
                f"{len(row)} values in data row {len(values[0]) + 1} but {len(header)} header names"
            )
        for i, name in enumerate(header):
            try:
                v = float(row[i])
            except (IndexError, ValueError):
                v = math.nan
                if malformed is None and i < len(row):
                    malformed = (
                        f"data row {len(values[0]) + 1}, column {name}: {row[i]!r} is not a number"
                    )
            values[i].append(v)
    cols = {name: np.asarray(v, dtype=float) for name, v in zip(header, values)}
    return Trace(path, header, cols, len(values[0]), malformed)


def load_trace(path: Path) -> dict:
    """trace.csv -> {column: array} for the report; errors name the file and the missing
    columns, the first cell that is not a number, or too few rows."""
    trace = read_trace(path)
    missing = [c for c in TRACE_COLUMNS if c not in trace.header]
    if missing:
        raise ReportError(f"{path}: missing column(s) {', '.join(missing)}")
    if trace.malformed:
        raise ReportError(f"{path}: cannot parse as numeric CSV: {trace.malformed}")
    if trace.rows < 2:
        raise ReportError(f"{path}: needs at least 2 data rows, has {trace.rows}")
    return trace.columns


def intervals(t: np.ndarray, flag: np.ndarray) -> list:
    """Contiguous [t_start, t_end) intervals where flag is set."""
    on = np.asarray(flag) > 0.5
    if not on.any():
        return []
    d = np.diff(on.astype(int), prepend=0, append=0)
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    return [(float(t[a]), float(t[b]) + dt) for a, b in zip(starts, ends)]


def load_metrics(path: Path) -> dict:
    if not path.exists():
        raise MissingRunFile(f"missing file {path}")
    try:
        metrics = json.loads(_read_text(path, bounded_file.MAX_JSON_BYTES))
    except json.JSONDecodeError as exc:
        raise ReportError(f"{path}: invalid JSON: {exc}") from exc
    if not isinstance(metrics, dict):
        raise ReportError(f"{path}: expected a JSON object")
    missing = [k for k in METRIC_KEYS if k not in metrics]
    if missing:
        raise ReportError(f"{path}: missing key(s) {', '.join(missing)}")
    return decoded(metrics)  # "nan", "inf", "-inf" as floats


@dataclasses.dataclass
class Run:
    scenario: str
    name: str  # directory name, e.g. "lpv-comp-kf"
    controller: str  # "lpv", "nonlinear", "linear", "lpv-ours"
    compensated: bool
    estimator: str
    path: Path
    trace: dict
    metrics: dict


def load_run(scenario: str, run_dir: Path) -> Run:
    parsed = parse_run_name(run_dir.name)
    if parsed is None:
        raise ReportError(f"{run_dir}: name is not <controller>-<comp|nocomp>-<estimator>")
    controller, compensated, estimator = parsed
    return Run(
        scenario,
        run_dir.name,
        controller,
        compensated,
        estimator,
        run_dir,
        load_trace(run_dir / "trace.csv"),
        load_metrics(run_dir / "metrics.json"),
    )


def load_manifest(runs_dir: Path) -> Optional[dict]:
    path = runs_dir / "manifest.json"
    if not path.exists():
        return None
    try:
        return json.loads(_read_text(path, bounded_file.MAX_JSON_BYTES))
    except json.JSONDecodeError as exc:
        raise ReportError(f"{path}: invalid JSON: {exc}") from exc


@dataclasses.dataclass
class Collection:
    """All runs found, grouped by scenario, plus the runs that were expected but are missing."""

    runs: dict  # scenario -> {run name -> Run}
    missing: dict  # scenario -> {run name -> reason}
    manifest: Optional[dict]


def collect_runs(runs_dir: Path, partial: bool) -> Collection:
    """Loads every run. Without `partial`, a missing design run is an error naming its directory."""
    if not runs_dir.is_dir():
        what = "is not a directory" if runs_dir.exists() else "does not exist"
        raise ReportError(f"{runs_dir}: runs directory {what}")
    manifest = load_manifest(runs_dir)
    expected: dict = {}  # scenario -> {name -> reason if it failed}
    if manifest is not None:
        for entry in manifest.get("runs", []):
            reason = None if entry.get("ok", True) else entry.get("error", "run failed")
            expected.setdefault(entry["scenario"], {})[entry["name"]] = reason
    else:
        for sdir in sorted(p for p in runs_dir.iterdir() if p.is_dir()):
            names = [d.name for d in sdir.iterdir() if d.is_dir() and parse_run_name(d.name)]
            if names:
                expected[sdir.name] = {n: None for n in set(names) | set(DESIGN_RUNS)}
    if not expected:
        raise ReportError(
            f"no run directories (<scenario>/<controller>-<comp|nocomp>-<estimator>) "
            f"under {runs_dir}"
        )
    runs: dict = {}
    missing: dict = {}
    for scenario in sorted(expected, key=scenario_sort_key):
        runs[scenario] = {}
        missing[scenario] = {}
        for name in sorted(expected[scenario], key=run_sort_key):
            run_dir = runs_dir / scenario / name
            reason = expected[scenario][name]
            if reason is None and not run_dir.is_dir():
                reason = f"directory {run_dir} does not exist"
            if reason is not None:
                if not partial:
                    raise ReportError(f"run {scenario}/{name} is missing: {reason}")
                missing[scenario][name] = reason
                continue
            try:
                runs[scenario][name] = load_run(scenario, run_dir)
            except MissingRunFile as exc:
                # (A malformed file is an interface bug, not a failed run: always an error.)
                if not partial:
                    raise
                missing[scenario][name] = str(exc)
    return Collection(runs, missing, manifest)


def scenario_sort_key(name: str) -> tuple:
    """The paper's order (ramps, then curve), then any other scenario alphabetically."""
    order = ["paper_ramps", "paper_curve"]
    return (order.index(name) if name in order else len(order), name)


def run_sort_key(name: str) -> tuple:
    order = list(DESIGN_RUNS) + list(EXTRA_RUNS)
    return (order.index(name) if name in order else len(order), name)
