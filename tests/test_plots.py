"""The report's tables: intervals within what can happen, convergence beside the first hit."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rl687 import plots


def _frame(returns: np.ndarray, env_id: str = "CartPole-v1") -> pd.DataFrame:
    runs, episodes = returns.shape
    return pd.DataFrame(
        {
            "env_id": env_id,
            "run": np.repeat(np.arange(runs), episodes),
            "episode": np.tile(np.arange(episodes), runs),
            "return": returns.ravel(),
            "length": returns.ravel().astype(int),
            "diverged": np.zeros(runs * episodes, dtype=bool),
        }
    )


def test_summary_intervals_stay_within_the_returns_cartpole_can_give() -> None:
    g = np.full((5, 100), 500.0)
    g[0, -10:] = 400.0  # one run dips at the end: a plain t-interval passes 500
    s = plots.summarize(_frame(g), target=500)
    assert s["last_high"].iloc[0] == 500.0
    assert s["last_low"].iloc[0] < s["last_mean"].iloc[0] < 500.0


def test_summary_gives_convergence_beside_the_first_hit() -> None:
    g = np.full((4, 100), 20.0)
    g[:, 30] = 500.0  # a lucky episode
    g[:, 60:] = 500.0  # converged from episode 61
    s = plots.summarize(_frame(g), target=500)
    assert s["first_reach"].iloc[0] == 31
    assert s["converged"].iloc[0] == 4
    # the first 10-episode window without a 20 in it is 61..70: the mean is >= 495 from 70 on
    assert s["converged_mean"].iloc[0] == 70
    table = plots.format_table(s, target=500)
    assert "converged from episode (runs)" in table.columns
