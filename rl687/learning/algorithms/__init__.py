"""The algorithms rl687 runs, one registry entry each.

An algorithm is one folder, ``rl687/learning/algorithms/<name>/``, with three modules:

``config.py``
    its configuration, a frozen dataclass on `rl687.learning.config.CommonConfig`;
``reference.py``
    its single-run loop against the gymnasium environment, written from the
    book's pseudocode: the statement of the algorithm and the engine's oracle;
``lanes.py``
    the same algorithm for a batch of lanes, on the engine's lane driver.

and one line below. Nothing is imported until it is asked for, so listing the
algorithms (the command line's help, say) loads neither numba nor gymnasium.
`make_config` builds the configuration of an algorithm named here, and
`run_lanes` runs a batch of its lanes on the engine.
"""

from __future__ import annotations

import dataclasses
import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from rl687.errors import ConfigError

if TYPE_CHECKING:
    from rl687.learning.engine import LaneBatch


@dataclass(frozen=True)
class Algorithm:
    """One algorithm: its name, its title, and where its three parts live."""

    name: str
    """The name used in results, on the command line and in notebooks."""
    title: str
    """How the report and the command line's help call it."""
    package: str
    """The package of its folder, holding ``config``, ``reference`` and ``lanes``."""
    config_name: str
    """Its configuration class, in ``<package>.config``."""
    reference_name: str
    """Its reference loop, ``(config, run) -> Episodes``, in ``<package>.reference``."""
    lanes_name: str
    """Its batched run, ``list[(config, run)] -> LaneBatch``, in ``<package>.lanes``."""

    def _load(self, module: str, name: str):
        return getattr(importlib.import_module(f"{self.package}.{module}"), name)

    @property
    def config(self) -> type:
        """The configuration class."""
        return self._load("config", self.config_name)

    @property
    def reference(self):
        """The reference loop."""
        return self._load("reference", self.reference_name)

    @property
    def lanes(self):
        """The batched run of a list of (config, run) lanes."""
        return self._load("lanes", self.lanes_name)


ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in (
        Algorithm("sarsa", "n-step SARSA", "rl687.learning.algorithms.sarsa",
                  "SarsaConfig", "sarsa_reference", "run_sarsa_batch"),
        Algorithm("actor-critic", "one-step actor-critic", "rl687.learning.algorithms.actor_critic",
                  "ActorCriticConfig", "actor_critic_reference", "run_actor_critic_batch"),
        Algorithm("sarsa-lambda", "Sarsa(λ)", "rl687.learning.algorithms.sarsa_lambda",
                  "SarsaLambdaConfig", "sarsa_lambda_reference", "run_sarsa_lambda_batch"),
    )
}  # fmt: skip


def get(name: str) -> Algorithm:
    """The algorithm called ``name``; a `ConfigError` naming the known ones otherwise."""
    if name not in ALGORITHMS:
        raise ConfigError(f"algo must be one of {tuple(ALGORITHMS)}; got {name!r}")
    return ALGORITHMS[name]


def run_lanes(lanes: list[tuple]) -> LaneBatch:
    """Run a batch of (config, run) lanes that share `~rl687.learning.engine.batch_key`.

    The batch goes to the lanes of its algorithm (`Algorithm.lanes`), which run
    on the engine's one lane driver; the returned `~rl687.learning.engine.LaneBatch`
    holds each lane's `~rl687.learning.episodes.Episodes`, in the order given.
    """
    return get(lanes[0][0].algo).lanes(lanes)


def make_config(algo: str, **params: Any):
    """Build and validate the configuration of ``algo`` from keyword parameters.

    Parameters
    ----------
    algo : str
        A name in `ALGORITHMS`: ``"sarsa"``, ``"actor-critic"``, ``"sarsa-lambda"``.
    **params
        Any init field of the algorithm's configuration; the others keep their
        defaults.

    Raises
    ------
    ConfigError
        For an unknown algorithm, an unknown parameter, or a value not allowed.

    Examples
    --------
    >>> from rl687.learning.algorithms import make_config
    >>> config = make_config("sarsa", env_id="CartPole-v1", alpha=0.01, n=4)
    >>> type(config).__name__, config.alpha, config.n, config.episodes
    ('SarsaConfig', 0.01, 4, 500)
    >>> make_config("sarsa", alpha=-1)
    Traceback (most recent call last):
        ...
    rl687.errors.ConfigError: alpha must be a finite number > 0; got -1
    """
    cls = get(algo).config
    names = {f.name for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(params) - names)
    if unknown:
        raise ConfigError(
            f"unknown parameter(s) for {algo}: {', '.join(unknown)}; "
            f"allowed: {', '.join(sorted(names))}"
        )
    if params.get("bounds") is not None:
        try:
            params["bounds"] = tuple(tuple(float(v) for v in b) for b in params["bounds"])
        except (TypeError, ValueError):
            raise ConfigError(
                f"bounds must be (low, high) pairs of numbers, one per dimension of the "
                f"observation; got {params['bounds']!r}"
            ) from None
    return cls(**params)
