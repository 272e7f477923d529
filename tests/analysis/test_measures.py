"""rl687.analysis.measures on synthetic runs whose answers are known."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rl687.analysis import measures


def _cartpole_like() -> np.ndarray:
    """One run: 100 until episode 211, 500 at episode 212, dips, then 500 from episode 361."""
    g = np.full(500, 100.0)
    g[211] = 500.0  # episode 212
    g[300:360] = 480.0
    g[320] = 500.0
    g[360:] = 500.0  # episode 361 on
    return g[None, :]


def test_first_hit_and_convergence_are_different_episodes() -> None:
    g = _cartpole_like()
    assert measures.first_reaching(g, 500).tolist() == [212.0]
    assert measures.settled_episode(g, 500).tolist() == [361.0]
    # the window of episodes 359..368 holds two 480s and eight 500s: mean 496 >= 495,
    # while 358..367 averages 494; with a tolerance of 20 every window from 301..310 on
    # averages at least 480
    assert measures.converged_episode(g, 500, window=10, tolerance=5).tolist() == [368.0]
    assert measures.converged_episode(g, 500, window=10, tolerance=20).tolist() == [310.0]


def test_never_is_one_after_the_last_episode() -> None:
    g = np.array([[1.0, 2.0, 3.0], [5.0, 5.0, 5.0]])
    assert measures.first_reaching(g, 5).tolist() == [4.0, 1.0]
    assert measures.settled_episode(g, 5).tolist() == [4.0, 1.0]
    assert measures.censored(measures.first_reaching(g, 5), 3) == 1


def test_a_late_drop_undoes_convergence() -> None:
    g = np.array([[0.0, 10.0, 10.0, 10.0, 0.0]])
    assert measures.settled_episode(g, 10).tolist() == [6.0]
    assert measures.first_reaching(g, 10).tolist() == [2.0]


def test_diverged_runs() -> None:
    g = np.array([[1.0, 2.0, np.nan, np.nan], [1.0, 2.0, 3.0, 4.0]])
    assert measures.diverged(g).tolist() == [1.0, 0.0]
    d = measures.divergence_episode(g)
    assert d[0] == 3.0 and np.isnan(d[1])
    assert measures.settled_episode(g, 1).tolist() == [5.0, 1.0]  # never settles once diverged
    fm = measures.final_mean(g, 2)
    assert np.isnan(fm[0]) and fm[1] == 3.5


def test_final_initial_improvement_spread() -> None:
    g = np.array([[0.0, 2.0, 4.0, 6.0, 8.0, 10.0]])
    assert measures.initial_mean(g, 2).tolist() == [1.0]
    assert measures.final_mean(g, 2).tolist() == [9.0]
    assert measures.improvement(g, 2).tolist() == [8.0]
    assert measures.final_spread(g, 3).tolist() == pytest.approx([2.0])
    assert measures.mean_return(g).tolist() == [5.0]
    with pytest.raises(ValueError, match="k must be"):
        measures.final_mean(g, 7)


def test_steps_to_reach_is_the_learning_curves_x() -> None:
    g = np.array([[10.0, 20.0, 500.0, 500.0], [1.0, 1.0, 1.0, 1.0]])
    n = np.array([[10.0, 20.0, 500.0, 500.0], [3.0, 3.0, 3.0, 3.0]])
    assert measures.steps_to_reach(g, n, 500).tolist() == [530.0, np.inf]  # never: no value


def test_a_run_diverged_in_its_first_episode_never_reaches_and_is_not_fastest() -> None:
    g = np.array([[10.0, 500.0, 500.0], [np.nan, np.nan, np.nan], [500.0, 500.0, 500.0]])
    n = np.array([[10.0, 500.0, 500.0], [2.0, 0.0, 0.0], [500.0, 500.0, 500.0]])
    steps = measures.steps_to_reach(g, n, 500)
    assert steps.tolist() == [510.0, np.inf, 500.0]
    assert np.argmin(steps) == 2  # the diverged run, with 2 actions taken, is last, not first


def test_fractions_of_episodes() -> None:
    n = np.array([[500.0, 20.0, 500.0, 30.0], [10.0, 0.0, 0.0, 0.0]])  # run 2 diverged
    assert measures.truncated_fraction(n, 500).tolist() == [0.5, 0.0]
    assert measures.goal_fraction(n, 500).tolist() == [0.5, 0.25]


def test_matrices_from_the_tidy_frame() -> None:
    df = pd.DataFrame(
        {
            "run": [1, 0, 1, 0],
            "episode": [0, 1, 1, 0],
            "return": [3.0, 2.0, 4.0, 1.0],
            "length": [3, 2, 4, 1],
        }
    )
    g, n = measures.matrices(df)
    assert g.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert n.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    with pytest.raises(ValueError, match="one setting"):
        measures.matrices(df.iloc[:3])
