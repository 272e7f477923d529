"""rl687.report.cost: workload (d)'s batch groups from the chunk log, and their bound."""

from __future__ import annotations

import json

import pytest

from rl687.report.cost import chunk_groups, report_bound


def test_the_chunk_log_sums_each_batch_groups_steps_most_first(tmp_path):
    log = tmp_path / "chunks.jsonl"
    assert chunk_groups(log) == []  # no chunk ran: no log, no group
    sarsa = dict(algo="sarsa", env_id="CartPole-v1", features="fourier", order=2)
    grid = dict(algo="sarsa", env_id="rl687/GridWorld687-v0", features="one-hot", order=1)
    chunks = [
        dict(sarsa, lanes=4, steps=100, seconds=0.1),
        dict(grid, lanes=2, steps=700, seconds=0.2),
        dict(sarsa, lanes=1, steps=900, seconds=0.3),
    ]
    log.write_text("".join(json.dumps(c) + "\n" for c in chunks))
    assert chunk_groups(log) == [dict(sarsa, steps=1000), dict(grid, steps=700)]


def test_the_report_bound_is_each_groups_steps_times_its_floor_and_learning():
    groups = [
        dict(algo="sarsa", env_id="CartPole-v1", features="fourier", order=1, steps=10_000),
        dict(algo="sarsa-lambda", env_id="CartPole-v1", features="fourier", order=1, steps=5_000),
    ]
    tiny = dict(algo="sarsa", env_id="CartPole-v1", features="fourier", order=2, steps=10)
    bound = report_bound([*groups, tiny], cores=2, lanes=2, episodes=3)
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
    bound = report_bound([group], cores=2, rates=rates)
    assert bound["cpu_seconds"] == 4_000 * 0.75 / 1e6  # the rates given, not a new timing
    other = dict(group, order=2, steps=1_000)
    bound = report_bound([group, other], cores=2, lanes=2, episodes=3, rates=rates)
    assert set(rates) == {
        ("sarsa", "CartPole-v1", "fourier", 1),
        ("sarsa", "CartPole-v1", "fourier", 2),
    }
    floor, learning = rates["sarsa", "CartPole-v1", "fourier", 2]
    assert bound["cpu_seconds"] == pytest.approx((3_000 + 1_000 * (floor + learning)) / 1e6)


def test_the_book_step_is_not_timed_where_the_report_was_not_executed(tmp_path, monkeypatch):
    import nbformat

    from rl687.report.cost import book_seconds

    (tmp_path / "notebooks").mkdir()
    cell = nbformat.v4.new_code_cell("x = 1", metadata={"tags": ["parameters"]})
    nbformat.write(nbformat.v4.new_notebook(cells=[cell]), tmp_path / "notebooks" / "page.ipynb")
    (tmp_path / "report.yml").write_text(
        "executions:\n  - name: page\n    notebook: notebooks/page.ipynb\n", encoding="utf-8"
    )
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("RL687_GENERATED_DIR", raising=False)
    assert book_seconds() is None  # book/_generated/page.ipynb is missing
