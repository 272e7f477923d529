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
