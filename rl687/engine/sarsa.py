"""Batched episodic semi-gradient n-step SARSA (Sutton & Barto, 2018, §10.2).

The loop of `rl687.agents.sarsa.sarsa_reference` run for many lanes at once. A
lane whose episode has ended (t >= T) spends its next n − 1 iterations on the
remaining updates τ = T − n + 1, …, T − 1 without stepping its environment, then
starts its next episode; all lanes do the same arithmetic on arrays, with
per-lane Python only at episode boundaries.
"""

from __future__ import annotations

import numpy as np

from rl687.agents.policies import (
    DIVERGENCE_THRESHOLD,
    epsilon_at,
    epsilon_greedy,
    linear_values,
    n_step_return,
)
from rl687.engine.lanes import LaneBatch

NEVER = np.iinfo(np.int64).max // 2


def run_sarsa_batch(lanes: list[tuple]) -> LaneBatch:
    """Run every (SarsaConfig, run) lane of ``lanes`` to its last episode."""
    b = LaneBatch(lanes, draws_per_decision=2)
    L, F, n, nA, idx = b.L, b.F, b.configs[0].n, b.n_actions, b.idx
    alpha = b.step_sizes("alpha")
    gamma_powers = b.gamma[:, None] ** np.arange(n + 1)
    w = np.zeros((L, nA, F))
    S = np.zeros((L, n + 1, F))  # φ(S_t), stored at t mod n + 1
    A = np.zeros((L, n + 1), dtype=np.int64)
    R = np.zeros((L, n + 1))
    t = np.zeros(L, dtype=np.int64)
    T = np.full(L, NEVER)
    terminated_at_T = np.zeros(L, dtype=bool)
    epsilon = np.zeros(L)
    k = np.arange(n)

    def start_episodes(lanes: np.ndarray) -> None:
        obs = b.env.reset_lanes(lanes)
        for i in lanes:
            c = b.configs[i]
            epsilon[i] = epsilon_at(int(b.episode[i]), c.epsilon, c.epsilon_decay,
                                    c.decay_every, c.epsilon_min)
        phi0 = b.features(obs[lanes])
        mask = np.zeros(L, dtype=bool)
        mask[lanes] = True
        u = b.u.take(mask)[lanes]
        S[lanes, 0] = phi0
        A[lanes, 0] = epsilon_greedy(linear_values(w[lanes], phi0), u, epsilon[lanes])
        t[lanes], T[lanes] = 0, NEVER

    start_episodes(idx)
    while b.active.any():
        active = b.active
        acting = active & (t < T)
        slot = (t + 1) % (n + 1)
        obs, reward, terminated, truncated = b.env.step(A[idx, t % (n + 1)], acting)
        phi = b.features(obs)
        b.steps += int(acting.sum())
        # writes of lanes in their tail land on slots no pending update reads
        R[idx, slot] = reward
        S[idx, slot] = phi
        b.G0 += np.where(acting, reward, 0.0)
        ended = acting & (terminated | truncated)
        T = np.where(ended, t + 1, T)
        terminated_at_T = np.where(ended, terminated, terminated_at_T)
        choose = acting & ~terminated
        A[idx, slot] = epsilon_greedy(linear_values(w, phi), b.u.take(choose), epsilon)

        tau = t - n + 1
        update = active & (tau >= 0)
        end = np.minimum(tau + n, T)
        window = np.where(k < (end - tau)[:, None], R[idx[:, None], (tau[:, None] + 1 + k) % (n + 1)], 0.0)
        G = n_step_return(window, gamma_powers[:, :n])
        bootstrap = ~((end == T) & terminated_at_T)
        bslot = end % (n + 1)
        q_boot = np.sum(w[idx, A[idx, bslot]] * S[idx, bslot], axis=-1)
        G = np.where(bootstrap, G + gamma_powers[idx, np.clip(end - tau, 0, n)] * q_boot, G)
        tslot = tau % (n + 1)
        a_tau, phi_tau = A[idx, tslot], S[idx, tslot]
        delta = G - np.sum(w[idx, a_tau] * phi_tau, axis=-1)
        bad = update & ~(np.abs(delta) <= DIVERGENCE_THRESHOLD)
        if bad.any():
            b.diverge(np.flatnonzero(bad))
            update &= ~bad
        delta = np.where(update, delta, 0.0)
        w[idx, a_tau] += (alpha * delta[:, None]) * phi_tau
        finished = update & (tau == T - 1)
        t += 1
        if finished.any():
            lanes = np.flatnonzero(finished)
            b.record(lanes, T[lanes])
            going = lanes[b.active[lanes]]
            if len(going):
                start_episodes(going)
    for i, r in enumerate(b.results):
        r.weights = {"w": w[i]}
    return b
