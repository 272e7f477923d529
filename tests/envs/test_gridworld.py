"""Tests of the 687-GridWorld environment and its exact model."""

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rl687
from rl687.envs import GridWorld687Env
from rl687.envs.gridworld import (
    AD,
    AL,
    AR,
    AU,
    CELLS,
    GOAL,
    N_ACTIONS,
    N_STATES,
    START,
    WATER,
    build_model,
    cell_to_index,
    format_policy,
)

ENV_ID = rl687.GRIDWORLD_ID


class FixedUniform:
    """Stands in for the env's generator and returns the given uniforms in order."""

    def __init__(self, *u):
        self.u = list(u)
        self.calls = 0

    def random(self):
        self.calls += 1
        return self.u.pop(0)


def _cell_after_move(cell, delta):
    """Independent re-statement of the movement rule: off-grid or obstacle stays."""
    r, c = cell[0] + delta[0], cell[1] + delta[1]
    if 0 <= r < 5 and 0 <= c < 5 and (r, c) not in {(2, 2), (3, 2)}:
        return (r, c)
    return cell


def _reference_P():
    """P built from rotations of direction vectors, a different route from the env's tables."""
    directions = {AU: (-1, 0), AD: (1, 0), AL: (0, -1), AR: (0, 1)}
    P = np.zeros((N_STATES, N_ACTIONS, N_STATES))
    for s, cell in enumerate(CELLS):
        if cell == (4, 4):
            P[s, :, s] = 1.0
            continue
        for a, (dr, dc) in directions.items():
            clockwise = (dc, -dr)
            anticlockwise = (-dc, dr)
            for p, delta in ((0.8, (dr, dc)), (0.05, clockwise), (0.05, anticlockwise)):
                P[s, a, CELLS.index(_cell_after_move(cell, delta))] += p
            P[s, a, s] += 0.1
    return P


@pytest.fixture
def env():
    e = GridWorld687Env()
    yield e
    e.close()


# --- API --------------------------------------------------------------------------------------


def test_check_env_passes_without_any_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        made = gym.make(ENV_ID)
        check_env(made.unwrapped)
        made.close()


def test_make_applies_time_limit_of_500_steps():
    made = gym.make(ENV_ID)
    assert made.spec.max_episode_steps == 500
    made.reset(seed=0)
    # AU from the top row never leaves it (the veers only slide along the row), so the
    # goal is never reached and the episode must end by truncation at exactly 500 steps.
    for t in range(1, 501):
        obs, reward, terminated, truncated, info = made.step(AU)
        assert info["cell"][0] == 0
        assert not terminated
        assert truncated == (t == 500)
    made.close()


def test_spaces(env):
    assert env.observation_space == gym.spaces.Discrete(23)
    assert env.action_space == gym.spaces.Discrete(4)


def test_invalid_action_is_refused(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(4)


def test_invalid_render_mode_is_refused():
    with pytest.raises(ValueError, match="render_mode"):
        GridWorld687Env(render_mode="human")


# --- state indexing ---------------------------------------------------------------------------


def test_named_cell_indices():
    assert len(CELLS) == N_STATES == 23
    assert cell_to_index((0, 0)) == START == 0
    assert cell_to_index((2, 3)) == 12
    assert cell_to_index((4, 2)) == WATER == 20
    assert cell_to_index((4, 4)) == GOAL == 22
    assert CELLS[12] == (2, 3)
    assert CELLS[11] == (2, 1)  # (2, 2) is skipped
    assert CELLS[14] == (3, 0)
    assert (2, 2) not in CELLS and (3, 2) not in CELLS
    assert all(cell_to_index(cell) == i for i, cell in enumerate(CELLS))


@pytest.mark.parametrize("cell", [(2, 2), (3, 2), (5, 0), (0, -1)])
def test_cell_to_index_refuses_non_states(cell):
    with pytest.raises(ValueError, match="not a state"):
        cell_to_index(cell)


# --- exact model ------------------------------------------------------------------------------


def test_model_shapes_and_dtypes(env):
    assert env.P.shape == (23, 4, 23) and env.P.dtype == np.float64
    assert env.R.shape == (23,) and env.R.dtype == np.float64
    assert env.terminal.shape == (23,) and env.terminal.dtype == np.bool_
    np.testing.assert_array_equal(env.P_cumsum, np.cumsum(env.P, axis=2))


def test_P_rows_are_probability_vectors(env):
    assert np.all(env.P >= 0)
    np.testing.assert_allclose(env.P.sum(axis=2), 1.0, rtol=0, atol=1e-15)


def test_cumulative_rows_reach_exactly_one(env):
    # random() can return 1 - 2**-53; a last cumulative value below 1.0 would make
    # argmax(cumsum > u) fall back to index 0 for such a draw.
    assert np.all(env.P_cumsum[:, :, -1] == 1.0)


def test_P_matches_independent_construction(env):
    np.testing.assert_allclose(env.P, _reference_P(), rtol=0, atol=1e-15)


def test_P_from_start_going_up(env):
    # Up and the left veer are both off the grid: 0.8 + 0.05 + 0.1 stay, the right veer moves.
    row = env.P[START, AU]
    assert row[START] == pytest.approx(0.95, abs=1e-15)
    assert row[cell_to_index((0, 1))] == pytest.approx(0.05, abs=1e-15)
    assert np.count_nonzero(row) == 2


def test_P_from_start_going_right(env):
    row = env.P[START, AR]
    assert row[cell_to_index((0, 1))] == pytest.approx(0.8)
    assert row[cell_to_index((1, 0))] == pytest.approx(0.05)  # right of right is down
    assert row[START] == pytest.approx(0.15)  # left of right is up: off the grid
    assert np.count_nonzero(row) == 3


def test_P_into_obstacle_stays(env):
    s = cell_to_index((1, 2))
    row = env.P[s, AD]
    assert row[s] == pytest.approx(0.9)
    assert row[cell_to_index((1, 1))] == pytest.approx(0.05)  # right of down is left
    assert row[cell_to_index((1, 3))] == pytest.approx(0.05)
    assert np.count_nonzero(row) == 3


def test_P_from_water_going_up(env):
    row = env.P[WATER, AU]
    assert row[WATER] == pytest.approx(0.9)  # up is the obstacle (3, 2)
    assert row[cell_to_index((4, 3))] == pytest.approx(0.05)
    assert row[cell_to_index((4, 1))] == pytest.approx(0.05)


def test_goal_row_is_absorbing(env):
    np.testing.assert_array_equal(env.P[GOAL, :, GOAL], 1.0)
    assert env.terminal[GOAL] and env.terminal.sum() == 1


def test_rewards_depend_on_next_cell(env):
    expected = np.zeros(23)
    expected[WATER] = -10.0
    expected[GOAL] = 10.0
    np.testing.assert_array_equal(env.R, expected)


def test_model_is_the_module_model(env):
    P, R, terminal = build_model()
    np.testing.assert_array_equal(env.P, P)
    np.testing.assert_array_equal(env.R, R)
    np.testing.assert_array_equal(env.terminal, terminal)


# --- sampling ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("u", "cell"),
    [(0.0, (0, 0)), (0.1499, (0, 0)), (0.1501, (0, 1)), (0.9499, (0, 1)), (0.9501, (1, 0))],
)
def test_step_uses_cumsum_rule_on_one_uniform(env, u, cell):
    # From (0, 0) with AR the cumulative row is 0.15 at (0, 0), 0.95 at (0, 1), 1.0 at (1, 0).
    env.reset(seed=0)
    env.np_random = FixedUniform(u)
    obs, *_ = env.step(AR)
    assert env.np_random.calls == 1
    assert CELLS[obs] == cell


def test_step_draws_exactly_one_uniform_and_reset_draws_none(env):
    env.reset(seed=123)
    reference = np.random.default_rng(123)
    assert env.np_random.bit_generator.state == reference.bit_generator.state
    rng = np.random.default_rng(0)
    for _ in range(50):
        _, _, terminated, _, _ = env.step(int(rng.integers(4)))
        reference.random()
        if terminated:
            env.reset()
    assert env.np_random.bit_generator.state == reference.bit_generator.state


def test_next_state_replays_from_uniform_stream(env):
    env.reset(seed=7)
    u_stream = np.random.default_rng(7)
    s = START
    for a in [AR, AR, AD, AD, AR, AD, AD, AR] * 5:
        obs, *_ = env.step(a)
        assert obs == int(np.argmax(env.P_cumsum[s, a] > u_stream.random()))
        s = obs


def test_empirical_frequencies_match_P(env):
    s, a, n = cell_to_index((1, 1)), AR, 20_000
    env.reset(seed=2024)
    counts = np.zeros(N_STATES)
    for _ in range(n):
        env.reset(options={"start": s})
        obs, *_ = env.step(a)
        counts[obs] += 1
    p = env.P[s, a]
    assert np.all(counts[p == 0] == 0)
    support = p > 0
    assert support.sum() == 4
    expected = n * p[support]
    sigma = np.sqrt(n * p[support] * (1 - p[support]))
    assert np.all(np.abs(counts[support] - expected) <= 4 * sigma)
    chi2 = np.sum((counts[support] - expected) ** 2 / expected)
    assert chi2 < 21.108  # the 0.9999 quantile of chi-square with 3 degrees of freedom


# --- rewards and termination ------------------------------------------------------------------


def test_water_pays_minus_ten_also_when_staying(env):
    env.reset(seed=3, options={"start": WATER})
    stays = 0
    for _ in range(40):
        obs, reward, terminated, truncated, _ = env.step(AU)
        assert not terminated and not truncated
        assert reward == (-10.0 if obs == WATER else 0.0)
        if obs != WATER:
            env.reset(options={"start": WATER})
        else:
            stays += 1
    assert stays > 20  # staying has probability 0.9


def test_entering_water_pays_minus_ten(env):
    env.reset(seed=0, options={"start": cell_to_index((4, 1))})
    env.np_random = FixedUniform(0.5)
    obs, reward, terminated, _, info = env.step(AR)
    assert obs == WATER and reward == -10.0 and not terminated and info == {"cell": (4, 2)}


def test_goal_terminates_with_plus_ten(env):
    env.reset(seed=5, options={"start": cell_to_index((3, 4))})
    for _ in range(200):
        obs, reward, terminated, _, _ = env.step(AD)
        if obs == GOAL:
            break
        assert not terminated and reward == 0.0
    assert obs == GOAL and terminated and reward == 10.0
    # Further steps stay in the goal and earn nothing.
    obs, reward, terminated, _, _ = env.step(AL)
    assert obs == GOAL and terminated and reward == 0.0


# --- reset ------------------------------------------------------------------------------------


def test_reset_defaults_to_start(env):
    obs, info = env.reset(seed=0)
    assert obs == START and isinstance(obs, int) and info == {"cell": (0, 0)}


@pytest.mark.parametrize("i", [0, 12, WATER, 21, np.int64(5)])
def test_reset_with_start_option(env, i):
    obs, info = env.reset(seed=0, options={"start": i})
    assert obs == int(i) and type(obs) is int and info["cell"] == CELLS[int(i)]


@pytest.mark.parametrize("i", [GOAL, 23, -1, 2.0, "3", True, None])
def test_reset_refuses_bad_start(env, i):
    with pytest.raises(ValueError, match=r"options\['start'\].*goal"):
        env.reset(options={"start": i})


def test_reset_is_keyword_only(env):
    with pytest.raises(TypeError):
        env.reset(0)


# --- render, pickle, determinism --------------------------------------------------------------


def test_render_ansi_draws_grid():
    e = gym.make(ENV_ID, render_mode="ansi")
    e.reset(seed=0)
    assert e.render() == "A....\n.....\n..#..\n..#..\n..~.G\n"
    e.reset(options={"start": 12})
    assert e.render().splitlines()[2] == "..#A."
    e.unwrapped.np_random = FixedUniform(0.5)
    e.step(AD)
    lines = e.render().splitlines()
    assert lines[0] == "  (AD)"
    assert lines[1:] == [".....", ".....", "..#..", "..#A.", "..~.G"]
    e.close()


def test_pickle_round_trip_continues_identically(env):
    env.reset(seed=11)
    for a in [AR, AD, AR]:
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(clone.P, env.P)
    for a in [AD, AD, AR, AR, AD, AU, AL] * 3:
        assert clone.step(a) == env.step(a)


def _rollout(seed, n_steps=100):
    e = gym.make(ENV_ID)
    actions = np.random.default_rng(seed + 1000)
    trajectory = [e.reset(seed=seed)]
    for _ in range(n_steps):
        step = e.step(int(actions.integers(4)))
        trajectory.append(step)
        if step[2] or step[3]:
            trajectory.append(e.reset())
    e.close()
    return trajectory


def test_same_seed_same_rollout():
    assert _rollout(42) == _rollout(42)


def test_different_seed_different_rollout():
    assert [t[0] for t in _rollout(42)] != [t[0] for t in _rollout(43)]


def test_the_environment_and_its_functions_show_examples():
    """Each has an ``Examples`` section that pytest runs (``--doctest-modules``)."""
    for obj in (GridWorld687Env, build_model, cell_to_index, format_policy):
        assert "Examples\n    --------\n" in obj.__doc__, obj.__name__
