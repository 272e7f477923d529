"""rl687.bench.bound: the floor replays the engine's steps and drops the lanes done; the
learning's run covers every lane alike; the ratio columns."""

from __future__ import annotations

import pytest

import rl687
from rl687.bench.bound import against_floor, learning, replay
from rl687.bench.timing import time_engine
from rl687.bench.workloads import Workload


def test_the_floor_takes_the_engines_steps_when_it_drops_the_lanes_done():
    # CartPole steps every lane of its batch, so the floor drops the lanes that have
    # replayed their episodes, as the engine does; here four lanes finish long before
    # the fifth, and the lanes left must still replay their own episodes
    lanes = [
        (rl687.make_config("sarsa", env_id="CartPole-v1", alpha=a, episodes=e), run)
        for run, (a, e) in enumerate([(0.01, 40), (0.01, 2), (0.01, 2), (0.01, 2), (0.01, 2)])
    ]
    w = Workload("unequal", lanes, 1, 1)
    _, steps, lengths = time_engine(w)
    assert sum(int(ep.sum()) for ep in lengths) == steps
    assert max(int(ep.sum()) for ep in lengths) > 5 * min(int(ep.sum()) for ep in lengths)
    _, floor_steps = replay(w, lengths)
    assert floor_steps == steps


@pytest.mark.parametrize("algo", ["sarsa", "actor-critic"])
def test_the_learning_run_steps_every_lane_alike_at_least_the_steps_asked(algo):
    lanes = [(rl687.make_config(algo, env_id="CartPole-v1", order=1), run) for run in range(3)]
    seconds, taken = learning(Workload("learning", lanes, 1, 1), steps=10)
    assert seconds > 0
    assert taken == 12  # 4 steps of each of the 3 lanes: the least whole number over 10
    assert learning(Workload("learning", lanes, 1, 1), steps=1)[1] == 3


def test_the_bound_is_floor_and_learning_over_floor():
    ratios = against_floor(engine=3.0, floor=1.0, learning=0.5)
    assert ratios == {"engine_over_floor": 3.0, "bound": 1.5, "engine_over_bound": 2.0}
