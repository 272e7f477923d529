"""The Python API (rl687.running.experiment): tidy results, the cache, and clear refusals."""

import numpy as np
import pandas as pd
import pytest
from checks import assert_cache_entries_sound, valid_but_costly
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import rl687
from rl687.cli.flags import REQUIRED, config_flags
from rl687.running.cache import cache_dir
from rl687.running.keys import run_key

BAD = [
    (dict(algo="q-learning"), "algo must be one of"),
    (dict(env_id="NoSuchEnv-v0"), "env_id must be a registered"),
    (dict(env_id="Pendulum-v1"), "env_id must be an environment with Discrete actions"),
    (dict(alpha=0), "alpha must be a finite number > 0"),
    (dict(alpha=-0.1), "alpha must be"),
    (dict(n=0), "n must be an integer >= 1"),
    (dict(epsilon=1.5), "epsilon must be a number in [0, 1]"),
    (dict(epsilon=-0.1), "epsilon must be"),
    (dict(gamma=1.01), "gamma must be"),
    (dict(order=20), "order must be at most"),
    (dict(env_id="Acrobot-v1", order=5), "order must be at most 4 for a 6-dimensional state"),
    (dict(episodes=0), "episodes must be an integer >= 1"),
    (dict(runs=1.5), "runs must be an integer"),
    (dict(features="tiles"), "features must be one of"),
    (dict(ties="middle"), "ties must be one of ('first', 'random'); got 'middle'"),
    (dict(ties=1), "ties must be one of ('first', 'random'); got 1"),
    (dict(observation="state"), "observation must be one of ('observation',) for CartPole-v1"),
    (
        dict(env_id="Acrobot-v1", observation="angles"),
        "observation must be one of ('observation', 'state') for Acrobot-v1; got 'angles'",
    ),
    (
        dict(env_id="Acrobot-v1", observation="state", order=11),
        "order must be at most 10 for a 4-dimensional state",
    ),
    (dict(env_id="Acrobot-v1", features="onehot"), "features must be 'fourier'"),
    (dict(bounds=[(0, 1)]), "bounds must be 4 finite (low, high) pairs"),
    (dict(lambda_=0.9), "unknown parameter(s) for sarsa: lambda_"),
]


@pytest.mark.parametrize("change,message", BAD)
def test_bad_parameters_are_refused_with_the_parameter_named(change, message):
    params = dict(algo="sarsa", env_id="CartPole-v1") | change
    algo = params.pop("algo")
    with pytest.raises(rl687.ConfigError) as err:
        rl687.run(algo, cache=False, **params)
    assert message in str(err.value)


def test_actor_critic_parameters_are_checked():
    for bad, name in [
        (dict(alpha_w=0.0), "alpha_w"),
        (dict(alpha_theta=-1.0), "alpha_theta"),
        (dict(sigma=0.0), "sigma"),
    ]:
        with pytest.raises(rl687.ConfigError, match=name):
            rl687.make_config("actor-critic", **bad)
    with pytest.raises(rl687.ConfigError, match="unknown parameter.*alpha"):
        rl687.make_config("actor-critic", alpha=0.1)


def test_run_returns_one_tidy_row_per_episode(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    df = rl687.run("sarsa", "CartPole-v1", alpha=0.01, order=1, n=2, episodes=7, runs=3)
    assert len(df) == 21
    for col in [
        "algo",
        "env_id",
        "alpha",
        "n",
        "order",
        "gamma",
        "epsilon",
        "epsilon_decay",
        "decay_every",
        "seed",
        "run",
        "episode",
        "return",
        "length",
        "diverged",
    ]:
        assert col in df.columns
    assert (df.algo == "sarsa").all() and (df.alpha == 0.01).all()
    assert sorted(df.run.unique()) == [0, 1, 2] and df.episode.max() == 6
    # CartPole pays +1 per step: the return is the length
    np.testing.assert_array_equal(df["return"].to_numpy(), df["length"].to_numpy())
    # cached: the second call reads the file and gives the same frame
    config = rl687.make_config(
        "sarsa", env_id="CartPole-v1", alpha=0.01, order=1, n=2, episodes=7, runs=3
    )
    assert all((cache_dir() / f"{run_key(config, r)}.npz").exists() for r in range(3))
    pd.testing.assert_frame_equal(
        df, rl687.run("sarsa", "CartPole-v1", alpha=0.01, order=1, n=2, episodes=7, runs=3)
    )


def test_sweep_is_the_product_of_its_lists(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    df = rl687.sweep(
        "actor-critic",
        rl687.GRIDWORLD_ID,
        alpha_w=[0.01, 0.1],
        alpha_theta=[0.01, 0.1],
        gamma=0.9,
        episodes=4,
        runs=2,
    )
    assert len(df) == 2 * 2 * 4 * 2
    assert set(zip(df.alpha_w, df.alpha_theta, strict=True)) == {
        (0.01, 0.01),
        (0.01, 0.1),
        (0.1, 0.01),
        (0.1, 0.1),
    }
    # every lane of the sweep equals the same setting run on its own
    alone = rl687.run(
        "actor-critic",
        rl687.GRIDWORLD_ID,
        alpha_w=0.1,
        alpha_theta=0.01,
        gamma=0.9,
        episodes=4,
        runs=2,
        cache=False,
    )
    part = df[(df.alpha_w == 0.1) & (df.alpha_theta == 0.01)].reset_index(drop=True)
    pd.testing.assert_frame_equal(part, alone)


VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6),
    st.lists(st.integers(-3, 3), max_size=3),
    st.lists(st.tuples(st.floats(), st.text(max_size=2)), max_size=5),
)

NAMES = [f.name for f in config_flags() if f.name not in REQUIRED] + ["workers", "unknown"]


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(name=st.sampled_from(NAMES), value=VALUES)
def test_the_python_api_gives_a_config_error_or_a_result(cache_path, name, value):
    assume(not valid_but_costly(name, value) or isinstance(value, bool))
    params = {"episodes": 2, "runs": 1, "workers": 1, name: value}
    try:
        df = rl687.run("sarsa", "CartPole-v1", **params)
    except rl687.ConfigError as err:
        assert str(err)
    else:
        assert len(df) >= 1
    assert_cache_entries_sound(cache_path)


def test_an_integer_past_int64_is_a_config_error_not_a_compiled_codes_traceback():
    with pytest.raises(rl687.ConfigError, match="decay_every must be an integer >= 1 and <= "):
        rl687.run("sarsa", "CartPole-v1", episodes=3, runs=1, decay_every=10**20, cache=False)
    with pytest.raises(rl687.ConfigError, match="decay_every must be an integer >= 1 and <= "):
        rl687.sweep("sarsa", "CartPole-v1", episodes=3, runs=1, decay_every=[2, 10**20])


def test_minus_zero_runs_the_setting_of_zero(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    df = rl687.run("sarsa", "CartPole-v1", episodes=2, runs=1, gamma=-0.0, workers=1)
    assert str(df["gamma"].iloc[0]) == "0.0"
    again = rl687.run("sarsa", "CartPole-v1", episodes=2, runs=1, gamma=0.0, workers=1)
    assert len(list(tmp_path.rglob("*.npz"))) == 1
    pd.testing.assert_frame_equal(df, again)


@pytest.mark.parametrize("api", [rl687.run, rl687.sweep, rl687.learned])
@pytest.mark.parametrize("cache", ["no", 0, 1, None, "false"])
def test_cache_must_be_a_boolean(api, cache):
    with pytest.raises(rl687.ConfigError, match=f"cache must be True or False; got {cache!r}"):
        api("sarsa", "CartPole-v1", episodes=2, runs=1, cache=cache)


@pytest.mark.parametrize("api", [rl687.run, rl687.sweep, rl687.learned])
@pytest.mark.parametrize("client", [3, object(), b"tcp://x"])
def test_client_must_be_a_dask_client_or_an_address(api, client):
    with pytest.raises(rl687.ConfigError, match="client must be a distributed.Client or"):
        api("sarsa", "CartPole-v1", episodes=2, runs=1, client=client)


def test_a_client_address_with_no_scheduler_is_one_config_error():
    with pytest.raises(rl687.ConfigError) as err:
        rl687.run("sarsa", "CartPole-v1", episodes=2, runs=1, client="tcp://x", cache=False)
    assert str(err.value).startswith("client must be a distributed.Client or the address")
    assert "'tcp://x'" in str(err.value) and "\n" not in str(err.value)
