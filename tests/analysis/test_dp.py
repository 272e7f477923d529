"""Tests of exact dynamic programming, on analytic MDPs and on the 687-GridWorld."""

import numpy as np
import pytest

from rl687.analysis.dp import (
    optimal_actions,
    policy_evaluation,
    policy_iteration,
    q_from_v,
    value_iteration,
)
from rl687.envs import GridWorld687Env
from rl687.envs.gridworld import GOAL, START, build_model, format_policy

GAMMA = 0.9


@pytest.fixture(scope="module")
def model():
    return build_model()


@pytest.fixture(scope="module")
def solution(model):
    P, R, terminal = model
    return value_iteration(P, R, GAMMA, terminal)


def _q_by_loops(P, R, gamma, terminal, v):
    """The backup written out term by term, for comparison with the vectorised one."""
    S, A, _ = P.shape
    q = np.zeros((S, A))
    for s in range(S):
        if terminal[s]:
            continue
        for a in range(A):
            for s_next in range(S):
                cont = 0.0 if terminal[s_next] else v[s_next]
                q[s, a] += P[s, a, s_next] * (R[s_next] + gamma * cont)
    return q


# --- analytic MDPs ----------------------------------------------------------------------------


@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.9, 0.99])
def test_self_loop_is_geometric_series(gamma):
    P = np.ones((1, 1, 1))
    R = np.array([1.0])
    sol = value_iteration(P, R, gamma, np.array([False]))
    assert sol.v[0] == pytest.approx(1.0 / (1.0 - gamma), abs=1e-9)
    v = policy_evaluation(P, R, gamma, np.array([False]), np.array([0]))
    assert v[0] == pytest.approx(1.0 / (1.0 - gamma), abs=1e-12)


def test_choice_between_exit_and_loop():
    # State 0: action 0 enters terminal state 1 (reward 1), action 1 loops on 0 (reward 0.2).
    # Exiting is worth 1; looping forever is worth 0.2 / (1 - gamma) = 2 at gamma 0.9.
    P = np.zeros((2, 2, 2))
    P[0, 0, 1] = 1.0
    P[0, 1, 0] = 1.0
    P[1, :, 1] = 1.0
    R = np.array([0.2, 1.0])
    terminal = np.array([False, True])
    sol = value_iteration(P, R, 0.9, terminal)
    assert sol.v == pytest.approx([2.0, 0.0], abs=1e-10)
    assert sol.q[0] == pytest.approx([1.0, 2.0], abs=1e-10)
    assert sol.pi.tolist() == [1, -1]
    sol = value_iteration(P, R, 0.5, terminal)  # looping now worth 0.4
    assert sol.v == pytest.approx([1.0, 0.0], abs=1e-10)
    assert sol.pi.tolist() == [0, -1]


# --- the GridWorld ----------------------------------------------------------------------------


def test_value_at_start(solution):
    # Exact value found: v*(0, 0) = 4.018690016957441 at gamma = 0.9.
    assert solution.v[START] == pytest.approx(4.0187, abs=1e-3)
    assert solution.v[START] == pytest.approx(4.018690016957441, abs=1e-10)


def test_bellman_optimality_equation(model, solution):
    P, R, terminal = model
    q = _q_by_loops(P, R, GAMMA, terminal, solution.v)
    live = ~terminal
    np.testing.assert_allclose(solution.v[live], q[live].max(axis=1), rtol=0, atol=1e-10)
    np.testing.assert_allclose(solution.q, q, rtol=0, atol=1e-10)
    assert solution.v[GOAL] == 0.0


def test_q_from_v_matches_loops(model):
    P, R, terminal = model
    v = np.random.default_rng(0).normal(size=23)
    np.testing.assert_allclose(
        q_from_v(P, R, GAMMA, terminal, v), _q_by_loops(P, R, GAMMA, terminal, v), atol=1e-12
    )


def test_greedy_policy_shape_and_terminal_marker(solution):
    assert solution.pi.shape == (23,) and np.issubdtype(solution.pi.dtype, np.integer)
    assert solution.pi[GOAL] == -1
    assert np.all((solution.pi[:GOAL] >= 0) & (solution.pi[:GOAL] < 4))
    assert solution.v.shape == (23,) and solution.q.shape == (23, 4)
    assert solution.iterations > 1


def test_optimal_policy_arrows(solution):
    assert format_policy(solution.pi) == "→→→↓↓\n→→→↓↓\n↑↑#↓↓\n↑↑#↓↓\n↑↑→→G\n"


def test_policy_evaluation_of_optimal_policy_is_v_star(model, solution):
    P, R, terminal = model
    v = policy_evaluation(P, R, GAMMA, terminal, solution.pi)
    np.testing.assert_allclose(v, solution.v, rtol=0, atol=1e-10)
    one_hot = np.eye(4)[np.maximum(solution.pi, 0)]
    v = policy_evaluation(P, R, GAMMA, terminal, one_hot)
    np.testing.assert_allclose(v, solution.v, rtol=0, atol=1e-10)


def test_policy_evaluation_of_uniform_policy_matches_iteration(model, solution):
    P, R, terminal = model
    uniform = np.full((23, 4), 0.25)
    v_exact = policy_evaluation(P, R, GAMMA, terminal, uniform)
    np.testing.assert_array_equal(uniform, 0.25)  # the caller's policy is left unchanged
    v = np.zeros(23)
    for _ in range(2_000):
        v = _q_by_loops(P, R, GAMMA, terminal, v).mean(axis=1)
    np.testing.assert_allclose(v_exact, v, rtol=0, atol=1e-9)
    # The random policy is worse than pi* everywhere except the goal, where both are 0.
    assert np.all(v_exact[:GOAL] < solution.v[:GOAL] - 1e-3)
    assert v_exact[GOAL] == 0.0


def test_policy_iteration_agrees_with_value_iteration(model, solution):
    P, R, terminal = model
    pi_sol = policy_iteration(P, R, GAMMA, terminal)
    np.testing.assert_allclose(pi_sol.v, solution.v, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(pi_sol.pi, solution.pi)


def test_env_model_gives_same_solution(solution):
    env = GridWorld687Env()
    sol = value_iteration(env.P, env.R, GAMMA, env.terminal)
    np.testing.assert_array_equal(sol.v, solution.v)


def test_no_ties_among_optimal_actions(model, solution):
    _, _, terminal = model
    best = optimal_actions(solution.q, terminal=terminal)
    assert best.shape == (23, 4)
    assert not best[GOAL].any()
    # Every non-terminal state has exactly one optimal action, and it is pi*.
    np.testing.assert_array_equal(best[:GOAL].sum(axis=1), 1)
    assert np.all(best[np.arange(GOAL), solution.pi[:GOAL]])


def test_optimal_actions_marks_ties():
    q = np.array([[1.0, 1.0, 0.0], [0.0, 2.0, 2.0 - 1e-12], [3.0, 0.0, 2.9]])
    expected = np.array([[True, True, False], [False, True, True], [True, False, False]])
    np.testing.assert_array_equal(optimal_actions(q), expected)
    assert optimal_actions(q, atol=0.2)[2].tolist() == [True, False, True]


# --- validation -------------------------------------------------------------------------------


@pytest.mark.parametrize("gamma", [1.0, -0.1, 1.5, float("nan")])
def test_gamma_outside_unit_interval_is_refused(model, gamma):
    P, R, terminal = model
    with pytest.raises(ValueError, match="gamma"):
        value_iteration(P, R, gamma, terminal)
    with pytest.raises(ValueError, match="gamma"):
        policy_evaluation(P, R, gamma, terminal, np.zeros(23, dtype=int))


def test_shape_mismatches_are_refused(model):
    P, R, terminal = model
    with pytest.raises(ValueError, match="R must"):
        value_iteration(P, R[:-1], GAMMA, terminal)
    with pytest.raises(ValueError, match="P must"):
        value_iteration(P[:, :, :-1], R, GAMMA, terminal)
    with pytest.raises(ValueError, match="terminal must"):
        value_iteration(P, R, GAMMA, terminal.astype(float))
    with pytest.raises(ValueError, match="probability"):
        value_iteration(P * 0.5, R, GAMMA, terminal)
    with pytest.raises(ValueError, match="pi must"):
        policy_evaluation(P, R, GAMMA, terminal, np.zeros(22, dtype=int))
    with pytest.raises(ValueError, match="pi must"):
        policy_evaluation(P, R, GAMMA, terminal, np.full(23, 4))
    with pytest.raises(ValueError, match="pi of shape"):
        policy_evaluation(P, R, GAMMA, terminal, np.full((23, 4), 0.3))


def test_non_convergence_is_an_error(model):
    P, R, terminal = model
    with pytest.raises(RuntimeError, match="max_iter"):
        value_iteration(P, R, GAMMA, terminal, max_iter=3)


def test_every_solver_shows_an_example():
    """Each has an ``Examples`` section that pytest runs (``--doctest-modules``)."""
    from rl687.analysis import dp

    assert len(dp.__all__) == 6
    for name in dp.__all__:
        assert "Examples\n    --------\n" in getattr(dp, name).__doc__, name
