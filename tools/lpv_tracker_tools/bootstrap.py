"""Paired comparisons of two controllers over the same draws (seeds or perturbed worlds): the
median difference and its percentile-bootstrap confidence interval (Efron and Tibshirani 1993,
ch. 13), and the distribution summary (median, 5th and 95th percentiles) of one sample.

A pair is one draw run by both controllers, so the difference a - b removes what the draw does to
both (the world's slope, mass, noise realisation) and the interval is about the controllers."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

#: Bootstrap resamples (the percentile interval's Monte Carlo error is well below its width at
#: 2000 for the sample sizes of a campaign, 10 .. 1000 draws).
DEFAULT_RESAMPLES = 2000
DEFAULT_LEVEL = 0.95


@dataclass(frozen=True)
class PairedDifference:
    """Median of a - b over the pairs, its bootstrap interval, and the relative median
    difference median(a - b) / median(b) (None when median(b) is 0)."""

    n: int
    median: float
    lo: float
    hi: float
    level: float
    relative: Optional[float]

    @property
    def excludes_zero(self) -> bool:
        return self.hi < 0.0 or self.lo > 0.0

    def as_dict(self) -> dict:
        return {
            "n": self.n,
            "median_difference": self.median,
            "ci_low": self.lo,
            "ci_high": self.hi,
            "ci_level": self.level,
            "relative_median_difference": self.relative,
        }


def paired_difference(
    a: Sequence[float],
    b: Sequence[float],
    resamples: int = DEFAULT_RESAMPLES,
    level: float = DEFAULT_LEVEL,
    seed: int = 0,
) -> PairedDifference:
    """Median of a[i] - b[i] and its percentile-bootstrap interval at `level`, resampling the
    pairs with replacement from a generator seeded by `seed` (reproducible). Pairs where either
    value is not finite are dropped; at least one pair must remain."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"paired samples need equal 1-D shapes, got {a.shape} and {b.shape}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be in (0, 1), got {level}")
    if resamples < 1:
        raise ValueError(f"resamples must be >= 1, got {resamples}")
    keep = np.isfinite(a) & np.isfinite(b)
    a, b = a[keep], b[keep]
    if a.size == 0:
        raise ValueError("no finite pair to compare")
    d = a - b
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, d.size, size=(resamples, d.size))
    boot = np.median(d[idx], axis=1)
    alpha = (1.0 - level) / 2.0
    lo, hi = np.quantile(boot, [alpha, 1.0 - alpha])
    med_b = float(np.median(b))
    med_d = float(np.median(d))
    relative = med_d / med_b if med_b != 0.0 else None
    return PairedDifference(int(d.size), med_d, float(lo), float(hi), level, relative)


def percentiles(values: Sequence[float]) -> dict:
    """n, median, p5 and p95 of the finite values (None each when there are none)."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"n": 0, "median": None, "p5": None, "p95": None}
    p5, med, p95 = np.quantile(v, [0.05, 0.5, 0.95])
    return {"n": int(v.size), "median": float(med), "p5": float(p5), "p95": float(p95)}
