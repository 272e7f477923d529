"""rl687.cli.flags: a flag for every field of every registered configuration, with its
docstring and default; values that start with a dash."""

from __future__ import annotations

import dataclasses
import sys
import textwrap

import pytest
from checks import RUN

import rl687
from rl687.cli import commands as cli
from rl687.cli.commands import main
from rl687.cli.flags import REQUIRED, attach_dash_values, config_flags, help_text, params_of
from rl687.learning.algorithms import ALGORITHMS, Algorithm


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
