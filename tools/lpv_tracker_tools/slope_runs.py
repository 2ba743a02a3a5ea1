"""The slope runs of the reproduction: turning on inclined planes, across a side slope and over
rolling hills (docs/experiments.md, "Slopes"), in OUT/slopes/<scenario>/<run>/ beside the paper's
runs, with OUT/slopes/manifest.json. reproduce.py runs them in the same pool as the paper's;
report_slopes.py reads them.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Optional

from . import bounded_file
from .project import CONTROLLERS, REPO
from .runs import MissingRunFile, ReportError, load_metrics, load_trace

#: The scenarios (config/scenarios/<name>.yaml): a 0.5 m circle at 0.3 m/s on the flat and on a
#: 20 and a 30 deg plane, a traverse across a 20 deg side slope, an oval over two ridges.
ARC_SCENARIOS = ("arc_flat", "arc_on_plane_20", "arc_on_plane_30")
SLOPE_SCENARIOS = ARC_SCENARIOS + ("side_slope_20", "rolling_hills")
#: lpv_sim option that converts the yaw rate to the body z rate (docs/design.md section 3.1.1).
BODY_RATE = "--body-rate"
#: Run-name suffix of the runs without that conversion (the controllers' omega sent as the
#: body rate, as in the paper).
NO_CONVERSION = "no-conversion"
#: The slope-aware gain (tools/lpv_synth.py --theta-max 30), run as the controller label
#: SLOPE_GAIN; designed for omega sent as the body rate, so run without the conversion.
SLOPE_GAIN = "lpv-slope"
DEFAULT_GAINS_SLOPE = REPO / "config/gains/slope_lpv.yaml"
#: The slope speed governor (lpv_sim --governor, docs/design.md section 3.12) off and on, lpv
#: with the Kalman pitch, on the fault scenarios it is for (each file states its bound).
GOVERNOR_SCENARIOS = ("too_steep_ramp", "low_friction_ramp")  # in config/scenarios/faults/
GOVERNOR = "lpv-governor"
#: The slope in eq. (11) near creases (docs/design.md section 11, "Creases"), lpv with the true
#: pitch (only the geometry differs): none, the chassis pitch (default), the slope under the
#: driven wheels (lpv_sim --wheel-slope).
CREASE_SCENARIOS = ("paper_ramps", "paper_curve")
CREASES = "lpv-creases"
CREASE_MODES = (
    ("none", ("--no-tilt-compensation",)),
    ("chassis", ()),
    ("wheels", ("--wheel-slope",)),
)


@dataclasses.dataclass(frozen=True)
class SlopeRun:
    """One slope run: OUT/slopes/<scenario>/<name>/."""

    scenario: str  # config/scenarios/<scenario>.yaml
    name: str  # run directory name
    controller: str  # lpv_sim --controller
    estimator: str  # lpv_sim --estimator
    options: tuple  # further lpv_sim options
    gains: str  # "lpv", "linear", "slope" (DEFAULT_GAINS_SLOPE) or "" (none: nonlinear)
    folder: str = ""  # the scenario file's folder under the scenario directory ("faults")


def _gains(controller: str) -> str:
    return "" if controller == "nonlinear" else controller


#: Every controller with the conversion and the true pitch and roll on every slope scenario
#: (issue 16's target holds for the true attitude); on the arcs also without the conversion,
#: and the slope-aware gain.
SLOPE_RUNS = tuple(
    [
        SlopeRun(s, c, c, "truth", (BODY_RATE,), _gains(c))
        for s in SLOPE_SCENARIOS
        for c in CONTROLLERS
    ]
    + [
        SlopeRun(s, f"{c}-{NO_CONVERSION}", c, "truth", (), _gains(c))
        for s in ARC_SCENARIOS
        for c in CONTROLLERS
    ]
    + [
        SlopeRun(s, f"{SLOPE_GAIN}-{NO_CONVERSION}", "lpv", "truth", (), "slope")
        for s in ARC_SCENARIOS
    ]
    + [
        SlopeRun(s, f"{GOVERNOR}-{g}", "lpv", "kf", ("--governor", g), "lpv", "faults")
        for s in GOVERNOR_SCENARIOS
        for g in ("off", "on")
    ]
    + [
        SlopeRun(s, f"{CREASES}-{m}", "lpv", "truth", opts, "lpv")
        for s in CREASE_SCENARIOS
        for m, opts in CREASE_MODES
    ]
)


def slope_specs(scenario_dir: Path, gains: dict, root: Path) -> list:
    """simulation.RunSpec of every SLOPE_RUNS run, its scenario scenario_dir/<scenario>.yaml,
    into root/<scenario>/<name>/; gains: {"lpv": file, "linear": file} (the slope-aware gain
    is DEFAULT_GAINS_SLOPE)."""
    from .simulation import RunSpec

    files = {**gains, "slope": DEFAULT_GAINS_SLOPE}
    return [
        RunSpec(
            scenario_dir / r.folder / f"{r.scenario}.yaml",
            r.name,
            SLOPE_GAIN if r.gains == "slope" else r.controller,
            r.controller,
            True,
            r.estimator,
            files[r.gains] if r.gains else None,
            options=r.options,
            root=root,
        )
        for r in SLOPE_RUNS
    ]


@dataclasses.dataclass
class SlopeResult:
    trace: dict
    metrics: dict


@dataclasses.dataclass
class SlopeRuns:
    """The slope runs found: {(scenario, name): SlopeResult}, and those expected but missing
    {(scenario, name): reason}; `error` when the directory itself is absent."""

    path: Optional[Path]
    runs: dict
    missing: dict
    manifest: Optional[dict] = None
    error: Optional[str] = None
    figures: dict = dataclasses.field(default_factory=dict)  # kind -> PNG next to report.md

    def get(self, scenario: str, name: str) -> Optional[SlopeResult]:
        return self.runs.get((scenario, name))


def load_slope_runs(path: Optional[Path]) -> SlopeRuns:
    """Reads OUT/slopes (None: not run): the runs its manifest.json lists (failed ones as
    missing, with their error), else SLOPE_RUNS. A malformed trace or metrics file is an
    error (ReportError); an absent one makes the run missing."""
    if path is None:
        return SlopeRuns(path, {}, {}, error="not run (--no-slopes)")
    if not path.is_dir():
        return SlopeRuns(path, {}, {}, error=f"no slope runs ({path} is not a directory)")
    manifest = None
    expected = {(r.scenario, r.name): None for r in SLOPE_RUNS}
    mpath = path / "manifest.json"
    if mpath.exists():
        try:
            manifest = json.loads(bounded_file.read_text(mpath, bounded_file.MAX_JSON_BYTES))
            expected = {
                (e["scenario"], e["name"]): (
                    None if e.get("ok", True) else e.get("error") or "run failed"
                )
                for e in manifest["runs"]
            }
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise ReportError(f"{mpath}: not a slope-run manifest: {exc}") from None
    runs, missing = {}, {}
    for key, reason in expected.items():
        run_dir = path / key[0] / key[1]
        if reason is not None:
            missing[key] = reason
            continue
        try:
            runs[key] = SlopeResult(
                load_trace(run_dir / "trace.csv"), load_metrics(run_dir / "metrics.json")
            )
        except MissingRunFile as exc:
            missing[key] = str(exc)
    return SlopeRuns(path, runs, missing, manifest)
