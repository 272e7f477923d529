"""Any gymnasium environment with ``Discrete`` actions, batched through gymnasium's vector API.

Not native: it is stepped from Python, one iteration of the engine at a time.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rl687.envs.batched.base import BatchedEnv
from rl687.envs.observed import Observed


class BatchedGymVector(BatchedEnv):
    """Any gymnasium environment with ``Discrete`` actions, as a `gymnasium.vector.SyncVectorEnv`.

    Autoreset is disabled: lane i's copy is seeded once with ``seeds[i]`` and reset
    on its own (``reset_mask``) when its lane starts an episode. Only the lanes in
    ``mask`` are stepped, one copy at a time, so that a lane finishing the updates
    of its last episode leaves its copy untouched, as the reference loop does.
    `close` closes the vector environment and its copies; the batch that opened
    it (`rl687.learning.engine.lanes.LaneBatch`) does so when its run ends
    (`rl687.learning.engine.driver.drive`). With ``view`` (an
    `rl687.envs.specs.Observation`), each copy is seen through it (`Observed`).
    """

    def __init__(self, env_id: str, seeds: list[int], view=None) -> None:
        self.env_id = env_id

        def make() -> gym.Env:
            env = gym.make(env_id)
            return env if view is None else Observed(env, view)

        self.vec = gym.vector.SyncVectorEnv(
            [make for _ in seeds], autoreset_mode=gym.vector.AutoresetMode.DISABLED
        )
        self.single_observation_space = self.vec.single_observation_space
        self.single_action_space = self.vec.single_action_space
        self.n_lanes = len(seeds)
        self._seeds = list(seeds)
        self.obs = None
        self.reward = np.zeros(self.n_lanes)
        self.terminated = np.zeros(self.n_lanes, dtype=bool)
        self.truncated = np.zeros(self.n_lanes, dtype=bool)

    @property
    def observations(self) -> np.ndarray:
        """The last observation of every copy (None before the first `reset_lanes`)."""
        return self.obs

    def reset_lanes(self, lanes) -> np.ndarray:
        """Reset the copies in ``lanes``; the first reset of the batch seeds every copy."""
        mask = np.zeros(self.n_lanes, dtype=bool)
        mask[np.asarray(lanes, dtype=np.int64)] = True
        if self.obs is None:
            self.obs, _ = self.vec.reset(seed=self._seeds)
            self.obs = np.array(self.obs)
            return self.obs
        obs, _ = self.vec.reset(options={"reset_mask": mask})
        self.obs[mask] = obs[mask]
        return self.obs

    def refill(self) -> None:
        """Nothing to draw: each copy draws from its own generator as it goes."""
        return None

    def step(self, actions: np.ndarray, mask: np.ndarray | None = None) -> tuple:
        """Step the copies in ``mask`` (all by default); the others keep their last result."""
        lanes = range(self.n_lanes) if mask is None else np.flatnonzero(mask)
        for i in lanes:
            o, r, te, tr, _ = self.vec.envs[i].step(int(actions[i]))
            self.obs[i], self.reward[i], self.terminated[i], self.truncated[i] = o, r, te, tr
        return self.obs, self.reward, self.terminated, self.truncated

    def close(self) -> None:
        """Close the vector environment, and with it every lane's copy."""
        self.vec.close()
        super().close()
