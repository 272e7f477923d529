"""Batched episodic semi-gradient n-step SARSA (Sutton & Barto, 2018, §10.2).

The loop of `rl687.agents.sarsa.sarsa_reference`, run for many lanes at once. A
lane whose episode has ended (t >= T) spends its next n − 1 iterations on the
remaining updates τ = T − n + 1, …, T − 1 without stepping its environment, then
starts its next episode. Per-lane Python runs only at episode boundaries.

Lanes may differ in n. The stores of S_t, A_t, R_t are rings of N + 1 slots
(N the largest n) indexed by the batch's iteration count g rather than by each
lane's own t: a lane at time t in iteration g keeps time u in slot
(g − t + u) mod (N + 1). Then S_{t+1} goes to slot g + 1 in every lane at once,
and S_τ (τ = t − n + 1) is read from slot g + 1 − n of each lane.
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

NEVER = np.iinfo(np.int64).max // 4
SCHEDULE = ("epsilon", "epsilon_decay", "decay_every", "epsilon_min")


def run_sarsa_batch(lanes: list[tuple]) -> LaneBatch:
    """Run every (SarsaConfig, run) lane of ``lanes`` to its last episode."""
    b = LaneBatch(lanes, draws_per_decision=2)
    L, F, nA = b.L, b.F, b.n_actions
    N = max(c.n for c in b.configs)
    n1 = N + 1
    alpha = b.step_sizes("alpha")
    lane = {
        "alpha": alpha,
        "gamma_powers": b.gamma[:, None] ** np.arange(n1),
        "n": np.array([c.n for c in b.configs]),
        "w": np.zeros((L, nA, F)),
        "A": np.zeros((L, n1), dtype=np.int64),  # A_u
        "R": np.zeros((L, n1)),  # R_u
        "Q": np.zeros((L, n1)),  # q̂(S_u, A_u, w) with w as it was when A_u was chosen
        "t": np.zeros(L, dtype=np.int64),
        "T": np.full(L, NEVER),
        "terminal_T": np.zeros(L, dtype=bool),  # did the episode end by termination
        "action": np.zeros(L, dtype=np.int64),  # A_t, the next action to take
        "eps": np.zeros(L),  # ε of the lane's current episode
        **{k: np.array([getattr(c, k) for c in b.configs]) for k in SCHEDULE},
    }
    # φ(S_u), slot first so that one slot is a contiguous (L, F) block
    ring = {"S": np.zeros((n1, L, F))}
    k = np.arange(N)
    g = 0

    def start_episodes(pos: np.ndarray) -> None:
        """Begin the next episode of lanes ``pos``: S_0 and A_0 go to slot g + 1."""
        obs = b.env.reset_lanes(pos)
        eps = lane["eps"]
        eps[pos] = epsilon_at(b.episode[pos], *(lane[k][pos] for k in SCHEDULE))
        phi0 = b.features(obs[pos])
        mask = np.zeros(b.L, dtype=bool)
        mask[pos] = True
        q0 = linear_values(lane["w"][pos], phi0)
        a0 = epsilon_greedy(q0, b.u.take(mask)[pos], eps[pos])
        s = (g + 1) % n1
        ring["S"][s, pos], lane["A"][pos, s] = phi0, a0
        lane["Q"][pos, s] = q0[np.arange(len(pos)), a0]
        lane["action"][pos], lane["t"][pos], lane["T"][pos] = a0, 0, NEVER

    start_episodes(b.idx)
    g = 1
    while np.count_nonzero(b.active):
        w, S, A, R, Q = lane["w"], ring["S"], lane["A"], lane["R"], lane["Q"]
        t, T, idx = lane["t"], lane["T"], b.idx
        n = lane["n"]
        s_next = (g + 1) % n1
        s_tau = (g + 1 - n) % n1
        active = b.active
        acting = active & (t < T)
        obs, reward, terminated, truncated = b.env.step(lane["action"], acting)
        b.steps += int(np.count_nonzero(acting))
        phi = b.features(obs, out=S[s_next])
        # a lane in its tail writes slots that no pending update reads
        R[:, s_next] = reward
        b.G0 += reward * acting
        ended = acting & (terminated | truncated)
        if np.count_nonzero(ended):
            T[ended] = t[ended] + 1
            lane["terminal_T"][ended] = terminated[ended]
        choose = acting & ~terminated
        q = linear_values(w, phi)
        a_next = epsilon_greedy(q, b.u.take(choose), lane["eps"])
        A[:, s_next] = a_next
        Q[:, s_next] = q[idx, a_next]
        lane["action"] = a_next

        # the update of time τ = t − n + 1, with m = min(τ + n, T) − τ rewards in G
        update = active & (t >= n - 1)
        m = np.maximum(np.minimum(T - t + n - 1, n), 0)  # (0 for lanes no longer active)
        window = np.where(k < m[:, None], R[idx[:, None], (s_tau[:, None] + 1 + k) % n1], 0.0)
        G = n_step_return(window, lane["gamma_powers"][:, :N])
        bootstrap = (t + 1 < T) | ~lane["terminal_T"]
        b_slot = (s_tau + m) % n1
        q_boot = Q[idx, b_slot]
        stale = update & bootstrap & (t >= T)  # w has changed since A_T was chosen
        if np.count_nonzero(stale):
            i = np.flatnonzero(stale)
            q_boot[i] = np.add.reduce(w[i, A[i, b_slot[i]]] * S[b_slot[i], i], axis=-1)
        G = np.where(bootstrap, G + lane["gamma_powers"][idx, m] * q_boot, G)
        a_tau, phi_tau = A[idx, s_tau], S[s_tau, idx]
        w_tau = w[idx, a_tau]
        delta = G - np.add.reduce(w_tau * phi_tau, axis=-1)
        bad = update & ~(np.abs(delta) <= DIVERGENCE_THRESHOLD)
        if np.count_nonzero(bad):
            i = np.flatnonzero(bad)
            b.diverge(i)
            b.keep_weights(i, w=w)
            update &= ~bad
        delta = np.where(update, delta, 0.0)
        w[idx, a_tau] = w_tau + (lane["alpha"] * delta[:, None]) * phi_tau
        finished = update & (t + 2 - n == T)  # τ = T − 1 was the last update
        t += 1
        if np.count_nonzero(finished):
            pos = np.flatnonzero(finished)
            going = b.record(pos, T[pos])
            b.keep_weights(pos[~b.active[pos]], w=w)
            if len(going):
                start_episodes(going)
            compacted = b.compact(lane, ring)
            if compacted is not None:
                lane, ring = compacted
        g += 1
    return b
