"""Batched one-step actor-critic (Sutton & Barto, 2018, §13.5).

The loop of `rl687.agents.actor_critic.actor_critic_reference` run for many lanes
at once; a lane whose episode ends starts the next one in the same iteration.
"""

from __future__ import annotations

import numpy as np

from rl687.agents.policies import (
    DIVERGENCE_THRESHOLD,
    actor_step,
    linear_values,
    sample_categorical,
    softmax,
)
from rl687.engine.lanes import LaneBatch


def run_actor_critic_batch(lanes: list[tuple]) -> LaneBatch:
    """Run every (ActorCriticConfig, run) lane of ``lanes`` to its last episode."""
    b = LaneBatch(lanes, draws_per_decision=1)
    L, F, nA, idx = b.L, b.F, b.n_actions, b.idx
    alpha_w = b.step_sizes("alpha_w")
    alpha_theta = b.step_sizes("alpha_theta")
    sigma = np.array([c.sigma for c in b.configs])
    w = np.zeros((L, F))
    theta = np.zeros((L, nA, F))
    I = np.ones(L)
    t = np.zeros(L, dtype=np.int64)
    phi = b.features(b.env.reset_lanes(idx)).copy()

    while b.active.any():
        active = b.active
        pi = softmax(linear_values(theta, phi), sigma)
        A = sample_categorical(pi, b.u.take(active)[:, 0])
        obs, R, terminated, truncated = b.env.step(A, active)
        b.steps += int(active.sum())
        phi_next = b.features(obs)
        v_next = np.where(terminated, 0.0, np.sum(w * phi_next, axis=-1))
        delta = R + b.gamma * v_next - np.sum(w * phi, axis=-1)
        bad = active & ~(np.abs(delta) <= DIVERGENCE_THRESHOLD)
        if bad.any():
            b.diverge(np.flatnonzero(bad))
        delta = np.where(b.active, delta, 0.0)
        w += (alpha_w * delta[:, None]) * phi
        theta += actor_step(pi, A, I * delta, sigma)[:, :, None] * (alpha_theta * phi)[:, None, :]
        I = b.gamma * I
        b.G0 += np.where(b.active, R, 0.0)
        t += 1
        phi = phi_next
        ended = b.active & (terminated | truncated)
        if ended.any():
            lanes = np.flatnonzero(ended)
            going = b.record(lanes, t[lanes])
            if len(going):
                obs = b.env.reset_lanes(going)
                phi = phi.copy()
                phi[going] = b.features(obs[going])
                I[going], t[going] = 1.0, 0
    for i, r in enumerate(b.results):
        r.weights = {"w": w[i], "theta": theta[i]}
    return b
