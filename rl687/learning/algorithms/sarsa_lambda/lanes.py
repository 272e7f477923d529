"""Batched Sarsa(λ) with accumulating traces (Sutton & Barto, 2018, §12.7), on the lane driver.

The loop of `rl687.learning.algorithms.sarsa_lambda.reference.sarsa_lambda_reference`, run
for many lanes at once by `rl687.learning.engine.driver`; a lane whose episode ends starts
the next one in the same iteration. φ(S) and φ(S′) are a ring of two slots
indexed by the batch's iteration count g: φ(S) of every lane in slot g mod 2,
φ(S′) written to slot g + 1.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rl687.learning.algorithms.sarsa_lambda.traces import accumulate_trace, traced_update
from rl687.learning.engine.driver import LaneAlgorithm
from rl687.learning.engine.lanes import FINISHED, LaneBatch, stop_diverged, uniform
from rl687.numerics.formulas import (
    diverged,
    dot,
    epsilon_at,
    epsilon_greedy_action,
    q_values,
    td_error,
)
from rl687.numerics.jit import compiled

SCHEDULE = ("epsilon", "epsilon_decay", "decay_every", "epsilon_min")


class SarsaLambdaAgent(NamedTuple):
    """The Sarsa(λ) agents of a batch's lanes: weights, traces, features and ε schedules."""

    alpha: np.ndarray  # (L, F), or (L, 1) when no lane scales its step sizes
    gamma: np.ndarray  # (L,) γ
    decay: np.ndarray  # (L,) γλ, the trace's decay per step
    w: np.ndarray  # (L, |A|, F): q̂(s, a, w) = w_a·φ(s)
    z: np.ndarray  # (L, |A|, F): the eligibility trace
    S: np.ndarray  # (2, L, F): φ(S) in slot g mod 2, φ(S′) in slot g + 1
    t: np.ndarray  # (L,) int64: steps of the current episode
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


def build(b: LaneBatch) -> SarsaLambdaAgent:
    """The agents of ``b``'s lanes at the start: w = z = 0, each lane's α, γ, λ and ε schedule."""
    L, F, nA = b.L, b.F, b.n_actions
    return SarsaLambdaAgent(
        alpha=b.step_sizes("alpha"),
        gamma=b.gamma.copy(),
        decay=np.array([c.gamma * c.lam for c in b.configs]),
        w=np.zeros((L, nA, F)),
        z=np.zeros((L, nA, F)),
        S=np.zeros((2, L, F)),
        t=np.zeros(L, dtype=np.int64),
        eps=np.zeros(L),
        random_ties=np.array([c.ties == "random" for c in b.configs]),
        q=np.empty(nA),
        **{k: np.array([getattr(c, k) for c in b.configs]) for k in SCHEDULE},
    )


def next_features(agent, g):
    """Ring slot g + 1: where iteration g puts φ(S′) of every lane."""
    return agent.S[(g + 1) % 2]


def episode_length(agent, i):
    """T of lane i's finished episode."""
    return agent.t[i]


@compiled(inline=True)
def choose(i, lanes, agent, phi):
    """A ε-greedy in lane i's state φ, and q̂(S, A, w)."""
    q = q_values(agent.w[i], phi, agent.q)
    u0 = uniform(lanes, i)
    u1 = uniform(lanes, i)
    a = epsilon_greedy_action(q, u0, u1, agent.eps[i], agent.random_ties[i])
    return a, q[a]


def start_lane(i, g, lanes, agent):
    """Start lane i's next episode, φ(S_0) in slot g + 1: its ε, z = 0, A_0, t = 0."""
    agent.eps[i] = epsilon_at(
        lanes.episode[i], agent.epsilon[i], agent.epsilon_decay[i], agent.decay_every[i],
        agent.epsilon_min[i],
    )  # fmt: skip
    agent.z[i] = 0.0
    lanes.action[i], _ = choose(i, lanes, agent, agent.S[(g + 1) % 2, i])
    agent.t[i], lanes.acting[i] = 0, True


def step(g, lanes, agent, reward, terminated, truncated):
    """One step of Sarsa(λ) in every lane that acted, after its environment has stepped.

        z ← γλ z + ∇q̂(S, A, w)                   (`accumulate_trace`)
        δ ← R + γ q̂(S′, A′, w) − q̂(S, A, w)       (`td_error`; 0 for q̂ at a terminal S′)
        w ← w + α δ z                             (`traced_update`)

    A′ ε-greedy in S′ unless S′ is terminal; refused (the lane `diverged`) when |δ|
    exceeds the divergence threshold. Returns a bit set of what needs Python: a
    finished episode, a diverged lane.
    """
    w, z, S = agent.w, agent.z, agent.S
    s, s_next = g % 2, (g + 1) % 2
    status = 0
    for i in range(w.shape[0]):
        if not lanes.acting[i]:
            continue
        lanes.steps[0] += 1
        lanes.G0[i] += reward[i]
        a, phi = lanes.action[i], S[s, i]
        accumulate_trace(z[i], agent.decay[i], a, phi)
        q_next = 0.0
        if not terminated[i]:
            lanes.action[i], q_next = choose(i, lanes, agent, S[s_next, i])
        delta = td_error(reward[i], agent.gamma[i], q_next, dot(w[i, a], phi))
        if diverged(delta):
            status |= stop_diverged(lanes, i)
            continue
        traced_update(w[i], delta, agent.alpha[i], z[i])
        agent.t[i] += 1
        if terminated[i] or truncated[i]:
            lanes.finished[i], lanes.acting[i] = True, False
            status |= FINISHED
    return status


SARSA_LAMBDA = LaneAlgorithm(
    agent=SarsaLambdaAgent,
    build=build,
    step=step,
    start_lane=start_lane,
    next_features=next_features,
    episode_length=episode_length,
    inline_step=True,
)


def run_sarsa_lambda_batch(lanes: list[tuple]) -> LaneBatch:
    """Run every (SarsaLambdaConfig, run) lane of ``lanes`` to its last episode."""
    return SARSA_LAMBDA.run(lanes)
