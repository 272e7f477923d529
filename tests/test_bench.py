"""The floor of ``rl687 bench`` replays the engine's steps, and drops the lanes done."""

from __future__ import annotations

import rl687
from rl687 import bench


def test_the_floor_takes_the_engines_steps_when_it_drops_the_lanes_done():
    # CartPole steps every lane of its batch, so the floor drops the lanes that have
    # replayed their episodes, as the engine does; here four lanes finish long before
    # the fifth, and the lanes left must still replay their own episodes
    lanes = [
        (rl687.make_config("sarsa", env_id="CartPole-v1", alpha=a, episodes=e), run)
        for run, (a, e) in enumerate([(0.01, 40), (0.01, 2), (0.01, 2), (0.01, 2), (0.01, 2)])
    ]
    w = bench.Workload("unequal", lanes, 1, 1)
    _, steps, lengths = bench.time_engine(w)
    assert sum(int(ep.sum()) for ep in lengths) == steps
    assert max(int(ep.sum()) for ep in lengths) > 5 * min(int(ep.sum()) for ep in lengths)
    _, floor_steps = bench.replay(w, lengths)
    assert floor_steps == steps
