"""--out, standard output, refusals before work, and bad input at every entry point."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import rl687
from rl687.cli import commands as cli
from rl687.cli.commands import main
from rl687.cli.flags import REQUIRED, attach_dash_values, config_flags, help_text, params_of
from rl687.cli.output import parquet_engine
from rl687.learning.algorithms import ALGORITHMS, Algorithm
from rl687.report.plan import parse_overrides
from rl687.running import cache

RUN = ["run", "--algo", "sarsa", "--env", "CartPole-v1"]


def _cli(*args, cwd=None, env=None, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "rl687", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=cwd,
        env=dict(os.environ, **(env or {})),
        **kwargs,
    )


@pytest.fixture
def cache_path(tmp_path, monkeypatch):
    monkeypatch.setenv("RL687_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_the_extension_picks_the_format(tmp_path, cache_path):
    base = [*RUN, "--episodes", "4", "--runs", "2"]
    assert main([*base, "--out", str(tmp_path / "a.csv")]) == 0
    assert main([*base, "--out", str(tmp_path / "a.csv.gz")]) == 0
    with open(tmp_path / "a.csv.gz", "rb") as f:
        assert f.read(2) == b"\x1f\x8b"  # gzip
    plain = pd.read_csv(tmp_path / "a.csv")
    assert len(plain) == 8
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "a.csv.gz"), plain)
    code = main([*base, "--out", str(tmp_path / "a.parquet")])
    if parquet_engine() is None:
        assert code == 2 and not (tmp_path / "a.parquet").exists()
    else:
        assert code == 0
        pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "a.parquet"), plain)


@pytest.mark.parametrize("name", ["a.json", "a.parquet.txt", "a", "dir/"])
def test_an_unknown_or_unwritable_out_is_refused_before_work(tmp_path, cache_path, capsys, name):
    (tmp_path / "dir").mkdir()
    out = str(tmp_path / name)
    assert main([*RUN, "--episodes", "3", "--out", out]) == 2
    err = capsys.readouterr().err
    assert "--out must" in err and repr(out) in err
    assert not cache_path.exists() or not list(cache_path.glob("*.npz"))  # nothing was run
    assert not Path(out).is_file()


def test_parquet_without_an_engine_names_what_to_install(tmp_path, capsys):
    if parquet_engine() is not None:
        pytest.skip("a parquet engine is installed")
    assert main([*RUN, "--out", str(tmp_path / "a.parquet")]) == 2
    assert "pyarrow" in capsys.readouterr().err


def test_out_dash_writes_csv_to_standard_output(tmp_path):
    proc = _cli(
        *RUN, "--episodes", "3", "--runs", "2", "--out", "-", env={"RL687_CACHE_DIR": str(tmp_path)}
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("algo,env_id,") and len(lines) == 1 + 6
    assert "episodes," in proc.stderr and not (tmp_path / "-").exists()


def test_a_closed_pipe_ends_quietly(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "rl687", *RUN, "--episodes", "60", "--runs", "20", "--out", "-"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=dict(os.environ, RL687_CACHE_DIR=str(tmp_path)),
    )
    assert proc.stdout.readline().startswith(b"algo,")
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert proc.returncode == 141
    assert "Traceback" not in err and "Error" not in err, err


def test_a_full_device_is_one_line_and_keeps_the_runs(tmp_path):
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [sys.executable, "-m", "rl687", *RUN, "--episodes", "60", "--runs", "20", "--out", "-"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            env=dict(os.environ, RL687_CACHE_DIR=str(tmp_path)),
            timeout=120,
        )
    assert proc.returncode == 1
    assert "could not write --out '-'" in proc.stderr and "Traceback" not in proc.stderr
    assert "Exception ignored" not in proc.stderr
    assert len(list(tmp_path.glob("*.npz"))) == 20


def test_a_missing_optional_package_is_one_line(tmp_path):
    proc = _cli(
        "run", "--algo", "sarsa", "--env", "LunarLander-v3", env={"RL687_CACHE_DIR": str(tmp_path)}
    )
    if proc.returncode == 0:
        pytest.skip("box2d is installed")
    assert proc.returncode == 2
    assert (
        proc.stderr.count("\n") == 1 and "not installed" in proc.stderr and "box2d" in proc.stderr
    )


@pytest.mark.parametrize(
    "args,name",
    [
        (["--episodes", "1000000000000"], "episodes"),
        (["--runs", "1000000000", "--episodes", "1"], "runs"),
        (["--n", "1000000000", "--episodes", "3"], "n"),
    ],
)
def test_a_request_that_cannot_fit_is_refused_naming_the_parameter(cache_path, capsys, args, name):
    assert main([*RUN, *args]) == 2
    err = capsys.readouterr().err
    assert f"error: {name} must be smaller" in err and "of memory" in err and "available" in err


def test_a_request_that_fits_is_accepted(tmp_path, cache_path):
    out = tmp_path / "many.csv"
    assert main([*RUN, "--runs", "300", "--episodes", "1", "--no-cache", "--out", str(out)]) == 0
    assert len(pd.read_csv(out)) == 300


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

#: Parameters whose valid values cost time in proportion: kept small when valid.
COSTLY = {"episodes": 30, "runs": 30, "n": 10**6}


def _valid_but_costly(name, value) -> bool:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return False
    return name in COSTLY and number == number and abs(number) > COSTLY[name]


def _entries_are_sound(directory: Path) -> None:
    assert not list(directory.glob(f"*{cache.TMP_SUFFIX}"))
    for f in directory.glob("*.npz"):
        with np.load(f, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k not in ("key", "checksum")}
            assert str(z["checksum"]) == cache.checksum(arrays), f


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(param=st.sampled_from(VALUE_FLAGS), text=TEXTS, command=st.sampled_from(["run", "sweep"]))
def test_the_cli_gives_a_clear_error_or_a_result_never_a_traceback(
    cache_path, param, text, command
):
    flag, name = param.option, param.name
    assume(not _valid_but_costly(name, text.split(",")[0] if command == "sweep" else text))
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
    _entries_are_sound(cache_path)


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
    assume(not _valid_but_costly(name, value) or isinstance(value, bool))
    params = {"episodes": 2, "runs": 1, "workers": 1, name: value}
    try:
        df = rl687.run("sarsa", "CartPole-v1", **params)
    except rl687.ConfigError as err:
        assert str(err)
    else:
        assert len(df) >= 1
    _entries_are_sound(cache_path)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.text(max_size=12), max_size=3))
def test_report_set_gives_a_config_error_or_overrides(texts):
    try:
        overrides = parse_overrides(texts)
    except rl687.ConfigError as err:
        assert "--set" in str(err)
    else:
        assert isinstance(overrides, dict)


# --- flags generated from the registered configurations ----------------------------


def _help(capsys, *argv) -> str:
    with pytest.raises(SystemExit) as exit_:
        main([*argv, "--help"])
    assert exit_.value.code == 0
    return " ".join(capsys.readouterr().out.split())


def _init_fields(algo: str) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(ALGORITHMS[algo].config) if f.init]


@pytest.mark.parametrize("algo", list(ALGORITHMS))
@pytest.mark.parametrize("command", ["run", "sweep"])
def test_every_field_of_every_configuration_has_a_flag(algo, command):
    parser = cli.build_parser()
    flags = {f.name: f for f in config_flags()}
    for field in _init_fields(algo):
        option = flags[field.name].option
        value = [] if flags[field.name].kind is bool else ["1"]
        argv = [command, "--algo", algo, "--env", "CartPole-v1", option, *value]
        if field.name == "env_id":
            argv = argv[:-2]
        args = parser.parse_args(argv)
        assert getattr(args, field.name) is not None, option


#: The algorithms registered by the package, in the registry's order.
REAL = tuple(ALGORITHMS)


def _having(field: str) -> list[str]:
    """The package's algorithms whose configuration has ``field``."""
    return [
        name
        for name in REAL
        if field in {f.name for f in dataclasses.fields(ALGORITHMS[name].config)}
    ]


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_the_help_gives_each_field_its_docstring_and_default(capsys, command):
    text = _help(capsys, command)
    for flag in config_flags():
        assert flag.doc and flag.option in text
        assert " ".join(help_text(flag).split()) in text
        for algo, default in flag.defaults.items():
            if flag.name not in REQUIRED:
                assert f"{default})" in text or f"{default};" in text, (flag.name, algo)
    assert f"Step size α > 0. ({', '.join(_having('alpha'))}: 0.001)" in text
    assert "Episodes per run. (default: 500)" in text


def test_sweep_marks_the_flags_that_take_lists_and_run_does_not(capsys):
    run, sweep = _help(capsys, "run"), _help(capsys, "sweep")
    assert run != sweep
    for flag in config_flags():
        marked = f"{flag.option} {flag.metavar},..."
        assert marked not in run
        assert (marked in sweep) == flag.takes_list, flag.option
    assert "--alpha ALPHA,..." in sweep and "--n N,..." in sweep
    assert "--bounds BOUNDS " in sweep  # one value: its commas separate pairs, not settings


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"rl687 {rl687.__version__}"


@pytest.mark.parametrize(
    "args,message",
    [
        (["--alpha", "-inf"], "alpha must be a finite number > 0; got -inf"),
        (["--alpha=-inf"], "alpha must be a finite number > 0; got -inf"),
        (["--alpha", "-1e-3"], "alpha must be a finite number > 0; got -0.001"),
        (["--alpha", "-1"], "alpha must be a finite number > 0; got -1.0"),
        (["--bounds", "-1:1,-1:1"], "bounds must be 4 finite (low, high) pairs"),
        (["--bounds", "1,2"], "--bounds must be LOW:HIGH pairs"),
        (["--epsilon-min", "-.5"], "epsilon_min must be a number in [0, 1]"),
    ],
)
def test_values_that_start_with_a_dash_are_values(capsys, args, message):
    assert main([*RUN, *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_a_dash_value_after_a_flag_is_joined_only_to_that_flag():
    options = {"--alpha", "--order"}
    assert attach_dash_values(["--alpha", "-inf", "--order", "2"], options) == [
        "--alpha=-inf",
        "--order",
        "2",
    ]
    kept = ["--alpha", "-h"], ["--alpha", "--order", "1"], ["--order", "-"], ["--seed", "-1"]
    for argv in kept:
        assert attach_dash_values(list(argv), options) == list(argv)


FAKE_CONFIG = """
    \"\"\"A made-up algorithm, to show that registering one is all its flags need.\"\"\"

    from dataclasses import dataclass, field

    from rl687.learning.config import CommonConfig, int_at_least, positive_float


    @dataclass(frozen=True)
    class FakeConfig(CommonConfig):
        \"\"\"A fake.\"\"\"

        beta: float = 0.25
        \"\"\"Step size β > 0 of the fake.\"\"\"
        rounds: int = 3
        \"\"\"Rounds per   episode,
        at least 1.\"\"\"
        order: int = 2
        \"\"\"Order k of the Fourier basis: (k + 1) ** d features.\"\"\"
        algo: str = field(default="fake", init=False)

        def __post_init__(self) -> None:
            self._validate_common()
            positive_float("beta", self.beta)
            int_at_least("rounds", self.rounds, 1)
"""


@pytest.fixture
def fake_algorithm(tmp_path, monkeypatch):
    package = tmp_path / "fake_algorithm"
    package.mkdir()
    (package / "__init__.py").write_text('"""A fake algorithm."""\n')
    (package / "config.py").write_text(textwrap.dedent(FAKE_CONFIG))
    monkeypatch.syspath_prepend(str(tmp_path))
    entry = Algorithm("fake", "a fake algorithm", "fake_algorithm", "FakeConfig", "-", "-")
    monkeypatch.setitem(ALGORITHMS, "fake", entry)
    yield entry
    for name in ("fake_algorithm", "fake_algorithm.config"):
        sys.modules.pop(name, None)


def test_a_registered_algorithm_gets_its_flags(fake_algorithm, capsys):
    flags = {f.name: f for f in config_flags()}
    assert flags["beta"].option == "--beta" and flags["beta"].kind is float
    assert flags["rounds"].kind is int and flags["rounds"].defaults == {"fake": 3}
    assert flags["order"].defaults == {**{name: 1 for name in REAL}, "fake": 2}
    text = _help(capsys, "sweep")
    assert "a fake algorithm (--algo fake):" in text
    assert "--beta BETA,... Step size β > 0 of the fake. (fake: 0.25)" in text
    assert "Rounds per episode, at least 1. (fake: 3)" in text
    assert "--order ORDER,... Order k of the Fourier basis" in text
    assert f"({', '.join(REAL)}: 1; fake: 2)" in text
    assert f"Step size α > 0. ({', '.join(_having('alpha'))}: 0.001)" in text  # not every one's
    args = cli.build_parser().parse_args(
        ["sweep", "--algo", "fake", "--env", "CartPole-v1", "--beta", "0.5,1", "--rounds", "4"]
    )
    params = params_of(args, config_flags(), many=True)
    assert params == {"beta": [0.5, 1.0], "rounds": [4]}
    config = rl687.make_config("fake", env_id="CartPole-v1", beta=0.5, rounds=4)
    assert (config.algo, config.beta, config.rounds, config.order) == ("fake", 0.5, 4, 2)
    # the fake's own check refuses a bad value given on the command line
    assert main(["run", "--algo", "fake", "--env", "CartPole-v1", "--beta", "-2"]) == 2
    assert "beta must be a finite number > 0; got -2.0" in capsys.readouterr().err


def test_a_field_of_a_type_no_flag_parses_is_refused_when_the_parser_is_built(
    fake_algorithm, monkeypatch
):
    config = fake_algorithm.config
    monkeypatch.setattr(config, "__annotations__", {**config.__annotations__, "beta": "complex"})
    with pytest.raises(TypeError, match="FakeConfig.beta: the command line has no flag type"):
        config_flags()


def test_a_field_two_algorithms_type_differently_is_refused(fake_algorithm, monkeypatch):
    config = fake_algorithm.config
    monkeypatch.setattr(config, "__annotations__", {**config.__annotations__, "order": "float"})
    with pytest.raises(TypeError, match="field order is int in sarsa and float in fake"):
        config_flags()
