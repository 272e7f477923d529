"""Batched episodic semi-gradient n-step SARSA (Sutton & Barto, 2018, §10.2), on the lane driver.

The loop of `rl687.learning.algorithms.sarsa.reference.sarsa_reference`, run for many lanes at once
by `rl687.learning.engine.driver`. A lane whose episode has ended (t >= T) spends its
next n − 1 iterations on the remaining updates τ = T − n + 1, …, T − 1 without
stepping its environment, then starts its next episode.

Lanes may differ in n. The stores of S_t, A_t, R_t are rings of N + 1 slots
(N the largest n) indexed by the batch's iteration count g rather than by each
lane's own t: a lane at time t in iteration g keeps time u in slot
(g − t + u) mod (N + 1). Then S_{t+1} goes to slot g + 1 in every lane at once,
and S_τ (τ = t − n + 1) is read from slot g + 1 − n of each lane.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rl687.learning.engine.driver import LaneAlgorithm
from rl687.learning.engine.lanes import FINISHED, LaneBatch, stop_diverged, uniform
from rl687.numerics.formulas import (
    diverged,
    dot,
    epsilon_at,
    epsilon_greedy_action,
    n_step_return,
    q_values,
    semi_gradient_update,
)
from rl687.numerics.jit import compiled

NEVER = np.iinfo(np.int64).max // 4
SCHEDULE = ("epsilon", "epsilon_decay", "decay_every", "epsilon_min")


class SarsaAgent(NamedTuple):
    """The n-step SARSA agents of a batch's lanes: weights, stores and ε schedules."""

    n: np.ndarray  # (L,) int64
    alpha: np.ndarray  # (L, F), or (L, 1) when no lane scales its step sizes
    gamma_powers: np.ndarray  # (L, N + 1): γ^0, γ^1, …
    w: np.ndarray  # (L, |A|, F): q̂(s, a, w) = w_a·φ(s)
    S: np.ndarray  # (N + 1, L, F): φ(S_u), slot first so that one slot is one (L, F) block
    A: np.ndarray  # (L, N + 1) int64: A_u
    R: np.ndarray  # (L, N + 1): R_u
    Q: np.ndarray  # (L, N + 1): q̂(S_u, A_u, w) with w as it was when A_u was chosen
    t: np.ndarray  # (L,) int64
    T: np.ndarray  # (L,) int64, NEVER until the episode ends
    terminal_T: np.ndarray  # (L,) bool: did the episode end by termination
    eps: np.ndarray  # (L,) ε of the lane's current episode
    epsilon: np.ndarray  # (L,) the ε schedule (`epsilon_at`)
    epsilon_decay: np.ndarray
    decay_every: np.ndarray
    epsilon_min: np.ndarray
    random_ties: np.ndarray  # (L,) bool: ties between greedy actions broken at random
    q: np.ndarray  # (|A|,) room for one state's action values

    RINGS = ("S",)
    SHARED = ("q",)
    WEIGHTS = ("w",)


def build(b: LaneBatch) -> SarsaAgent:
    """The agents of ``b``'s lanes at the start: w = 0, and each lane's n, α, γ and ε schedule."""
    L, F, nA = b.L, b.F, b.n_actions
    n1 = max(c.n for c in b.configs) + 1
    per_lane = {k: np.array([getattr(c, k) for c in b.configs]) for k in ("n", *SCHEDULE)}
    return SarsaAgent(
        alpha=b.step_sizes("alpha"),
        gamma_powers=b.gamma[:, None] ** np.arange(n1),
        w=np.zeros((L, nA, F)),
        S=np.zeros((n1, L, F)),
        A=np.zeros((L, n1), dtype=np.int64),
        R=np.zeros((L, n1)),
        Q=np.zeros((L, n1)),
        t=np.zeros(L, dtype=np.int64),
        T=np.full(L, NEVER),
        terminal_T=np.zeros(L, dtype=bool),
        eps=np.zeros(L),
        random_ties=np.array([c.ties == "random" for c in b.configs]),
        q=np.empty(nA),
        **per_lane,
    )


def next_features(agent, g):
    """Ring slot g + 1 of φ: where iteration g puts φ(S_{t+1}) of every lane."""
    return agent.S[(g + 1) % agent.S.shape[0]]


def episode_length(agent, i):
    """T of lane i's finished episode."""
    return agent.T[i]


@compiled(inline=True)
def choose(i, lanes, agent, phi, s):
    """A ε-greedy in lane i's state φ (`epsilon_greedy_action`), stored as A and q̂ in slot s."""
    q = q_values(agent.w[i], phi, agent.q)
    u0 = uniform(lanes, i)
    u1 = uniform(lanes, i)
    a = epsilon_greedy_action(q, u0, u1, agent.eps[i], agent.random_ties[i])
    agent.A[i, s], agent.Q[i, s], lanes.action[i] = a, q[a], a


def start_lane(i, g, lanes, agent):
    """Start lane i's episode, φ(S_0) in ring slot g + 1: its ε, A_0, t = 0 and T = ∞."""
    s = (g + 1) % agent.S.shape[0]
    agent.eps[i] = epsilon_at(
        lanes.episode[i], agent.epsilon[i], agent.epsilon_decay[i], agent.decay_every[i],
        agent.epsilon_min[i],
    )  # fmt: skip
    choose(i, lanes, agent, agent.S[s, i], s)
    agent.t[i], agent.T[i], lanes.acting[i] = 0, NEVER, True


def step(g, lanes, agent, reward, terminated, truncated):
    """One iteration of n-step SARSA in every lane, after its environment has stepped.

    For a lane that acted: store R_{t+1} (S_{t+1} is in slot g + 1 already), note
    T = t + 1 if the episode ended, and choose A_{t+1} ε-greedily unless S_{t+1} is
    terminal. Then, if τ = t − n + 1 >= 0, the update of time τ:

        G ← G_{τ:τ+n}                                          (`n_step_return`)
        w_{A_τ} ← w_{A_τ} + α [G − q̂(S_τ, A_τ, w)] φ(S_τ),      (`semi_gradient_update`)

    refused (the lane `diverged`) when |G − q̂| exceeds the divergence threshold.
    Returns a bit set of what needs Python: a finished episode, a diverged lane.
    """
    n, w, S, A, R, Q, t, T = agent.n, agent.w, agent.S, agent.A, agent.R, agent.Q, agent.t, agent.T
    terminal_T, active, acting = agent.terminal_T, lanes.active, lanes.acting
    n1 = S.shape[0]
    s_next = (g + 1) % n1
    status = 0
    for i in range(n.shape[0]):
        if not active[i]:
            continue
        ti, Ti, ni = t[i], T[i], n[i]  # read once: a store to any array could be one of them
        if acting[i]:
            lanes.steps[0] += 1
            R[i, s_next] = reward[i]
            lanes.G0[i] += reward[i]
            if terminated[i] or truncated[i]:
                Ti = ti + 1
                T[i], terminal_T[i] = Ti, terminated[i]
            if not terminated[i]:
                choose(i, lanes, agent, S[s_next, i], s_next)
        if ti >= ni - 1:
            s_tau = s_next - ni if s_next >= ni else s_next - ni + n1  # (g + 1 − n) mod (N + 1)
            m = max(min(Ti - ti + ni - 1, ni), 0)
            bootstrap = ti + 1 < Ti or not terminal_T[i]
            q_boot = 0.0
            if bootstrap:
                b = s_tau + m if s_tau + m < n1 else s_tau + m - n1  # (τ + m) mod (N + 1)
                # after T, w has changed since A_T was chosen: q̂ is computed afresh
                q_boot = dot(w[i, A[i, b]], S[b, i]) if ti >= Ti else Q[i, b]
            G = n_step_return(R[i], s_tau, m, agent.gamma_powers[i], bootstrap, q_boot)
            w_a, phi = w[i, A[i, s_tau]], S[s_tau, i]
            delta = G - dot(w_a, phi)
            if diverged(delta):
                status |= stop_diverged(lanes, i)
                continue
            semi_gradient_update(w_a, delta, agent.alpha[i], phi)
            if ti + 2 - ni == Ti:  # τ = T − 1 was the last update
                lanes.finished[i] = True
                status |= FINISHED
        t[i] = ti + 1
        acting[i] = ti + 1 < Ti
    return status


SARSA = LaneAlgorithm(
    agent=SarsaAgent,
    build=build,
    step=step,
    start_lane=start_lane,
    next_features=next_features,
    episode_length=episode_length,
    inline_step=True,
)


def run_sarsa_batch(lanes: list[tuple]) -> LaneBatch:
    """Run every (SarsaConfig, run) lane of ``lanes`` to its last episode."""
    return SARSA.run(lanes)
