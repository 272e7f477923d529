"""rl687.running.compute: the work cut into chunks by cost, and the chunks that finished kept."""

import pytest

import rl687
from rl687.running.cache import cache_dir
from rl687.running.compute import split_batches
from rl687.running.keys import run_key


def test_work_is_shared_out_by_cost():
    cheap, dear = list(range(10)), list(range(100, 104))
    cost = {**dict.fromkeys(cheap, 1), **dict.fromkeys(dear, 10)}
    chunks = split_batches([cheap, dear], workers=2, cost=lambda ch: sum(cost[x] for x in ch))
    assert sorted(x for ch in chunks for x in ch) == sorted(cheap + dear)
    for ch in chunks:  # no chunk mixes groups
        assert set(ch) <= set(cheap) or set(ch) <= set(dear)
    # the dear group (40 of 50) is more than one worker's share, so it is split
    assert sum(1 for ch in chunks if set(ch) <= set(dear)) >= 2
    assert split_batches([cheap, dear], workers=1) == [cheap, dear]


def test_results_finished_before_a_failure_are_kept(tmp_path, monkeypatch):
    import rl687.running.compute as computing

    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    grid = rl687.make_config(
        "sarsa", env_id=rl687.GRIDWORLD_ID, alpha=0.1, n=2, gamma=0.9, episodes=3, runs=2
    )
    pole = rl687.make_config("sarsa", env_id="CartPole-v1", alpha=0.001, episodes=3, runs=2)
    run_chunk, calls = computing._run_chunk, []

    def fail_second(lanes):
        calls.append(lanes[0][0].env_id)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return run_chunk(lanes)

    monkeypatch.setattr(computing, "_run_chunk", fail_second)
    monkeypatch.setattr(computing.warmup, "is_ready", lambda config: True)  # the engine's path
    with pytest.raises(KeyboardInterrupt):
        computing.compute([grid, pole], workers=1)
    first = grid if calls[0] == grid.env_id else pole
    second = pole if first is grid else grid
    # each run is an entry of its own: the chunk that finished is kept, the one that failed not
    assert all((cache_dir() / f"{run_key(first, r)}.npz").exists() for r in range(2))
    assert not any((cache_dir() / f"{run_key(second, r)}.npz").exists() for r in range(2))
