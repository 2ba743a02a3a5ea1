"""Helpers of the report tests: the PNG check and the sections and tables of report.md."""

from __future__ import annotations

from pathlib import Path

import report_fixtures as rf

from lpv_tracker_tools import robustness as lt_rob

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
MIN_PNG_BYTES = 20_000  # a real multi-panel plot at 110 dpi is far above this; a blank one is not


def png_size(path: Path) -> tuple:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC, f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def _section(text: str, heading: str) -> str:
    """From `heading` to the next section heading ("## ...") of report.md."""
    start = text.index(heading)
    end = text.find("\n## ", start + len(heading))
    return text[start : end if end >= 0 else len(text)]


def calibration_section(text: str) -> str:
    return _section(text, "## Default vs calibrated pitch filter")


def robustness_section(text: str) -> str:
    return _section(text, "## Robustness")


def fault_row(sec: str, scenario: str, controller: str) -> list:
    """The cells of the fault table's row of scenario/controller (scenario named on its first
    row only)."""
    rows = [ln for ln in sec.splitlines() if ln.startswith("| ")]
    current = None
    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split(" | ")]
        if cells[0].startswith("`"):
            current = cells[0].strip("`")
        if current == scenario and len(cells) > 2 and cells[2] == controller:
            return cells
    raise AssertionError(f"no row {scenario}/{controller}")


def table_rows(sec: str) -> dict:
    """{check: [measured, verdict]} of the table "Faults, bad input and fuzzing"."""
    start = sec.index("### Faults, bad input and fuzzing")
    rows = {}
    for ln in sec[start:].splitlines()[2:]:
        if not ln.startswith("| "):
            if rows:
                break
            continue
        cells = [c.strip() for c in ln.strip().strip("|").split(" | ")]
        if cells[0] not in ("check", "---"):
            rows[cells[0]] = cells[1:]
    return rows


def n_output_columns() -> int:
    return sum(c in rf.COLUMNS for c in lt_rob.OUTPUT_COLUMNS)
