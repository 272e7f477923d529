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

import gymnasium as gym
import numpy as np

from rl687.envs.gridworld import GridWorld687Env


class BatchedCartPole:
    """CartPole-v1 (Barto, Sutton & Anderson, 1983) as gymnasium 1.x defines it, batched.

    Euler integration with τ = 0.02 s; reward +1 on every step, the terminating
    one included; terminated when |x| > 2.4 or |θ| > 12°; truncated after 500 steps.
    Observations are float32, as gymnasium returns them; the state is float64.
    """

    gravity, masscart, masspole, length, force_mag, tau = 9.8, 1.0, 0.1, 0.5, 10.0, 0.02
    total_mass = masspole + masscart
    polemass_length = masspole * length
    theta_threshold_radians = 12 * 2 * math.pi / 360
    x_threshold = 2.4

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        self.rngs = rngs
        self.n_lanes = len(rngs)
        self.n_actions = 2
        self.max_episode_steps = max_episode_steps
        self.state = np.zeros((4, self.n_lanes))  # rows x, ẋ, θ, θ̇
        self.elapsed = np.zeros(self.n_lanes, dtype=np.int64)
        self.obs = np.zeros((self.n_lanes, 4), dtype=np.float32)
        self.reward = np.ones(self.n_lanes)
        self._force = np.array([-self.force_mag, self.force_mag])

    def reset_lanes(self, lanes) -> np.ndarray:
        """Draw s_0 ~ U(−0.05, 0.05)^4 from each lane's generator."""
        for i in lanes:
            self.state[:, i] = self.rngs[i].uniform(low=-0.05, high=0.05, size=(4,))
            self.elapsed[i] = 0
            self.obs[i] = self.state[:, i]
        return self.obs

    def step(self, actions: np.ndarray, mask: np.ndarray | None = None):
        """Advance every lane by one Euler step under force ±10 N (``mask`` is not needed)."""
        x, x_dot, theta, theta_dot = self.state
        force = self._force[actions]
        costheta = np.cos(theta)
        sintheta = np.sin(theta)
        temp = (force + self.polemass_length * np.square(theta_dot) * sintheta) / self.total_mass
        thetaacc = (self.gravity * sintheta - costheta * temp) / (
            self.length * (4.0 / 3.0 - self.masspole * np.square(costheta) / self.total_mass)
        )
        xacc = temp - self.polemass_length * thetaacc * costheta / self.total_mass
        new = np.empty_like(self.state)
        np.add(x, self.tau * x_dot, out=new[0])
        np.add(x_dot, self.tau * xacc, out=new[1])
        np.add(theta, self.tau * theta_dot, out=new[2])
        np.add(theta_dot, self.tau * thetaacc, out=new[3])
        self.state = new
        terminated = (np.abs(new[0]) > self.x_threshold) | (
            np.abs(new[2]) > self.theta_threshold_radians
        )
        self.elapsed += 1
        truncated = self.elapsed >= self.max_episode_steps
        self.obs[:] = new.T
        return self.obs, self.reward, terminated, truncated

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        self.rngs = [self.rngs[i] for i in keep]
        self.n_lanes = len(keep)
        self.state, self.elapsed = self.state[:, keep], self.elapsed[keep]
        self.obs, self.reward = self.obs[keep], self.reward[keep]


class BatchedAcrobot:
    """Acrobot-v1 (Sutton, 1996; Sutton & Barto, 2018) as gymnasium 1.x defines it, batched.

    One RK4 step of 0.2 s of the "book" dynamics under torque {−1, 0, +1}; angles
    wrapped to [−π, π], velocities bounded by 4π and 9π; reward −1, 0 on reaching
    −cos θ₁ − cos(θ₁ + θ₂) > 1 (terminated); truncated after 500 steps.
    Observations are (cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂) in float32.
    """

    dt = 0.2
    LINK_LENGTH_1 = LINK_MASS_1 = LINK_MASS_2 = LINK_MOI = 1.0
    LINK_COM_POS_1 = LINK_COM_POS_2 = 0.5
    MAX_VEL_1, MAX_VEL_2 = 4 * math.pi, 9 * math.pi
    AVAIL_TORQUE = np.array([-1.0, 0.0, +1.0])

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        self.rngs = rngs
        self.n_lanes = len(rngs)
        self.n_actions = 3
        self.max_episode_steps = max_episode_steps
        self.state = np.zeros((self.n_lanes, 5))  # θ₁, θ₂, θ̇₁, θ̇₂ and the torque
        self.elapsed = np.zeros(self.n_lanes, dtype=np.int64)
        self.obs = np.zeros((self.n_lanes, 6), dtype=np.float32)
        # gymnasium squares scalars with ``x**2``, i.e. pow(); so does an array exponent
        self._two = np.full(self.n_lanes, 2.0)

    def reset_lanes(self, lanes) -> np.ndarray:
        """Draw s_0 ~ U(−0.1, 0.1)^4 in float32 from each lane's generator."""
        for i in lanes:
            s = self.rngs[i].uniform(low=-0.1, high=0.1, size=(4,)).astype(np.float32)
            self.state[i, :4] = s
            self.elapsed[i] = 0
            # the first observation is computed in float32, from the float32 state
            self.obs[i] = (np.cos(s[0]), np.sin(s[0]), np.cos(s[1]), np.sin(s[1]), s[2], s[3])
        return self.obs

    def _dsdt(self, s: np.ndarray):
        m1, m2 = self.LINK_MASS_1, self.LINK_MASS_2
        l1 = self.LINK_LENGTH_1
        lc1, lc2 = self.LINK_COM_POS_1, self.LINK_COM_POS_2
        I1 = I2 = self.LINK_MOI
        g = 9.8
        pi = math.pi
        cos, sin, two = np.cos, np.sin, self._two
        a = s[:, 4]
        theta1, theta2, dtheta1, dtheta2 = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
        d1 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * cos(theta2)) + I1 + I2
        d2 = m2 * (lc2**2 + l1 * lc2 * cos(theta2)) + I2
        phi2 = m2 * lc2 * g * cos(theta1 + theta2 - pi / 2.0)
        phi1 = (
            -m2 * l1 * lc2 * np.power(dtheta2, two) * sin(theta2)
            - 2 * m2 * l1 * lc2 * dtheta2 * dtheta1 * sin(theta2)
            + (m1 * lc1 + m2 * l1) * g * cos(theta1 - pi / 2)
            + phi2
        )
        ddtheta2 = (
            a + d2 / d1 * phi1 - m2 * l1 * lc2 * np.power(dtheta1, two) * sin(theta2) - phi2
        ) / (m2 * lc2**2 + I2 - np.power(d2, two) / d1)
        ddtheta1 = -(d2 * ddtheta2 + phi1) / d1
        out = np.empty_like(s)
        out[:, 0], out[:, 1], out[:, 2], out[:, 3], out[:, 4] = (
            dtheta1,
            dtheta2,
            ddtheta1,
            ddtheta2,
            0.0,
        )
        return out

    def step(self, actions: np.ndarray, mask: np.ndarray | None = None):
        """Advance every lane by one RK4 step (gymnasium's ``rk4`` over [0, dt])."""
        y0 = self.state
        y0[:, 4] = self.AVAIL_TORQUE[actions]
        dt = self.dt
        dt2 = dt / 2.0
        k1 = self._dsdt(y0)
        k2 = self._dsdt(y0 + dt2 * k1)
        k3 = self._dsdt(y0 + dt2 * k2)
        k4 = self._dsdt(y0 + dt * k3)
        ns = y0 + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        for j in (0, 1):
            ns[:, j] = _wrap(ns[:, j], -math.pi, math.pi)
        ns[:, 2] = np.minimum(np.maximum(ns[:, 2], -self.MAX_VEL_1), self.MAX_VEL_1)
        ns[:, 3] = np.minimum(np.maximum(ns[:, 3], -self.MAX_VEL_2), self.MAX_VEL_2)
        self.state = ns
        th1, th2 = ns[:, 0], ns[:, 1]
        terminated = -np.cos(th1) - np.cos(th2 + th1) > 1.0
        obs = self.obs
        obs[:, 0], obs[:, 1] = np.cos(th1), np.sin(th1)
        obs[:, 2], obs[:, 3] = np.cos(th2), np.sin(th2)
        obs[:, 4], obs[:, 5] = ns[:, 2], ns[:, 3]
        self.elapsed += 1
        truncated = self.elapsed >= self.max_episode_steps
        return obs, np.where(terminated, 0.0, -1.0), terminated, truncated

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        self.rngs = [self.rngs[i] for i in keep]
        self.n_lanes = len(keep)
        self.state, self.elapsed = self.state[keep], self.elapsed[keep]
        self.obs, self._two = self.obs[keep], self._two[keep]


def _wrap(x: np.ndarray, m: float, M: float) -> np.ndarray:
    """Gymnasium's ``wrap``: add or subtract M − m until m <= x <= M."""
    diff = M - m
    while np.any(x > M):
        x = np.where(x > M, x - diff, x)
    while np.any(x < m):
        x = np.where(x < m, x + diff, x)
    return x


class BatchedGridWorld:
    """The 687-GridWorld, batched: one uniform per lane and step picks the next cell.

    The next cell is the first s' with u < Σ_{x <= s'} P(x | s, a), the rule of
    `GridWorld687Env.step`; reward R(s'); terminated on the goal.
    """

    def __init__(
        self, rngs: list[np.random.Generator], max_episode_steps: int = 500, block: int = 1024
    ) -> None:
        env = GridWorld687Env()
        self.P_cumsum = env.P_cumsum
        self.R = env.R
        self.terminal = env.terminal
        self.start = 0
        self.rngs = rngs
        self.n_lanes = len(rngs)
        self.n_actions = 4
        self.max_episode_steps = max_episode_steps
        self.s = np.zeros(self.n_lanes, dtype=np.int64)
        self.elapsed = np.zeros(self.n_lanes, dtype=np.int64)
        self._u = UniformBuffer(rngs, block, draws_per_step=1)
        self._all = np.ones(self.n_lanes, dtype=bool)

    def reset_lanes(self, lanes) -> np.ndarray:
        """Put each of ``lanes`` on the start cell (no random draw, as the env)."""
        for i in lanes:
            self.s[i] = self.start
            self.elapsed[i] = 0
        return self.s

    def step(self, actions: np.ndarray, mask: np.ndarray | None = None):
        """Sample s' ~ P(· | s, a) in every lane; only lanes in ``mask`` use up a uniform."""
        u = self._u.take(self._all if mask is None else mask)[:, 0]
        cdf = self.P_cumsum[self.s, actions]
        self.s = np.argmax(cdf > u[:, None], axis=1)
        self.elapsed += 1
        truncated = self.elapsed >= self.max_episode_steps
        return self.s, self.R[self.s], self.terminal[self.s], truncated

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        self.rngs = [self.rngs[i] for i in keep]
        self.n_lanes = len(keep)
        self.s, self.elapsed, self._all = self.s[keep], self.elapsed[keep], self._all[keep]
        self._u.compact(keep)


class UniformBuffer:
    """Per-lane blocks of U[0, 1) draws, consumed in order as the generator would give them.

    ``rng.random(k)`` returns the same numbers as k calls of ``rng.random()``, so
    drawing a block ahead and handing it out ``draws_per_step`` at a time gives each
    lane exactly its generator's sequence, with Python only when a block runs out.
    """

    def __init__(self, rngs: list[np.random.Generator], block: int, draws_per_step: int) -> None:
        self.rngs = rngs
        self.k = draws_per_step
        self.block = block - block % draws_per_step
        self.buf = np.stack([r.random(self.block) for r in rngs]).reshape(len(rngs), -1, self.k)
        self.pos = np.zeros(len(rngs), dtype=np.int64)
        self._lanes = np.arange(len(rngs))

    def take(self, mask: np.ndarray) -> np.ndarray:
        """Return the next ``draws_per_step`` uniforms of every lane, advancing ``mask`` lanes."""
        u = self.buf[self._lanes, self.pos]
        self.pos += mask
        full = self.pos == self.buf.shape[1]
        if np.count_nonzero(full):
            for i in np.flatnonzero(full):
                self.buf[i] = self.rngs[i].random(self.block).reshape(-1, self.k)
                self.pos[i] = 0
        return u

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        self.rngs = [self.rngs[i] for i in keep]
        self.buf, self.pos = self.buf[keep], self.pos[keep]
        self._lanes = np.arange(len(keep))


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
