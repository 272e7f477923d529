"""The bound the engine is compared to: the floor's and the learning's compiled runs.

floor
    what no implementation can avoid: stepping the batched environment and
    computing the features of every lane that stepped, in a compiled loop like
    the engine's, with a fixed random policy and no learning; each lane replays
    the episode lengths of its engine run, so the floor takes the same steps
    and the same resets (`replay`). Like the engine's, its time starts before
    the batch exists, so it includes creating the batched environment with
    every lane's stream;
learning
    the arithmetic on the weights that every step of the algorithm needs, alone:
    the engine's own kernels for its dot products and updates, on arrays of the
    workload's shape, with no environment, no features and no bookkeeping
    (`learning`).

The floor plus the learning is the least any implementation of the same
arithmetic can cost, so (floor + learning) / floor bounds engine / floor from
below (`against_floor`).
"""

from __future__ import annotations

import time

import numpy as np

from rl687.bench.workloads import Workload
from rl687.envs.batched import step_native
from rl687.learning.algorithms import get
from rl687.learning.config import env_spaces
from rl687.learning.engine.lanes import make_env_and_features, observe, reset_lane, worth_dropping
from rl687.learning.features import make_features
from rl687.numerics.jit import borrowed, compiled

#: Rows of the floor's fixed random policy, one per iteration, repeated (`replay`).
POLICY_ROWS = 256


@compiled
def _floor_run(env, feat, actions, k, lengths, episode, left, acting, phi, steps):
    """Step the lanes in ``acting`` and compute their features, no learning.

    Actions are ``actions[k mod K]``. A lane whose episode has had its recorded
    length (``lengths[i, episode[i]]``, ``left`` steps to go) is reset and its
    features computed, as the engine does, until it has replayed all its
    episodes. Runs until every lane has, or the environment needs Python, or a
    quarter of the lanes have replayed theirs (for Python to drop them, as the
    engine drops its dead lanes: an environment may step every lane); returns
    the next k.
    """
    env, feat, actions, lengths, episode, left, acting, phi, steps = borrowed(
        (env, feat, actions, lengths, episode, left, acting, phi, steps)
    )
    K, L = actions.shape[0], acting.shape[0]
    while True:
        refill = step_native(env, actions[k % K], acting)
        observe(env, feat, phi, acting)
        k += 1
        dead = 0
        for i in range(L):
            if not acting[i]:
                dead += 1
                continue
            steps[0] += 1
            left[i] -= 1
            if left[i] == 0:
                episode[i] += 1
                if episode[i] < lengths.shape[1] and lengths[i, episode[i]] > 0:
                    left[i] = lengths[i, episode[i]]
                    refill |= reset_lane(env, feat, i, phi)
                else:
                    acting[i] = False
                    dead += 1
        if refill or dead == L or worth_dropping(dead, L):
            return k


def replay(w: Workload, episode_lengths: list[np.ndarray]) -> tuple[float, int]:
    """The floor's run: seconds, and the environment steps taken (the engine's, replayed).

    Lanes that have replayed all their episodes are dropped as the engine drops
    its dead lanes. The timing, like the engine's, starts before the batch
    exists: it includes creating the batched environment with each lane's
    stream, and the feature map.
    """
    episodes = [ep[ep > 0] for ep in episode_lengths]
    L = len(w.lanes)
    lengths = np.zeros((L, max(len(ep) for ep in episodes) + 1), dtype=np.int64)
    for i, ep in enumerate(episodes):
        lengths[i, : len(ep)] = ep
    episode = np.zeros(L, dtype=np.int64)
    left = lengths[:, 0].copy()
    acting = left > 0
    n_actions = int(env_spaces(w.lanes[0][0].env_id)[1].n)
    # the fixed policy: POLICY_ROWS rows of actions, repeated; small enough that
    # reading a row per iteration, and copying the table when lanes are dropped,
    # cost next to nothing even for many lanes
    actions = np.random.default_rng(0).integers(n_actions, size=(POLICY_ROWS, L))
    steps, k = np.zeros(1, dtype=np.int64), 0
    start = time.perf_counter()
    env, features = make_env_and_features(w.lanes)
    phi = np.zeros((L, features.n_features))
    features(env.reset_lanes(np.arange(L)), out=phi)
    env_args, feat = env.kernel_args(), features.kernel_args()
    while np.count_nonzero(acting):
        k = _floor_run(env_args, feat, actions, k, lengths, episode, left, acting, phi, steps)
        env.refill()
        dead = len(acting) - int(np.count_nonzero(acting))
        if worth_dropping(dead, len(acting)):  # as `LaneBatch.compact` drops the engine's
            keep = np.flatnonzero(acting)
            env.compact(keep)
            env_args = env.kernel_args()
            lengths, episode, left, acting = lengths[keep], episode[keep], left[keep], acting[keep]
            phi, actions = phi[keep], np.ascontiguousarray(actions[:, keep])
    return time.perf_counter() - start, int(steps[0])


def learning(w: Workload, steps: int) -> tuple[float, int]:
    """The learning's run for ``w``'s lanes: seconds, and the lane steps it stood for.

    The algorithm's own (`rl687.learning.algorithms.Algorithm.learning_bound`: its
    ``learning_run`` over its ``learning_args``), over about ``steps`` steps of the
    lanes (a whole number of steps of every lane), after one step that compiles it.
    The weights, features and rewards are random and the step sizes tiny, so that
    nothing overflows; the cost of the arithmetic does not depend on the values.
    """
    config = w.lanes[0][0]
    L = len(w.lanes)
    obs_space, action_space = env_spaces(config.env_id)
    F, n_actions = make_features(config, obs_space).n_features, int(action_space.n)
    run, make_args = get(config.algo).learning_bound
    args = make_args(config, L, F, n_actions, np.random.default_rng(0))
    repeats = max(1, -(-steps // L))
    run(*args, 1)
    start = time.perf_counter()
    run(*args, repeats)
    return time.perf_counter() - start, repeats * L


def against_floor(engine: float, floor: float, learning: float) -> dict:
    """The ratio columns of a workload: engine / floor, the bound and engine / bound.

    The bound is (floor + learning) / floor, as low as engine / floor can go.
    """
    return {
        "engine_over_floor": engine / floor,
        "bound": (floor + learning) / floor,
        "engine_over_bound": engine / (floor + learning),
    }
