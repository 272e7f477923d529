"""Batched Sarsa(λ) with accumulating traces (Sutton & Barto, 2018, §12.7).

The loop of `rl687.algorithms.sarsa_lambda.reference.sarsa_lambda_reference`, run
for many lanes at once; a lane whose episode ends starts the next one in the same
iteration. φ(S) and φ(S′) live in a ring of two slots indexed by the batch's
iteration count g: S of every lane in slot g mod 2, S′ written to slot g + 1.
For the natively batched environments the iterations, and the starts of new
episodes, run in one compiled loop (`_run`) that returns to Python only when a
lane has run its last episode or diverged, or a block of random numbers is used
up; any other environment is stepped from Python, one iteration at a time.
"""

from __future__ import annotations

import numpy as np

from rl687.algorithms.sarsa_lambda.traces import accumulate_trace, traced_update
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
    dot,
    epsilon_at,
    epsilon_greedy_action,
    q_values,
)
from rl687.jit import borrowed, compiled

SCHEDULE = ("epsilon", "epsilon_decay", "decay_every", "epsilon_min")


@compiled(inline=True)
def _choose(i, w, phi, eps, ubuf, upos, q):
    """A ε-greedy in q̂(S, ·, w) of lane i (φ(S) in ``phi``); (A, q̂(S, A, w), REFILL bit)."""
    q_values(w[i], phi, q)
    k = upos[i]
    a = epsilon_greedy_action(q, ubuf[i, k, 0], ubuf[i, k, 1], eps[i])
    upos[i] = k + 1
    return a, q[a], REFILL if k + 1 == ubuf.shape[1] else 0


@compiled(inline=True)
def _iteration(
    g, alpha, gamma, decay, w, z, S, action, eps, t, active, reward, terminated, truncated,
    ubuf, upos, G0, finished, bad, steps, q,
):  # fmt: skip
    """One step of Sarsa(λ) in every active lane, after its environment has stepped.

        z ← γλ z + ∇q̂(S, A, w);  δ ← R + γ q̂(S′, A′, w) − q̂(S, A, w);  w ← w + α δ z

    (no bootstrap at a terminal S′), A′ ε-greedy in S′ unless S′ is terminal;
    refused (``bad``) when |δ| exceeds the divergence threshold. Returns a bit set
    of what needs Python: a finished episode, a diverged lane, uniforms used up.
    """
    s, s_next = g % 2, (g + 1) % 2
    status = 0
    for i in range(w.shape[0]):
        if not active[i]:
            continue
        steps[0] += 1
        G0[i] += reward[i]
        a, phi = action[i], S[s, i]
        accumulate_trace(z[i], decay[i], a, phi)
        target = reward[i]
        a_next = a
        if not terminated[i]:
            a_next, q_next, refill = _choose(i, w, S[s_next, i], eps, ubuf, upos, q)
            status |= refill
            target = target + gamma[i] * q_next
        delta = target - dot(w[i, a], phi)
        if not abs(delta) <= DIVERGENCE_THRESHOLD:
            bad[i] = True
            status |= BAD
            continue
        traced_update(w[i], delta, alpha[i], z[i])
        t[i] += 1
        action[i] = a_next
        if terminated[i] or truncated[i]:
            finished[i] = True
            status |= FINISHED
    return status


@compiled(inline=True)
def _start_lane(i, phi, episode, schedule, eps, w, z, action, t, ubuf, upos, q):
    """Start lane i's next episode, φ(S_0) in ``phi``: ε of the episode, z = 0, A_0, t = 0."""
    epsilon, decay, every, floor = schedule
    eps[i] = epsilon_at(episode[i], epsilon[i], decay[i], every[i], floor[i])
    z[i] = 0.0
    action[i], _, refill = _choose(i, w, phi, eps, ubuf, upos, q)
    t[i] = 0
    return refill


@compiled
def _start(lanes, S, episode, schedule, eps, w, z, action, t, ubuf, upos):
    """`_start_lane` for each of ``lanes``, φ(S_0) of lane i in ``S[i]``."""
    q = np.empty(w.shape[1])
    status = 0
    for i in lanes:
        status |= _start_lane(i, S[i], episode, schedule, eps, w, z, action, t, ubuf, upos, q)
    return status


@compiled
def _run(
    g, env, feat, record, schedule, done, alpha, gamma, decay, w, z, S, action, eps, t, active,
    ubuf, upos, G0, finished, bad, steps, q,
):  # fmt: skip
    """Iterations g, g + 1, … of a natively batched environment, until one needs Python.

    Each is the environment's step, φ(S′) into ring slot g + 1, `_iteration`, and
    for the lanes whose episode finished, the record of it and the start of the
    next (its S_0 into slot g + 1, which is slot g of the next iteration). A lane
    with no episodes left, or no uniform left for its A_0, is marked ``done`` for
    Python. Returns the status bits of the last iteration run and its g.
    """
    env, feat, record, schedule, done, alpha, gamma, decay, w, z, S = borrowed(
        (env, feat, record, schedule, done, alpha, gamma, decay, w, z, S)
    )
    action, eps, t, active, ubuf, upos, G0, finished, bad, steps, q = borrowed(
        (action, eps, t, active, ubuf, upos, G0, finished, bad, steps, q)
    )
    episode = record[0]
    for _ in range(FOREVER):
        env_refill = step_native(env, action, active)
        s_next = (g + 1) % 2
        observe(env, feat, S[s_next])
        status = _iteration(
            g, alpha, gamma, decay, w, z, S, action, eps, t, active, env.reward,
            env.terminated, env.truncated, ubuf, upos, G0, finished, bad, steps, q,
        )  # fmt: skip
        if status & FINISHED:
            status &= ~FINISHED
            for i in range(finished.shape[0]):
                if not finished[i]:
                    continue
                finished[i] = False
                if not record_episode(i, record, G0, t[i], active, done):
                    status |= FINISHED
                elif upos[i] == ubuf.shape[1]:  # no uniform left for A_0: Python starts it
                    done[i] = True
                    status |= START
                else:
                    if reset_lane(env, feat, i, S[s_next]):
                        status |= ENV_REFILL
                    status |= _start_lane(
                        i, S[s_next, i], episode, schedule, eps, w, z, action, t, ubuf, upos, q
                    )
        if env_refill:
            status |= ENV_REFILL
        if status:
            return status, g
        g += 1
    return 0, g


def run_sarsa_lambda_batch(lanes: list[tuple]) -> LaneBatch:
    """Run every (SarsaLambdaConfig, run) lane of ``lanes`` to its last episode."""
    b = LaneBatch(lanes, draws_per_decision=2)
    L, F, nA = b.L, b.F, b.n_actions
    lane = {
        "alpha": b.step_sizes("alpha"),
        "gamma": b.gamma.copy(),
        "decay": np.array([c.gamma * c.lam for c in b.configs]),  # γλ
        "w": np.zeros((L, nA, F)),
        "z": np.zeros((L, nA, F)),
        "action": np.zeros(L, dtype=np.int64),  # A of the current step
        "eps": np.zeros(L),  # ε of the lane's current episode
        "t": np.zeros(L, dtype=np.int64),
        "finished": np.zeros(L, dtype=bool),  # its episode ended this iteration
        "bad": np.zeros(L, dtype=bool),  # it diverged this iteration
        **{k: np.array([getattr(c, k) for c in b.configs]) for k in SCHEDULE},
    }
    ring = {"S": np.zeros((2, L, F))}  # φ(S) in slot g mod 2, φ(S′) in slot g + 1
    steps = np.zeros(1, dtype=np.int64)
    q = np.empty(nA)

    def start(pos: np.ndarray, g: int) -> None:
        """Begin the next episode of lanes ``pos``: φ(S_0) and A_0 go to slot g + 1."""
        obs = b.env.reset_lanes(pos)
        S = ring["S"][(g + 1) % 2]
        S[pos] = b.features(obs[pos])
        schedule = tuple(lane[k] for k in SCHEDULE)
        _start(pos, S, b.episode, schedule, lane["eps"], lane["w"], lane["z"], lane["action"],
               lane["t"], b.u.buf, b.u.pos)  # fmt: skip
        b.u.refill()

    def state() -> tuple:
        return (lane["alpha"], lane["gamma"], lane["decay"], lane["w"], lane["z"], ring["S"],
                lane["action"], lane["eps"], lane["t"], b.active)  # fmt: skip

    def tail() -> tuple:
        return b.u.buf, b.u.pos, b.G0, lane["finished"], lane["bad"], steps, q

    start(b.idx, 0)
    g = 1
    while np.count_nonzero(b.active):
        if b.native:
            schedule = tuple(lane[k] for k in SCHEDULE)
            status, g = _run(g, b.env_args, b.feat, b.record_arrays, schedule, b.done, *state(),
                             *tail())  # fmt: skip
        else:
            obs, reward, terminated, truncated = b.env.step(lane["action"], b.active)
            b.features.batch(obs, ring["S"][(g + 1) % 2])
            status = _iteration(g, *state(), reward, terminated, truncated, *tail())
        b.service(status, lane["bad"], w=lane["w"])
        if status & (FINISHED | START):
            if b.native:  # episodes were recorded (and most started) in compiled code
                pos = np.flatnonzero(b.done)
                b.done[pos] = False
                b.keep_weights(pos[~b.active[pos]], w=lane["w"])
                if status & START:
                    start(pos[b.active[pos]], g)
            else:
                pos = np.flatnonzero(lane["finished"])
                lane["finished"][pos] = False
                going = b.record(pos, lane["t"][pos])
                b.keep_weights(pos[~b.active[pos]], w=lane["w"])
                if len(going):
                    start(going, g)
            compacted = b.compact(lane, ring)
            if compacted is not None:
                lane, ring = compacted
        g += 1
    b.steps += int(steps[0])
    return b
