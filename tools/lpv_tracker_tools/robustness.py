"""The results of reproduce.py's robustness stage, as read for the report: fault runs scanned
for non-finite values, the Monte Carlo campaign's summary, the malformed-file corpus test, and
the latest scripts/fuzz.sh summary (quoted; this job does not fuzz).

OUT/robustness/ holds manifest.json, faults/<scenario>/<controller>/ and campaign/summary.json.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import math
from pathlib import Path
from typing import Optional

import numpy as np

from . import bounded_file, campaign_stats
from .cli import UserError
from .metrics_file import NON_FINITE_STRINGS, decoded
from .project import CONTROLLERS, REPO
from .runs import MissingRunFile, ReportError, Trace, read_trace

#: Window at the end of a fault run over which max(|e1|, |e2|) says whether it recovered [s].
END_WINDOW_S = 2.0


#: trace.csv columns that are outputs of the controller and the estimators (docs/outputs.md):
#: the commands and the wheel targets sent to the motors, and every pitch and bias estimate.
OUTPUT_COLUMNS = (
    "v_cmd",
    "omega_cmd",
    "wheel_left",
    "wheel_right",
    "theta_hat",
    "bias_hat",
    "theta_kf",
    "theta_accel",
    "theta_gyro",
    "theta_incl",
    "roll_incl",
)


@dataclasses.dataclass
class OutputScan:
    rows: int
    nonfinite_trace: dict  # column -> number of non-finite or non-numeric cells
    nonfinite_metrics: list  # metrics.json keys holding a non-finite number
    columns: tuple = ()  # trace.csv's header

    @property
    def output_columns(self) -> list:
        """The OUTPUT_COLUMNS in this trace."""
        return [c for c in OUTPUT_COLUMNS if c in self.columns]

    @property
    def output_cells(self) -> int:
        return self.rows * len(self.output_columns)

    @property
    def nonfinite_outputs(self) -> int:
        """Non-finite cells in the command and estimate columns."""
        return sum(self.nonfinite_trace.get(c, 0) for c in self.output_columns)


def _nonfinite_keys(doc, prefix: str = "") -> list:
    if isinstance(doc, dict):
        return [k for key, v in doc.items() for k in _nonfinite_keys(v, f"{prefix}{key}.")]
    if isinstance(doc, list):
        return [k for i, v in enumerate(doc) for k in _nonfinite_keys(v, f"{prefix}{i}.")]
    if isinstance(doc, float) and not math.isfinite(doc):
        return [prefix.rstrip(".")]
    if isinstance(doc, str) and doc in NON_FINITE_STRINGS:  # lpv_sim's "nan", "inf", "-inf"
        return [prefix.rstrip(".")]
    return []


def _read_json(path: Path):
    """bounded_file.read_json(), its refusals as ReportError, invalid JSON as ValueError."""
    try:
        text = bounded_file.read_text(path, bounded_file.MAX_JSON_BYTES)
    except UserError as exc:
        raise ReportError(str(exc)) from None
    return json.loads(text)


def scan_run_outputs(run_dir: Path) -> OutputScan:
    """Non-finite values in a run's trace.csv (every column) and metrics.json (every number;
    Python's json reads NaN and Infinity; a file that is not JSON at all counts as one)."""
    return _scan(run_dir)[0]


def _scan(run_dir: Path) -> tuple:
    """(OutputScan, Trace) of a run directory (see scan_run_outputs)."""
    trace = read_trace(run_dir / "trace.csv")
    path = run_dir / "metrics.json"
    if not path.exists():
        raise MissingRunFile(f"missing file {path}")
    try:
        doc = _read_json(path)
        keys = _nonfinite_keys({k: v for k, v in doc.items() if k != "non_finite_metrics"})
        listed = doc.get("non_finite_metrics")
        keys += [str(k) for k in listed if k not in keys] if isinstance(listed, list) else []
    except json.JSONDecodeError:
        keys = ["(not valid JSON)"]
    except AttributeError:
        keys = ["(not a JSON object)"]
    return OutputScan(trace.rows, trace.nonfinite, keys, trace.header), trace


def fault_expectation(path: Path) -> tuple:
    """(fault, expectation) quoted from the comment block at the top of a fault scenario: the
    text after 'Fault:' up to 'Expectation', and from 'Expectation' to the end of the block."""
    try:
        lines = bounded_file.read_text(path, bounded_file.MAX_CONFIG_BYTES).splitlines()
    except UserError:
        return None, None
    block = []
    for ln in lines:
        if not ln.startswith("#"):
            break
        block.append(ln.lstrip("#").strip())
    text = " ".join(b for b in block if b)
    fault, expect = text, None
    i = text.find("Expectation")
    if i >= 0:
        fault, expect = text[:i].strip(), text[i:]
        colon = expect.find(":")
        if 0 <= colon < 60:  # 'Expectation:' or 'Expectation (tests/sim/test_faults.cpp):'
            expect = expect[colon + 1 :].strip()
    if fault.startswith("Fault:"):
        fault = fault[len("Fault:") :].strip()
    return fault or None, expect


@dataclasses.dataclass
class FaultRun:
    scenario: str
    controller: str
    scenario_file: Optional[Path]
    finished: bool
    error: Optional[str]  # why it did not finish
    scan: Optional[OutputScan]
    metrics: dict
    derived: dict  # max_abs_e1, end_error, has_push

    @property
    def nonfinite(self) -> bool:
        return self.scan is not None and bool(
            self.scan.nonfinite_trace or self.scan.nonfinite_metrics
        )

    @property
    def survived(self) -> bool:
        return self.finished and self.scan is not None and not self.nonfinite


@dataclasses.dataclass
class Robustness:
    path: Path
    manifest: dict
    faults: list  # FaultRun
    campaign: Optional[dict]  # lpv_campaign's summary.json
    campaign_error: Optional[str]
    # The latest scripts/fuzz.sh summary.json, quoted (this job does not fuzz): its path as
    # reproduce.py's manifest gives it (None: no entry), the summary (None: no usable file),
    # why it is unusable, and when it was written.
    fuzz_file: Optional[Path] = None
    fuzz: Optional[dict] = None
    fuzz_error: Optional[str] = None
    fuzz_made: Optional[str] = None

    @property
    def malformed_info(self) -> Optional[dict]:
        """reproduce.py's record of the malformed-corpus test (None: not in the manifest)."""
        return self.manifest.get("malformed")

    def malformed_state(self) -> str:
        """'not run', 'skipped', 'ok' or 'failed'."""
        m = self.malformed_info
        if m is None:
            return "not run"
        if m.get("skipped"):
            return "skipped"
        return "ok" if m.get("ok") and not m.get("error") else "failed"

    def fuzz_state(self) -> str:
        """Of the quoted fuzz summary: 'not run' (none), 'unreadable', 'ok' or 'failed' (a crash,
        a harness that failed)."""
        if self.fuzz is None:
            return "unreadable" if self.fuzz_error else "not run"
        loaders = self.fuzz.get("loaders") or []
        bad = (
            self.fuzz.get("status") != "ok"
            or not loaders
            or any(e.get("status") != "ok" or int(e.get("crashes") or 0) for e in loaders)
        )
        return "failed" if bad else "ok"

    def totals(self) -> dict:
        f = self.faults
        camp = (self.campaign or {}).get("controllers") or {}
        camp_runs = sum(int(e.get("runs", 0)) for e in camp.values())
        camp_failed = sum(int(e.get("failed", 0)) for e in camp.values())
        camp_nonfinite = sum(
            1
            for e in camp.values()
            for x in e.get("failures") or []
            if "non-finite" in str(x.get("error"))
        )
        scans = [r.scan for r in f if r.finished and r.scan is not None]
        fuzz_crashes = None  # of the quoted summary: not counted among this job's crashes
        if self.fuzz is not None:
            fuzz_crashes = sum(int(e.get("crashes") or 0) for e in self.fuzz.get("loaders") or [])
        m = self.malformed_info or {}
        return {
            "runs": len(f),
            "survived": sum(r.survived for r in f),
            "crashes": sum(not r.finished for r in f),
            "nonfinite": sum(r.nonfinite for r in f),
            "traces": len(scans),
            "output_cells": sum(sc.output_cells for sc in scans),
            "nonfinite_outputs": sum(sc.nonfinite_outputs for sc in scans),
            "campaign_runs": camp_runs,
            "campaign_ok": camp_runs - camp_failed,
            "campaign_failed": camp_failed,
            "campaign_nonfinite": camp_nonfinite,
            "fuzz_crashes": fuzz_crashes,  # None: no fuzz summary quoted
            "malformed_crashed": bool(m.get("crashed")) if m and not m.get("skipped") else None,
        }

    @property
    def ok(self) -> bool:
        """This job's verdict: the quoted fuzz summary is not part of it."""
        t = self.totals()
        return (
            t["runs"] > 0
            and t["survived"] == t["runs"]
            and self.campaign_error is None
            and self.campaign is not None
            and t["campaign_failed"] == 0
            and self.malformed_state() != "failed"
        )


def _load_fault_run(entry: dict, root: Path) -> FaultRun:
    scenario, controller = entry["scenario"], entry["controller"]
    run_dir = Path(entry.get("run_dir") or root / "faults" / scenario / controller)
    sc_file = entry.get("scenario_file")
    sc_file = Path(sc_file) if sc_file else REPO / "config/scenarios/faults" / f"{scenario}.yaml"
    finished = bool(entry.get("finished", True))
    error = entry.get("error") if not finished else None
    scan, metrics, derived = None, {}, {}
    if finished:
        try:
            scan, trace = _scan(run_dir)
            metrics = _read_json(run_dir / "metrics.json")
            metrics = decoded(metrics) if isinstance(metrics, dict) else {}
        except MissingRunFile as exc:
            finished, error = False, f"{exc} (lpv_sim did not write it)"
        except (ReportError, ValueError) as exc:
            scan = OutputScan(0, {}, [f"(unreadable: {exc})"])
        else:
            derived = _fault_metrics(trace)
    return FaultRun(scenario, controller, sc_file, finished, error, scan, metrics, derived)


def _fault_metrics(trace: Trace) -> dict:
    """max_abs_e1 (and when), end_error, stop_overshoot_e1 and has_push of a fault run's trace,
    taken while the reference runs (v_r0 > 0)."""
    cols = trace.columns
    derived = {}
    t, v = cols.get("t"), cols.get("v_r0")
    e1, e2 = cols.get("e1"), cols.get("e2")
    if t is not None and t.size and e1 is not None and e2 is not None:
        # Over the reference only: once v_r0 drops to 0 the robot stops with an overshoot.
        moving = np.flatnonzero(v > 0) if v is not None else np.arange(t.size)
        last = int(moving[-1]) if moving.size else t.size - 1
        on = np.arange(t.size) <= last
        end = on & (t >= t[last] - END_WINDOW_S)
        i = int(np.nanargmax(np.abs(e1[on])))
        derived["max_abs_e1"], derived["max_abs_e1_t"] = float(abs(e1[i])), float(t[i])
        derived["end_error"] = float(np.nanmax(np.maximum(np.abs(e1[end]), np.abs(e2[end]))))
        if last + 1 < t.size:
            derived["stop_overshoot_e1"] = float(np.nanmax(np.abs(e1[last + 1 :])))
        push = cols.get("push_active")
        derived["has_push"] = bool(push is not None and np.nansum(push) > 0)
    return derived


def load_robustness(path: Path) -> Robustness:
    """OUT/robustness as reproduce.py writes it (manifest.json, faults/<scenario>/<controller>/,
    campaign/summary.json); without a manifest, the run directories found are used."""
    if not path.is_dir():
        raise ReportError(f"robustness directory {path} does not exist")
    manifest = {}
    mpath = path / "manifest.json"
    if mpath.exists():
        try:
            manifest = _read_json(mpath)
        except json.JSONDecodeError as exc:
            raise ReportError(f"{mpath}: invalid JSON: {exc}") from exc
    entries = manifest.get("faults")
    if entries is None:
        entries = [
            {"scenario": s.name, "controller": c.name}
            for s in sorted((path / "faults").glob("*"))
            if s.is_dir()
            for c in sorted(s.iterdir())
            if c.is_dir()
        ]
    order = {c: i for i, c in enumerate(CONTROLLERS)}
    entries = sorted(entries, key=lambda e: (e["scenario"], order.get(e["controller"], 9)))
    faults = [_load_fault_run(e, path) for e in entries]
    camp_info = manifest.get("campaign") or {}
    campaign, camp_error = None, None
    summary = Path(camp_info.get("out") or path / "campaign") / "summary.json"
    if summary.exists():
        try:
            campaign = _read_json(summary)
        except json.JSONDecodeError as exc:
            camp_error = f"{summary}: invalid JSON: {exc}"
        except ReportError as exc:
            camp_error = str(exc)
    if camp_info and not camp_info.get("ok", True):
        camp_error = camp_info.get("error") or "lpv_campaign failed"
    elif campaign is None and camp_error is None:
        camp_error = f"no campaign summary ({summary} does not exist)"
    info = manifest.get("fuzz")
    fuzz_file = None
    if isinstance(info, dict) and info.get("summary_file"):
        fuzz_file = Path(info["summary_file"])
    fuzz, fuzz_error, fuzz_made = load_fuzz_summary(fuzz_file)
    return Robustness(
        path, manifest, faults, campaign, camp_error, fuzz_file, fuzz, fuzz_error, fuzz_made
    )


def load_fuzz_summary(path: Optional[Path]) -> tuple:
    """(summary, error, written) of a scripts/fuzz.sh summary.json: (None, None, None) when
    there is none; `written` is its "finished_utc" (fuzz.sh's timestamp), else the file's
    modification time, as text."""
    if path is None or not path.is_file():
        return None, None, None
    try:
        doc = _read_json(path)
        if not isinstance(doc, dict) or not isinstance(doc.get("loaders"), list):
            raise ValueError("no 'loaders' list")
        mtime = path.stat().st_mtime
    except (ReportError, OSError, ValueError) as exc:
        return None, f"{type(exc).__name__}: {exc}", None
    stamp = doc.get("finished_utc")
    if isinstance(stamp, str) and stamp:
        made = f"finished {stamp}"
    else:
        when = datetime.datetime.fromtimestamp(mtime, datetime.timezone.utc)
        made = f"file modified {when.strftime('%Y-%m-%dT%H:%M:%SZ')}"
    if doc.get("commit"):
        made += f", commit {doc['commit']}"
    return doc, None, made


def campaign_spread(campaign: dict) -> dict:
    """{metric: {controller: values relative to their median - 1 [%]}} for lpv_campaign's
    plotted metrics with a positive median."""
    out = {}
    for key in campaign_stats.PLOTTED:
        for ctrl, e in (campaign.get("controllers") or {}).items():
            m = (e.get("metrics") or {}).get(key) or {}
            vals, med = m.get("values") or [], m.get("median")
            if vals and med:
                out.setdefault(key, {})[ctrl] = [100.0 * (v / med - 1.0) for v in vals]
    return out
