"""The lane driver's own jobs: starting, recording, refilling, compacting, stopping lanes.

Besides the two algorithms of the package, a third, written here against the
driver's interface alone, runs on it: a uniformly random policy that counts its
actions. Its lanes must give what a plain gymnasium loop with the same streams
gives, however the driver batches, refills and compacts them.
"""

from typing import NamedTuple

import gymnasium as gym
import numpy as np
import pytest
from checks import assert_same_run
from numba.core.caching import NullCache

import rl687
from rl687.learning.algorithms import run_lanes
from rl687.learning.algorithms.actor_critic.reference import actor_critic_reference
from rl687.learning.algorithms.sarsa.reference import sarsa_reference
from rl687.learning.engine import driver
from rl687.learning.engine.driver import LaneAlgorithm, compact_agent
from rl687.learning.engine.lanes import FINISHED, uniform
from rl687.numerics.jit import compiled
from rl687.numerics.rng import lane_seeds

REFERENCE = {"sarsa": sarsa_reference, "actor-critic": actor_critic_reference}


# --- a third algorithm, on the driver's interface alone ------------------------------


class RandomAgent(NamedTuple):
    """A uniformly random policy: its steps into the episode, and how often it took each action."""

    t: np.ndarray  # (L,)
    phi: np.ndarray  # (L, F): φ of every lane's state, which it does not look at
    count: np.ndarray  # (L, |A|)

    WEIGHTS = ("count",)


def _build(b):
    return RandomAgent(np.zeros(b.L, np.int64), np.zeros((b.L, b.F)), np.zeros((b.L, b.n_actions)))


@compiled(inline=True)
def _choose(i, lanes, agent):
    n_actions = agent.count.shape[1]
    a = min(int(uniform(lanes, i) * n_actions), n_actions - 1)
    lanes.action[i] = a
    agent.count[i, a] += 1.0


def _start_lane(i, g, lanes, agent):
    agent.t[i], lanes.acting[i] = 0, True
    _choose(i, lanes, agent)


def _step(g, lanes, agent, reward, terminated, truncated):
    status = 0
    for i in range(lanes.active.shape[0]):
        if not lanes.acting[i]:
            continue
        lanes.steps[0] += 1
        lanes.G0[i] += reward[i]
        agent.t[i] += 1
        if terminated[i] or truncated[i]:
            lanes.finished[i] = True
            status |= FINISHED
        else:
            _choose(i, lanes, agent)
    return status


RANDOM = LaneAlgorithm(
    agent=RandomAgent,
    build=_build,
    step=_step,
    start_lane=_start_lane,
    next_features=lambda agent, g: agent.phi,
    episode_length=lambda agent, i: agent.t[i],
)


def _random_reference(config, run):
    """The random policy on gymnasium's own environment, one run, its numbers drawn one by one."""
    agent_seed, env_seed = lane_seeds(config.seed, run)
    rng = np.random.default_rng(agent_seed)
    env = gym.make(config.env_id)
    n_actions = int(env.action_space.n)
    returns, lengths, count = [], [], np.zeros(n_actions)
    for episode in range(config.episodes):
        env.reset(seed=env_seed if episode == 0 else None)
        G, t, done = 0.0, 0, False
        while not done:
            a = min(int(rng.random() * n_actions), n_actions - 1)
            count[a] += 1
            _, reward, terminated, truncated, _ = env.step(a)
            G, t, done = G + reward, t + 1, terminated or truncated
        returns.append(G)
        lengths.append(t)
    return np.array(returns), np.array(lengths), count


@pytest.fixture
def uncached_driver(monkeypatch):
    """The driver's loops, compiled for the test's agent without writing numba's cache.

    A cache index that names a type of this test module could not be read by a
    process that cannot import it.
    """
    for name in ("run_native", "next_episodes", "iterate", "start_lanes"):
        monkeypatch.setattr(getattr(driver, name), "_cache", NullCache())


@pytest.mark.parametrize("env_id", ["CartPole-v1", "rl687/GridWorld687-v0"])
def test_a_third_algorithm_runs_on_the_driver(env_id, uncached_driver):
    c = rl687.make_config("sarsa", env_id=env_id, order=1, episodes=6)
    # lanes with few episodes finish first and are compacted away
    pairs = [(c.replace(episodes=e), run) for run, e in enumerate((2, 9, 2, 12, 3, 70))]
    batch = RANDOM.run(pairs)
    assert batch.L < len(pairs)  # compacted
    for (config, run), got in zip(pairs, batch.results, strict=True):
        returns, lengths, count = _random_reference(config, run)
        np.testing.assert_array_equal(got.returns, returns)
        np.testing.assert_array_equal(got.lengths, lengths)
        np.testing.assert_array_equal(got.weights["count"], count)
        assert not got.diverged.any()
    assert batch.steps == sum(int(r.lengths.sum()) for r in batch.results)


# --- the package's algorithms through the driver's jobs ------------------------------


@pytest.mark.parametrize(
    "algo,params",
    [
        ("sarsa", dict(alpha=0.01, order=1, n=4, epsilon=0.3)),
        ("actor-critic", dict(alpha_w=0.01, alpha_theta=0.01, order=1)),
    ],
)
def test_compaction_and_refills_keep_every_lanes_numbers(algo, params):
    # the lane of 70 episodes draws a second block of start states (64 a block)
    c = rl687.make_config(algo, env_id="CartPole-v1", **params)
    pairs = [(c.replace(episodes=e), run) for run, e in enumerate((3, 15, 2, 20, 4, 6, 70))]
    batch = run_lanes(pairs)
    assert batch.L < len(pairs)  # dead lanes were dropped
    for (config, run), got in zip(pairs, batch.results, strict=True):
        assert_same_run(got, REFERENCE[algo](config, run))


def test_a_diverged_lane_stops_and_keeps_its_weights_while_the_others_go_on():
    bad_c = rl687.make_config("sarsa", env_id="CartPole-v1", alpha=1.0, order=2, episodes=40)
    good_c = bad_c.replace(alpha=0.001)
    pairs = [(bad_c, 0), (good_c, 0), (good_c, 1), (good_c, 2)]
    batch = run_lanes(pairs)
    bad = batch.results[0]
    first = int(np.argmax(bad.diverged))
    assert bad.diverged[first:].all() and not bad.diverged[:first].any()
    assert bad.lengths[first:].sum() == 0  # no step after it diverged is recorded
    want = sarsa_reference(bad_c, 0)
    np.testing.assert_array_equal(bad.weights["w"], want.weights["w"])  # as they were then
    for (config, run), got in zip(pairs[1:], batch.results[1:], strict=True):
        assert not got.diverged.any()
        assert_same_run(got, sarsa_reference(config, run))


def test_compacting_an_agent_moves_lanes_on_their_axis():
    class Agent(NamedTuple):
        x: np.ndarray
        ring: np.ndarray
        room: np.ndarray
        RINGS = ("ring",)
        SHARED = ("room",)

    agent = Agent(np.arange(5.0), np.arange(15.0).reshape(3, 5), np.arange(2.0))
    kept = compact_agent(agent, np.array([1, 3]))
    np.testing.assert_array_equal(kept.x, [1.0, 3.0])
    np.testing.assert_array_equal(kept.ring, [[1.0, 3.0], [6.0, 8.0], [11.0, 13.0]])
    assert kept.ring.flags.c_contiguous
    assert kept.room is agent.room


def test_an_agent_is_declared_by_name():
    class NoWeights(NamedTuple):
        w: np.ndarray

    class Misnamed(NamedTuple):
        w: np.ndarray
        WEIGHTS = ("w",)
        RINGS = ("S",)

    hooks = dict(
        build=_build, step=_step, start_lane=_start_lane,
        next_features=lambda agent, g: agent.w, episode_length=lambda agent, i: 0,
    )  # fmt: skip
    with pytest.raises(TypeError, match="WEIGHTS must name"):
        LaneAlgorithm(agent=NoWeights, **hooks)
    with pytest.raises(TypeError, match=r"Misnamed.RINGS names no field: \['S'\]"):
        LaneAlgorithm(agent=Misnamed, **hooks)
    with pytest.raises(TypeError, match="NamedTuple"):
        LaneAlgorithm(agent=dict, **hooks)
