"""The scheduling test (issue 17 part 3): the LPV gain against fixed gains designed at p_min, at
the midpoint and at p_max of the polytope, on a scenario whose feedforward speed sweeps the whole
polytope on flat ground and on slopes (config/scenarios/scheduling_sweep.yaml).

tools/reproduce.py runs every design over a few seeds into OUT/scheduling/<design>/seed_<n>/
(lpv_sim's trace.csv and metrics.json) and writes OUT/scheduling/manifest.json; analyse() reads
them back and judges each LPV design against each fixed design on the sweep phases, where v_r
moves across the polytope (docs/experiments.md "Scheduling").

Phases come from the scenario's reference, not from the errors: a sweep is a maximal run of
control steps where the reference's v_r0 changes (the smooth transition between two segments'
speeds, reference.speed_transition_time), extended by SETTLE_S after it for the error's response;
the start (v_r0 rising from 0 at t = 0) and the stop (v_r0 falling to 0) are not sweeps.
"""

from __future__ import annotations

import concurrent.futures
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from .atomic_file import write_text_atomically
from .bootstrap import paired_difference
from .cli import UserError
from .project import REPO
from .runs import load_metrics, load_trace
from .simulation import RunSpec, command, execute

DEFAULT_SCENARIO = REPO / "config/scenarios/scheduling_sweep.yaml"
DEFAULT_SEEDS = 6
GAINS = REPO / "config/gains"


@dataclass(frozen=True)
class Design:
    label: str  # directory name and table label
    controller: str  # lpv_sim --controller
    gains: Path
    what: str
    lpv: bool


DESIGNS = (
    Design("lpv", "lpv", GAINS / "paper.yaml", "LPV, the paper's published gain (eq. 26)", True),
    Design("lpv-ours", "lpv", GAINS / "paper_lpv.yaml", "LPV, our synthesis (lpv_synth)", True),
    Design("linear-pmin", "linear", GAINS / "linear_pmin.yaml", "fixed, at p_min 0.2 m/s", False),
    Design("linear-mid", "linear", GAINS / "linear.yaml", "fixed, at the midpoint 0.35 m/s", False),
    Design("linear-pmax", "linear", GAINS / "linear_pmax.yaml", "fixed, at p_max 0.5 m/s", False),
)

#: Time after the end of a speed transition that still belongs to its sweep phase [s]: the
#: closed-loop poles have Re < -1.7 1/s (the D-region strip), so 2 s is > 3 time constants.
SETTLE_S = 2.0
#: A difference is of practical significance from this relative size of the median difference
#: on: 10 % of the fixed design's own error (the seed spread of these metrics is about 1 %).
PRACTICAL = 0.10
#: v_r0 changes smaller than this between control steps are not a transition [m/s].
V_EPS = 1e-9
#: A sweep whose middle has |theta_true| above this is "on a slope" [rad] (1 deg).
SLOPE_RAD = math.radians(1.0)
METRICS = (("rms_e1", "e1", "mm"), ("rms_e2", "e2", "mm"), ("rms_e3", "e3", "mrad"))


def sweep_phases(t: np.ndarray, v_r0: np.ndarray, theta: np.ndarray) -> list:
    """[(t_start, t_end, v_from, v_to, on_slope)] of the speed sweeps of a trace (module doc)."""
    changing = np.abs(np.diff(v_r0)) > V_EPS
    idx = np.flatnonzero(changing)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = idx[np.r_[0, breaks + 1]]
    ends = idx[np.r_[breaks, idx.size - 1]] + 1  # the row where v_r0 reached its new value
    out = []
    for a, b in zip(starts, ends):
        v_from, v_to = float(v_r0[a]), float(v_r0[b])
        if v_from <= V_EPS or v_to <= V_EPS:
            continue  # the start or the stop
        mid = (a + b) // 2
        t_end = min(float(t[b]) + SETTLE_S, float(t[-1]))
        out.append((float(t[a]), t_end, v_from, v_to, bool(abs(theta[mid]) > SLOPE_RAD)))
    return out


def phase_mask(t: np.ndarray, phases: list) -> np.ndarray:
    mask = np.zeros(t.shape, dtype=bool)
    for a, b, *_ in phases:
        mask |= (t >= a) & (t <= b)
    return mask


def run_metrics(run_dir: Path) -> dict:
    """The sweep-phase RMS errors of one run (e1, e2 in mm, e3 in mrad), per sweep and over
    all sweeps, with the phases and the whole-run metrics.json values."""
    tr = load_trace(run_dir / "trace.csv")
    phases = sweep_phases(tr["t"], tr["v_r0"], tr["theta_true"])
    mask = phase_mask(tr["t"], phases)
    if not mask.any():
        raise UserError(f"{run_dir}/trace.csv: no speed sweep in the reference")

    def rms(col: str, m: np.ndarray) -> float:
        return float(np.sqrt(np.mean(tr[col][m] ** 2)) * 1e3)

    out: dict = {f"{m}_sweep": rms(m[4:], mask) for m, _, _ in METRICS}
    out["per_sweep"] = [
        {
            "t": [a, b],
            "v_r0": [vf, vt],
            "on_slope": slope,
            **{m: rms(m[4:], phase_mask(tr["t"], [(a, b)])) for m, _, _ in METRICS},
        }
        for a, b, vf, vt, slope in phases
    ]
    out["p_range"] = [float(np.min(tr["p"][mask])), float(np.max(tr["p"][mask]))]
    out["sweep_time_s"] = float(np.count_nonzero(mask) * np.median(np.diff(tr["t"])))
    whole = load_metrics(run_dir / "metrics.json")
    out["whole_run"] = {m: whole.get(m) for m, _, _ in METRICS}
    return out


# --------------------------------------------------------------------------------------------
# The stage (tools/reproduce.py)
# --------------------------------------------------------------------------------------------


def stage_runs(lpv_sim: Path, out: Path, seeds: int, scenario: Path = DEFAULT_SCENARIO) -> list:
    """(RunSpec, lpv_sim command, run directory, seed) of every run of the stage."""
    todo = []
    for d in DESIGNS:
        spec = RunSpec(scenario, d.label, d.label, d.controller, True, "kf", d.gains)
        for s in range(1, seeds + 1):
            run_dir = out / d.label / f"seed_{s}"
            todo.append((spec, command(lpv_sim, spec, run_dir, seed=s), run_dir, s))
    return todo


@dataclass
class PendingStage:
    """The runs of the stage submitted to a pool (submit_stage), not yet waited for."""

    futures: dict  # future -> (spec, seed)
    out: Path
    seeds: int
    scenario: Path
    start: float


def submit_stage(
    pool: concurrent.futures.Executor,
    lpv_sim: Path,
    out: Path,
    logs: Path,
    seeds: int = DEFAULT_SEEDS,
    timeout: float = 300.0,
    scenario: Path = DEFAULT_SCENARIO,
) -> PendingStage:
    """Queues every design x seeds 1..`seeds` on `scenario` in `pool` (tools/reproduce.py: the
    paper simulations' pool, behind their runs); finish_stage() waits for them."""
    start = time.monotonic()
    futs = {
        pool.submit(execute, sp, cmd, rd, logs / sp.label / f"seed_{s}.log", timeout): (sp, s)
        for sp, cmd, rd, s in stage_runs(lpv_sim, out, seeds, scenario)
    }
    return PendingStage(futs, out, seeds, scenario, start)


def finish_stage(pending: PendingStage) -> dict:
    """Waits for the runs of submit_stage(); returns (and writes as OUT/manifest.json) the
    manifest: the designs, the seeds, the failed runs and the wall time from the submission."""
    failed = []
    for f in concurrent.futures.as_completed(pending.futures):
        r = f.result()
        if not r.ok:
            sp, s = pending.futures[f]
            failed.append(f"{sp.label} seed {s}: {r.error}")
    manifest = {
        "scenario": str(pending.scenario),
        "seeds": [1, pending.seeds],
        "designs": [
            {"label": d.label, "controller": d.controller, "gains": str(d.gains), "what": d.what}
            for d in DESIGNS
        ],
        "failed": sorted(failed),
        "wall_time_s": time.monotonic() - pending.start,
    }
    write_text_atomically(pending.out / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    return manifest


def run_stage(
    lpv_sim: Path,
    out: Path,
    logs: Path,
    seeds: int = DEFAULT_SEEDS,
    jobs: int = 2,
    timeout: float = 300.0,
    scenario: Path = DEFAULT_SCENARIO,
) -> dict:
    """The stage on its own pool of `jobs` runs: submit_stage() then finish_stage()."""
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        return finish_stage(submit_stage(pool, lpv_sim, out, logs, seeds, timeout, scenario))


# --------------------------------------------------------------------------------------------
# The comparison (report_scheduling.py)
# --------------------------------------------------------------------------------------------


def verdict(diff) -> str:
    """'better', 'worse' or 'no practical difference' for a paired median difference
    lpv - fixed: better (worse) when its whole interval is below (above) 0 and the relative
    median difference is at least PRACTICAL."""
    rel = diff.relative
    if rel is not None and diff.hi < 0.0 and rel <= -PRACTICAL:
        return "better"
    if rel is not None and diff.lo > 0.0 and rel >= PRACTICAL:
        return "worse"
    return "no practical difference"


def analyse(directory: Path) -> dict:
    """Per design the sweep-phase metrics of every seed, and per (LPV design, fixed design,
    metric) the paired difference over the seeds and its verdict."""
    manifest = json.loads((directory / "manifest.json").read_text())
    designs = [d["label"] for d in manifest["designs"]]
    lo, hi = manifest["seeds"]
    per: dict = {d: {} for d in designs}
    missing = []
    for d in designs:
        for s in range(lo, hi + 1):
            rd = directory / d / f"seed_{s}"
            if (rd / "trace.csv").is_file():
                per[d][s] = run_metrics(rd)
            else:
                missing.append(f"{d} seed {s}")
    lpv = [d["label"] for d in manifest["designs"] if d["controller"] == "lpv"]
    fixed = [d["label"] for d in manifest["designs"] if d["controller"] != "lpv"]
    comparisons = []
    for a in lpv:
        for b in fixed:
            seeds = sorted(set(per[a]) & set(per[b]))
            if not seeds:
                continue
            for m, _, _ in METRICS:
                key = f"{m}_sweep"
                diff = paired_difference(
                    [per[a][s][key] for s in seeds], [per[b][s][key] for s in seeds]
                )
                comparisons.append(
                    {"lpv": a, "fixed": b, "metric": m, **diff.as_dict(), "verdict": verdict(diff)}
                )
    return {"manifest": manifest, "runs": per, "missing": missing, "comparisons": comparisons}


def median_of(per_design: dict, key: str) -> Optional[float]:
    vals = [r[key] for r in per_design.values()]
    return float(np.median(vals)) if vals else None
