"""The physics campaign of tools/reproduce.py (issue 17 part 5): tools/lpv_campaign.py --physics
on the campaign scenario for lpv, nonlinear and linear, into OUT/physics/ (docs/experiments.md
"The physics campaign"); the seed-only campaign of the robustness stage is its noise floor."""

from __future__ import annotations

import argparse
from pathlib import Path

from .robustness_stage import campaign_command, run_campaign

DEFAULT_SEEDS = 100


def physics_command(args: argparse.Namespace, lpv_sim: Path, out: Path) -> list:
    """The robustness campaign's command (same controllers and gains) with --physics over seeds
    1..--physics-seeds."""
    cmd = campaign_command(args, lpv_sim, out)
    i = cmd.index("--seeds")
    cmd[i + 2] = str(args.physics_seeds)
    return cmd + ["--physics"]


def run_physics(args: argparse.Namespace, lpv_sim: Path, out: Path, log: Path) -> dict:
    """Runs the campaign (robustness_stage.run_campaign: progress, log, never raises); its
    entry: command, return code, wall time, runs and failures."""
    cmd = physics_command(args, lpv_sim, out)
    print(
        f"reproduce: physics campaign (3 x {args.physics_seeds} runs, perturbed plant, nominal "
        f"controllers) -> {out}",
        flush=True,
    )
    return run_campaign(cmd, out, log)
