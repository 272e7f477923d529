"""The floor of ``rl687 bench`` replays the engine's steps, and drops the lanes done."""

from __future__ import annotations

import json

import pytest

import rl687
from rl687.bench import workloads as bench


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


def test_each_chunk_run_leaves_a_line_in_the_chunk_log(tmp_path, monkeypatch):
    from rl687.running.compute import CHUNK_LOG_ENV, compute

    log = tmp_path / "chunks.jsonl"
    monkeypatch.setenv(CHUNK_LOG_ENV, str(log))
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    configs = [
        rl687.make_config("sarsa", env_id="CartPole-v1", episodes=3, runs=2),
        rl687.make_config("actor-critic", env_id="CartPole-v1", episodes=3, runs=3),
    ]
    stats: dict = {}
    compute(configs, workers=2, stats=stats)
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    assert {line["algo"] for line in lines} == {"sarsa", "actor-critic"}
    assert sum(line["lanes"] for line in lines) == stats["lanes"] == 5
    assert sum(line["steps"] for line in lines) == stats["steps"] > 0


def test_the_report_bound_is_each_groups_steps_times_its_floor_and_learning():
    groups = [
        dict(algo="sarsa", env_id="CartPole-v1", features="fourier", order=1, steps=10_000),
        dict(algo="sarsa-lambda", env_id="CartPole-v1", features="fourier", order=1, steps=5_000),
    ]
    tiny = dict(algo="sarsa", env_id="CartPole-v1", features="fourier", order=2, steps=10)
    bound = bench.report_bound([*groups, tiny], cores=2, lanes=2, episodes=3)
    assert bound["steps_left_out"] == 10  # too few steps to time: left out, a bound still
    sarsa, lam = bound["groups"]
    assert sarsa["floor_us"] > 0 and sarsa["learning_us"] > 0
    assert lam["learning_us"] == 0.0  # no learning kernel: its floor alone, still a bound
    want = sum(g["steps"] * (g["floor_us"] + g["learning_us"]) / 1e6 for g in bound["groups"])
    assert bound["cpu_seconds"] == pytest.approx(want)
    assert bound["seconds"] == pytest.approx(want / 2)


def test_the_report_bound_times_a_group_once_across_calls():
    group = dict(algo="sarsa", env_id="CartPole-v1", features="fourier", order=1, steps=4_000)
    rates = {("sarsa", "CartPole-v1", "fourier", 1): (0.25, 0.5)}  # as if timed before
    bound = bench.report_bound([group], cores=2, rates=rates)
    assert bound["cpu_seconds"] == 4_000 * 0.75 / 1e6  # the rates given, not a new timing
    other = dict(group, order=2, steps=1_000)
    bound = bench.report_bound([group, other], cores=2, lanes=2, episodes=3, rates=rates)
    assert set(rates) == {
        ("sarsa", "CartPole-v1", "fourier", 1),
        ("sarsa", "CartPole-v1", "fourier", 2),
    }
    floor, learning = rates["sarsa", "CartPole-v1", "fourier", 2]
    assert bound["cpu_seconds"] == pytest.approx((3_000 + 1_000 * (floor + learning)) / 1e6)


def test_the_quick_workloads_are_the_full_ones_cut_to_at_most_20_episodes():
    full, quick = bench.workloads(), bench.workloads(quick=True)
    assert [w.name for w in quick] == [w.name for w in full]
    for f, q in zip(full, quick, strict=True):
        assert len(q.lanes) == len(f.lanes)
        for (fc, fr), (qc, qr) in zip(f.lanes, q.lanes, strict=True):
            assert qr == fr and qc.episodes == min(fc.episodes, 20)
            assert qc.replace(episodes=fc.episodes) == fc
        assert q.reference_episodes == min(f.reference_episodes, 20)
