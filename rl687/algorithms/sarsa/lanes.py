"""Batched episodic semi-gradient n-step SARSA (Sutton & Barto, 2018, §10.2).

The loop of `rl687.algorithms.sarsa.reference.sarsa_reference`, run for many lanes at once. A
lane whose episode has ended (t >= T) spends its next n − 1 iterations on the
remaining updates τ = T − n + 1, …, T − 1 without stepping its environment, then
starts its next episode.

Each iteration is the batched environment's step, the features of every lane,
and `_sarsa_iteration`, a loop over the lanes that does the rest of the book's
iteration for each of them. For the natively batched environments the
iterations, and the starts of new episodes, run in one compiled loop
(`_sarsa_run`) that returns to Python only when a lane has run its last episode
or diverged, or a block of random numbers is used up; any other environment is
stepped from Python, one iteration at a time.

Lanes may differ in n. The stores of S_t, A_t, R_t are rings of N + 1 slots
(N the largest n) indexed by the batch's iteration count g rather than by each
lane's own t: a lane at time t in iteration g keeps time u in slot
(g − t + u) mod (N + 1). Then S_{t+1} goes to slot g + 1 in every lane at once,
and S_τ (τ = t − n + 1) is read from slot g + 1 − n of each lane.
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
    add_scaled,
    dot,
    epsilon_at,
    epsilon_greedy_action,
    q_values,
)
from rl687.jit import borrowed, compiled

NEVER = np.iinfo(np.int64).max // 4
SCHEDULE = ("epsilon", "epsilon_decay", "decay_every", "epsilon_min")


@compiled(inline=True)
def _sarsa_iteration(
    g, n, alpha, gamma_powers, w, S, A, R, Q, t, T, terminal_T, action, eps,
    active, acting, reward, terminated, truncated, ubuf, upos, G0, finished, bad, steps, q,
):  # fmt: skip
    """One iteration of n-step SARSA in every lane, after its environment has stepped.

    For a lane that acted: store R_{t+1} (S_{t+1} is in slot g + 1 already), note
    T = t + 1 if the episode ended, and choose A_{t+1} ε-greedily unless S_{t+1} is
    terminal. Then, if τ = t − n + 1 >= 0, the update of time τ:

        G = Σ_{i=τ+1}^{min(τ+n,T)} γ^{i−τ−1} R_i (+ γ^n q̂(S_{τ+n}, A_{τ+n}, w) unless terminal)
        w_{A_τ} ← w_{A_τ} + α [G − q̂(S_τ, A_τ, w)] φ(S_τ),

    refused (``bad``) when |G − q̂| exceeds the divergence threshold. Returns a
    bit set of what needs Python: a finished episode, a diverged lane, a lane's
    uniforms used up. ``q`` is room for the action values of one state.
    """
    L, n_actions, F = w.shape
    n1 = S.shape[0]
    s_next = (g + 1) % n1
    status = 0
    for i in range(L):
        if not active[i]:
            continue
        if acting[i]:
            steps[0] += 1
            R[i, s_next] = reward[i]
            G0[i] += reward[i]
            if terminated[i] or truncated[i]:
                T[i], terminal_T[i] = t[i] + 1, terminated[i]
            if not terminated[i]:
                q_values(w[i], S[s_next, i], q)
                k = upos[i]
                a = epsilon_greedy_action(q, ubuf[i, k, 0], ubuf[i, k, 1], eps[i])
                upos[i] = k + 1
                if k + 1 == ubuf.shape[1]:
                    status |= REFILL
                A[i, s_next], Q[i, s_next], action[i] = a, q[a], a
        ni = n[i]
        if t[i] >= ni - 1:
            s_tau = s_next - ni if s_next >= ni else s_next - ni + n1  # (g + 1 − n) mod (N + 1)
            m = max(min(T[i] - t[i] + ni - 1, ni), 0)
            G = 0.0
            slot = s_tau
            for k in range(m):  # slot = (s_tau + 1 + k) mod (N + 1), without a division
                slot = slot + 1 if slot + 1 < n1 else 0
                G += gamma_powers[i, k] * R[i, slot]
            if t[i] + 1 < T[i] or not terminal_T[i]:
                b = s_tau + m if s_tau + m < n1 else s_tau + m - n1  # (τ + m) mod (N + 1)
                # after T, w has changed since A_T was chosen: q̂ is computed afresh
                q_boot = dot(w[i, A[i, b]], S[b, i]) if t[i] >= T[i] else Q[i, b]
                G = G + gamma_powers[i, m] * q_boot
            a_tau = A[i, s_tau]
            w_a, phi = w[i, a_tau], S[s_tau, i]
            delta = G - dot(w_a, phi)
            if not abs(delta) <= DIVERGENCE_THRESHOLD:
                bad[i] = True
                acting[i] = False
                status |= BAD
                continue
            add_scaled(w_a, delta, alpha[i], phi)
            if t[i] + 2 - ni == T[i]:  # τ = T − 1 was the last update
                finished[i] = True
                status |= FINISHED
        t[i] += 1
        acting[i] = t[i] < T[i]
    return status


@compiled
def _sarsa_run(
    iterations, g, env, feat, record, schedule, done, n, alpha, gamma_powers, w, S, A, R, Q,
    t, T, terminal_T, action, eps, active, acting, ubuf, upos, G0, finished, bad, steps, q,
):  # fmt: skip
    """Iterations g, g + 1, … of a natively batched environment, until one needs Python.

    Each is the environment's step (`rl687.envs.batched.step_native`), the
    features of every lane into ring slot g + 1, `_sarsa_iteration`, and for the
    lanes whose episode finished, `_sarsa_next_episodes`. Returns the status bits
    of the last iteration run and its g. Its arrays, the room ``q`` for one
    state's action values among them, are `borrowed` for the call.
    """
    env, feat, record, schedule, done, n, alpha, gamma_powers, w, S, A, R, Q, t = borrowed(
        (env, feat, record, schedule, done, n, alpha, gamma_powers, w, S, A, R, Q, t)
    )
    T, terminal_T, action, eps, active, acting, ubuf, upos, G0, finished, bad, steps, q = borrowed(
        (T, terminal_T, action, eps, active, acting, ubuf, upos, G0, finished, bad, steps, q)
    )
    reward = env.reward
    terminated, truncated = env.terminated, env.truncated
    n1 = S.shape[0]
    for _ in range(iterations):
        env_refill = step_native(env, action, acting)
        observe(env, feat, S[(g + 1) % n1])
        status = _sarsa_iteration(
            g, n, alpha, gamma_powers, w, S, A, R, Q, t, T, terminal_T, action, eps, active,
            acting, reward, terminated, truncated, ubuf, upos, G0, finished, bad, steps, q,
        )  # fmt: skip
        if status & FINISHED:
            status = (status & ~FINISHED) | _sarsa_next_episodes(
                g, env, feat, record, schedule, w, S, A, Q, t, T, action, eps, active,
                acting, ubuf, upos, G0, finished, done, q,
            )  # fmt: skip
        if env_refill:
            status |= ENV_REFILL
        if status:
            return status, g
        g += 1
    return 0, g - 1


@compiled(inline=True)
def _sarsa_start_lane(
    i, s, episode, epsilon, decay, every, floor, eps, w, S, A, Q, action, t, T,
    acting, ubuf, upos, q,
):  # fmt: skip
    """Start the next episode of lane i, whose φ(S_0) is in ring slot s (``S``).

    ε of the episode follows the lane's schedule (`epsilon_at`); A_0 is ε-greedy
    in S_0; t = 0 and T = ∞. Returns REFILL if its uniforms ran out.
    """
    eps[i] = epsilon_at(episode[i], epsilon[i], decay[i], every[i], floor[i])
    q_values(w[i], S[i], q)
    k = upos[i]
    a = epsilon_greedy_action(q, ubuf[i, k, 0], ubuf[i, k, 1], eps[i])
    upos[i] = k + 1
    A[i, s], Q[i, s], action[i] = a, q[a], a
    t[i], T[i], acting[i] = 0, NEVER, True
    return REFILL if k + 1 == ubuf.shape[1] else 0


@compiled
def _sarsa_start(
    lanes, s, episode, epsilon, decay, every, floor, eps, w, S, A, Q, action, t, T,
    acting, ubuf, upos,
):  # fmt: skip
    """`_sarsa_start_lane` for each of ``lanes``."""
    q = np.empty(w.shape[1])
    status = 0
    for i in lanes:
        status |= _sarsa_start_lane(
            i, s, episode, epsilon, decay, every, floor, eps, w, S, A, Q, action, t, T,
            acting, ubuf, upos, q,
        )  # fmt: skip
    return status


@compiled(inline=True)
def _sarsa_next_episodes(
    g, env, feat, record, schedule, w, S, A, Q, t, T, action, eps, active, acting,
    ubuf, upos, G0, finished, done, q,
):  # fmt: skip
    """In compiled code, what Python does when episodes finish: record each, start the next.

    A lane with no episodes left is marked ``done`` (and inactive) for Python to
    collect its weights; so is a lane whose block of uniforms ran out in this very
    iteration, for Python to start once it has drawn more. Returns the status bits
    that still need Python.
    """
    episode = record[0]
    epsilon, decay, every, floor = schedule
    n1 = S.shape[0]
    s = (g + 1) % n1
    status = 0
    for i in range(finished.shape[0]):
        if not finished[i]:
            continue
        finished[i] = False
        acting[i] = False
        if not record_episode(i, record, G0, T[i], active, done):
            status |= FINISHED
            continue
        if upos[i] == ubuf.shape[1]:  # no uniform left for A_0: Python starts this one
            done[i] = True
            status |= START
            continue
        if reset_lane(env, feat, i, S[s]):
            status |= ENV_REFILL
        status |= _sarsa_start_lane(
            i, s, episode, epsilon, decay, every, floor, eps, w, S[s], A, Q, action, t, T,
            acting, ubuf, upos, q,
        )  # fmt: skip
    return status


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
        "acting": np.zeros(L, dtype=bool),  # steps its environment this iteration (t < T)
        "eps": np.zeros(L),  # ε of the lane's current episode
        **{k: np.array([getattr(c, k) for c in b.configs]) for k in SCHEDULE},
    }
    # φ(S_u), slot first so that one slot is a contiguous (L, F) block
    ring = {"S": np.zeros((n1, L, F))}
    g = 0

    def start_episodes(pos: np.ndarray) -> None:
        """Begin the next episode of lanes ``pos``: S_0 and A_0 go to slot g + 1."""
        obs = b.env.reset_lanes(pos)
        S = ring["S"][(g + 1) % n1]
        S[pos] = b.features(obs[pos])
        _sarsa_start(
            pos, (g + 1) % n1, b.episode, lane["epsilon"], lane["epsilon_decay"],
            lane["decay_every"], lane["epsilon_min"], lane["eps"], lane["w"], S, lane["A"],
            lane["Q"], lane["action"], lane["t"], lane["T"], lane["acting"], b.u.buf, b.u.pos,
        )  # fmt: skip
        b.u.refill()

    start_episodes(b.idx)
    g = 1

    def kernel_arguments() -> tuple[tuple, tuple]:
        """The arrays `_sarsa_iteration` takes before and after the environment's step."""
        before = (
            lane["n"], lane["alpha"], lane["gamma_powers"], lane["w"], ring["S"], lane["A"],
            lane["R"], lane["Q"], lane["t"], lane["T"], lane["terminal_T"], lane["action"],
            lane["eps"], b.active, lane["acting"],
        )  # fmt: skip
        flags = np.zeros(b.L, dtype=bool), np.zeros(b.L, dtype=bool)
        return before, (b.u.buf, b.u.pos, b.G0, *flags, steps)

    def advance(g: int) -> tuple[int, int]:
        """Run iterations from g until one needs Python; return its status and g."""
        if b.native:
            schedule = tuple(lane[k] for k in SCHEDULE)
            record = b.record_arrays
            return _sarsa_run(
                FOREVER, g, b.env_args, b.feat, record, schedule, b.done, *before, *after, q
            )
        obs, reward, terminated, truncated = b.env.step(lane["action"], lane["acting"])
        b.features.batch(obs, ring["S"][(g + 1) % n1])
        return _sarsa_iteration(g, *before, reward, terminated, truncated, *after, q), g

    steps = np.zeros(1, dtype=np.int64)
    q = np.empty(nA)  # room for one state's action values
    before, after = kernel_arguments()
    finished, bad = after[3], after[4]
    running = True
    while running:
        status, g = advance(g)
        b.service(status, bad, w=lane["w"])
        if status & (FINISHED | START):
            if b.native:  # episodes were recorded (and most started) in compiled code
                pos = np.flatnonzero(b.done)
                b.done[pos] = False
                b.keep_weights(pos[~b.active[pos]], w=lane["w"])
                if status & START:
                    start_episodes(pos[b.active[pos]])
            else:
                pos = np.flatnonzero(finished)
                finished[pos] = False
                going = b.record(pos, lane["T"][pos])
                b.keep_weights(pos[~b.active[pos]], w=lane["w"])
                lane["acting"][pos] = False
                if len(going):
                    start_episodes(going)
            compacted = b.compact(lane, ring)
            if compacted is not None:
                lane, ring = compacted
                before, after = kernel_arguments()
                finished, bad = after[3], after[4]
        if status & (BAD | FINISHED | START):
            running = bool(np.count_nonzero(b.active))
        g += 1
    b.steps += int(steps[0])
    return b
