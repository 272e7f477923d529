"""A run that begins before its engine is compiled: reference loops meanwhile, the same numbers."""

import pytest
from checks import assert_same_run

from rl687.learning.algorithms import make_config
from rl687.running import tiers, warmup
from rl687.running.compute import compute
from rl687.running.keys import run_key

SETTINGS = [
    ("sarsa", "CartPole-v1", {"order": 1, "n": 4}),
    ("actor-critic", "Acrobot-v1", {"order": 1}),
    ("sarsa-lambda", "rl687/GridWorld687-v0", {"lam": 0.8}),
    ("sarsa", "rl687/GridWorld687-v0", {"alpha": 1e6}),  # diverges: a run cut short
]


class Compiling:
    """A stand-in for `rl687.running.warmup.BackgroundCompile`, done after ``checks`` checks."""

    started: list = []

    def __init__(self, configs, checks):
        self.checks, self.waited = checks, False
        Compiling.started.append(self)

    def running(self):
        self.checks -= 1
        return self.checks >= 0

    def wait(self):
        self.waited = True


def _cold(monkeypatch, checks):
    monkeypatch.setattr(warmup, "is_ready", lambda config: False)
    monkeypatch.setattr(warmup, "BackgroundCompile", lambda configs: Compiling(configs, checks))
    Compiling.started = []


@pytest.mark.parametrize("algo, env_id, params", SETTINGS)
@pytest.mark.parametrize("checks", [100, 3])  # all lanes in reference loops; a switch mid-chunk
def test_lanes_run_while_the_engine_compiles_give_the_engines_numbers(
    monkeypatch, algo, env_id, params, checks
):
    configs = [
        make_config(algo, env_id=env_id, episodes=6, runs=3, seed=s, **params) for s in (0, 1)
    ]
    engine_stats, stats = {}, {}
    want = compute(configs, workers=1, cache=False, stats=engine_stats)
    _cold(monkeypatch, checks)
    ran = []
    reference_lane = tiers.reference_lane
    monkeypatch.setattr(
        tiers, "reference_lane", lambda lane: ran.append(lane) or reference_lane(lane)
    )
    got = compute(configs, workers=1, cache=False, stats=stats)
    assert len(Compiling.started) == 1
    assert len(ran) == (6 if checks == 100 else 2)  # the others on the engine
    for runs_got, runs_want in zip(got, want, strict=True):
        for a, b in zip(runs_got, runs_want, strict=True):
            assert_same_run(a, b)
    assert stats["steps"] == engine_stats["steps"] > 0
    assert stats["lanes"] == engine_stats["lanes"] == 6
    if "alpha" in params:
        assert all(ep.diverged.any() for runs in got for ep in runs)


def test_a_lane_too_long_for_a_reference_loop_waits_for_the_engine(monkeypatch):
    config = make_config("actor-critic", env_id="Acrobot-v1", order=1, episodes=3, runs=2)
    _cold(monkeypatch, 100)
    monkeypatch.setattr(tiers, "REFERENCE_SECONDS", 0.0)
    ran = []
    monkeypatch.setattr(tiers, "reference_lane", lambda lane: ran.append(lane))
    got = compute([config], workers=1, cache=False)
    assert ran == [] and len(got[0]) == 2
    assert not Compiling.started  # nothing short to run meanwhile: compiled here, as before


def test_the_bound_on_a_reference_run_counts_every_episode_at_the_time_limit():
    config = make_config("sarsa", env_id="CartPole-v1", episodes=10)
    seconds = tiers.reference_seconds(config, n_features=16, n_actions=2)
    assert seconds == pytest.approx(
        10 * 500 * (tiers.PER_STEP_US + 48 * tiers.PER_WEIGHT_US) * 1e-6
    )


def test_a_ready_engine_is_marked_on_disk(tmp_path, monkeypatch):
    monkeypatch.setattr(warmup.jit, "CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(warmup, "_ready", set())
    config = make_config("sarsa", env_id="rl687/GridWorld687-v0", episodes=1)
    assert not warmup.is_ready(config)
    warmup.ensure_compiled([config])
    assert warmup.is_ready(config)
    monkeypatch.setattr(warmup, "_ready", set())  # another process: only the mark is left
    assert warmup.is_ready(config)
    assert warmup.is_ready(config.replace(order=config.order + 1))  # the same compiled code
    assert not warmup.is_ready(make_config("actor-critic", env_id=config.env_id))


def test_runs_finished_in_reference_loops_are_kept_when_interrupted(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    grid = make_config("sarsa", env_id="rl687/GridWorld687-v0", episodes=3, runs=2)
    pole = make_config("sarsa", env_id="CartPole-v1", episodes=3, runs=2)
    _cold(monkeypatch, 100)
    reference_lane, envs = tiers.reference_lane, []

    def interrupted_at_the_second_setting(lane):
        envs.append(lane[0].env_id)
        if len(set(envs)) == 2:
            raise KeyboardInterrupt
        return reference_lane(lane)

    monkeypatch.setattr(tiers, "reference_lane", interrupted_at_the_second_setting)
    with pytest.raises(KeyboardInterrupt):
        compute([grid, pole], workers=1)
    first = grid if envs[0] == grid.env_id else pole
    second = pole if first is grid else grid
    kept = {p.stem for p in tmp_path.glob("*.npz")}
    assert kept == {run_key(first, r) for r in range(2)}
    assert not kept & {run_key(second, r) for r in range(2)}
