"""Batched one-step actor-critic (Sutton & Barto, 2018, §13.5).

The loop of `rl687.agents.actor_critic.actor_critic_reference`, run for many
lanes at once; a lane whose episode ends starts the next one in the same
iteration. Per-lane Python runs only at episode boundaries.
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
    L, F, nA = b.L, b.F, b.n_actions
    lane = {
        "alpha_w": b.step_sizes("alpha_w"),
        "alpha_theta": b.step_sizes("alpha_theta"),
        "sigma": np.array([c.sigma for c in b.configs]),
        "w": np.zeros((L, F)),
        "theta": np.zeros((L, nA, F)),
        "I": np.ones(L),
        "t": np.zeros(L, dtype=np.int64),
        "phi": b.features(b.env.reset_lanes(b.idx)),
        "phi_next": np.zeros((L, F)),
    }

    while np.count_nonzero(b.active):
        w, theta, phi, sigma, I = lane["w"], lane["theta"], lane["phi"], lane["sigma"], lane["I"]
        active = b.active
        pi = softmax(linear_values(theta, phi), sigma)
        A = sample_categorical(pi, b.u.take(active)[:, 0])
        obs, R, terminated, truncated = b.env.step(A, active)
        b.steps += int(np.count_nonzero(active))
        phi_next = b.features(obs, out=lane["phi_next"])
        v_next = np.where(terminated, 0.0, np.add.reduce(w * phi_next, axis=-1))
        delta = R + b.gamma * v_next - np.add.reduce(w * phi, axis=-1)
        bad = active & ~(np.abs(delta) <= DIVERGENCE_THRESHOLD)
        if np.count_nonzero(bad):
            i = np.flatnonzero(bad)
            b.diverge(i)
            b.keep_weights(i, w=w, theta=theta)
        delta = np.where(b.active, delta, 0.0)
        w += (lane["alpha_w"] * delta[:, None]) * phi
        theta += (
            actor_step(pi, A, I * delta, sigma)[:, :, None]
            * (lane["alpha_theta"] * phi)[:, None, :]
        )
        lane["I"] = b.gamma * I
        b.G0 += R * b.active
        lane["t"] += 1
        # S ← S': swap the two feature buffers
        lane["phi"], lane["phi_next"] = phi_next, phi
        ended = b.active & (terminated | truncated)
        if np.count_nonzero(ended):
            pos = np.flatnonzero(ended)
            going = b.record(pos, lane["t"][pos])
            b.keep_weights(pos[~b.active[pos]], w=w, theta=theta)
            if len(going):
                obs = b.env.reset_lanes(going)
                lane["phi"][going] = b.features(obs[going])
                lane["I"][going], lane["t"][going] = 1.0, 0
            compacted = b.compact(lane, {})
            if compacted is not None:
                lane, _ = compacted
    return b
