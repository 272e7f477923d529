"""rl687: n-step SARSA and one-step actor-critic with Fourier features, batched in numpy.

Importing the package registers the 687-GridWorld with gymnasium as
``rl687/GridWorld687-v0``.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

GRIDWORLD_ID = "rl687/GridWorld687-v0"

if GRIDWORLD_ID not in registry:
    register(
        id=GRIDWORLD_ID,
        entry_point="rl687.envs.gridworld:GridWorld687Env",
        max_episode_steps=500,
    )

from rl687.config import ActorCriticConfig, ConfigError, SarsaConfig, make_config  # noqa: E402
from rl687.experiment import learned, run, sweep  # noqa: E402

__all__ = [
    "GRIDWORLD_ID",
    "ActorCriticConfig",
    "ConfigError",
    "SarsaConfig",
    "__version__",
    "learned",
    "make_config",
    "run",
    "sweep",
]
