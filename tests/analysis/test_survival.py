"""rl687.analysis.survival: censored times on synthetic runs with known answers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from rl687.analysis import measures, survival


def test_a_run_that_never_reaches_is_censored_not_averaged() -> None:
    g = np.full((5, 100), 10.0)
    for run, first in enumerate([20, 30, 40, 50]):
        g[run, first - 1 :] = 500.0  # run 5 never reaches 500
    t = survival.times(measures.first_reaching(g, 500), never=100)
    assert t.tolist() == [20.0, 30.0, 40.0, 50.0, np.inf]
    r = survival.reached(t)
    assert r.estimate == pytest.approx(0.8) and r.method == "clopper-pearson"
    assert r.low == pytest.approx(stats.binomtest(4, 5).proportion_ci().low)
    med = survival.median_time(t)
    assert med.estimate == 40.0  # the third of five, not the mean with 101 put in
    assert med.low <= 40.0 and med.method == "kaplan-meier"


def test_a_run_diverged_in_episode_1_never_reaches() -> None:
    g = np.full((3, 10), 500.0)
    g[1, :] = np.nan  # diverged in its first episode
    t = survival.times(measures.first_reaching(g, 500), never=10)
    assert t.tolist() == [1.0, np.inf, 1.0]
    assert survival.reached(t).estimate == pytest.approx(2 / 3)


def test_more_than_half_censored_has_no_median() -> None:
    t = np.array([5.0, 8.0, np.inf, np.inf, np.inf])
    med = survival.median_time(t)
    assert med.estimate == np.inf and med.high == np.inf
    assert survival.km_median(t) == np.inf
    assert survival.median_time(np.full(4, np.inf)).estimate == np.inf


def test_the_median_of_end_censored_times_is_the_kaplan_meier_median() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        t = rng.integers(1, 50, 7).astype(float)
        t[rng.random(7) < 0.3] = np.inf
        hit = t[np.isfinite(t)]
        if len(hit) == 0:
            continue
        data = stats.CensoredData(uncensored=hit, right=np.full(7 - len(hit), 1000.0))
        sf = stats.ecdf(data).sf
        below = sf.probabilities <= 0.5
        scipy_median = sf.quantiles[below.argmax()] if below.any() else np.inf
        scipy_median = np.inf if scipy_median == 1000.0 else scipy_median
        assert survival.km_median(t) == scipy_median
        assert survival.median_time(t).estimate == scipy_median


def test_median_interval_with_every_run_reaching() -> None:
    med = survival.median_time(np.array([3.0, 5.0, 7.0, 9.0, 11.0]))
    assert (med.estimate, med.low, med.high) == (7.0, 3.0, 11.0)


def test_paired_median_difference_and_a_diverged_setting() -> None:
    fast = np.array([10.0, 12.0, 11.0, 13.0, 10.0])
    slow = fast + 40.0
    c = survival.median_difference(slow, fast)
    assert c.paired and c.interval.estimate == 40.0
    assert c.interval.low == c.interval.high == 40.0  # every pair differs by 40
    never = np.full(5, np.inf)  # diverged at once: never reaches
    d = survival.median_difference(never, fast)
    assert d.interval.estimate == np.inf and d.interval.low == np.inf  # later than all
    both = survival.median_difference(never, never)
    assert both.interval.low == -np.inf and both.interval.high == np.inf  # unknown
    assert c.logrank_p < 0.05
    with pytest.raises(ValueError, match="paired times"):
        survival.median_difference(fast, fast[:3])
    again = survival.median_difference(slow, fast + rng_noise())
    assert again == survival.median_difference(slow, fast + rng_noise())  # seeded


def rng_noise() -> np.ndarray:
    return np.random.default_rng(3).integers(-5, 5, 5).astype(float)
