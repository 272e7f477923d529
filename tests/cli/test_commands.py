"""The command line (rl687.cli.commands): runs and sweeps, bad input at every flag, the version."""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd
import pytest
from checks import assert_cache_entries_sound, run_cli, valid_but_costly
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import rl687
from rl687.cli.commands import main
from rl687.cli.flags import REQUIRED, config_flags

#: The start of a CartPole run of n-step SARSA, after the command.
RUN_ARGS = ("--algo", "sarsa", "--env", "CartPole-v1")


def test_a_missing_optional_package_is_one_line(tmp_path):
    proc = run_cli(
        "run", "--algo", "sarsa", "--env", "LunarLander-v3", env={"RL687_CACHE_DIR": str(tmp_path)}
    )
    if proc.returncode == 0:
        pytest.skip("box2d is installed")
    assert proc.returncode == 2
    assert (
        proc.stderr.count("\n") == 1 and "not installed" in proc.stderr and "box2d" in proc.stderr
    )


# --- bad input, generated ---------------------------------------------------------------

#: Texts that look like numbers, lists and words, and numbers of every size.
TEXTS = st.one_of(
    st.text(max_size=8),
    st.sampled_from(
        ["nan", "inf", "-inf", "1e400", "0", "-0", "1,2", ",", " ", "0x10", "1_0", "٣"]
    ),
    st.integers(-(10**20), 10**20).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
#: The generated flags that take a value (every field's but --env, which every call gives).
VALUE_FLAGS = [f for f in config_flags() if f.kind is not bool and f.name not in REQUIRED]


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(param=st.sampled_from(VALUE_FLAGS), text=TEXTS, command=st.sampled_from(["run", "sweep"]))
def test_the_cli_gives_a_clear_error_or_a_result_never_a_traceback(
    cache_path, param, text, command
):
    flag, name = param.option, param.name
    assume(not valid_but_costly(name, text.split(",")[0] if command == "sweep" else text))
    budget = [] if flag in ("--episodes", "--runs") else ["--episodes", "2", "--runs", "1"]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out.csv"
        argv = [command, "--algo", "sarsa", "--env", "CartPole-v1", *budget, f"{flag}={text}"]
        try:
            code = main([*argv, "--out", str(out), "--workers", "1"])
        except SystemExit as exit_:  # argparse's own refusals
            code = exit_.code
        assert code in (0, 2)
        if code == 0:
            assert len(pd.read_csv(out)) >= 1
        else:
            assert not out.exists()
    assert_cache_entries_sound(cache_path)


# --- flags generated from the registered configurations ----------------------------


def test_compile_takes_the_engines_the_report_runs_beyond_the_study_s(tmp_path):
    from checks import ROOT

    from rl687.cli.commands import report_engines
    from rl687.study import settings as study

    engines = report_engines(ROOT, study.configs())
    assert [(c.algo, c.env_id, c.episodes, c.runs) for c in engines] == [
        ("sarsa-lambda", "MountainCar-v0", 1, 1)  # the classic page's
    ]
    assert report_engines(tmp_path, []) == []  # no report.yml: nothing more


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"rl687 {rl687.__version__}"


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
        (
            ["--algo", "sarsa", "--env", "CartPole-v1", "--observation", "state"],
            "observation must be one of ('observation',) for CartPole-v1; got 'state'",
        ),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--epsilon", "2"], "epsilon must be"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--n", "0"], "n must be an integer >= 1"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha", "-inf"], "alpha must be a finite"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha=-inf"], "alpha must be a finite"),
        (["--algo", "sarsa", "--env", "CartPole-v1", "--alpha", "-1e-3"], "got -0.001"),
        (
            ["--algo", "sarsa-lambda", "--env", "CartPole-v1", "--ties", "low"],
            "ties must be one of ('first', 'random'); got 'low'",
        ),
        (
            ["--algo", "actor-critic", "--env", "CartPole-v1", "--ties", "random"],
            "unknown parameter(s) for actor-critic: ties",
        ),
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


@pytest.mark.parametrize("flag", ["--decay-every", "--episodes", "--runs", "--seed", "--n"])
def test_an_integer_past_int64_is_one_line_and_status_2(flag):
    proc = run_cli("run", *RUN_ARGS, "--episodes", "3", "--runs", "1", flag, "99999999999999999999")
    assert proc.returncode == 2, proc.stderr
    name = flag.removeprefix("--").replace("-", "_")
    assert proc.stderr.startswith(f"rl687 run: error: {name} must be")
    assert "99999999999999999999" in proc.stderr and proc.stderr.count("\n") == 1


def test_ties_broken_at_random_on_the_command_line_are_the_api_s(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "ties.csv"
    grid = ["--env", rl687.GRIDWORLD_ID, "--features", "onehot", "--gamma", "0.9"]
    budget = ["--episodes", "4", "--runs", "2", "--epsilon", "0.1", "--workers", "1"]
    code = main(["run", "--algo", "sarsa", *grid, *budget, "--ties", "random", "--out", str(out)])
    assert code == 0
    df = pd.read_csv(out)
    assert set(df.ties) == {"random"}
    api = rl687.run(
        "sarsa", rl687.GRIDWORLD_ID, features="onehot", gamma=0.9, episodes=4, runs=2,
        epsilon=0.1, ties="random", workers=1,
    )  # fmt: skip
    assert df["return"].tolist() == api["return"].tolist()
    first = rl687.run(
        "sarsa", rl687.GRIDWORLD_ID, features="onehot", gamma=0.9, episodes=4, runs=2,
        epsilon=0.1, workers=1,
    )  # fmt: skip
    assert df["length"].tolist() != first["length"].tolist()


def test_acrobot_s_state_on_the_command_line(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    out = tmp_path / "state.csv"
    args = ["--env", "Acrobot-v1", "--observation", "state", "--order", "3", "--epsilon", "0.1"]
    budget = ["--episodes", "2", "--runs", "1", "--workers", "1", "--out", str(out)]
    assert main(["run", "--algo", "sarsa", *args, *budget]) == 0
    df = pd.read_csv(out)
    assert set(df.observation) == {"state"} and len(df) == 2
    api = rl687.run(
        "sarsa", "Acrobot-v1", observation="state", order=3, epsilon=0.1, episodes=2, runs=1
    )
    assert df["return"].tolist() == api["return"].tolist()


def test_minus_zero_on_the_command_line_is_the_run_of_zero(tmp_path, monkeypatch, capsys):
    from rl687.cli.commands import main

    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    args = ["run", *RUN_ARGS, "--episodes", "2", "--runs", "1", "--workers", "1"]
    assert main([*args, "--gamma", "0"]) == 0
    capsys.readouterr()
    assert main([*args, "--gamma", "-0"]) == 0
    assert "1 of 1 runs from the cache" in capsys.readouterr().out


class _Writes:
    """A standard error that records each write."""

    def __init__(self):
        self.writes: list[str] = []

    def write(self, text: str) -> int:
        self.writes.append(text)
        return len(text)

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False


def test_the_interrupt_message_ends_with_its_newline_in_one_write(tmp_path, monkeypatch):
    import rl687.running.compute as computing

    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(computing.warmup, "is_ready", lambda config: True)

    def interrupted(lanes):
        raise KeyboardInterrupt

    monkeypatch.setattr(computing, "_run_chunk", interrupted)
    err = _Writes()
    monkeypatch.setattr(sys, "stderr", err)
    args = [
        "sweep",
        "--algo",
        "sarsa",
        "--env",
        rl687.GRIDWORLD_ID,
        "--episodes",
        "2",
        "--workers",
        "1",
    ]
    code = main([*args, "--runs", "3", "--alpha", "0.1,0.2", "--out", str(tmp_path / "s.csv")])
    assert code == 130
    message = next(w for w in err.writes if "interrupted" in w)
    # written whole, its newline with it: a second interrupt cannot leave the line open
    assert message.endswith("compute only the other 6\n"), err.writes
    assert all(w.endswith("\n") for w in err.writes), err.writes


def test_a_sweep_on_a_full_cache_disk_says_so_in_one_line(tmp_path, monkeypatch, capsys):
    import errno

    from rl687.running import cache

    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    made = cache.tempfile.mkstemp

    def full(*args, prefix=None, **kwargs):  # an entry's file cannot be made; the probe can
        if prefix is not None:
            raise OSError(errno.ENOSPC, "No space left on device")
        return made(*args, **kwargs)

    monkeypatch.setattr(cache.tempfile, "mkstemp", full)
    args = ["sweep", "--algo", "sarsa", "--env", "rl687/GridWorld687-v0", "--episodes", "2"]
    args += ["--alpha", "0.01,0.02,0.03", "--n", "1,2", "--runs", "2", "--workers", "1"]
    assert main(args) == 0
    out = capsys.readouterr()
    said = [line for line in out.err.splitlines() if "cache" in line]
    assert said == [
        f"rl687: warning: 12 runs could not be cached: no space left on device at "
        f"{str(tmp_path)!r}; the results are complete, the next run computes them again"
    ], out.err


def test_a_sweep_too_large_is_refused_within_a_second_with_its_count_and_the_way_past(
    tmp_path,
):
    import time

    alphas = ",".join(f"{0.001 * (k + 1):.6g}" for k in range(1000))
    ns = ",".join(str(k + 1) for k in range(1000))
    started = time.perf_counter()
    proc = run_cli(
        "sweep", "--algo", "sarsa", "--env", "CartPole-v1", "--alpha", alphas, "--n", ns,
        "--episodes", "1", env={"RL687_CACHE_DIR": str(tmp_path)},
    )  # fmt: skip
    seconds = time.perf_counter() - started
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr == (
        "rl687 sweep: error: the sweep has 1,000,000 settings (1000 alpha × 1000 n), more "
        "than --max-settings 10,000; give fewer values, or --max-settings 1000000 to run "
        "them all\n"
    )
    assert seconds < 5  # a fresh interpreter's imports included; the count itself is instant


def test_max_settings_moves_the_limit_and_a_large_sweep_is_stated_first(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path))
    args = ["sweep", "--algo", "sarsa", "--env", "rl687/GridWorld687-v0", "--episodes", "1"]
    args += ["--alpha", "0.01,0.02,0.03", "--n", "1,2", "--runs", "1", "--workers", "1"]
    assert main([*args, "--max-settings", "5"]) == 2
    assert "the sweep has 6 settings (3 alpha × 2 n), more than --max-settings 5" in (
        capsys.readouterr().err
    )
    assert main([*args, "--max-settings", "6"]) == 0
    capsys.readouterr()
    big = ["--alpha", ",".join(f"{0.001 * (k + 1):.3g}" for k in range(1000))]
    assert main([*args[:7], *big, "--runs", "1", "--no-cache", "--max-settings", "1"]) == 2
    assert "the sweep has 1,000 settings (1000 alpha)" in capsys.readouterr().err
    from rl687.cli import flags

    monkeypatch.setattr("rl687.cli.commands.STATE_SETTINGS", 6)
    assert main(args) == 0
    assert capsys.readouterr().err.startswith("rl687 sweep: 6 settings (3 alpha × 2 n); checking")
    assert flags.sweep_size({"alpha": [1.0]}) == (1, "one setting")
