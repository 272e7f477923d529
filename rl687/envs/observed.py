"""An environment seen through another of its observations, as a gymnasium wrapper.

An environment's declaration may offer observations besides gymnasium's
(`rl687.envs.specs.Observation`), each computed from gymnasium's by one compiled
function, its ``transform``. `Observed` is gymnasium's ``ObservationWrapper`` that
applies it: the reference loops run in it, and so does a batch that cannot compute
the observation in its own compiled code (`rl687.envs.batched.BatchedGymVector`).

>>> import gymnasium as gym
>>> from rl687.envs import specs
>>> from rl687.envs.observed import Observed
>>> env = Observed(gym.make("Acrobot-v1"), specs.get("Acrobot-v1").observation("state"))
>>> obs, _ = env.reset(seed=0)
>>> obs.shape, obs.dtype, env.observation_space.shape
((4,), dtype('float64'), (4,))
"""

from __future__ import annotations

import functools
import importlib

import gymnasium as gym
import numpy as np


@functools.cache
def transform_of(where: str):
    """The function ``"module:function"`` names (an `Observation`'s ``transform``)."""
    module, _, name = where.partition(":")
    return getattr(importlib.import_module(module), name)


class Observed(gym.ObservationWrapper):
    """``env`` with the observation ``view`` (an `rl687.envs.specs.Observation`) for its own.

    Its observation space is the ``Box`` of the view's bounds, in float64.
    """

    def __init__(self, env: gym.Env, view) -> None:
        super().__init__(env)
        self.view = view
        self.transform = transform_of(view.transform)
        self.observation_space = self.space_of(view)

    @staticmethod
    def space_of(view) -> gym.spaces.Box:
        """The observation space of ``view``: the ``Box`` of its bounds, in float64."""
        low, high = np.array(view.bounds, dtype=float).T
        return gym.spaces.Box(low, high, dtype=np.float64)

    def observation(self, observation):
        """The view of gymnasium's ``observation``, by the view's compiled ``transform``."""
        return self.transform(np.asarray(observation), np.empty(len(self.view.bounds)))
