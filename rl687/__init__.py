"""rl687: n-step SARSA and one-step actor-critic with Fourier features, batched in numpy.

Importing the package registers the 687-GridWorld with gymnasium as
``rl687/GridWorld687-v0``.
"""

__version__ = "0.1.0"

from rl687.algorithms.actor_critic.config import ActorCriticConfig  # noqa: E402
from rl687.algorithms.sarsa.config import SarsaConfig  # noqa: E402
from rl687.config import make_config  # noqa: E402
from rl687.envs import GRIDWORLD_ID  # noqa: E402  (registers the GridWorld)
from rl687.errors import ConfigError  # noqa: E402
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
