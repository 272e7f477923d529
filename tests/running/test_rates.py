"""rl687.running.rates: the estimate at the start, from what earlier computations saw."""

from __future__ import annotations

import io
import json

import pytest

import rl687
from rl687.running import cache as store
from rl687.running import rates, tiers
from rl687.running.compute import compute
from rl687.running.keys import dims
from rl687.running.progress import Progress

SETTING = dict(env_id="CartPole-v1", episodes=4, runs=2, seed=3)


def test_a_lane_is_priced_from_its_settings_runs_then_its_group_then_the_bound() -> None:
    config = rl687.make_config("sarsa", **SETTING)
    step = tiers.engine_step_seconds(config, *dims(config))
    lanes = [(config, 0, 0), (config, 1, 0)]
    # nothing seen: each episode at the time limit (500 steps), and said to be at most
    seconds, at_most = rates.estimate(lanes, {}, {}, workers=1)
    assert at_most and seconds == pytest.approx(2 * 4 * 500 * step)
    # the group's steps per episode seen before, and the machine twice the model's price
    measured = {
        "groups": {rates.group_of(config): {"episodes": 10, "steps": 250}},
        "speed": {"seconds": 2.0, "priced": 1.0},
    }
    seconds, at_most = rates.estimate(lanes, {}, measured, workers=2)
    assert not at_most and seconds == pytest.approx(2 * 4 * 25 * step * 2.0 / 2)
    # runs of the very setting in the cache come first: their mean steps per run
    seconds, at_most = rates.estimate(lanes, {0: (3, 300)}, measured, workers=1)
    assert not at_most and seconds == pytest.approx(2 * 100 * step * 2.0)


def test_a_computation_records_its_rates_and_the_next_is_estimated_from_them(
    tmp_path, monkeypatch
) -> None:
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    import rl687.running.progress as progress

    monkeypatch.setattr(progress, "ANNOUNCE_OVER", -1.0)  # every estimate is said
    config = rl687.make_config("sarsa", **SETTING)
    first = io.StringIO()
    (runs,) = compute([config], workers=1, progress=Progress(first, bar=False))
    assert "up to about" in first.getvalue()  # nothing seen yet: the bound
    recorded = json.loads((tmp_path / rates.RATES_FILE).read_text())
    steps = sum(int(r.lengths.sum()) for r in runs)
    assert recorded["groups"][rates.group_of(config)] == {"episodes": 8, "steps": steps}
    # two more runs of the same setting: the two read are the runs seen
    again = io.StringIO()
    compute([config.replace(runs=4)], workers=1, progress=Progress(again, bar=False))
    said = again.getvalue()
    assert "2 runs to compute: about " in said, said
    assert "from the episode lengths and the engine's speed seen before" in said
    # clearing the cache clears what was measured on it
    store.clear(tmp_path)
    assert not (tmp_path / rates.RATES_FILE).exists()


def test_rates_that_cannot_be_read_assume_nothing(tmp_path) -> None:
    (tmp_path / rates.RATES_FILE).write_text("not json", encoding="utf-8")
    assert rates.load(tmp_path) == {"groups": {}, "speed": {}}
    rates.record(tmp_path, {"g": (2, 30)}, None)
    assert rates.load(tmp_path)["groups"] == {"g": {"episodes": 2, "steps": 30}}
