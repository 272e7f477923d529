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


def _lanes(config, index=0):
    return [(config, r, index) for r in range(config.runs)]


def test_a_sweep_of_a_minute_is_cut_fine_enough_that_an_interrupt_loses_little():
    from rl687.running.compute import MIN_CHUNK_LANES, lane_cost, plan_chunks

    # 480 runs of Acrobot, about a minute on two workers: each chunk about 5% of that, at
    # most 1/16 (halving 30 lanes would leave fewer than MIN_CHUNK_LANES in a half)
    sweep = rl687.make_config("sarsa", env_id="Acrobot-v1", episodes=100, runs=480)
    chunks = plan_chunks([_lanes(sweep)], [sweep], workers=2)
    share = lane_cost((sweep, 0)) * sweep.runs / 2
    assert sorted(r for ch in chunks for _, r, _ in ch) == list(range(480))
    assert all(len(ch) * lane_cost((sweep, 0)) <= share / 16 for ch in chunks)
    assert min(len(ch) for ch in chunks) >= MIN_CHUNK_LANES  # batches that keep the engine fast


def test_no_chunk_of_a_sweep_of_hours_takes_more_than_about_30_seconds():
    from rl687.running.compute import CHUNK_SECONDS, FAST_CHUNK_LANES, lane_cost, plan_chunks

    sweep = rl687.make_config("sarsa", env_id="CartPole-v1", episodes=500, runs=20_000)
    chunks = plan_chunks([_lanes(sweep)], [sweep], workers=2)
    each = lane_cost((sweep, 0))
    assert each * sweep.runs / 2 > 3600  # hours of work
    assert all(len(ch) * each <= CHUNK_SECONDS for ch in chunks)
    assert min(len(ch) for ch in chunks) >= FAST_CHUNK_LANES


def test_an_interrupted_sweep_keeps_its_finished_chunks_and_computes_only_the_rest(
    tmp_path, monkeypatch
):
    import rl687.running.compute as computing

    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(computing.warmup, "is_ready", lambda config: True)  # the engine's path
    configs = [
        rl687.make_config(
            "sarsa", env_id=rl687.GRIDWORLD_ID, alpha=a, n=2, gamma=0.9, episodes=3, runs=40
        )
        for a in (0.05, 0.1)
    ]
    whole = computing.compute(configs, workers=1, cache=False)
    run_chunk, sizes = computing._run_chunk, []

    def stop_at_the_fourth(lanes):
        if len(sizes) == 3:
            raise KeyboardInterrupt
        sizes.append(len(lanes))
        return run_chunk(lanes)

    monkeypatch.setattr(computing, "_run_chunk", stop_at_the_fourth)
    stats: dict = {}
    with pytest.raises(KeyboardInterrupt):
        computing.compute(configs, workers=1, stats=stats)
    assert stats["saved"] == sum(sizes) and len(sizes) == 3 and sum(sizes) < 80
    monkeypatch.setattr(computing, "_run_chunk", run_chunk)
    again: dict = {}
    out = computing.compute(configs, workers=1, stats=again)
    assert (again["cached"], again["saved"]) == (sum(sizes), 80 - sum(sizes))
    for runs, expected in zip(out, whole, strict=True):
        for ep, ex in zip(runs, expected, strict=True):
            assert ep.returns.tobytes() == ex.returns.tobytes()
            assert ep.lengths.tobytes() == ex.lengths.tobytes()


def test_the_cheapest_runs_go_first_so_an_interrupt_keeps_the_most_runs():
    from rl687.running.compute import lane_cost, plan_chunks
    from rl687.running.experiment import settings

    # the issue's sweep: half its runs (order 2) cost twice the others' and were run first,
    # so that at 60% of its time fewer than half its runs were done
    configs = settings(
        "sarsa", "Acrobot-v1", alpha=[0.0005, 0.001, 0.002], order=[1, 2], n=[1, 2, 4, 8],
        epsilon=0.1, gamma=1.0, episodes=800, runs=20, seed=1,
    )  # fmt: skip
    groups: dict = {}
    for i, c in enumerate(configs):
        groups.setdefault(c.order, []).extend(_lanes(c, i))
    chunks = plan_chunks(list(groups.values()), configs, workers=2)
    per_lane = [sum(lane_cost((c, 0)) for c, _, _ in ch) / len(ch) for ch in chunks]
    assert per_lane == sorted(per_lane) and per_lane[0] < per_lane[-1]
    # so the runs done grow at least as fast as the work: half the work, half the runs or more
    cost = [p * len(ch) for p, ch in zip(per_lane, chunks, strict=True)]
    done, spent = 0, 0.0
    for ch, c in zip(chunks, cost, strict=True):
        spent += c
        done += len(ch)
        assert done / 480 >= spent / sum(cost) - 1e-9
