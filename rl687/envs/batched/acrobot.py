"""Acrobot-v1 (Sutton, 1996; Sutton & Barto, 2018) as gymnasium 1.x defines it, batched.

One RK4 step of 0.2 s of the "book" dynamics under torque {−1, 0, +1}; angles
wrapped to [−π, π], velocities bounded by 4π and 9π; reward −1, 0 on reaching
−cos θ₁ − cos(θ₁ + θ₂) > 1 (terminated); truncated after 500 steps.
Observations are (cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂) in float32. The
arithmetic of `step` is gymnasium's ``AcrobotEnv.step``, operation for operation
(``tests/envs/test_batched.py`` steps both side by side).

Its declaration also offers the four-number state (θ₁, θ₂, θ̇₁, θ̇₂) of Sutton (1996)
and Konidaris et al. (2011) as an observation, ``state``, computed from gymnasium's
observation by `state_of`; `BatchedAcrobotState` computes it in its compiled steps.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from gymnasium.envs.classic_control.acrobot import AcrobotEnv

from rl687.envs.batched.base import Kernels
from rl687.envs.batched.squares import square_as_pow
from rl687.envs.batched.started import StartedBatch, reset_from_start
from rl687.numerics.jit import compiled

# Constants, as gymnasium's class defines them.
DT = 0.2
MAX_VEL_1, MAX_VEL_2 = 4 * math.pi, 9 * math.pi

#: 2.0 as data: Acrobot squares with pow(x, two) (`square_as_pow`), which a constant
#: 2.0 would let the compiler turn into x·x (not always the same number as pow's).
TWO = np.array([2.0])


class AcrobotArrays(NamedTuple):
    """A batch of Acrobot lanes as the compiled loops take it."""

    state: np.ndarray  # (L, 5) float64: θ₁, θ₂, θ̇₁, θ̇₂ and the last torque
    obs: np.ndarray  # (L, 6) float32, the observation
    elapsed: np.ndarray  # (L,) steps into the episode
    max_steps: int  # the time limit
    two: np.ndarray  # `TWO`
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    starts: np.ndarray  # (L, B, 10) start states, each followed by its first observation
    spos: np.ndarray  # (L,) how many of each lane's are used


@compiled(forceinline=True)
def _dsdt(theta1, theta2, dtheta1, dtheta2, a, two):
    """Gymnasium's ``AcrobotEnv._dsdt`` ("book" dynamics); squares as pow (`square_as_pow`)."""
    m1 = m2 = l1 = I1 = I2 = 1.0
    lc1 = lc2 = 0.5
    g = 9.8
    pi = math.pi
    cos, sin = math.cos, math.sin
    d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * cos(theta2)) + I1 + I2
    d2 = m2 * (lc2**2 + l1 * lc2 * cos(theta2)) + I2
    phi2 = m2 * lc2 * g * cos(theta1 + theta2 - pi / 2.0)
    phi1 = (
        -m2 * l1 * lc2 * square_as_pow(dtheta2, two) * sin(theta2)
        - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * sin(theta2)
        + (m1 * lc1 + m2 * l1) * g * cos(theta1 - pi / 2)
        + phi2
    )
    ddtheta2 = (
        a + d2 / d1 * phi1 - m2 * l1 * lc2 * square_as_pow(dtheta1, two) * sin(theta2) - phi2
    ) / (m2 * lc2**2 + I2 - square_as_pow(d2, two) / d1)
    ddtheta1 = -(d2 * ddtheta2 + phi1) / d1
    return dtheta1, dtheta2, ddtheta1, ddtheta2


@compiled(forceinline=True)
def _wrap(x, m, M):
    """Gymnasium's ``wrap``: add or subtract M − m until m <= x <= M."""
    diff = M - m
    while x > M:
        x = x - diff
    while x < m:
        x = x + diff
    return x


@compiled
def step(env, actions, mask):
    """Gymnasium's ``AcrobotEnv.step`` (``rk4`` over [0, dt], wrap, bound) in every lane.

    Every lane steps (``mask`` is not used); returns False, as nothing is drawn
    during a step.
    """
    state, obs, elapsed, max_steps, two = env.state, env.obs, env.elapsed, env.max_steps, env.two[0]
    reward, terminated, truncated = env.reward, env.terminated, env.truncated
    dt = DT
    dt2 = dt / 2.0
    for i in range(state.shape[0]):
        a = -1.0 if actions[i] == 0 else (0.0 if actions[i] == 1 else 1.0)
        y0, y1, y2, y3 = state[i, 0], state[i, 1], state[i, 2], state[i, 3]
        k1 = _dsdt(y0, y1, y2, y3, a, two)
        k2 = _dsdt(y0 + dt2 * k1[0], y1 + dt2 * k1[1], y2 + dt2 * k1[2], y3 + dt2 * k1[3], a, two)
        k3 = _dsdt(y0 + dt2 * k2[0], y1 + dt2 * k2[1], y2 + dt2 * k2[2], y3 + dt2 * k2[3], a, two)
        k4 = _dsdt(y0 + dt * k3[0], y1 + dt * k3[1], y2 + dt * k3[2], y3 + dt * k3[3], a, two)
        # each variable as gymnasium's rk4: y0 + dt / 6 (k1 + 2 k2 + 2 k3 + k4)
        th1 = y0 + dt / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        th2 = y1 + dt / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        dth1 = y2 + dt / 6.0 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
        dth2 = y3 + dt / 6.0 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
        th1, th2 = _wrap(th1, -math.pi, math.pi), _wrap(th2, -math.pi, math.pi)
        dth1 = min(max(dth1, -MAX_VEL_1), MAX_VEL_1)
        dth2 = min(max(dth2, -MAX_VEL_2), MAX_VEL_2)
        state[i, 0], state[i, 1], state[i, 2], state[i, 3], state[i, 4] = th1, th2, dth1, dth2, a
        done = -math.cos(th1) - math.cos(th2 + th1) > 1.0
        obs[i, 0], obs[i, 1] = math.cos(th1), math.sin(th1)
        obs[i, 2], obs[i, 3] = math.cos(th2), math.sin(th2)
        obs[i, 4], obs[i, 5] = dth1, dth2
        terminated[i] = done
        reward[i] = 0.0 if done else -1.0
        elapsed[i] += 1
        truncated[i] = elapsed[i] >= max_steps
    return False


@compiled(inline=True)
def observations(env):
    """The float32 observations (cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂), (L, 6)."""
    return env.obs


class BatchedAcrobot(StartedBatch):
    """Acrobot-v1, batched: lanes of `AcrobotArrays` stepped by `step`."""

    env_class = AcrobotEnv
    Arrays = AcrobotArrays
    kernels = Kernels(step, reset_from_start, observations)
    # views: set below, `BatchedAcrobotState`

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        super().__init__(rngs, max_episode_steps)
        self._setup_state(5, 6, self._draw_starts)  # θ₁, θ₂, θ̇₁, θ̇₂ and the torque

    @staticmethod
    def _draw_starts(rng: np.random.Generator, k: int) -> np.ndarray:
        """K start states s_0 ~ U(−0.1, 0.1)^4 in float32, each followed by its first observation.

        As gymnasium's, the first observation is computed in float32, from the
        float32 state; both are stored exactly in float64.
        """
        s = rng.uniform(low=-0.1, high=0.1, size=(k, 4)).astype(np.float32)
        c, si = np.cos(s[:, :2]), np.sin(s[:, :2])
        obs = np.stack([c[:, 0], si[:, 0], c[:, 1], si[:, 1], s[:, 2], s[:, 3]], axis=1)
        return np.concatenate([s, obs], axis=1).astype(np.float64)

    def kernel_args(self) -> AcrobotArrays:
        """The batch's arrays for the compiled loops."""
        return AcrobotArrays(
            self.state, self.obs, self.elapsed, self.max_episode_steps, TWO, self.reward,
            self.terminated, self.truncated, self._starts.buf, self._starts.pos,
        )  # fmt: skip


# -- the four-number state, as an observation ------------------------------------------------


@compiled(forceinline=True)
def state_of(obs, out):
    """The state (θ₁, θ₂, θ̇₁, θ̇₂) of an observation (cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂).

    θ = atan2(sin θ, cos θ) of the observation's float32 cosine and sine, read as float64,
    wrapped to [−π, π] as gymnasium's step wraps θ (`_wrap`; atan2's range is that
    already, so it leaves each as it is); θ̇₁, θ̇₂ as they are. Into ``out`` (float64).
    The one function the reference loops (`rl687.envs.observed.Observed`) and the compiled
    steps (`BatchedAcrobotState`) compute it by.
    """
    out[0] = _wrap(math.atan2(np.float64(obs[1]), np.float64(obs[0])), -math.pi, math.pi)
    out[1] = _wrap(math.atan2(np.float64(obs[3]), np.float64(obs[2])), -math.pi, math.pi)
    out[2] = obs[4]
    out[3] = obs[5]
    return out


class AcrobotStateArrays(NamedTuple):
    """A batch of Acrobot lanes observed by their state, as the compiled loops take it."""

    state: np.ndarray  # (L, 5) float64: θ₁, θ₂, θ̇₁, θ̇₂ and the last torque
    obs: np.ndarray  # (L, 6) float32, gymnasium's observation
    elapsed: np.ndarray  # (L,) steps into the episode
    max_steps: int  # the time limit
    two: np.ndarray  # `TWO`
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    starts: np.ndarray  # (L, B, 10) start states, each followed by its first observation
    spos: np.ndarray  # (L,) how many of each lane's are used
    observed: np.ndarray  # (L, 4) float64: `state_of` each observation, what the batch observes


@compiled
def step_observing_state(env, actions, mask):
    """`step`, then the state of each lane's observation (`state_of`) into ``env.observed``."""
    refill = step(env, actions, mask)
    for i in range(env.obs.shape[0]):
        state_of(env.obs[i], env.observed[i])
    return refill


@compiled(inline=True)
def reset_observing_state(env, i):
    """`reset_from_start` of lane i, then the state of its first observation, into ``observed``."""
    refill = reset_from_start(env, i)
    state_of(env.obs[i], env.observed[i])
    return refill


@compiled(inline=True)
def observed_state(env):
    """The state of every lane's observation, (L, 4) float64 (`state_of`)."""
    return env.observed


class BatchedAcrobotState(BatchedAcrobot):
    """Acrobot-v1 observed by its state (θ₁, θ₂, θ̇₁, θ̇₂), batched: `AcrobotStateArrays`.

    The dynamics, starts and observations of `BatchedAcrobot`; each observation's state
    (`state_of`) is what the batch observes.
    """

    Arrays = AcrobotStateArrays
    kernels = Kernels(step_observing_state, reset_observing_state, observed_state)
    _LANE_ARRAYS = ("state", "obs", "observed")

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        super().__init__(rngs, max_episode_steps)
        self.observed = np.zeros((self.n_lanes, 4))

    @property
    def observations(self) -> np.ndarray:
        """The state of every lane's observation, (L, 4) float64."""
        return self.observed

    def reset_lanes(self, lanes) -> np.ndarray:
        """Start each of ``lanes`` from its next start state; return `observations`."""
        obs = super().reset_lanes(lanes)
        for i in np.asarray(lanes, dtype=np.int64):
            state_of(obs[i], self.observed[i])
        return self.observed

    def kernel_args(self) -> AcrobotStateArrays:
        """The batch's arrays for the compiled loops."""
        return AcrobotStateArrays(*super().kernel_args(), self.observed)


BatchedAcrobot.views = {"state": BatchedAcrobotState}
