"""The campaign statistics (tools/lpv_tracker_tools/bootstrap.py): the paired bootstrap interval
of the median difference and the percentile summary, on synthetic data with known answers."""

import numpy as np
import pytest

from lpv_tracker_tools.bootstrap import paired_difference, percentiles


def test_a_constant_difference_has_a_zero_width_interval_at_it():
    b = np.linspace(1.0, 2.0, 30)
    d = paired_difference(b - 0.25, b)
    assert d.n == 30
    assert d.median == pytest.approx(-0.25) and d.lo == pytest.approx(-0.25)
    assert d.hi == pytest.approx(-0.25)
    assert d.excludes_zero
    assert d.relative == pytest.approx(-0.25 / 1.5)


def test_the_pairing_removes_the_shared_spread():
    # b varies a lot from draw to draw; a = b + 0.1 + small noise. Unpaired, the spread of b
    # (sd 1) would swamp 0.1; paired, the interval is about the +0.1 shift.
    rng = np.random.default_rng(3)
    b = rng.normal(10.0, 1.0, 200)
    a = b + 0.1 + rng.normal(0.0, 0.02, 200)
    d = paired_difference(a, b)
    assert d.lo < 0.1 < d.hi
    assert d.hi - d.lo < 0.02
    assert d.lo > 0.0 and d.excludes_zero


def test_the_interval_covers_the_true_median_at_about_its_level():
    # 200 synthetic campaigns of 40 draws with a known median difference 0 (symmetric noise):
    # a 95 % interval must cover 0 in roughly 95 % of them (binomial sd 1.5 %; the percentile
    # bootstrap of a median is a little conservative or liberal at n = 40: 88..99 % accepted).
    rng = np.random.default_rng(11)
    covered = 0
    for k in range(200):
        b = rng.uniform(1.0, 2.0, 40)
        a = b + rng.normal(0.0, 0.05, 40)
        d = paired_difference(a, b, resamples=500, seed=k)
        covered += d.lo <= 0.0 <= d.hi
    assert 0.88 <= covered / 200 <= 0.99


def test_reproducible_by_seed_and_depends_on_it():
    rng = np.random.default_rng(5)
    b = rng.uniform(size=25)
    a = b + rng.normal(0.0, 0.1, 25)
    assert paired_difference(a, b, seed=1) == paired_difference(a, b, seed=1)
    # (few resamples: the interval's Monte Carlo error shows between generator seeds)
    ends = {
        (paired_difference(a, b, 50, seed=s).lo, paired_difference(a, b, 50, seed=s).hi)
        for s in range(8)
    }
    assert len(ends) > 1


def test_non_finite_pairs_are_dropped_and_bad_input_refused():
    d = paired_difference([1.0, np.nan, 3.0, 4.0], [0.0, 1.0, np.inf, 3.0])
    assert d.n == 2 and d.median == pytest.approx(1.0)
    with pytest.raises(ValueError, match="no finite pair"):
        paired_difference([np.nan], [1.0])
    with pytest.raises(ValueError, match="equal 1-D shapes"):
        paired_difference([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="level"):
        paired_difference([1.0], [1.0], level=1.0)


def test_percentiles_known_answers():
    p = percentiles(list(range(101)) + [None, float("nan")])
    assert p == {"n": 101, "median": 50.0, "p5": 5.0, "p95": 95.0}
    assert percentiles([None]) == {"n": 0, "median": None, "p5": None, "p95": None}
