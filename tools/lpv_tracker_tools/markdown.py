"""Markdown building blocks of report.md: tables, cells, numbers read from JSON or YAML, and the
figure captions (shared by the figures and the text that embeds them)."""

from __future__ import annotations

import math
from typing import Optional


def md_table(header: list, rows: list) -> str:
    """A markdown table: the header, then one line per row (cells as str())."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def cell(value, fmt: str) -> str:
    """`value` formatted by `fmt`, or '–' when it is null or not finite."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return fmt.format(value)


def esc(text: str) -> str:
    """`text` inside a table cell (its | escaped)."""
    return text.replace("|", "\\|")


def count(value) -> str:
    """An integer with thousands separators, '?' when unknown."""
    return "?" if value is None else f"{int(value):,}"


def number(v) -> Optional[float]:
    """A finite number, or None. Strings are parsed too: PyYAML (YAML 1.1) reads 3e-08, which
    yaml-cpp and lpv_sim take as a number, as a string."""
    if isinstance(v, str):
        try:
            v = float(v)
        except ValueError:
            return None
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return float(v) if math.isfinite(v) else None


#: (paper figure for paper_ramps, paper figure for paper_curve, caption) per figure kind.
FIGURES = {
    "path_top": ("4", "10", "Trajectory tracking, top-down view"),
    "path_3d": ("5", "11", "Trajectory tracking, 3D view"),
    "feedforward": (
        "6",
        None,
        "Feedforward reference velocities with and without tilt compensation",
    ),
    "inputs": ("7", None, "Control inputs"),
    "errors": ("8", "12", "Pose errors"),
    "errors_detail": ("8", "12", "Pose errors, detail"),
    "pitch": ("9", None, "Robot pitch estimation"),
    "calibration": (None, None, "Default vs calibrated pitch filter"),
    "phases": (None, None, "RMS pose errors per phase and controller"),
}


def figure_title(scenario: str, kind: str) -> str:
    ramps, curve, caption = FIGURES[kind]
    paper = ramps if "ramp" in scenario else curve if "curve" in scenario else None
    return f"{scenario}: {caption}" + (f" (cf. paper Fig. {paper})" if paper else "")
