"""rl687.analysis.intervals against known answers: analytic cases and scipy on the same data."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as sps

from rl687.analysis import intervals


def test_t_interval_matches_the_formula_and_scipy() -> None:
    x = np.array([3.0, 5.0, 4.0, 8.0, 10.0])
    i = intervals.mean_interval(x)
    half = sps.t.ppf(0.975, 4) * x.std(ddof=1) / np.sqrt(5)
    assert i.estimate == pytest.approx(6.0)
    assert (i.low, i.high) == pytest.approx((6.0 - half, 6.0 + half))
    lo, hi = sps.t.interval(0.95, 4, loc=x.mean(), scale=sps.sem(x))
    assert (i.low, i.high) == pytest.approx((lo, hi))
    assert i.n == 5 and i.method == "t" and not i.clipped


def test_t_quantile_known_values() -> None:
    assert intervals.t_quantile(1) == pytest.approx(12.7062, abs=1e-4)
    assert intervals.t_quantile(4) == pytest.approx(2.7764, abs=1e-4)
    assert intervals.t_quantile(29) == pytest.approx(2.0452, abs=1e-4)
    with pytest.raises(ValueError, match="dof"):
        intervals.t_quantile(0)


def test_interval_is_clipped_to_what_can_happen() -> None:
    # five CartPole runs near the 500 cap: the t-interval would pass 500
    x = np.array([500.0, 500.0, 480.0, 500.0, 500.0])
    raw = intervals.mean_interval(x)
    assert raw.high > 500
    i = intervals.mean_interval(x, bounds=(0.0, 500.0))
    assert i.high == 500.0 and i.low == raw.low and i.clipped


def test_degenerate_samples() -> None:
    one = intervals.mean_interval([4.0])
    assert one.estimate == 4.0 and np.isnan(one.low) and np.isnan(one.high)
    same = intervals.mean_interval([2.0, 2.0, 2.0])
    assert (same.low, same.high) == (2.0, 2.0)
    with pytest.raises(ValueError, match="NaN"):
        intervals.mean_interval([1.0, np.nan])


def test_percentile_bootstrap_matches_scipy_on_the_same_data() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(10.0, 3.0, size=30)
    ours = intervals.bootstrap_interval(x, resamples=20_000, seed=2)
    ref = sps.bootstrap(
        (x,), np.mean, method="percentile", n_resamples=20_000, random_state=3
    ).confidence_interval
    # different draws, the same distribution: the ends agree to well within the width
    width = ours.high - ours.low
    assert ours.low == pytest.approx(ref.low, abs=0.05 * width)
    assert ours.high == pytest.approx(ref.high, abs=0.05 * width)
    assert ours.estimate == pytest.approx(x.mean())


def test_bootstrap_is_bit_reproducible_from_its_seed() -> None:
    x = np.arange(12.0) ** 1.5
    a = intervals.bootstrap_interval(x, seed=7)
    b = intervals.bootstrap_interval(x, seed=7)
    c = intervals.bootstrap_interval(x, seed=8)
    assert a == b
    assert a != c
    gen = intervals.bootstrap_interval(x, seed=np.random.default_rng(7))
    assert gen == a


def test_bootstrap_of_a_statistic_without_axis() -> None:
    x = np.array([1.0, 2.0, 3.0, 4.0, 100.0])
    i = intervals.bootstrap_interval(x, lambda v: float(np.median(v)), resamples=500)
    assert i.estimate == 3.0 and 1.0 <= i.low <= i.high <= 100.0


def test_stratified_bootstrap_keeps_each_group() -> None:
    # the statistic is the difference of the group means: resampling within groups keeps
    # one group's values from leaking into the other
    a, b = np.full(8, 10.0), np.full(6, 1.0)
    i = intervals.stratified_bootstrap_interval([a, b], lambda g: g[0].mean() - g[1].mean())
    assert (i.estimate, i.low, i.high) == (9.0, 9.0, 9.0)
    assert i.n == 14


def test_iqm_is_the_trimmed_mean() -> None:
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 100.0])
    assert intervals.iqm(x) == pytest.approx(4.5)  # mean of 3, 4, 5, 6
    assert intervals.iqm(x) == pytest.approx(sps.trim_mean(x, 0.25))
    rows = np.vstack([x, x + 1])
    assert intervals.iqm(rows, axis=1) == pytest.approx([4.5, 5.5])


def test_probability_of_improvement() -> None:
    assert intervals.probability_of_improvement([2.0, 3.0], [0.0, 1.0]) == 1.0
    assert intervals.probability_of_improvement([0.0, 1.0], [2.0, 3.0]) == 0.0
    assert intervals.probability_of_improvement([1.0, 1.0], [1.0, 1.0]) == 0.5
    x, y = np.array([1.0, 4.0, 6.0]), np.array([2.0, 3.0, 5.0, 7.0])
    u = sps.mannwhitneyu(x, y).statistic
    assert intervals.probability_of_improvement(x, y) == pytest.approx(u / (3 * 4))
    i = intervals.probability_of_improvement_interval(x, y, seed=0)
    assert 0.0 <= i.low <= i.estimate <= i.high <= 1.0


def test_clopper_pearson_known_values() -> None:
    i = intervals.proportion_interval(5, 5)
    assert i.low == pytest.approx(0.025 ** (1 / 5)) and i.high == 1.0  # 0.478
    j = intervals.proportion_interval(0, 30)
    assert j.low == 0.0 and j.high == pytest.approx(1 - 0.025 ** (1 / 30))
    k = intervals.proportion_interval(3, 10)
    ref = sps.binomtest(3, 10).proportion_ci(0.95, method="exact")
    assert (k.low, k.high) == pytest.approx((ref.low, ref.high))
    with pytest.raises(ValueError, match="k must be"):
        intervals.proportion_interval(6, 5)


def test_welch_difference_matches_scipy() -> None:
    x = np.array([5.1, 4.9, 5.6, 5.8, 6.0, 5.2])
    y = np.array([4.0, 4.2, 3.9, 5.0, 4.4])
    d = intervals.difference_interval(x, y)
    ref = sps.ttest_ind(x, y, equal_var=False).confidence_interval(0.95)
    assert d.estimate == pytest.approx(x.mean() - y.mean())
    assert (d.low, d.high) == pytest.approx((ref.low, ref.high))
    exact = intervals.difference_interval([1.0, 1.0], [0.0, 0.0])
    assert exact.method == "exact" and (exact.low, exact.high) == (1.0, 1.0)


def test_quantiles_and_iqm_are_scipy_stats_bit_for_bit() -> None:
    # rl687.analysis.intervals computes them with scipy.special and numpy (scipy.stats takes half a
    # second to import in every page); the numbers must be scipy.stats' own
    for dof in [*range(1, 60), 1000]:
        for c in (0.5, 0.9, 0.95, 0.99):
            assert intervals.t_quantile(dof, c) == sps.t.ppf(0.5 + c / 2, dof)
    alpha = 1 - intervals.CONFIDENCE
    for m in range(1, 60):
        for k in range(m + 1):
            got = intervals.proportion_interval(k, m)
            low = 0.0 if k == 0 else sps.beta.ppf(alpha / 2, k, m - k + 1)
            high = 1.0 if k == m else sps.beta.ppf(1 - alpha / 2, k + 1, m - k)
            assert (got.low, got.high) == (low, high)
    rng = np.random.default_rng(3)
    for m in range(1, 40):
        x = rng.normal(size=(m, 7)) * 10.0 ** rng.integers(-3, 4)
        assert intervals.iqm(x) == sps.trim_mean(x.ravel(), 0.25)
        for axis in (0, 1):
            assert np.array_equal(intervals.iqm(x, axis=axis), sps.trim_mean(x, 0.25, axis=axis))
    x, y = rng.normal(size=9), rng.normal(size=4) * 3
    d = intervals.difference_interval(x, y)
    va, vb = np.var(x, ddof=1) / 9, np.var(y, ddof=1) / 4
    dof = (va + vb) ** 2 / (va**2 / 8 + vb**2 / 3)
    assert d.high - d.estimate == sps.t.ppf(0.975, dof) * np.sqrt(va + vb)


def test_every_public_function_and_class_shows_an_example() -> None:
    """Each has an ``Examples`` section that pytest runs (``--doctest-modules``)."""
    public = [name for name in intervals.__all__ if callable(getattr(intervals, name))]
    assert len(public) == 10
    for name in public:
        assert "Examples\n    --------\n" in getattr(intervals, name).__doc__, name
