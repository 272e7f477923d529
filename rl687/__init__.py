"""rl687: n-step SARSA and one-step actor-critic with Fourier features, batched in numpy.

The names below are loaded when first used (PEP 562), so ``import rl687`` costs
almost nothing: ``rl687 --help`` and ``import rl687.envs.gridworld`` (gymnasium
imports it to make the GridWorld) load neither numba nor pandas. Reading
`GRIDWORLD_ID`, or anything that runs an environment, registers the 687-GridWorld
with gymnasium as ``rl687/GridWorld687-v0`` (`rl687.envs`).
"""

from __future__ import annotations

import importlib
import importlib.util

__version__ = "0.1.0"

#: Where each public name lives: ``rl687.<name>`` is ``<module>.<name>``.
_EXPORTS = {
    "run": "rl687.running.experiment",
    "sweep": "rl687.running.experiment",
    "learned": "rl687.running.experiment",
    "make_config": "rl687.learning.algorithms",
    "SarsaConfig": "rl687.learning.algorithms.sarsa.config",
    "ActorCriticConfig": "rl687.learning.algorithms.actor_critic.config",
    "ConfigError": "rl687.errors",
    "GRIDWORLD_ID": "rl687.envs",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    """Import the module that defines ``name`` (a public name or a submodule) on first use."""
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
    elif not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value  # the next access is a plain lookup
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
