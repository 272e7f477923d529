"""rl687.running.ranges: every field in the range compiled code takes, and −0 read as 0."""

from __future__ import annotations

import dataclasses
import math
import typing

import pytest

import rl687
from rl687.learning import algorithms as registry
from rl687.running import ranges
from rl687.running.ranges import INT64_MAX

FIELDS = [
    (algo, f.name, typing.get_type_hints(entry.config)[f.name])
    for algo, entry in registry.ALGORITHMS.items()
    for f in dataclasses.fields(entry.config)
    if f.init
]
INTS = [(algo, name) for algo, name, hint in FIELDS if hint is int]
FLOATS = [(algo, name) for algo, name, hint in FIELDS if hint is float]


def checked(algo: str, **params):
    """``params`` made into a configuration and checked as `rl687.run` checks it."""
    return ranges.check(rl687.make_config(algo, **params))


@pytest.mark.parametrize("algo,name", INTS)
@pytest.mark.parametrize("value", [2**63, 10**20])
def test_an_integer_field_past_int64_is_one_config_error_naming_it(algo, name, value):
    with pytest.raises(rl687.ConfigError) as err:
        checked(algo, **{name: value})
    message = str(err.value)
    assert message.startswith(f"{name} must be") and "\n" not in message
    assert f"got {value}" in message


def test_the_int64_bound_is_named():
    with pytest.raises(rl687.ConfigError) as err:
        checked("sarsa", decay_every=10**20)
    assert str(err.value) == (
        f"decay_every must be an integer >= 1 and <= {INT64_MAX} (int64, what compiled "
        f"code takes); got {10**20}"
    )


def test_int64_max_itself_is_taken():
    config = checked("sarsa", decay_every=INT64_MAX, seed=INT64_MAX)
    assert config.decay_every == config.seed == INT64_MAX


@pytest.mark.parametrize("algo,name", FLOATS)
@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_a_float_field_is_finite(algo, name, value):
    with pytest.raises(rl687.ConfigError, match=f"^{name} must be"):
        checked(algo, **{name: value})


@pytest.mark.parametrize("algo", list(registry.ALGORITHMS))
def test_a_boolean_field_refuses_what_is_not_a_boolean(algo):
    for value in ("no", 0, 1, None):
        with pytest.raises(rl687.ConfigError, match="alpha_scaling must be True or False"):
            checked(algo, alpha_scaling=value)


def test_minus_zero_is_read_as_zero_and_nothing_else_changes():
    given = {"gamma": -0.0, "alpha": 0.5, "n": 0, "bounds": ((-0.0, 1), (-4.0, 4.0)), "s": "x"}
    out = ranges.canonical(given)
    assert math.copysign(1.0, out["gamma"]) == 1.0 and out["gamma"] == 0.0
    assert math.copysign(1.0, out["bounds"][0][0]) == 1.0
    assert out == given and isinstance(out["bounds"], tuple) and isinstance(out["n"], int)
    assert ranges.canonical([-0.0, [1.5, -0.0]]) == [0.0, [1.5, 0.0]]
