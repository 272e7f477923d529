"""rl687.bench.timing: µs per step from each run's seconds and steps, the least of repeats."""

from __future__ import annotations

import os

import numpy as np
import pytest

import rl687
from rl687.bench import timing
from rl687.bench.workloads import Workload

LANES = [(rl687.make_config("sarsa", env_id="CartPole-v1", order=1, episodes=2), r) for r in (0, 1)]


def test_the_floor_and_learning_are_their_runs_seconds_over_their_steps(monkeypatch):
    w = Workload("w", LANES, 1, 1)
    monkeypatch.setattr(timing.bound, "replay", lambda w, lengths: (0.5, 250_000))
    monkeypatch.setattr(timing.bound, "learning", lambda w, steps: (0.25, 2 * steps))
    assert timing.time_floor(w, []) == pytest.approx(2.0)
    assert timing.time_learning(w, 1_000) == pytest.approx(125.0)


def _timed(monkeypatch, engine, floor, learning):
    """Make the three timers return these timings, in turn."""
    engine, floor, learning = iter(engine), iter(floor), iter(learning)
    monkeypatch.setattr(timing, "time_engine", lambda w: (next(engine), 100, []))
    monkeypatch.setattr(timing, "time_floor", lambda w, lengths: next(floor))
    monkeypatch.setattr(timing, "time_learning", lambda w, steps: next(learning))


def test_least_timings_keeps_the_least_of_each_cost_apart(monkeypatch):
    w = Workload("w", LANES, 1, 1)
    _timed(monkeypatch, [5.0, 3.0, 4.0], [2.0, 2.5, 1.0], [0.7, 0.9, 0.8])
    assert timing.least_timings(w, 3) == (3.0, 1.0, 0.7, 100)
    _timed(monkeypatch, [1.0, 2.0], [0.5, 0.25], [])  # no learning kernel: never timed
    assert timing.least_timings(w, 2, learns=False) == (1.0, 0.25, 0.0, 100)


def test_the_engine_and_reference_time_the_steps_they_take():
    w = Workload("w", LANES, 1, 2)
    us, steps, lengths = timing.time_engine(w)
    assert us > 0 and steps == sum(int(ep.sum()) for ep in lengths) > 0
    assert [len(ep) for ep in lengths] == [2, 2]
    assert np.isfinite(us) and timing.time_reference(w) > 0


def test_default_cores_is_what_this_process_may_run_on():
    assert 1 <= timing.default_cores() <= (os.cpu_count() or 1)
