"""Progress: a bar on a terminal, plain lines otherwise, nothing from the library by default."""

from __future__ import annotations

import io

import rl687
from rl687.running.compute import compute
from rl687.running.progress import Progress

SETTING = dict(env_id="CartPole-v1", alpha=0.01, order=1, n=2, episodes=5, runs=3)


def test_plain_lines_say_runs_done_and_then_what_came_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    # two environments: two batches, so that a line comes after the first
    configs = [
        rl687.make_config("sarsa", **SETTING),
        rl687.make_config("sarsa", **{**SETTING, "env_id": "Acrobot-v1"}),
    ]
    first = io.StringIO()
    compute(configs, workers=1, progress=Progress(first, bar=False, every=0))
    assert "3 of 6 runs done" in first.getvalue() and "steps/s" in first.getvalue()
    assert "left" in first.getvalue()
    again = io.StringIO()
    compute(configs, workers=1, progress=Progress(again, bar=False, every=0))
    expected = "rl687: taken from the cache: 6 of 6 runs (2 of 2 settings complete)\n"
    assert again.getvalue() == expected


def test_a_bar_shows_runs_and_steps_per_second(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    out = io.StringIO()
    compute([rl687.make_config("sarsa", **SETTING)], workers=1, progress=Progress(out, bar=True))
    text = out.getvalue()
    assert "3/3" in text and "run" in text and "steps/s" in text and "\r" in text


def test_the_library_prints_no_progress(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    rl687.run("sarsa", workers=2, **SETTING)
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_work_of_more_than_a_minute_is_announced_with_its_estimate_before_it_starts(
    tmp_path, monkeypatch
):
    import rl687.running.compute as computing
    from rl687.running.progress import ANNOUNCE_OVER

    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    config = rl687.make_config("sarsa", **SETTING)
    assert computing.expected_seconds([[(config, 0, 0)]], [config], 1) < ANNOUNCE_OVER
    quiet = io.StringIO()
    compute([config], workers=1, progress=Progress(quiet, bar=False), cache=False)
    assert "up to about" not in quiet.getvalue()  # a few seconds: nothing to announce
    # the same per-step costs, ten thousand times dearer: over a minute, announced first
    monkeypatch.setattr(computing.tiers, "ENGINE_STEP_US", 15000.0)
    runs, said = computing._run_chunk, []

    def noted(lanes):
        said.append(out.getvalue())
        return runs(lanes)

    monkeypatch.setattr(computing, "_run_chunk", noted)
    monkeypatch.setattr(computing.warmup, "is_ready", lambda config: True)
    out = io.StringIO()
    compute([config], workers=1, progress=Progress(out, bar=False), cache=False)
    expected = computing.expected_seconds([[(config, r, 0) for r in range(3)]], [config], 1)
    assert expected > ANNOUNCE_OVER
    line = f"3 runs to compute: up to about {expected / 60:.0f} min on 1 worker"
    assert line in said[0] and "Ctrl-C keeps the finished runs\n" in said[0]
