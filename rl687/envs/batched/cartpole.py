"""CartPole-v1 (Barto, Sutton & Anderson, 1983) as gymnasium 1.x defines it, batched.

Euler integration with τ = 0.02 s; reward +1 on every step, the terminating one
included; terminated when |x| > 2.4 or |θ| > 12°; truncated after 500 steps.
Observations are float32, as gymnasium returns them; the state (x, ẋ, θ, θ̇) is
float64. The arithmetic of `step` is gymnasium's ``CartPoleEnv.step``, operation
for operation (``tests/envs/test_batched.py`` steps both side by side).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from gymnasium.envs.classic_control.cartpole import CartPoleEnv

from rl687.envs.batched.base import Kernels
from rl687.envs.batched.started import StartedBatch, reset_from_start
from rl687.numerics.jit import compiled

# Physical constants, as gymnasium's class defines them.
GRAVITY, MASSCART, MASSPOLE, LENGTH, FORCE_MAG, TAU = 9.8, 1.0, 0.1, 0.5, 10.0, 0.02
TOTAL_MASS = MASSPOLE + MASSCART
POLEMASS_LENGTH = MASSPOLE * LENGTH
THETA_THRESHOLD_RADIANS = 12 * 2 * math.pi / 360
X_THRESHOLD = 2.4


class CartPoleArrays(NamedTuple):
    """A batch of CartPole lanes as the compiled loops take it."""

    state: np.ndarray  # (L, 4) float64 (x, ẋ, θ, θ̇)
    obs: np.ndarray  # (L, 4) float32, the observation
    elapsed: np.ndarray  # (L,) steps into the episode
    max_steps: int  # the time limit
    reward: np.ndarray  # (L,) always 1
    terminated: np.ndarray
    truncated: np.ndarray
    starts: np.ndarray  # (L, B, 8) start states, each followed by itself as the observation
    spos: np.ndarray  # (L,) how many of each lane's are used


@compiled
def step(env, actions, mask):
    """Gymnasium's ``CartPoleEnv.step`` (Euler) in every lane, operation for operation.

    Every lane steps (``mask`` is not used); returns False, as nothing is drawn
    during a step.
    """
    state, obs, elapsed, max_steps = env.state, env.obs, env.elapsed, env.max_steps
    terminated, truncated = env.terminated, env.truncated
    for i in range(state.shape[0]):
        x, x_dot, theta, theta_dot = state[i, 0], state[i, 1], state[i, 2], state[i, 3]
        force = FORCE_MAG if actions[i] == 1 else -FORCE_MAG
        costheta = math.cos(theta)
        sintheta = math.sin(theta)
        temp = (force + POLEMASS_LENGTH * (theta_dot * theta_dot) * sintheta) / TOTAL_MASS
        thetaacc = (GRAVITY * sintheta - costheta * temp) / (
            LENGTH * (4.0 / 3.0 - MASSPOLE * (costheta * costheta) / TOTAL_MASS)
        )
        xacc = temp - POLEMASS_LENGTH * thetaacc * costheta / TOTAL_MASS
        x = x + TAU * x_dot
        x_dot = x_dot + TAU * xacc
        theta = theta + TAU * theta_dot
        theta_dot = theta_dot + TAU * thetaacc
        state[i, 0], state[i, 1], state[i, 2], state[i, 3] = x, x_dot, theta, theta_dot
        obs[i, 0], obs[i, 1], obs[i, 2], obs[i, 3] = x, x_dot, theta, theta_dot
        terminated[i] = abs(x) > X_THRESHOLD or abs(theta) > THETA_THRESHOLD_RADIANS
        elapsed[i] += 1
        truncated[i] = elapsed[i] >= max_steps
    return False


@compiled(inline=True)
def observations(env):
    """The float32 observations (x, ẋ, θ, θ̇), (L, 4)."""
    return env.obs


class BatchedCartPole(StartedBatch):
    """CartPole-v1, batched: lanes of `CartPoleArrays` stepped by `step`."""

    env_class = CartPoleEnv
    Arrays = CartPoleArrays
    kernels = Kernels(step, reset_from_start, observations)

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        super().__init__(rngs, max_episode_steps)
        self.reward[:] = 1.0
        self._setup_state(4, 4, self._draw_starts)

    @staticmethod
    def _draw_starts(rng: np.random.Generator, k: int) -> np.ndarray:
        """K start states s_0 ~ U(−0.05, 0.05)^4, each followed by itself as the observation."""
        s = rng.uniform(low=-0.05, high=0.05, size=(k, 4))
        return np.concatenate([s, s], axis=1)

    def kernel_args(self) -> CartPoleArrays:
        """The batch's arrays for the compiled loops."""
        return CartPoleArrays(
            self.state, self.obs, self.elapsed, self.max_episode_steps, self.reward,
            self.terminated, self.truncated, self._starts.buf, self._starts.pos,
        )  # fmt: skip
