"""rl687.report.plan: ``rl687 report --set`` gives overrides, or a ConfigError naming --set."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

import rl687
from rl687.report.plan import parse_overrides


@settings(max_examples=60, deadline=None)
@given(st.lists(st.text(max_size=12), max_size=3))
def test_report_set_gives_a_config_error_or_overrides(texts):
    try:
        overrides = parse_overrides(texts)
    except rl687.ConfigError as err:
        assert "--set" in str(err)
    else:
        assert isinstance(overrides, dict)


def test_an_empty_value_is_refused_naming_its_key():
    import pytest

    for text in ("runs=", "runs= ", "runs=\t"):
        with pytest.raises(rl687.ConfigError, match="^--set runs: the value is empty"):
            parse_overrides([text])
    assert parse_overrides(["runs=5"]) == {"runs": 5}


def test_numbers_are_read_as_a_user_writes_them():
    got = parse_overrides(
        ["alpha=1e-3", "tol=1E-6", "sigma=.5", "big=-2e+3", "b=1.e3", "lams=[1e-3, 0.5]"]
    )
    assert got == {
        "alpha": 1e-3,
        "tol": 1e-6,
        "sigma": 0.5,
        "big": -2000.0,
        "b": 1000.0,
        "lams": [1e-3, 0.5],
    }
    assert all(isinstance(v, float) for k, v in got.items() if k != "lams")
    # what YAML already read stays as it was: integers, strings, booleans
    assert parse_overrides(["runs=5", "env_id=CartPole-v1", "flag=true", "name=e3"]) == {
        "runs": 5,
        "env_id": "CartPole-v1",
        "flag": True,
        "name": "e3",
    }
