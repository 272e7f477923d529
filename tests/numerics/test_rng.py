"""rl687.numerics.rng: a run's seeds, its uniforms drawn in compiled code and its start states
are the numbers numpy's generators give, in their order."""

import numpy as np
import pytest
from numba import njit

from rl687.numerics.rng import StartBuffer, lane_seeds, next_uniform, pcg64_states


@njit
def _draw(states, lanes, out):
    """``out[j] = next_uniform(states, lanes[j])``, in order: lanes drawing in turn."""
    for j in range(lanes.shape[0]):
        out[j] = next_uniform(states, lanes[j])


def test_compiled_uniforms_are_each_generators_own_in_order():
    """Each lane draws its own generator's next ``random()``, however the lanes interleave."""
    seeds = [0, 1, 2**63 + 5, *lane_seeds(687, 3), *lane_seeds(12345, 0)]
    rngs = [np.random.default_rng(s) for s in seeds]
    rngs[1].random(7)  # a generator that has drawn already goes on from where it is
    states = pcg64_states(rngs)
    lanes = np.random.default_rng(9).integers(len(seeds), size=20_000)
    out = np.empty(len(lanes))
    _draw(states, lanes, out)
    for i, rng in enumerate(rngs):
        np.testing.assert_array_equal(out[lanes == i], rng.random(np.count_nonzero(lanes == i)))
    np.testing.assert_array_equal(states, pcg64_states(rngs))  # and ends where the generator does


def test_compiled_uniforms_need_numpys_pcg64():
    with pytest.raises(TypeError, match="rngs must draw from PCG64, not MT19937"):
        pcg64_states([np.random.Generator(np.random.MT19937(0))])


def test_a_runs_seeds_are_its_own_spawned_stream():
    for seed, run in [(0, 0), (687, 3), (2**40 + 1, 17)]:
        state = np.random.SeedSequence(seed, spawn_key=(run,)).generate_state(2, np.uint32)
        assert lane_seeds(seed, run) == (int(state[0]), int(state[1]))
    # runs and base seeds give different streams, and the agent's differs from the environment's
    seeds = {lane_seeds(seed, run) for seed in (0, 1) for run in range(50)}
    assert len(seeds) == 100
    assert all(agent != env for agent, env in seeds)


def _starts(rng, k):
    """CartPole's draw of k start states at once."""
    return rng.uniform(-0.05, 0.05, size=(k, 4))


def test_a_start_buffer_gives_each_lanes_generator_numbers_in_order():
    rngs = [np.random.default_rng(s) for s in (3, 4, 5)]
    buffer = StartBuffer(rngs, _starts, block=4)
    taken = {i: [] for i in range(3)}
    # lanes take their starts unevenly, across several refills of their blocks
    for lanes in ([0, 1, 2], [0], [0, 2], [0], [0, 1], [0], [0, 2], [0], [0], [2, 0]):
        rows = buffer.take(np.array(lanes))
        for lane, row in zip(lanes, rows, strict=True):
            taken[lane].append(row)
    for lane, seed in enumerate((3, 4, 5)):
        expected = np.random.default_rng(seed).uniform(-0.05, 0.05, size=(len(taken[lane]), 4))
        np.testing.assert_array_equal(np.array(taken[lane]), expected)


def test_a_compacted_start_buffer_keeps_its_lanes_positions():
    rngs = [np.random.default_rng(s) for s in (3, 4, 5)]
    buffer = StartBuffer(rngs, _starts, block=4)
    buffer.take(np.array([0, 1, 2]))
    buffer.take(np.array([2]))
    buffer.compact(np.array([2, 0]))  # lane 1 is done; lane 2 is now 0, lane 0 is now 1
    first, second = buffer.take(np.array([0, 1]))
    np.testing.assert_array_equal(first, _starts(np.random.default_rng(5), 3)[2])
    np.testing.assert_array_equal(second, _starts(np.random.default_rng(3), 2)[1])
