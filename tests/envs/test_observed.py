"""rl687.envs.observed: an environment seen through another of its observations."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rl687.envs import specs
from rl687.envs.observed import Observed


def test_acrobots_state_is_its_angles_from_cos_and_sin_and_its_two_velocities() -> None:
    view = specs.get("Acrobot-v1").observation("state")
    env = Observed(gym.make("Acrobot-v1"), view)
    inner = env.unwrapped
    assert env.observation_space.shape == (4,)
    assert np.array_equal(env.observation_space.high, [np.pi, np.pi, 4 * np.pi, 9 * np.pi])
    obs, _ = env.reset(seed=3)
    for t in range(200):
        seen = inner._get_ob()  # gymnasium's own six numbers for the same state
        angles = np.arctan2(seen[[1, 3]], seen[[0, 2]])
        assert np.allclose(obs[:2], angles, atol=1e-6), t
        assert np.array_equal(obs[2:], seen[4:].astype(np.float64)), t
        assert env.observation_space.contains(obs), t
        obs, _, terminated, truncated, _ = env.step(t % 3)
        if terminated or truncated:
            break
    env.close()
