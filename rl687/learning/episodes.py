"""What both reference loops share: building the env and features, and an episode record."""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from rl687.envs import specs
from rl687.envs.observed import Observed
from rl687.learning.features import make_features, step_sizes


@dataclass
class Episodes:
    """Per-episode results of one run: undiscounted return, length, and divergence.

    Attributes
    ----------
    returns : ndarray(float, ndim=1)
        G₀ = Σ_t R_{t+1} of each episode (NaN once the run has diverged).
    lengths : ndarray(int, ndim=1)
        Steps T of each episode (0 once the run has diverged).
    diverged : ndarray(bool, ndim=1)
        True from the episode in which the run diverged on.
    weights : dict of str to ndarray
        The learned parameters at the end (``w``; and ``theta`` for actor-critic).
    """

    returns: np.ndarray
    lengths: np.ndarray
    diverged: np.ndarray
    weights: dict = field(default_factory=dict)

    @classmethod
    def empty(cls, episodes: int) -> Episodes:
        """Records for ``episodes`` episodes, all marked as not (yet) run."""
        return cls(
            np.full(episodes, np.nan), np.zeros(episodes, np.int64), np.zeros(episodes, bool)
        )

    def mark_diverged(self, episode: int) -> None:
        """Mark ``episode`` and all after it as diverged."""
        self.returns[episode:] = np.nan
        self.lengths[episode:] = 0
        self.diverged[episode:] = True


def setup(config, alpha: float, env: gym.Env | None = None):
    """Return (env, features, per-feature step sizes α) for a reference run.

    ``env`` is the environment to run in, by default ``gym.make(config.env_id)``
    (one that counts its steps, `StepCounter`, for example); seen through another
    of its observations (`Observed`) if the configuration's ``observation`` asks.
    """
    env = gym.make(config.env_id) if env is None else env
    view = specs.get(config.env_id).observation(config.observation)
    if view is not None:
        env = Observed(env, view)
    features = make_features(config, env.observation_space)
    return env, features, step_sizes(features, alpha, config.alpha_scaling)


class StepCounter(gym.Wrapper):
    """An environment that counts the steps taken in it, over all its episodes: ``steps``."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.steps = 0

    def step(self, action):
        """Step the environment, counting the step."""
        self.steps += 1
        return self.env.step(action)
