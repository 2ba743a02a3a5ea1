"""Reading lpv_sim's metrics.json (docs/outputs.md): the non-finite values.

JSON has no NaN or infinity, so lpv_sim writes a non-finite metric as the string "nan", "inf" or
"-inf", and lists the names of all of them in the top-level "non_finite_metrics" (always
present, empty when every metric is finite). `null` means "not applicable" (e.g. recovery_time
when nothing happened), not a failure. Older files may carry the bare tokens NaN / Infinity
(Python's json reads them as floats); they count as non-finite too.
"""

from __future__ import annotations

import math
from typing import Iterable

#: The strings that stand for a non-finite number, and their values.
NON_FINITE_STRINGS = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}
#: The keys of metrics.json that hold text (names of the run), never a number.
TEXT_KEYS = frozenset(
    (
        "scenario",
        "scenario_file",
        "controller",
        "gains",
        "estimator",
        "tilt_mode",
        "pose_source",
        "friction_normal",
    )
)


def non_finite_metrics(metrics: dict, numeric: Iterable[str] = ()) -> list:
    """Names of the non-finite metrics of a metrics.json object, in file order: those listed in
    "non_finite_metrics", those whose value is "nan" / "inf" / "-inf" or a non-finite float,
    and those of `numeric` (keys that must hold a number or null) whose value is any string."""
    names = []
    listed = metrics.get("non_finite_metrics")
    if isinstance(listed, list):
        names += [str(n) for n in listed]
    elif listed is not None:
        names.append(f"non_finite_metrics (not a list: {listed!r})")
    numeric = set(numeric)
    for key, value in metrics.items():
        if key == "non_finite_metrics" or key in TEXT_KEYS:
            continue
        bad = (isinstance(value, str) and (value in NON_FINITE_STRINGS or key in numeric)) or (
            isinstance(value, float) and not math.isfinite(value)
        )
        if bad and key not in names:
            names.append(key)
    return names


def describe(metrics: dict, names: Iterable[str]) -> str:
    """ "name = value, ..." of the named metrics as the file has them."""
    return ", ".join(f"{n} = {metrics.get(n)!r}" if n in metrics else n for n in names)


def decoded(metrics: dict) -> dict:
    """A copy with "nan" / "inf" / "-inf" values as the floats they stand for (for readers that
    judge finiteness with math.isfinite)."""
    return {
        k: NON_FINITE_STRINGS[v] if isinstance(v, str) and v in NON_FINITE_STRINGS else v
        for k, v in metrics.items()
    }


def encoded(metrics: dict) -> dict:
    """A metrics object as lpv_sim writes it: non-finite floats as "nan" / "inf" / "-inf" and
    their names in "non_finite_metrics" (last key)."""
    out, names = {}, []
    for k, v in metrics.items():
        if isinstance(v, float) and not math.isfinite(v):
            v = "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
            names.append(k)
        out[k] = v
    out["non_finite_metrics"] = names
    return out
