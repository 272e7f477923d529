"""The Python API and the command line: tidy results, cache, and clear refusals."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import rl687
from rl687.cli.commands import main
from rl687.running.cache import cache_dir
from rl687.running.keys import config_key, run_key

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


def test_the_cache_key_covers_every_field():
    a = rl687.make_config("sarsa", alpha=0.01)
    assert config_key(a) != config_key(a.replace(alpha=0.02))
    assert config_key(a) != config_key(a.replace(seed=1))
    assert config_key(a) == config_key(rl687.make_config("sarsa", alpha=0.01))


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


def test_cli_run_writes_the_dataframe_columns(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "r.csv"
    code = main(
        [
            "run",
            "--algo",
            "sarsa",
            "--env",
            "CartPole-v1",
            "--alpha",
            "0.001",
            "--order",
            "2",
            "--n",
            "8",
            "--epsilon",
            "0.9",
            "--epsilon-decay",
            "0.1",
            "--decay-every",
            "50",
            "--gamma",
            "1",
            "--episodes",
            "5",
            "--runs",
            "2",
            "--seed",
            "0",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    df = pd.read_csv(out)
    assert len(df) == 10 and {"return", "length", "diverged", "alpha", "n"} <= set(df.columns)
    assert "steps" in capsys.readouterr().out


def test_cli_sweep_takes_comma_separated_lists(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    out = tmp_path / "s.csv"
    code = main(
        [
            "sweep",
            "--algo",
            "actor-critic",
            "--env",
            "rl687/GridWorld687-v0",
            "--alpha-w",
            "0.001,0.01",
            "--alpha-theta",
            "0.01",
            "--sigma",
            "1",
            "--order",
            "1",
            "--gamma",
            "0.9",
            "--episodes",
            "3",
            "--runs",
            "2",
            "--no-cache",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    assert sorted(pd.read_csv(out).alpha_w.unique()) == [0.001, 0.01]
    assert not any(tmp_path.glob("*.npz"))  # --no-cache wrote nothing


@pytest.mark.parametrize(
    "args,message",
    [
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha", "-1"], "alpha must be"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha", "abc"], "--alpha must be a number"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha", "0.1,0.2"], "use 'rl687 sweep'"),
        (["--algo", "ppo", "--env", "CartPole-v1"], "algo must be one of"),
        (["--algo", "sarsa", "--env", "MountainCarContinuous-v0"], "Discrete actions"),
        (["--algo", "sarsa", "--env", "Acrobot-v1", "--order", "7"], "order must be at most 4"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--epsilon", "2"], "epsilon must be"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--n", "0"], "n must be an integer >= 1"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha", "-inf"], "alpha must be a finite"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha=-inf"], "alpha must be a finite"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha", "-1e-3"], "got -0.001"),
        (
            ["--algo", "actor-critic", "--env", "CartPole-v1", "--alpha", "0.1"],
            "unknown parameter(s) for actor-critic: alpha",
        ),
    ],
)
def test_cli_refuses_bad_input_with_status_2_and_no_traceback(args, message):
    proc = subprocess.run(
        [sys.executable, "-m", "rl687", "run", *args], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr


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
