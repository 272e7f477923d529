"""rl687.analysis.paired: the paired t interval of differences over runs that share seeds."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from rl687.analysis import intervals, paired


def test_paired_interval_matches_the_t_test_and_is_narrower_than_welch() -> None:
    rng = np.random.default_rng(0)
    seed_effect = rng.normal(0, 50, 10)  # what run r of every setting shares
    x = 300 + seed_effect + rng.normal(0, 2, 10)
    y = 295 + seed_effect + rng.normal(0, 2, 10)
    i = paired.paired_difference_interval(x, y)
    ci = stats.ttest_rel(x, y).confidence_interval()
    assert (i.low, i.high) == pytest.approx((ci.low, ci.high))
    welch = intervals.difference_interval(x, y)
    assert i.high - i.low < (welch.high - welch.low) / 5
    assert i.low > 0  # the 5 apart is seen once the seeds are paired


def test_unequal_runs_fall_back_to_welch() -> None:
    assert paired.paired_difference_interval([1.0, 2.0, 3.0], [1.0, 2.0]).method == "welch"
    with pytest.raises(ValueError, match="at least two"):
        paired.paired_difference_interval([1.0], [2.0])
