"""MountainCar-v0 (Moore, 1990; Sutton & Barto, 2018, §10.1) as gymnasium 1.x defines it, batched.

Under the action a ∈ {0, 1, 2} (push left, none, push right),

    v_{t+1} = clip(v_t + (a − 1) · 0.001 + cos(3 x_t) · (−0.0025), −0.07, 0.07)
    x_{t+1} = clip(x_t + v_{t+1}, −1.2, 0.6),

and v_{t+1} = 0 when the car hits the left wall (x_{t+1} = −1.2 with v_{t+1} < 0).
Reward −1 on every step, the terminating one included; terminated when
x ≥ 0.5 with v ≥ 0 (``goal_position``, ``goal_velocity``); truncated after 200
steps. A start is x_0 ~ U(−0.6, −0.4), v_0 = 0. The state (x, v) is float64,
the observation its float32 copy, as gymnasium returns it. The arithmetic of
`step` is gymnasium's ``MountainCarEnv.step``, operation for operation
(``tests/envs/test_batched.py`` steps both side by side).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from gymnasium.envs.classic_control.mountain_car import MountainCarEnv

from rl687.envs.batched.base import Kernels
from rl687.envs.batched.started import StartedBatch, reset_from_start
from rl687.numerics.jit import compiled

# Constants, as gymnasium's class defines them (``goal_velocity`` at its default).
MIN_POSITION, MAX_POSITION, MAX_SPEED = -1.2, 0.6, 0.07
GOAL_POSITION, GOAL_VELOCITY = 0.5, 0.0
FORCE, GRAVITY = 0.001, 0.0025


class MountainCarArrays(NamedTuple):
    """A batch of MountainCar lanes as the compiled loops take it."""

    state: np.ndarray  # (L, 2) float64 (x, v)
    obs: np.ndarray  # (L, 2) float32, the observation
    elapsed: np.ndarray  # (L,) steps into the episode
    max_steps: int  # the time limit
    reward: np.ndarray  # (L,) always −1
    terminated: np.ndarray
    truncated: np.ndarray
    starts: np.ndarray  # (L, B, 4) start states, each followed by its observation
    spos: np.ndarray  # (L,) how many of each lane's are used


@compiled
def step(env, actions, mask):
    """Gymnasium's ``MountainCarEnv.step`` in every lane, operation for operation.

    ``velocity += (action − 1) · force + cos(3 · position) · (−gravity)`` adds the
    sum of the two terms to v, as Python's ``+=`` does; each ``np.clip`` of one
    number is a max then a min. Every lane steps (``mask`` is not used); returns
    False, as nothing is drawn during a step.
    """
    state, obs, elapsed, max_steps = env.state, env.obs, env.elapsed, env.max_steps
    terminated, truncated = env.terminated, env.truncated
    for i in range(state.shape[0]):
        position, velocity = state[i, 0], state[i, 1]
        push = (actions[i] - 1) * FORCE
        velocity = velocity + (push + math.cos(3 * position) * (-GRAVITY))
        velocity = min(max(velocity, -MAX_SPEED), MAX_SPEED)
        position = position + velocity
        position = min(max(position, MIN_POSITION), MAX_POSITION)
        if position == MIN_POSITION and velocity < 0:
            velocity = 0.0
        state[i, 0], state[i, 1] = position, velocity
        obs[i, 0], obs[i, 1] = position, velocity
        terminated[i] = position >= GOAL_POSITION and velocity >= GOAL_VELOCITY
        elapsed[i] += 1
        truncated[i] = elapsed[i] >= max_steps
    return False


@compiled(inline=True)
def observations(env):
    """The float32 observations (x, v), (L, 2)."""
    return env.obs


class BatchedMountainCar(StartedBatch):
    """MountainCar-v0, batched: lanes of `MountainCarArrays` stepped by `step`."""

    env_class = MountainCarEnv
    Arrays = MountainCarArrays
    kernels = Kernels(step, reset_from_start, observations)

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 200) -> None:
        super().__init__(rngs, max_episode_steps)
        self.reward[:] = -1.0
        self._setup_state(2, 2, self._draw_starts)

    @staticmethod
    def _draw_starts(rng: np.random.Generator, k: int) -> np.ndarray:
        """K start states (x_0 ~ U(−0.6, −0.4), v_0 = 0), each followed by its observation.

        The observation is the float32 state, stored exactly in float64.
        """
        s = np.zeros((k, 2))
        s[:, 0] = rng.uniform(low=-0.6, high=-0.4, size=k)
        return np.concatenate([s, s.astype(np.float32)], axis=1)

    def kernel_args(self) -> MountainCarArrays:
        """The batch's arrays for the compiled loops."""
        return MountainCarArrays(
            self.state, self.obs, self.elapsed, self.max_episode_steps, self.reward,
            self.terminated, self.truncated, self._starts.buf, self._starts.pos,
        )  # fmt: skip
