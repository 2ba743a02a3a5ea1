"""docs/tools.md documents every option of every command: each option in a command's --help
(argparse for the Python tools, CLI11 for lpv_sim and lpv_calibrate) appears in that command's
section of docs/tools.md. The C++ programs are checked when built ($LPV_SIM or
build/src/apps/lpv_sim, lpv_calibrate next to it)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
TOOLS_MD = REPO / "docs/tools.md"
LPV_SIM = Path(os.environ.get("LPV_SIM", REPO / "build/src/apps/lpv_sim"))

#: command -> (how to run it, the text its section heading names it by)
PYTHON_COMMANDS = {
    "lpv-synth": ("synth_cli", "`lpv-synth`"),
    "lpv-reproduce": ("reproduce", "`lpv-reproduce`"),
    "lpv-report": ("report", "`lpv-report`"),
    "lpv-campaign": ("campaign", "`lpv-campaign`"),
    "lpv-bag-metrics": ("bag_metrics", "`lpv-bag-metrics`"),
    "lpv-bag-to-imu-csv": ("bag_to_imu_csv", "`lpv-bag-to-imu-csv`"),
    "lpv-broad-eval": ("broad_eval", "`lpv-broad-eval`"),
}
CXX_COMMANDS = {
    "lpv_sim": "`lpv_sim`",
    "lpv_calibrate": "`lpv_calibrate`",
    "lpv_estimate": "`lpv_estimate`",
}


def section(markdown: str, heading_text: str) -> str:
    """The text of the first '## ' section whose heading contains heading_text."""
    parts = re.split(r"^## ", markdown, flags=re.M)
    for part in parts[1:]:
        if heading_text in part.split("\n", 1)[0]:
            return part
    raise AssertionError(f"docs/tools.md has no section heading with {heading_text}")


def argparse_options(help_text: str) -> set:
    """The options of an argparse usage block (its first paragraph), without -h."""
    usage = help_text.split("\n\n", 1)[0]
    return set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*|-[a-zA-Z])\b", usage)) - {"-h"}


def cli11_options(help_text: str) -> set:
    """The long options of a CLI11 --help, without --help."""
    return set(re.findall(r"^\s+(?:-\w,)?(--[a-z][a-z0-9-]*)", help_text, re.M)) - {"--help"}


def undocumented(options: set, text: str) -> list:
    return sorted(o for o in options if not re.search(rf"(?<![\w-]){re.escape(o)}(?![\w-])", text))


def run_help(cmd: list) -> str:
    r = subprocess.run(cmd + ["--help"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"{' '.join(cmd)} --help: exit {r.returncode}: {r.stderr}"
    return r.stdout


@pytest.mark.parametrize("command", sorted(PYTHON_COMMANDS))
def test_every_python_option_is_in_its_section(command):
    module, heading = PYTHON_COMMANDS[command]
    options = argparse_options(run_help([sys.executable, "-m", f"lpv_tracker_tools.{module}"]))
    assert len(options) >= 2, f"{command}: the usage scan found {options}"
    missing = undocumented(options, section(TOOLS_MD.read_text(), heading))
    assert not missing, f"docs/tools.md, section {heading}: undocumented options {missing}"


@pytest.mark.parametrize("command", sorted(CXX_COMMANDS))
def test_every_cxx_option_is_in_its_section(command):
    binary = LPV_SIM.parent / command
    if not binary.exists():
        pytest.skip(f"{binary} is not built")
    options = cli11_options(run_help([str(binary)]))
    assert {"--out", "--quiet"} <= options, f"{command}: the --help scan found {options}"
    missing = undocumented(options, section(TOOLS_MD.read_text(), CXX_COMMANDS[command]))
    assert not missing, f"docs/tools.md, section {CXX_COMMANDS[command]}: undocumented {missing}"


def test_an_undocumented_option_would_be_caught():
    usage = "usage: x [-h] [--out OUT] [--new-flag] [-q]\n\nWrites things.\n"
    assert argparse_options(usage) == {"--out", "--new-flag", "-q"}
    cli11 = "Options:\n  -h,--help   Print\n  --out TEXT REQUIRED\n  -q,--quiet  Quiet\n"
    assert cli11_options(cli11) == {"--out", "--quiet"}
    text = (
        "## `x`: a command\n\n`--out DIR` and `-q`; `--new-flag-2` is another.\n"
        "## `y`\n--new-flag\n"
    )
    assert undocumented({"--out", "--new-flag", "-q"}, section(text, "`x`")) == ["--new-flag"]
