"""The workloads of ``rl687 bench``, the chunk log workload (d) reads, and the benchmark's place:
it imports nothing of the report or the command line above it."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

import rl687
from rl687.bench.workloads import many_lanes_workload, mountain_car_workload, workloads

BENCH = Path(rl687.__file__).parent / "bench"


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


def test_the_quick_workloads_are_the_full_ones_cut_to_at_most_20_episodes():
    full, quick = workloads(), workloads(quick=True)
    assert [w.name for w in quick] == [w.name for w in full]
    for f, q in zip(full, quick, strict=True):
        assert len(q.lanes) == len(f.lanes)
        for (fc, fr), (qc, qr) in zip(f.lanes, q.lanes, strict=True):
            assert qr == fr and qc.episodes == min(fc.episodes, 20)
            assert qc.replace(episodes=fc.episodes) == fc
        assert q.reference_episodes == min(f.reference_episodes, 20)


@pytest.mark.parametrize("quick", [False, True])
def test_workload_f_is_a_on_mountain_car_with_as_many_features(quick):
    from rl687.learning.engine.lanes import make_env_and_features

    (a, *_), f = workloads(quick), mountain_car_workload(quick)
    assert [run for _, run in f.lanes] == [run for _, run in a.lanes]
    for (fc, _), (ac, _) in zip(f.lanes, a.lanes, strict=True):
        assert (fc.env_id, fc.order) == ("MountainCar-v0", 8)
        assert fc.replace(env_id=ac.env_id, order=ac.order) == ac
    features = [make_env_and_features(w.lanes[:1])[1].n_features for w in (a, f)]
    assert features == [81, 81]


def test_workload_e_is_the_actor_critic_of_b_on_many_lanes():
    (_, b, _), e = workloads(), many_lanes_workload(lanes=50, episodes=2)
    assert [run for _, run in e.lanes] == list(range(50))
    config = e.lanes[0][0]
    assert all(c == config for c, _ in e.lanes)
    assert (config.algo, config.env_id, config.order, config.episodes) == (
        b.lanes[0][0].algo,
        b.lanes[0][0].env_id,
        b.lanes[0][0].order,
        2,
    )


def _imported(path: Path) -> set[str]:
    """Every module ``path`` imports, at its top or inside a function."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_the_benchmark_imports_nothing_of_the_report_or_the_command_line():
    modules = sorted(BENCH.glob("*.py"))
    assert {m.stem for m in modules} >= {"workloads", "timing", "bound", "scaling", "table"}
    upward = {
        m.name: sorted(n for n in _imported(m) if n.startswith(("rl687.report", "rl687.cli")))
        for m in modules
    }
    assert not any(upward.values()), upward
