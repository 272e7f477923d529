"""Batched environments: many independent copies stepped as numpy arrays.

Each copy (a *lane*) keeps its own generator, so what happens in a lane does not
depend on which other lanes share the batch. CartPole-v1, Acrobot-v1 and the
687-GridWorld are re-expressed as array code whose arithmetic is gymnasium's own,
operation for operation (``tests/test_batched_envs.py`` steps them side by side
with gymnasium from the same states with the same actions); any other
environment with ``Discrete`` actions runs through gymnasium's vector API.

Every batched environment has the same small interface:

``reset_lanes(lanes)``
    start a new episode in each of ``lanes`` (an index array) and return the
    observations of the whole batch;
``step(actions, mask)``
    step every lane (``mask``: the lanes whose step counts) and return
    ``(obs, reward, terminated, truncated)``, each with a leading lane axis;
    ``truncated`` is the time limit of the registered env.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import gymnasium as gym
import numpy as np

from rl687.envs.gridworld import GridWorld687Env
from rl687.jit import compiled
from rl687.rng import StartBuffer, UniformBuffer


class NativeEnv(NamedTuple):
    """A natively batched environment's arrays, as the compiled loops take them.

    Fields an environment has no use for hold small placeholders of the right type,
    so that every environment gives the compiled loops the same types.
    """

    kind: int  # CARTPOLE, ACROBOT or GRIDWORLD
    state: np.ndarray  # (L, k) float64 continuous state
    cells: np.ndarray  # (L,) int64: the GridWorld's cell, its observation
    elapsed: np.ndarray  # (L,) steps into the episode
    max_steps: int  # the time limit
    P_cumsum: np.ndarray  # the GridWorld's model: cumulative P(s' | s, a)
    R: np.ndarray  # and R(s')
    terminal: np.ndarray
    ubuf: np.ndarray  # the GridWorld's uniforms, (L, B, 1), and how many of each lane's are used
    upos: np.ndarray
    two: np.ndarray  # [2.0], see `_TWO`
    obs: np.ndarray  # (L, d) float32 observations of CartPole and Acrobot
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    starts: np.ndarray  # (L, B, k + d) start states and first observations, and how many used
    spos: np.ndarray


class _NativeBatch:
    """What the natively batched environments share: lanes, time limit, one step's results."""

    KIND: int

    def _setup(self, rngs: list[np.random.Generator], max_episode_steps: int, n_actions: int):
        self.rngs = rngs
        self.n_lanes = len(rngs)
        self.n_actions = n_actions
        self.max_episode_steps = max_episode_steps
        self.elapsed = np.zeros(self.n_lanes, dtype=np.int64)
        self.reward = np.zeros(self.n_lanes)
        self.terminated = np.zeros(self.n_lanes, dtype=bool)
        self.truncated = np.zeros(self.n_lanes, dtype=bool)

    def step(self, actions: np.ndarray, mask: np.ndarray | None = None):
        """Step every lane (the GridWorld: those in ``mask``) with `step_native`."""
        mask = np.ones(self.n_lanes, dtype=bool) if mask is None else mask
        if step_native(self.kernel_args(), actions, mask):
            self.refill()
        return self.observations, self.reward, self.terminated, self.truncated

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        self.rngs = [self.rngs[i] for i in keep]
        self.n_lanes = len(keep)
        for name in ("elapsed", "reward", "terminated", "truncated", *self._LANE_ARRAYS):
            setattr(self, name, getattr(self, name)[keep])


class _StartedBatch(_NativeBatch):
    """CartPole and Acrobot: a float64 state, float32 observations, start states drawn ahead."""

    _LANE_ARRAYS = ("state", "obs")

    def _setup_state(self, state_width: int, obs_width: int, draw) -> None:
        self.state = np.zeros((self.n_lanes, state_width))
        self.obs = np.zeros((self.n_lanes, obs_width), dtype=np.float32)
        self._starts = StartBuffer(self.rngs, draw)

    @property
    def observations(self) -> np.ndarray:
        """The float32 observations of every lane."""
        return self.obs

    def reset_lanes(self, lanes) -> np.ndarray:
        """Start each of ``lanes`` from its next start state (see `StartBuffer`)."""
        lanes = np.asarray(lanes, dtype=np.int64)
        start = self._starts.take(lanes)
        d = self.obs.shape[1]
        self.state[lanes, : start.shape[1] - d] = start[:, :-d]
        self.elapsed[lanes] = 0
        self.obs[lanes] = start[:, -d:]
        return self.obs

    def refill(self) -> None:
        """Draw new blocks of start states for the lanes that have used theirs up."""
        self._starts.refill()

    def kernel_args(self) -> NativeEnv:
        """The batch's arrays for the compiled loops."""
        L = self.n_lanes
        return NativeEnv(
            self.KIND, self.state, np.zeros(L, dtype=np.int64), self.elapsed,
            self.max_episode_steps, np.zeros((1, 1, 1)), np.zeros(1), np.zeros(1, dtype=bool),
            np.zeros((L, 1, 1)), np.zeros(L, dtype=np.int64), _TWO, self.obs, self.reward,
            self.terminated, self.truncated, self._starts.buf, self._starts.pos,
        )  # fmt: skip

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        super().compact(keep)
        self._starts.compact(keep)


class BatchedCartPole(_StartedBatch):
    """CartPole-v1 (Barto, Sutton & Anderson, 1983) as gymnasium 1.x defines it, batched.

    Euler integration with τ = 0.02 s; reward +1 on every step, the terminating
    one included; terminated when |x| > 2.4 or |θ| > 12°; truncated after 500 steps.
    Observations are float32, as gymnasium returns them; the state (x, ẋ, θ, θ̇) is float64.
    """

    KIND = 0
    gravity, masscart, masspole, length, force_mag, tau = 9.8, 1.0, 0.1, 0.5, 10.0, 0.02
    total_mass = masspole + masscart
    polemass_length = masspole * length
    theta_threshold_radians = 12 * 2 * math.pi / 360
    x_threshold = 2.4

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        self._setup(rngs, max_episode_steps, n_actions=2)
        self.reward[:] = 1.0
        self._setup_state(4, 4, self._draw_starts)

    @staticmethod
    def _draw_starts(rng: np.random.Generator, k: int) -> np.ndarray:
        """K start states s_0 ~ U(−0.05, 0.05)^4, each followed by itself as the observation."""
        s = rng.uniform(low=-0.05, high=0.05, size=(k, 4))
        return np.concatenate([s, s], axis=1)


class BatchedAcrobot(_StartedBatch):
    """Acrobot-v1 (Sutton, 1996; Sutton & Barto, 2018) as gymnasium 1.x defines it, batched.

    One RK4 step of 0.2 s of the "book" dynamics under torque {−1, 0, +1}; angles
    wrapped to [−π, π], velocities bounded by 4π and 9π; reward −1, 0 on reaching
    −cos θ₁ − cos(θ₁ + θ₂) > 1 (terminated); truncated after 500 steps.
    Observations are (cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂) in float32.
    """

    KIND = 1
    dt = 0.2
    LINK_LENGTH_1 = LINK_MASS_1 = LINK_MASS_2 = LINK_MOI = 1.0
    LINK_COM_POS_1 = LINK_COM_POS_2 = 0.5
    MAX_VEL_1, MAX_VEL_2 = 4 * math.pi, 9 * math.pi

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        self._setup(rngs, max_episode_steps, n_actions=3)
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


# Physical constants, as gymnasium's classes define them.
_CP = BatchedCartPole
_CP_GRAVITY, _CP_MASSPOLE, _CP_TOTAL_MASS = _CP.gravity, _CP.masspole, _CP.total_mass
_CP_LENGTH, _CP_POLEMASS_LENGTH = _CP.length, _CP.polemass_length
_CP_FORCE_MAG, _CP_TAU = _CP.force_mag, _CP.tau
_CP_THETA_LIMIT, _CP_X_LIMIT = _CP.theta_threshold_radians, _CP.x_threshold


@compiled
def _cartpole_step(state, actions, elapsed, max_steps, obs, terminated, truncated):
    """Gymnasium's ``CartPoleEnv.step`` (Euler) lane by lane, operation for operation."""
    for i in range(state.shape[0]):
        x, x_dot, theta, theta_dot = state[i, 0], state[i, 1], state[i, 2], state[i, 3]
        force = _CP_FORCE_MAG if actions[i] == 1 else -_CP_FORCE_MAG
        costheta = math.cos(theta)
        sintheta = math.sin(theta)
        temp = (force + _CP_POLEMASS_LENGTH * (theta_dot * theta_dot) * sintheta) / _CP_TOTAL_MASS
        thetaacc = (_CP_GRAVITY * sintheta - costheta * temp) / (
            _CP_LENGTH * (4.0 / 3.0 - _CP_MASSPOLE * (costheta * costheta) / _CP_TOTAL_MASS)
        )
        xacc = temp - _CP_POLEMASS_LENGTH * thetaacc * costheta / _CP_TOTAL_MASS
        x = x + _CP_TAU * x_dot
        x_dot = x_dot + _CP_TAU * xacc
        theta = theta + _CP_TAU * theta_dot
        theta_dot = theta_dot + _CP_TAU * thetaacc
        state[i, 0], state[i, 1], state[i, 2], state[i, 3] = x, x_dot, theta, theta_dot
        obs[i, 0], obs[i, 1], obs[i, 2], obs[i, 3] = x, x_dot, theta, theta_dot
        terminated[i] = abs(x) > _CP_X_LIMIT or abs(theta) > _CP_THETA_LIMIT
        elapsed[i] += 1
        truncated[i] = elapsed[i] >= max_steps


_AB = BatchedAcrobot
_AB_DT, _AB_MAX_VEL_1, _AB_MAX_VEL_2 = _AB.dt, _AB.MAX_VEL_1, _AB.MAX_VEL_2


@compiled(inline=True)
def _acrobot_dsdt(theta1, theta2, dtheta1, dtheta2, a, two):
    """Gymnasium's ``AcrobotEnv._dsdt`` ("book" dynamics); ``x**two`` is pow(), as there."""
    m1 = m2 = l1 = I1 = I2 = 1.0
    lc1 = lc2 = 0.5
    g = 9.8
    pi = math.pi
    cos, sin = math.cos, math.sin
    d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * cos(theta2)) + I1 + I2
    d2 = m2 * (lc2**2 + l1 * lc2 * cos(theta2)) + I2
    phi2 = m2 * lc2 * g * cos(theta1 + theta2 - pi / 2.0)
    phi1 = (
        -m2 * l1 * lc2 * dtheta2**two * sin(theta2)
        - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * sin(theta2)
        + (m1 * lc1 + m2 * l1) * g * cos(theta1 - pi / 2)
        + phi2
    )
    ddtheta2 = (a + d2 / d1 * phi1 - m2 * l1 * lc2 * dtheta1**two * sin(theta2) - phi2) / (
        m2 * lc2**2 + I2 - d2**two / d1
    )
    ddtheta1 = -(d2 * ddtheta2 + phi1) / d1
    return dtheta1, dtheta2, ddtheta1, ddtheta2


@compiled(inline=True)
def _wrap(x, m, M):
    """Gymnasium's ``wrap``: add or subtract M − m until m <= x <= M."""
    diff = M - m
    while x > M:
        x = x - diff
    while x < m:
        x = x + diff
    return x


@compiled
def _acrobot_step(state, actions, elapsed, max_steps, two, obs, reward, terminated, truncated):
    """Gymnasium's ``AcrobotEnv.step`` (``rk4`` over [0, dt], wrap, bound) lane by lane."""
    dt = _AB_DT
    dt2 = dt / 2.0
    for i in range(state.shape[0]):
        a = -1.0 if actions[i] == 0 else (0.0 if actions[i] == 1 else 1.0)
        y0, y1, y2, y3 = state[i, 0], state[i, 1], state[i, 2], state[i, 3]
        k1 = _acrobot_dsdt(y0, y1, y2, y3, a, two)
        k2 = _acrobot_dsdt(
            y0 + dt2 * k1[0], y1 + dt2 * k1[1], y2 + dt2 * k1[2], y3 + dt2 * k1[3], a, two
        )
        k3 = _acrobot_dsdt(
            y0 + dt2 * k2[0], y1 + dt2 * k2[1], y2 + dt2 * k2[2], y3 + dt2 * k2[3], a, two
        )
        k4 = _acrobot_dsdt(
            y0 + dt * k3[0], y1 + dt * k3[1], y2 + dt * k3[2], y3 + dt * k3[3], a, two
        )
        ns = np.empty(4)
        for j, yj in enumerate((y0, y1, y2, y3)):
            ns[j] = yj + dt / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j])
        ns[0] = _wrap(ns[0], -math.pi, math.pi)
        ns[1] = _wrap(ns[1], -math.pi, math.pi)
        ns[2] = min(max(ns[2], -_AB_MAX_VEL_1), _AB_MAX_VEL_1)
        ns[3] = min(max(ns[3], -_AB_MAX_VEL_2), _AB_MAX_VEL_2)
        for j in range(4):
            state[i, j] = ns[j]
        state[i, 4] = a
        th1, th2 = ns[0], ns[1]
        done = -math.cos(th1) - math.cos(th2 + th1) > 1.0
        obs[i, 0], obs[i, 1] = math.cos(th1), math.sin(th1)
        obs[i, 2], obs[i, 3] = math.cos(th2), math.sin(th2)
        obs[i, 4], obs[i, 5] = ns[2], ns[3]
        terminated[i] = done
        reward[i] = 0.0 if done else -1.0
        elapsed[i] += 1
        truncated[i] = elapsed[i] >= max_steps


class BatchedGridWorld(_NativeBatch):
    """The 687-GridWorld, batched: one uniform per lane and step picks the next cell.

    The next cell is the first s' with u < Σ_{x <= s'} P(x | s, a), the rule of
    `GridWorld687Env.step`; reward R(s'); terminated on the goal.
    """

    KIND = 2
    _LANE_ARRAYS = ("s",)

    def __init__(
        self, rngs: list[np.random.Generator], max_episode_steps: int = 500, block: int = 8192
    ) -> None:
        env = GridWorld687Env()
        self.P_cumsum = env.P_cumsum
        self.R = env.R
        self.terminal = env.terminal
        self.start = 0
        self._setup(rngs, max_episode_steps, n_actions=4)
        self.s = np.zeros(self.n_lanes, dtype=np.int64)
        self._u = UniformBuffer(rngs, block, draws_per_step=1)

    @property
    def observations(self) -> np.ndarray:
        """The cell of every lane."""
        return self.s

    def reset_lanes(self, lanes) -> np.ndarray:
        """Put each of ``lanes`` on the start cell (no random draw, as the env)."""
        lanes = np.asarray(lanes, dtype=np.int64)
        self.s[lanes] = self.start
        self.elapsed[lanes] = 0
        return self.s

    def refill(self) -> None:
        """Draw new blocks of uniforms for the lanes that have used theirs up."""
        self._u.refill()

    def kernel_args(self) -> NativeEnv:
        """The batch's arrays for the compiled loops."""
        L, u = self.n_lanes, self._u
        return NativeEnv(
            self.KIND, np.zeros((L, 1)), self.s, self.elapsed, self.max_episode_steps,
            self.P_cumsum, self.R, self.terminal, u.buf, u.pos, _TWO,
            np.zeros((L, 1), dtype=np.float32), self.reward, self.terminated, self.truncated,
            np.zeros((L, 1, 2)), np.zeros(L, dtype=np.int64),
        )  # fmt: skip

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        super().compact(keep)
        self._u.compact(keep)


#: Kinds of natively batched environment, `NativeEnv.kind`.
CARTPOLE, ACROBOT, GRIDWORLD = BatchedCartPole.KIND, BatchedAcrobot.KIND, BatchedGridWorld.KIND

#: 2.0 as data: Acrobot squares with pow(x, two), which a constant 2.0 would let
#: the compiler turn into x·x (not always the same number as pow's).
_TWO = np.array([2.0])


@compiled
def _gridworld_step(
    s, actions, mask, P_cumsum, R, terminal, ubuf, upos, elapsed, max_steps,
    reward, terminated, truncated,
):  # fmt: skip
    """`GridWorld687Env.step` in each lane of ``mask``: s' = the first cell with u < cdf(s').

    As the env (``argmax`` of ``cdf > u``), cell 0 if there is none. Returns True
    when some lane's block of uniforms is used up.
    """
    refill = False
    for i in range(s.shape[0]):
        if not mask[i]:
            continue
        k = upos[i]
        u = ubuf[i, k, 0]
        upos[i] = k + 1
        refill |= k + 1 == ubuf.shape[1]
        cdf = P_cumsum[s[i], actions[i]]
        nxt = 0
        for x in range(cdf.shape[0]):
            if cdf[x] > u:
                nxt = x
                break
        s[i] = nxt
        reward[i], terminated[i] = R[nxt], terminal[nxt]
        elapsed[i] += 1
        truncated[i] = elapsed[i] >= max_steps
    return refill


@compiled
def step_native(env, actions, mask):
    """Step a natively batched environment, given as its `NativeEnv` ``env``.

    Every lane of CartPole and Acrobot steps; of the GridWorld, those in ``mask``.
    Returns True when the GridWorld's uniforms of some lane are used up.
    """
    if env.kind == CARTPOLE:
        _cartpole_step(
            env.state, actions, env.elapsed, env.max_steps, env.obs, env.terminated,
            env.truncated,
        )  # fmt: skip
        return False
    if env.kind == ACROBOT:
        _acrobot_step(
            env.state, actions, env.elapsed, env.max_steps, env.two[0], env.obs, env.reward,
            env.terminated, env.truncated,
        )  # fmt: skip
        return False
    return _gridworld_step(
        env.cells, actions, mask, env.P_cumsum, env.R, env.terminal, env.ubuf, env.upos,
        env.elapsed, env.max_steps, env.reward, env.terminated, env.truncated,
    )  # fmt: skip


@compiled(inline=True)
def reset_native(env, i):
    """`reset_lanes` of lane i; True when its block of start states is used up.

    CartPole and Acrobot take their next start state and first observation from
    the `StartBuffer`; the GridWorld starts on cell 0.
    """
    env.elapsed[i] = 0
    if env.kind == GRIDWORLD:
        env.cells[i] = 0
        return False
    k = env.spos[i]
    start, d = env.starts[i, k], env.obs.shape[1]
    width = start.shape[0] - d
    for j in range(width):
        env.state[i, j] = start[j]
    for j in range(d):
        env.obs[i, j] = start[width + j]
    env.spos[i] = k + 1
    return k + 1 == env.starts.shape[1]


class BatchedGymVector:
    """Any gymnasium environment with ``Discrete`` actions, as a `gymnasium.vector.SyncVectorEnv`.

    Autoreset is disabled: lane i's copy is seeded once with ``seeds[i]`` and reset
    on its own (``reset_mask``) when its lane starts an episode. Only the lanes in
    ``mask`` are stepped, one copy at a time, so that a lane finishing the updates
    of its last episode leaves its copy untouched, as the reference loop does.
    """

    def __init__(self, env_id: str, seeds: list[int]) -> None:
        self.vec = gym.vector.SyncVectorEnv(
            [lambda: gym.make(env_id) for _ in seeds],
            autoreset_mode=gym.vector.AutoresetMode.DISABLED,
        )
        self.n_lanes = len(seeds)
        self.n_actions = int(self.vec.single_action_space.n)
        self._seeds = list(seeds)
        self.obs = None
        self.reward = np.zeros(self.n_lanes)
        self.terminated = np.zeros(self.n_lanes, dtype=bool)
        self.truncated = np.zeros(self.n_lanes, dtype=bool)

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

    def step(self, actions: np.ndarray, mask: np.ndarray | None = None):
        """Step the copies in ``mask`` (all by default); the others keep their last result."""
        lanes = range(self.n_lanes) if mask is None else np.flatnonzero(mask)
        for i in lanes:
            o, r, te, tr, _ = self.vec.envs[i].step(int(actions[i]))
            self.obs[i], self.reward[i], self.terminated[i], self.truncated[i] = o, r, te, tr
        return self.obs, self.reward, self.terminated, self.truncated


#: Batched versions of environments, by gymnasium entry point.
NATIVE = {
    "gymnasium.envs.classic_control.cartpole:CartPoleEnv": BatchedCartPole,
    "gymnasium.envs.classic_control.acrobot:AcrobotEnv": BatchedAcrobot,
    "rl687.envs.gridworld:GridWorld687Env": BatchedGridWorld,
}


def native_class(env_id: str):
    """The batched class for ``env_id`` (None if it runs through the vector API).

    Any id registered with one of the entry points of `NATIVE` and no extra
    arguments qualifies, with its own time limit (CartPole-v0's 200 steps, say).
    """
    spec = gym.spec(env_id)
    return None if spec.kwargs else NATIVE.get(spec.entry_point)


def make_batched(env_id: str, env_seeds: list[int]):
    """Return the batched version of ``env_id`` with lane i's env stream seeded by env_seeds[i].

    A lane's generator is ``np.random.default_rng(seed)``: the generator that
    gymnasium's ``env.reset(seed=seed)`` gives the env itself.
    """
    cls = native_class(env_id)
    if cls is None:
        return BatchedGymVector(env_id, env_seeds)
    steps = gym.spec(env_id).max_episode_steps
    return cls([np.random.default_rng(s) for s in env_seeds], steps)
