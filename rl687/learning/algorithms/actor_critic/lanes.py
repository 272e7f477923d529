"""Batched one-step actor-critic (Sutton & Barto, 2018, §13.5), on the lane driver.

The loop of `rl687.learning.algorithms.actor_critic.reference.actor_critic_reference`, run for many
lanes at once by `rl687.learning.engine.driver`; a lane whose episode ends starts the
next one in the same iteration.

φ(S) and φ(S′) are two arrays, ``phi0`` and ``phi1``, that swap roles at each
iteration: iteration g puts φ(S′) in ``phi0`` if g is even, else in ``phi1``
(`next_features`), and reads φ(S) from the other. (Two arrays, not two halves
of one: their rows would lie a power of two apart.)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rl687.learning.engine.driver import LaneAlgorithm
from rl687.learning.engine.lanes import FINISHED, LaneBatch, stop_diverged, uniform
from rl687.numerics.formulas import (
    actor_step,
    actor_update,
    add_scaled_dots,
    diverged,
    dot,
    q_values,
    semi_gradient_update,
    softmax_action,
    td_error,
)
from rl687.numerics.jit import borrowed, compiled


class ActorCriticAgent(NamedTuple):
    """The one-step actor-critic agents of a batch's lanes: critic, actor and their step sizes."""

    alpha_w: np.ndarray  # (L, F), or (L, 1) when no lane scales its step sizes
    alpha_theta: np.ndarray  # (L, F) or (L, 1)
    gamma: np.ndarray  # (L,)
    sigma: np.ndarray  # (L,) the softmax temperature
    w: np.ndarray  # (L, F): v̂(s, w) = w·φ(s)
    theta: np.ndarray  # (L, |A|, F): preferences θ_a·φ(s)
    I: np.ndarray  # (L,) γ^t
    t: np.ndarray  # (L,) int64
    pi: np.ndarray  # (L, |A|): π(·|S_t, θ) of the action taken
    v: np.ndarray  # (L,) v̂(S_t, w)
    phi0: np.ndarray  # (L, F): φ(S) or φ(S′), see `next_features`
    phi1: np.ndarray  # (L, F)
    work: np.ndarray  # (3, 1 + |A|): room for the actor's steps, the one pass's steps and values

    SHARED = ("work",)
    WEIGHTS = ("w", "theta")


def build(b: LaneBatch) -> ActorCriticAgent:
    """The agents of ``b``'s lanes at the start: w = 0, θ = 0, and each lane's α^w, α^θ, γ, σ."""
    L, F, nA = b.L, b.F, b.n_actions
    return ActorCriticAgent(
        alpha_w=b.step_sizes("alpha_w"),
        alpha_theta=b.step_sizes("alpha_theta"),
        gamma=b.gamma.copy(),
        sigma=np.array([c.sigma for c in b.configs], dtype=float),
        w=np.zeros((L, F)),
        theta=np.zeros((L, nA, F)),
        I=np.ones(L),
        t=np.zeros(L, dtype=np.int64),
        pi=np.zeros((L, nA)),
        v=np.zeros(L),
        phi0=np.zeros((L, F)),
        phi1=np.zeros((L, F)),
        work=np.empty((3, 1 + nA)),
    )


@compiled(inline=True)
def next_features(agent, g):
    """Where iteration g puts φ(S′) of every lane: ``phi0`` if g is even, else ``phi1``."""
    return agent.phi0 if g % 2 == 0 else agent.phi1


def episode_length(agent, i):
    """T of lane i's finished episode: its steps t."""
    return agent.t[i]


@compiled(inline=True)
def choose(i, h, lanes, agent):
    """A ~ π(·|S, θ) in lane i from its preferences h (`softmax_action`)."""
    lanes.action[i] = softmax_action(h, agent.sigma[i], uniform(lanes, i), agent.pi[i])


@compiled(inline=True)
def act(i, lanes, agent, phi):
    """v̂(S, w) into v[i], and A ~ π(·|S, θ), in lane i whose φ(S) is phi[i]."""
    h = agent.work[0, : agent.theta.shape[1]]
    agent.v[i] = dot(agent.w[i], phi[i])
    q_values(agent.theta[i], phi[i], h)
    choose(i, h, lanes, agent)


def start_lane(i, g, lanes, agent):
    """Start lane i's next episode, φ(S_0) in place: I = 1, t = 0, v̂(S_0, w) and A_0."""
    agent.I[i], agent.t[i], lanes.acting[i] = 1.0, 0, True
    act(i, lanes, agent, next_features(agent, g))


def step(g, lanes, agent, R, terminated, truncated):
    """One step of one-step actor-critic in every lane that acted, after its environment stepped.

    In each lane:

        δ ← R + γ v̂(S', w) − v̂(S, w)       (`td_error`; v̂(S', w) = 0 if S' is terminal)
        w ← w + α^w δ φ(S)                  (`semi_gradient_update`)
        θ ← θ + α^θ I δ ∇ln π(A|S, θ)       (`actor_step`, `actor_update`)
        I ← γ I,

    refused (the lane `diverged`) when |δ| exceeds the divergence threshold;
    then, unless the episode ended, the next action is chosen in S'. v̂(S, w)
    is ``v[i]``, kept from the step before: with one step size per lane, the
    update and the values at S' it is followed by (v̂(S', w) for the next step,
    and the preferences θ_a·φ(S')) are one pass over the weights
    (`add_scaled_dots`). Returns the bits of what needs Python (an ended
    episode, a diverged lane).
    """
    # held for the whole call, no view escaping: views of them need no reference counts
    lanes, agent, R, terminated, truncated = borrowed((lanes, agent, R, terminated, truncated))
    phi, phi_next = next_features(agent, g - 1), next_features(agent, g)
    alpha_w, alpha_theta, gamma, w, theta = (
        agent.alpha_w, agent.alpha_theta, agent.gamma, agent.w, agent.theta,
    )  # fmt: skip
    I, v, t, work = agent.I, agent.v, agent.t, agent.work
    L, n_actions, F = theta.shape
    h, sizes, after = work[0, :n_actions], work[1], work[2]
    shared = alpha_w.shape[1] == 1 and alpha_theta.shape[1] == 1
    status = 0
    for i in range(L):
        if not lanes.acting[i]:
            continue
        lanes.steps[0] += 1
        wi, phi_i = w[i], phi[i]
        v_next = 0.0 if terminated[i] else dot(wi, phi_next[i])
        delta = td_error(R[i], gamma[i], v_next, v[i])
        if diverged(delta):
            status |= stop_diverged(lanes, i)
            continue
        actor_step(agent.pi[i], lanes.action[i], I[i] * delta, agent.sigma[i], h)
        I[i] = gamma[i] * I[i]
        lanes.G0[i] += R[i]
        t[i] += 1
        episode_ended = terminated[i] or truncated[i]
        if shared and not episode_ended:  # the update, then the values at S', in one pass
            sizes[0] = alpha_w[i, 0] * delta
            for a in range(n_actions):
                sizes[1 + a] = alpha_theta[i, 0] * h[a]
            add_scaled_dots(wi, theta[i], sizes, phi_i, phi_next[i], after)
            v[i] = after[0]
            h_next = after[1:]
        else:
            semi_gradient_update(wi, delta, alpha_w[i], phi_i)
            actor_update(theta[i], h, alpha_theta[i], phi_i)
            if episode_ended:
                lanes.finished[i] = True
                status |= FINISHED
                continue
            v[i] = dot(wi, phi_next[i])  # the values at S' (`act`)
            h_next = q_values(theta[i], phi_next[i], h)
        choose(i, h_next, lanes, agent)  # A' ~ π(·|S', θ)
    return status


ACTOR_CRITIC = LaneAlgorithm(
    agent=ActorCriticAgent,
    build=build,
    step=step,
    start_lane=start_lane,
    next_features=next_features,
    episode_length=episode_length,
    inline_step=False,
)


def run_actor_critic_batch(lanes: list[tuple]) -> LaneBatch:
    """Run every (ActorCriticConfig, run) lane of ``lanes`` to its last episode."""
    return ACTOR_CRITIC.run(lanes)
