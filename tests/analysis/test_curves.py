"""rl687.analysis.curves over a results table: curves, divergence, running sums, sensitivity."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from rl687.analysis import curves


def _frame(returns: np.ndarray, env_id: str = "CartPole-v1", **columns) -> pd.DataFrame:
    runs, episodes = returns.shape
    return pd.DataFrame(
        {
            "env_id": env_id,
            **columns,
            "run": np.repeat(np.arange(runs), episodes),
            "episode": np.tile(np.arange(episodes), runs),
            "return": returns.ravel(),
            "length": np.ones(runs * episodes, dtype=int),
            "diverged": np.isnan(returns.ravel()),
        }
    )


def test_curve_stats_is_the_mean_and_t_interval_at_each_episode() -> None:
    g = np.array([[1.0, 2.0, 3.0], [3.0, 4.0, 8.0], [5.0, 9.0, np.nan]])
    c = curves.curve_stats(_frame(g))
    assert c["episode"].tolist() == [0, 1, 2]
    assert c["mean"].tolist() == pytest.approx([3.0, 5.0, 5.5])
    assert c["runs"].tolist() == [3, 3, 3] and c["alive"].tolist() == [3, 3, 2]
    half = sps.t.ppf(0.975, 2) * np.std([2.0, 4.0, 9.0], ddof=1) / np.sqrt(3)
    assert (c["low"].iloc[1], c["high"].iloc[1]) == pytest.approx((5.0 - half, 5.0 + half))
    cut, first = curves.until_divergence(c)
    assert first == 2 and cut["episode"].tolist() == [0, 1]
    whole, none = curves.until_divergence(c.iloc[:2])
    assert none is None and len(whole) == 2


def test_curve_stats_by_setting_and_one_run_has_no_interval() -> None:
    df = pd.concat(
        [_frame(np.array([[1.0, 2.0]]), alpha=0.1), _frame(np.array([[5.0, 6.0]]), alpha=0.01)],
        ignore_index=True,
    )
    c = curves.curve_stats(df, "alpha")
    assert c["alpha"].tolist() == [0.01, 0.01, 0.1, 0.1]  # sorted settings
    assert c["mean"].tolist() == [5.0, 6.0, 1.0, 2.0]
    assert c["low"].isna().all() and c["high"].isna().all()


def test_divergence_counts_runs_and_their_first_and_last_episodes() -> None:
    g = np.ones((3, 10))
    g[0, 4:] = np.nan  # episode 5
    g[2, 7:] = np.nan  # episode 8
    d = curves.divergence(_frame(g))
    assert d[["runs", "diverged", "first", "last"]].iloc[0].tolist() == [3, 2, 5.0, 8.0]
    none = curves.divergence(_frame(np.ones((2, 4))))
    assert none["diverged"].iloc[0] == 0 and np.isnan(none["first"].iloc[0])


def test_running_sum_and_trailing_mean_per_run() -> None:
    g = np.array([[1.0, 2.0, 3.0, 4.0], [10.0, 20.0, np.nan, np.nan]])
    df = _frame(g).sample(frac=1.0, random_state=0)  # any row order: aligned by index
    total = curves.cumsum_per_run(df, "return")
    assert total.sort_index().tolist()[:4] == [1.0, 3.0, 6.0, 10.0]
    assert total.sort_index().tolist()[4:6] == [10.0, 30.0]
    assert total.sort_index().iloc[6:].isna().all()
    mean = curves.trailing_mean_per_run(df, "return", 2).sort_index()
    assert mean.tolist()[:4] == [1.0, 1.5, 2.5, 3.5]  # the first episode is its own mean
    raw = curves.trailing_mean_per_run(df, "return", 1).sort_index()
    assert raw.tolist()[:6] == [1.0, 2.0, 3.0, 4.0, 10.0, 20.0]
    with pytest.raises(ValueError, match="smooth must be an integer >= 1"):
        curves.trailing_mean_per_run(df, "return", 0)


def test_sensitivity_averages_the_first_episodes_and_marks_diverged_settings() -> None:
    a = _frame(np.array([[10.0, 20.0, 90.0], [30.0, 40.0, 90.0]]), alpha=0.1, n=1)
    b = _frame(np.array([[10.0, np.nan, np.nan], [30.0, 40.0, 90.0]]), alpha=1.0, n=1)
    both = pd.concat([a, b], ignore_index=True)
    s = curves.sensitivity(both, "alpha", 2, by="n", bounds=(0.0, 500.0))
    assert s["alpha"].tolist() == [0.1, 1.0]
    assert s["mean"].iloc[0] == 25.0  # runs' means 15 and 35
    half = sps.t.ppf(0.975, 1) * np.std([15.0, 35.0], ddof=1) / np.sqrt(2)
    assert s["low"].iloc[0] == pytest.approx(max(25.0 - half, 0.0))  # clipped to the bounds
    assert s["diverged"].tolist() == [0, 1] and np.isnan(s["mean"].iloc[1])
    with pytest.raises(ValueError, match="first_n must be an integer in 1..3"):
        curves.sensitivity(a, "alpha", 4)


def test_groups_yield_each_setting_in_order() -> None:
    df = pd.DataFrame({"n": [4, 1, 4], "x": [1, 2, 3]})
    assert [(v, len(s)) for v, s in curves.groups(df, "n")] == [((1,), 1), ((4,), 2)]
    assert [(v, len(s)) for v, s in curves.groups(df, None)] == [((), 3)]
    assert curves.by_columns(("n", "alpha")) == ["n", "alpha"]


def test_every_public_function_shows_an_example() -> None:
    """Each has an ``Examples`` section that pytest runs (``--doctest-modules``)."""
    public = [name for name in curves.__all__ if callable(getattr(curves, name))]
    assert len(public) == 8
    for name in public:
        assert "Examples\n    --------\n" in getattr(curves, name).__doc__, name
