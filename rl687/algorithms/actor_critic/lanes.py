"""Batched one-step actor-critic (Sutton & Barto, 2018, §13.5).

The loop of `rl687.algorithms.actor_critic.reference.actor_critic_reference`, run for many
lanes at once; a lane whose episode ends starts the next one in the same
iteration. Each iteration is the batched environment's step, the features of
every lane and `_actor_critic_iteration`, a loop over the lanes. For the natively
batched environments the steps, and the starts of new episodes, run in one
compiled loop (`_actor_critic_run`) that returns to Python only when a lane has
run its last episode or diverged, or a block of random numbers is used up; any
other environment is stepped from Python, one step at a time.
"""

from __future__ import annotations

import numpy as np

from rl687.engine.lanes import (
    BAD,
    ENV_REFILL,
    FINISHED,
    FOREVER,
    REFILL,
    START,
    LaneBatch,
    observe,
    record_episode,
    reset_lane,
)
from rl687.envs.batched import step_native
from rl687.formulas import (
    DIVERGENCE_THRESHOLD,
    actor_step,
    add_scaled,
    add_scaled_dots,
    dot,
    q_values,
    sample_action,
    softmax_into,
)
from rl687.jit import borrowed, compiled


@compiled(inline=True)
def _choose(i, h, sigma, ubuf, upos, pi, A):
    """A ~ π(·|S, θ) in lane i from its preferences h; REFILL if its uniforms ran out."""
    softmax_into(h, sigma[i], pi[i])
    k = upos[i]
    A[i] = sample_action(pi[i], ubuf[i, k, 0])
    upos[i] = k + 1
    return REFILL if k + 1 == ubuf.shape[1] else 0


@compiled(inline=True)
def _act(i, w, theta, phi, sigma, ubuf, upos, h, pi, A, v):
    """v̂(S, w) into v[i], and A ~ π(·|S, θ), in lane i whose φ(S) is phi[i]."""
    v[i] = dot(w[i], phi[i])
    q_values(theta[i], phi[i], h)
    return _choose(i, h, sigma, ubuf, upos, pi, A)


@compiled
def _act_lanes(lanes, w, theta, phi, sigma, ubuf, upos, pi, A, v):
    """`_act` in each of ``lanes``."""
    h = np.empty(theta.shape[1])
    status = 0
    for i in lanes:
        status |= _act(i, w, theta, phi, sigma, ubuf, upos, h, pi, A, v)
    return status


@compiled
def _actor_critic_iteration(
    alpha_w, alpha_theta, gamma, sigma, w, theta, pi, A, I, t, G0, v, active,
    phi, phi_next, R, terminated, truncated, ubuf, upos, ended, bad, steps, work,
):  # fmt: skip
    """One step of one-step actor-critic in every active lane, after its environment stepped.

    In each lane:

        δ ← R + γ v̂(S', w) − v̂(S, w)       (v̂(S', w) = 0 if S' is terminal)
        w ← w + α^w δ φ(S)
        θ ← θ + α^θ I δ (e_A − π(·|S)) φ(S)ᵀ / σ
        I ← γ I,

    refused (``bad``) when |δ| exceeds the divergence threshold; then, unless the
    episode ended, the next action is chosen in S'. v̂(S, w) is ``v[i]``, kept
    from the step before: with one step size per lane, the update and the
    values at S' it is followed by (v̂(S', w) for the next step, and the
    preferences θ_a·φ(S')) are one pass over the weights (`add_scaled_dots`).
    Returns the bits of what needs Python (an ended episode, a diverged lane,
    used-up uniforms). ``work`` (3, 1 + |A|) is room for the actor's steps,
    the step sizes of the one pass and the values it gives.
    """
    L, n_actions, F = theta.shape
    h, sizes, after = work[0, :n_actions], work[1], work[2]
    shared = alpha_w.shape[1] == 1 and alpha_theta.shape[1] == 1
    status = 0
    for i in range(L):
        if not active[i]:
            continue
        steps[0] += 1
        wi, phi_i = w[i], phi[i]
        v_next = 0.0 if terminated[i] else dot(wi, phi_next[i])
        delta = R[i] + gamma[i] * v_next - v[i]
        if not abs(delta) <= DIVERGENCE_THRESHOLD:
            bad[i] = True
            status |= BAD
            continue
        actor_step(pi[i], A[i], I[i] * delta, sigma[i], h)
        I[i] = gamma[i] * I[i]
        G0[i] += R[i]
        t[i] += 1
        episode_ended = terminated[i] or truncated[i]
        if shared and not episode_ended:  # the update, then the values at S', in one pass
            sizes[0] = alpha_w[i, 0] * delta
            for a in range(n_actions):
                sizes[1 + a] = alpha_theta[i, 0] * h[a]
            add_scaled_dots(wi, theta[i], sizes, phi_i, phi_next[i], after)
            v[i] = after[0]
            status |= _choose(i, after[1:], sigma, ubuf, upos, pi, A)
            continue
        add_scaled(wi, delta, alpha_w[i], phi_i)
        for a in range(n_actions):
            add_scaled(theta[i, a], h[a], alpha_theta[i], phi_i)
        if episode_ended:
            ended[i] = True
            status |= FINISHED
        else:
            status |= _act(i, w, theta, phi_next, sigma, ubuf, upos, h, pi, A, v)
    return status


@compiled
def _actor_critic_next_episodes(
    env, feat, record, sigma, w, theta, phi, pi, A, I, t, G0, v, active, ubuf, upos, ended, done,
):  # fmt: skip
    """In compiled code, what Python does when episodes end: record each, start the next.

    ``phi`` receives φ(S_0). A lane with no episodes left is marked ``done`` (and
    inactive) for Python to collect its weights; so, for Python to start, is one
    with no uniform left. Returns the status bits that still need Python.
    """
    h = np.empty(theta.shape[1])
    status = 0
    for i in range(ended.shape[0]):
        if not ended[i]:
            continue
        ended[i] = False
        if not record_episode(i, record, G0, t[i], active, done):
            status |= FINISHED
            continue
        if upos[i] == ubuf.shape[1]:
            done[i] = True
            status |= START
            continue
        if reset_lane(env, feat, i, phi):
            status |= ENV_REFILL
        I[i], t[i] = 1.0, 0
        status |= _act(i, w, theta, phi, sigma, ubuf, upos, h, pi, A, v)
    return status


@compiled
def _actor_critic_run(
    iterations, p, env, feat, record, done, alpha_w, alpha_theta, gamma, sigma, w, theta, pi,
    A, I, t, G0, v, active, phi0, phi1, ubuf, upos, ended, bad, steps, work,
):  # fmt: skip
    """Steps of a natively batched environment until one needs Python.

    Each is the environment's step (`rl687.envs.batched.step_native`), the
    features of S' into one of ``phi0, phi1`` (those of S are in ``phi0`` if p is
    0, else in ``phi1``) and `_actor_critic_iteration`; then S ← S' (p ← 1 − p),
    and for the lanes whose episode ended, `_actor_critic_next_episodes`.
    Returns the status bits of the last step run and p. Its arrays are
    `borrowed` for the call.
    """
    env, feat, record, done, alpha_w, alpha_theta, gamma, sigma, w, theta, pi = borrowed(
        (env, feat, record, done, alpha_w, alpha_theta, gamma, sigma, w, theta, pi)
    )
    A, I, t, G0, v, active, phi0, phi1, ubuf, upos, ended, bad, steps, work = borrowed(
        (A, I, t, G0, v, active, phi0, phi1, ubuf, upos, ended, bad, steps, work)
    )
    R = env.reward
    terminated, truncated = env.terminated, env.truncated
    for _ in range(iterations):
        phi, phi_next = (phi0, phi1) if p == 0 else (phi1, phi0)
        env_refill = step_native(env, A, active)
        observe(env, feat, phi_next)
        status = _actor_critic_iteration(
            alpha_w, alpha_theta, gamma, sigma, w, theta, pi, A, I, t, G0, v, active,
            phi, phi_next, R, terminated, truncated, ubuf, upos, ended, bad, steps, work,
        )  # fmt: skip
        p = 1 - p
        if status & FINISHED:
            status = (status & ~FINISHED) | _actor_critic_next_episodes(
                env, feat, record, sigma, w, theta, phi_next, pi, A, I, t, G0, v, active,
                ubuf, upos, ended, done,
            )  # fmt: skip
        if env_refill:
            status |= ENV_REFILL
        if status:
            return status, p
    return 0, p


def run_actor_critic_batch(lanes: list[tuple]) -> LaneBatch:
    """Run every (ActorCriticConfig, run) lane of ``lanes`` to its last episode."""
    b = LaneBatch(lanes, draws_per_decision=1)
    L, F, nA = b.L, b.F, b.n_actions
    lane = {
        "alpha_w": b.step_sizes("alpha_w"),
        "alpha_theta": b.step_sizes("alpha_theta"),
        "sigma": np.array([c.sigma for c in b.configs], dtype=float),
        "w": np.zeros((L, F)),
        "theta": np.zeros((L, nA, F)),
        "I": np.ones(L),
        "t": np.zeros(L, dtype=np.int64),
        "pi": np.zeros((L, nA)),  # π(·|S_t, θ) of the action taken
        "v": np.zeros(L),  # v̂(S_t, w)
        "A": np.zeros(L, dtype=np.int64),
    }
    # φ(S) and φ(S'), swapped at each step: φ(S) is phi0 when p is 0, else phi1
    # (two arrays, not two halves of one: their rows would lie a power of two apart)
    lane["phi0"], lane["phi1"] = np.zeros((L, F)), np.zeros((L, F))
    p = 0
    b.features(b.env.reset_lanes(b.idx), out=lane["phi0"])

    def phi(p: int) -> np.ndarray:
        return lane["phi0"] if p == 0 else lane["phi1"]

    def start_episodes(lanes: np.ndarray) -> None:
        """A_0 ~ π(·|S_0, θ) in each of ``lanes``, whose φ(S_0) is in place."""
        _act_lanes(
            lanes, lane["w"], lane["theta"], phi(p), lane["sigma"], b.u.buf, b.u.pos,
            lane["pi"], lane["A"], lane["v"],
        )  # fmt: skip
        b.u.refill()

    start_episodes(b.idx)

    def kernel_arguments() -> tuple[tuple, tuple]:
        """The arrays `_actor_critic_iteration` takes before and after the step's results."""
        before = (
            lane["alpha_w"], lane["alpha_theta"], b.gamma, lane["sigma"], lane["w"],
            lane["theta"], lane["pi"], lane["A"], lane["I"], lane["t"], b.G0, lane["v"],
            b.active,
        )  # fmt: skip
        flags = np.zeros(b.L, dtype=bool), np.zeros(b.L, dtype=bool)
        return before, (b.u.buf, b.u.pos, *flags, steps, work)

    def advance(p: int) -> tuple[int, int]:
        """Run steps until one needs Python; return its status and the new p."""
        if b.native:
            return _actor_critic_run(
                FOREVER, p, b.env_args, b.feat, b.record_arrays, b.done, *before, lane["phi0"],
                lane["phi1"], *after,
            )  # fmt: skip
        obs, R, terminated, truncated = b.env.step(lane["A"], b.active)
        b.features.batch(obs, phi(1 - p))
        status = _actor_critic_iteration(
            *before, phi(p), phi(1 - p), R, terminated, truncated, *after
        )
        return status, 1 - p

    steps = np.zeros(1, dtype=np.int64)
    work = np.empty((3, 1 + nA))  # room for the actor's steps and the one pass, per lane in turn
    before, after = kernel_arguments()
    ended, bad = after[2], after[3]
    running = True
    while running:
        status, p = advance(p)
        b.service(status, bad, w=lane["w"], theta=lane["theta"])
        if status & (FINISHED | START):
            if b.native:  # episodes were recorded (and most started) in compiled code
                pos = np.flatnonzero(b.done)
                b.done[pos] = False
                going = pos[b.active[pos]]
            else:
                pos = np.flatnonzero(ended)
                ended[pos] = False
                going = b.record(pos, lane["t"][pos])
            b.keep_weights(pos[~b.active[pos]], w=lane["w"], theta=lane["theta"])
            if len(going):
                obs = b.env.reset_lanes(going)
                phi(p)[going] = b.features(obs[going])
                lane["I"][going], lane["t"][going] = 1.0, 0
                start_episodes(going)
            compacted = b.compact(lane, {})
            if compacted is not None:
                lane, _ = compacted
                before, after = kernel_arguments()
                ended, bad = after[2], after[3]
        if status & (BAD | FINISHED | START):
            running = bool(np.count_nonzero(b.active))
    b.steps += int(steps[0])
    return b
