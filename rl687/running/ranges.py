"""The values compiled code can take, checked for every configuration before any work.

A configuration's own checks (`rl687.learning.config`) give each field its domain:
γ in [0, 1], n >= 1, a finite step size. The engine then takes every integer field
as an int64 and every float as a float64, so a Python integer past 2**63 − 1 (Python's
integers have no bound) would reach compiled code and fail there with a traceback.
`check` refuses it first, in one line naming the field and its range; it also asks
of every float field that it is finite and of every boolean field that it is a bool,
whatever the configuration's own checks already say, so a new field is covered by
its annotation alone.

`canonical` reads −0.0 as 0.0: the same run, under the same cache key
(`rl687.running.keys`). It changes nothing else, so every other key is the one it was.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import typing
from typing import Any

from rl687.errors import ConfigError

#: The largest integer compiled code takes (int64).
INT64_MAX = 2**63 - 1


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def check(config):
    """Refuse a configuration with a field compiled code cannot take; return it.

    Parameters
    ----------
    config
        A configuration (`rl687.make_config`), already checked by its own fields' checks.

    Raises
    ------
    ConfigError
        One line: the field, its range, and the value.
    """
    hints = _hints(type(config))
    for f in dataclasses.fields(config):
        hint, value = hints.get(f.name), getattr(config, f.name)
        if hint is int and not -INT64_MAX - 1 <= value <= INT64_MAX:
            low = 1 if f.name in _AT_LEAST_ONE else 0
            raise ConfigError(
                f"{f.name} must be an integer >= {low} and <= {INT64_MAX} (int64, what "
                f"compiled code takes); got {value!r}"
            )
        if hint is float and not math.isfinite(value):
            raise ConfigError(f"{f.name} must be a finite number; got {value!r}")
        if hint is bool and not isinstance(value, bool):
            raise ConfigError(f"{f.name} must be True or False; got {value!r}")
    return config


#: The integer fields whose configuration's check asks >= 1 (the others ask >= 0).
_AT_LEAST_ONE = frozenset({"n", "decay_every", "episodes", "runs"})


def canonical(value: Any) -> Any:
    """``value`` with every −0.0 in it read as 0.0, in lists, tuples and dicts alike.

    Anything else is returned as it is (an int stays an int, a tuple a tuple), so
    that the JSON of a configuration without −0 is unchanged.
    """
    if isinstance(value, float):
        return 0.0 if value == 0 else value
    if isinstance(value, dict):
        return {k: canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return type(value)(canonical(v) for v in value)
    return value
