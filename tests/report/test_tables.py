"""rl687.report.tables: the numbers of a summary from hand-made runs, and their text."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from rl687.report import tables


def _frame(returns: np.ndarray, env_id: str = "CartPole-v1", **columns) -> pd.DataFrame:
    """The rows of one setting whose returns are ``returns`` (runs x episodes)."""
    runs, episodes = returns.shape
    return pd.DataFrame(
        {
            "env_id": env_id,
            **columns,
            "run": np.repeat(np.arange(runs), episodes),
            "episode": np.tile(np.arange(episodes), runs),
            "return": returns.ravel(),
            "length": np.nan_to_num(returns.ravel(), nan=1.0).astype(int),
            "diverged": np.isnan(returns.ravel()),
        }
    )


def test_summary_intervals_stay_within_the_returns_cartpole_can_give() -> None:
    g = np.full((5, 100), 500.0)
    g[0, -10:] = 400.0  # one run dips at the end: a plain t-interval passes 500
    s = tables.summarize(_frame(g), target=500)
    assert s["last_high"].iloc[0] == 500.0
    assert s["last_low"].iloc[0] < s["last_mean"].iloc[0] < 500.0


def test_summary_gives_convergence_beside_the_first_hit() -> None:
    g = np.full((4, 100), 20.0)
    g[:, 30] = 500.0  # a lucky episode
    g[:, 60:] = 500.0  # converged from episode 61
    s = tables.summarize(_frame(g), target=500)
    assert s["first_reach"].iloc[0] == 31
    assert s["converged"].iloc[0] == 4
    # the first 10-episode window without a 20 in it is 61..70: the mean is >= 495 from 70 on
    assert s["converged_median"].iloc[0] == 70
    table = tables.format_table(s, target=500)
    # four equal runs: the Kaplan-Meier interval is the point itself
    assert table["median converged from episode (runs)"].tolist() == ["70 [70, 70] (4/4)"]


def test_summary_means_and_t_intervals_of_the_first_and_last_episodes() -> None:
    # 3 runs of 20 episodes of Acrobot, well inside its returns [-500, 0]
    g = np.array([np.arange(20.0), np.arange(20.0) + 1.0, np.arange(20.0) + 5.0]) - 200.0
    s = tables.summarize(_frame(g, env_id="Acrobot-v1"), window=4)
    first = g[:, :4].mean(axis=1)
    last = g[:, -4:].mean(axis=1)
    assert s["window"].iloc[0] == 4 and s["episodes"].iloc[0] == 20 and s["runs"].iloc[0] == 3
    assert s["first_mean"].iloc[0] == pytest.approx(first.mean())
    half = sps.t.ppf(0.975, 2) * last.std(ddof=1) / np.sqrt(3)
    assert s["last_low"].iloc[0] == pytest.approx(last.mean() - half)
    assert s["last_high"].iloc[0] == pytest.approx(last.mean() + half)
    assert s["best"].iloc[0] == -176.0
    assert s["best_mean"].iloc[0] == pytest.approx(g[:, -1].mean())


def test_first_reach_is_the_kaplan_meier_median_over_all_runs_not_over_those_that_reached() -> None:
    g = np.full((3, 50), -500.0)
    g[0, 9:] = -90.0  # episode 10
    g[1, 29:] = -90.0  # episode 30
    s = tables.summarize(_frame(g, env_id="Acrobot-v1"), target=-100)
    assert s["reached"].iloc[0] == 2
    # the third run never reached -100: it is later than both, so the median is 30, not the
    # 20 of the two runs that did; the upper end is later than the runs show
    assert s["first_reach"].iloc[0] == 30.0
    assert s["first_reach_high"].iloc[0] == np.inf
    table = tables.format_table(s, target=-100)
    assert table["runs reaching -100"].tolist() == ["2/3"]
    assert table["median first episode ≥ -100"].tolist() == ["30 [10, later]"]
    assert "median converged from episode (runs)" not in table.columns  # not the best return
    assert "2/3 runs reached -100, at a median episode of 30 [10, later] (1 never did)" in (
        tables.describe(s, target=-100)
    )


def test_no_median_time_when_more_than_half_the_runs_never_reach_or_diverge() -> None:
    g = np.full((3, 40), 20.0)
    g[0, 4:] = 500.0  # reaches 500 on episode 5
    g[1, 0:] = np.nan  # diverged in episode 1: it never reaches, it is not the fastest
    s = tables.summarize(_frame(g), target=500)
    assert s["reached"].iloc[0] == 1
    assert s["first_reach"].iloc[0] == np.inf and s["converged_median"].iloc[0] == np.inf
    table = tables.format_table(s, target=500)
    assert table["median first episode ≥ 500"].tolist() == ["–"]
    assert table["median converged from episode (runs)"].tolist() == ["– (1/3)"]


def test_a_diverged_run_is_written_as_diverged_and_counted() -> None:
    g = np.full((2, 20), 10.0)
    g[1, 12:] = np.nan  # run 2 diverged on episode 13
    s = tables.summarize(_frame(g), window=5)
    assert s["diverged"].iloc[0] == 1 and s["diverged_by"].iloc[0] == 13.0
    assert np.isnan(s["last_mean"].iloc[0]) and s["first_mean"].iloc[0] == 10.0
    table = tables.format_table(s)
    assert table["mean return, last 5 ep."].tolist() == ["diverged"]
    assert table["diverged runs"].tolist() == ["1/2"]
    text = tables.describe(s)
    assert "1/2 runs diverged, the last by episode 13" in text


def test_format_table_writes_each_setting_and_its_interval() -> None:
    g = np.vstack([np.full((3, 10), 100.0), np.full((3, 10), 200.0)])
    g[:3] += np.array([[-1.0], [0.0], [1.0]])
    df = pd.concat(
        [_frame(g[:3], alpha=0.001), _frame(g[3:], alpha=0.01)],
        ignore_index=True,
    )
    s = tables.summarize(df, "alpha", window=2)
    table = tables.format_table(s)
    assert table["α"].tolist() == ["0.001", "0.01"]
    half = sps.t.ppf(0.975, 2) * 1.0 / np.sqrt(3)
    assert table["mean return, last 2 ep."].tolist() == [
        f"100.0 [{100 - half:.1f}, {100 + half:.1f}]",
        "200.0 [200.0, 200.0]",  # three equal runs: the interval is a point
    ]
    text = tables.describe(s, "alpha")
    assert (
        text.splitlines()[-1]
        == "The highest mean return over the last episodes is that of **α = 0.01**."
    )


def test_sensitivity_grid_has_a_row_per_n_and_a_column_per_alpha() -> None:
    rows = []
    for n, alpha, level in ((1, 0.1, 10.0), (1, 0.01, 20.0), (4, 0.1, 30.0), (4, 0.01, 40.0)):
        g = np.full((2, 5), level)
        g[1] += 2.0
        if (n, alpha) == (4, 0.1):
            g[0, 3:] = np.nan
        rows.append(_frame(g, n=n, alpha=alpha))
    grid = tables.sensitivity_grid(pd.concat(rows, ignore_index=True), "alpha", 5, by="n")
    assert list(grid.columns) == ["n", "α = 0.01", "α = 0.1"]
    assert grid["n"].tolist() == [1, 4]
    half = sps.t.ppf(0.975, 1) * np.std([20.0, 22.0], ddof=1) / np.sqrt(2)
    assert grid["α = 0.01"].iloc[0] == f"21.0 [{21 - half:.1f}, {21 + half:.1f}]"
    assert grid["α = 0.1"].iloc[1] == "diverged (1/2)"


PAIR = ("sarsa", "actor-critic")


def test_compare_last_gives_the_difference_and_says_which_ends_higher() -> None:
    x = np.array([[1.0, 10.0, 11.0], [1.0, 12.0, 13.0], [1.0, 11.0, 12.0]])
    y = x - 10.0
    table, verdicts = tables.compare_last(
        {"CartPole-v1": (_frame(x, algo="sarsa"), _frame(y, algo="actor-critic"))}, 2, algos=PAIR
    )
    row = table.iloc[0]
    assert row["environment"] == "CartPole-v1"
    assert row["n-step SARSA episodes"] == "3" and row["actor-critic episodes"] == "3"
    assert row["SARSA − AC"].startswith("10.0 [")
    assert row["P(SARSA run > AC run)"] == "1.00"
    assert verdicts.startswith("- CartPole-v1: n-step SARSA ends higher, by 10.0")
    same, words = tables.compare_last({"e": (_frame(x), _frame(x))}, 2, algos=PAIR)
    assert "contains 0" in words and same["P(SARSA run > AC run)"].iloc[0] == "0.50"
    x[0, -1] = np.nan
    cut, said = tables.compare_last({"e": (_frame(x), _frame(y))}, 2, algos=PAIR)
    assert cut["n-step SARSA"].iloc[0] == "diverged" and cut["SARSA − AC"].iloc[0] == "–"
    assert said == "- e: not compared, a run diverged or too few runs."
