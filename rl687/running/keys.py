"""What a run is cached under, and what its entry must hold.

A run's entry in the results cache (`rl687.running.cache`) is keyed by a hash of
its setting's full configuration but ``runs``, the run's index, the library
version and the digest of the code that decides results (`rl687.provenance`):
editing that code, or asking for another setting, never reads a stale entry,
and the first 5 runs of a 30-run request are those of the 5-run one. An entry is
valid only if it holds the episodes and weights of the shapes `expected_entry`
gives, from the setting's numbers of features and actions (`dims`).

A field of −0.0 is keyed as 0.0 (`rl687.running.ranges.canonical`): ``--gamma -0`` is
the run of ``--gamma 0``. A configuration with a field compiled code cannot take
(`rl687.running.ranges.check`) has no key: asking for one is a `ConfigError`, before
any work.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json

import gymnasium as gym

from rl687 import __version__, provenance
from rl687.learning.algorithms import make_config
from rl687.learning.engine import batch_key
from rl687.learning.features import make_features
from rl687.running import cache as store
from rl687.running import ranges


def code_digest() -> str:
    """`rl687.provenance.digest`: changed code that decides results never reads stale ones."""
    return provenance.digest()


def _fields(config) -> dict:
    """Every field of ``config``, checked (`ranges.check`) and −0 read as 0 (`ranges.canonical`)."""
    return ranges.canonical(dataclasses.asdict(ranges.check(config)))


def config_key(config) -> str:
    """A hash of every field of ``config``, the library version and `code_digest`."""
    fields = _fields(config)
    text = json.dumps(
        {"version": __version__, "code": code_digest(), **fields}, sort_keys=True, default=str
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def setting_key(config) -> str:
    """A hash of every field of ``config`` but ``runs``, the library version and `code_digest`.

    Run r of a setting uses the random stream of (seed, r) alone, so its result is
    the same however many runs were asked for: the first 5 runs of a 30-run request
    are the runs of the 5-run one, and are read from the cache, not computed again.
    """
    fields = {k: v for k, v in _fields(config).items() if k != "runs"}
    text = json.dumps(
        {"version": __version__, "code": code_digest(), **fields}, sort_keys=True, default=str
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def run_key(config, run: int, key: str | None = None) -> str:
    """The cache key of run ``run`` of ``config``: its `setting_key` (or ``key``) and the run."""
    key = setting_key(config) if key is None else key
    return hashlib.sha256(f"{key}/run/{run}".encode()).hexdigest()[:24]


@functools.cache
def _dims_of(key: tuple) -> tuple[int, int]:
    algo, env_id, features, order, bounds, observation = key
    env = gym.make(env_id)
    try:
        config = make_config(
            algo, env_id=env_id, features=features, order=order, bounds=bounds,
            observation=observation,
        )  # fmt: skip
        return make_features(config, env.observation_space).n_features, int(env.action_space.n)
    finally:
        env.close()


def dims(config) -> tuple[int, int]:
    """(number of features, number of actions) of ``config``'s lanes."""
    return _dims_of(batch_key(config))


def expected_entry(config) -> store.Expected:
    """What a valid cache entry of a run of ``config`` holds."""
    return store.Expected(config.episodes, config.weight_shapes(*dims(config)))
