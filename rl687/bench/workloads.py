"""``rl687 bench``: the cost of an environment step, batched and not, against its floor.

For each workload, in one process and one run:

reference
    the single-run reference loop (`rl687.learning.algorithms`) on a sample of the lanes;
engine
    the batched engine on all lanes;
floor
    what no implementation can avoid: stepping the batched environment and
    computing the features of every lane that stepped, in a compiled loop like
    the engine's, with a fixed random policy and no learning; each lane replays
    the episode lengths of its engine run, so the floor takes the same steps
    and the same resets.
    Like the engine's, its time starts before the batch exists, so it includes
    creating the batched environment with every lane's stream;
learning
    the arithmetic on the weights that every step of the algorithm needs, alone:
    the engine's own kernels for its dot products and updates, on arrays of the
    workload's shape, with no environment, no features and no bookkeeping. The
    floor plus this is the least any implementation of the same arithmetic can
    cost, so (floor + learning) / floor bounds engine / floor from below.

Before the timings, each loop runs one short episode, so that compiling (or
loading the compiled functions from numba's cache) is not counted.

Each is reported in microseconds per environment step, with the ratios
reference/engine (the speed-up), engine/floor (what learning adds), the
bound (floor + learning)/floor, and engine/(floor + learning): what the
engine's own bookkeeping adds to the least it could cost.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import rl687
from rl687.bench import coldstart, membound
from rl687.envs.batched import step_native
from rl687.errors import ConfigError
from rl687.learning.algorithms import run_lanes
from rl687.learning.algorithms.actor_critic.reference import actor_critic_reference
from rl687.learning.algorithms.sarsa.reference import sarsa_reference
from rl687.learning.algorithms.sarsa_lambda.reference import sarsa_lambda_reference
from rl687.learning.config import env_spaces
from rl687.learning.engine.lanes import make_env_and_features, observe, reset_lane, worth_dropping
from rl687.learning.features import make_features
from rl687.numerics.formulas import add_scaled, add_scaled_dots, dot, q_values
from rl687.numerics.jit import borrowed, compiled
from rl687.running.compute import CHUNK_LOG_ENV
from rl687.study import settings as study

REFERENCE = {
    "sarsa": sarsa_reference,
    "actor-critic": actor_critic_reference,
    "sarsa-lambda": sarsa_lambda_reference,
}


@dataclass
class Workload:
    """A named set of lanes and how many of them the reference loop runs."""

    name: str
    lanes: list
    reference_lanes: int
    reference_episodes: int


def _sarsa_cartpole(episodes: int, **params):
    """SARSA on CartPole-v1 with the study's order, n, ε schedule and γ (`rl687.study.settings`).

    ``params`` (the step size) replace the study's.
    """
    setting = study.page("sarsa", "CartPole-v1")["setting"]
    kept = {
        k: setting[k] for k in ("order", "n", "epsilon", "epsilon_decay", "decay_every", "gamma")
    }
    return rl687.make_config("sarsa", env_id="CartPole-v1", episodes=episodes, **kept, **params)


def workloads(quick: bool = False) -> list[Workload]:
    """The fixed workloads: (a) SARSA CartPole, (b) actor-critic Acrobot, (c) SARSA GridWorld.

    Their lanes run 200, 10 and 300 episodes; ``quick``, at most 20.
    """

    def episodes(full: int) -> int:
        return min(full, 20) if quick else full

    sarsa = _sarsa_cartpole(episodes(200))
    a = [
        (sarsa.replace(alpha=alpha), run)
        for alpha in (0.0001, 0.0005, 0.001, 0.002)
        for run in range(5)
    ]
    ac = rl687.make_config(
        "actor-critic",
        env_id="Acrobot-v1",
        order=3,
        alpha_w=0.001,
        alpha_theta=0.001,
        sigma=1.0,
        gamma=1.0,
        episodes=episodes(10),
    )
    b = [(ac, run) for run in range(10)]
    grid = rl687.make_config(
        "sarsa",
        env_id=rl687.GRIDWORLD_ID,
        order=1,
        n=8,
        alpha=0.01,
        epsilon=0.9,
        epsilon_decay=0.1,
        decay_every=50,
        gamma=0.9,
        episodes=episodes(300),
    )
    c = [(grid, run) for run in range(20)]
    return [
        Workload("(a) SARSA · CartPole-v1, order 2, n 8, 20 lanes", a, 2, episodes(200)),
        Workload(
            "(b) actor-critic · Acrobot-v1, order 3 (4096 features), 10 lanes", b, 1, episodes(3)
        ),
        Workload("(c) SARSA · GridWorld, order 1, n 8, 20 lanes", c, 2, episodes(300)),
    ]


def warm_up(w: Workload) -> None:
    """Run one short episode of ``w`` in each loop, so that no timing includes compiling.

    The compiled functions are built (or loaded from numba's cache) on first use.
    """
    short = [(c.replace(episodes=1), run) for c, run in w.lanes[:2]]
    _, _, lengths = time_engine(Workload(w.name, short, 1, 1))
    time_floor(Workload(w.name, short, 1, 1), lengths)
    REFERENCE[short[0][0].algo](short[0][0], 0)


def time_reference(w: Workload) -> float:
    """µs per environment step of the reference loop on the first lanes of ``w``."""
    steps, start = 0, time.perf_counter()
    for config, run in w.lanes[: w.reference_lanes]:
        out = REFERENCE[config.algo](config.replace(episodes=w.reference_episodes), run)
        steps += int(out.lengths.sum())
    return (time.perf_counter() - start) / steps * 1e6


def time_engine(w: Workload) -> tuple[float, int, list[np.ndarray]]:
    """µs per environment step of the batched engine on all lanes of ``w``.

    Also returns the steps it took and each lane's episode lengths.
    """
    start = time.perf_counter()
    batch = run_lanes(w.lanes)
    elapsed = time.perf_counter() - start
    return elapsed / batch.steps * 1e6, batch.steps, [r.lengths for r in batch.results]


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


def time_floor(w: Workload, episode_lengths: list[np.ndarray]) -> float:
    """µs per environment step of the batched env and the features alone, random actions.

    Each lane replays the episode lengths the engine's run of it had (the same
    steps and the same resets, in a compiled loop like the engine's), under a
    fixed random policy and with no learning (`replay`).
    """
    seconds, steps = replay(w, episode_lengths)
    return seconds / max(steps, 1) * 1e6


#: Rows of the floor's fixed random policy, one per iteration, repeated (`replay`).
POLICY_ROWS = 256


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


@compiled
def _sarsa_learning_run(w, phi, phi_next, gamma_powers, rewards, q, alpha, repeats):
    """The arithmetic of ``repeats`` steps of n-step SARSA in every lane, alone.

    Per lane and step: q̂(S′, ·, w) for every action (|A| dots), the n-step return
    G = Σ_k γ^k R_k + γ^n q̂, and w_A ← w_A + α [G − w_A·φ(S)] φ(S): one more
    dot and one update of F features. ``rewards`` are the n rewards of G.
    """
    w, phi, phi_next, gamma_powers, rewards, q, alpha = borrowed(
        (w, phi, phi_next, gamma_powers, rewards, q, alpha)
    )
    n = rewards.shape[0]
    total = 0.0
    for _ in range(repeats):
        for i in range(w.shape[0]):
            q_values(w[i], phi_next[i], q)
            G = 0.0
            for k in range(n):
                G += gamma_powers[k] * rewards[k]
            G = G + gamma_powers[n] * q[0]
            delta = G - dot(w[i, 0], phi[i])
            add_scaled(w[i, 0], delta, alpha, phi[i])
            total += delta
    return total


@compiled
def _actor_critic_learning_run(w, theta, phi, phi_next, sizes, after, repeats):
    """The arithmetic of ``repeats`` steps of one-step actor-critic in every lane, alone.

    Per lane and step: v̂(S′, w) = w·φ(S′) for δ, then the update of w and of
    every θ_a with the values at S′ the next step needs (v̂(S′, w) and the
    preferences θ_a·φ(S′)), in the engine's one pass (`add_scaled_dots`).
    """
    w, theta, phi, phi_next, sizes, after = borrowed((w, theta, phi, phi_next, sizes, after))
    total = 0.0
    for _ in range(repeats):
        for i in range(w.shape[0]):
            total += dot(w[i], phi_next[i])
            add_scaled_dots(w[i], theta[i], sizes, phi[i], phi_next[i], after)
            total += after[0]
    return total


def time_learning(w: Workload, steps: int) -> float:
    """µs per environment step of the arithmetic on the weights alone, for ``w``'s lanes.

    `_sarsa_learning_run` or `_actor_critic_learning_run`, over about ``steps``
    steps of the lanes. The weights, features and rewards are random and the
    step sizes tiny, so that nothing overflows; the cost of the arithmetic does
    not depend on the values.
    """
    config = w.lanes[0][0]
    L = len(w.lanes)
    obs_space, action_space = env_spaces(config.env_id)
    F, n_actions = make_features(config, obs_space).n_features, int(action_space.n)
    rng = np.random.default_rng(0)
    phi, phi_next = rng.random((L, F)), rng.random((L, F))
    repeats = max(1, -(-steps // L))
    if config.algo == "sarsa":
        run = _sarsa_learning_run
        gamma_powers = config.gamma ** np.arange(config.n + 1)
        rewards, q, alpha = rng.random(config.n), np.empty(n_actions), np.array([1e-12])
        args = (rng.random((L, n_actions, F)), phi, phi_next, gamma_powers, rewards, q, alpha)
    else:
        run = _actor_critic_learning_run
        sizes, after = np.full(1 + n_actions, 1e-12), np.empty(1 + n_actions)
        args = (rng.random((L, F)), rng.random((L, n_actions, F)), phi, phi_next, sizes, after)
    run(*args, 1)
    start = time.perf_counter()
    run(*args, repeats)
    return (time.perf_counter() - start) / (repeats * L) * 1e6


def least_timings(w: Workload, repeats: int, learns: bool = True) -> tuple[float, ...]:
    """The least of ``repeats`` timings of ``w``'s engine, floor and learning, and its steps (int).

    µs per environment step, each timed in turn, as ``timeit`` keeps the least:
    what another process on the machine adds to a timing is never negative.
    Without ``learns`` (an algorithm with no learning kernel here), learning is 0.
    """
    engine = floor = learning = np.inf
    for _ in range(repeats):
        e, steps, lengths = time_engine(w)
        engine = min(engine, e)
        floor = min(floor, time_floor(w, lengths))
        learning = min(learning, time_learning(w, steps) if learns else 0.0)
    return engine, floor, learning, steps


def _against_floor(engine: float, floor: float, learning: float) -> dict:
    """The ratio columns of a workload: engine / floor, the bound and engine / bound.

    The bound is (floor + learning) / floor, as low as engine / floor can go.
    """
    return {
        "engine_over_floor": engine / floor,
        "bound": (floor + learning) / floor,
        "engine_over_bound": engine / (floor + learning),
    }


def measure(quick: bool = False, repeats: int = 3) -> list[dict]:
    """Run every workload; return one row of measurements per workload.

    The engine, the floor and the learning are the least of ``repeats`` timings
    (`least_timings`).
    """
    rows = []
    for w in workloads(quick):
        warm_up(w)
        engine, floor, learning, steps = least_timings(w, repeats)
        reference = time_reference(w)
        rows.append(
            {
                "workload": w.name,
                "steps": steps,
                "reference_us": reference,
                "engine_us": engine,
                "floor_us": floor,
                "learning_us": learning,
                "speedup": reference / engine,
                **_against_floor(engine, floor, learning),
            }
        )
    return rows


def scaling_with_features(orders=(1, 2, 3, 4), lanes: int = 10, episodes: int = 1) -> list[dict]:
    """µs per step against the number of features: actor-critic on Acrobot-v1, order by order.

    The reference loop runs one lane for the same episodes; the engine and floor
    run ``lanes`` lanes.
    """
    rows = []
    for order in orders:
        c = rl687.make_config(
            "actor-critic",
            env_id="Acrobot-v1",
            order=order,
            alpha_w=0.001,
            alpha_theta=0.001,
            episodes=episodes,
        )
        w = Workload(f"order {order}", [(c, run) for run in range(lanes)], 1, episodes)
        if order == orders[0]:
            warm_up(w)
        engine, steps, lengths = time_engine(w)
        rows.append(
            {
                "order": order,
                "features": (order + 1) ** 6,
                "lanes": lanes,
                "reference_us": time_reference(w),
                "engine_us": engine,
                "floor_us": time_floor(w, lengths),
            }
        )
    return rows


def scaling_with_lanes(counts=(1, 4, 16, 64, 256), episodes: int = 10) -> list[dict]:
    """µs per step against the number of lanes: SARSA on CartPole-v1, order 2, n 8."""
    c = _sarsa_cartpole(episodes, alpha=0.001)
    warm_up(Workload("warm-up", [(c, 0), (c, 1)], 1, 1))
    reference = time_reference(Workload("reference", [(c, 0)], 1, episodes))
    rows = []
    for count in counts:
        w = Workload(f"{count} lanes", [(c, run) for run in range(count)], 1, episodes)
        engine, steps, lengths = time_engine(w)
        rows.append(
            {
                "lanes": count,
                "reference_us": reference,
                "engine_us": engine,
                "floor_us": time_floor(w, lengths),
            }
        )
    return rows


def many_lanes(lanes: int = 1000, episodes: int = 1, repeats: int = 2) -> dict:
    """Workload (e): actor-critic on Acrobot-v1, order 3, ``lanes`` lanes, against its memory bound.

    The engine's µs per step beside its floor and learning at this many lanes,
    whose weights no longer stay in the caches, and beside
    `rl687.bench.membound.bound_us`: the bytes a step moves over the bandwidth
    measured now, on this machine. Each is the least of ``repeats`` timings.
    """
    c = rl687.make_config(
        "actor-critic", env_id="Acrobot-v1", order=3, alpha_w=0.001, alpha_theta=0.001,
        episodes=episodes,
    )  # fmt: skip
    w = Workload(f"{lanes} lanes", [(c, run) for run in range(lanes)], 1, episodes)
    warm_up(w)
    engine, floor, learning, steps = least_timings(w, repeats)
    rate = membound.bandwidth()
    n_features, n_actions = (c.order + 1) ** 6, 3
    memory = membound.bound_us(n_features, n_actions, rate)
    return {
        "workload": f"(e) actor-critic · Acrobot-v1, order 3 (4096 features), {lanes} lanes",
        "steps": steps,
        "engine_us": engine,
        "floor_us": floor,
        "learning_us": learning,
        **_against_floor(engine, floor, learning),
        "bytes_per_step": membound.bytes_per_step(n_features, n_actions),
        "bandwidth_gb_s": rate / 1e9,
        "memory_bound_us": memory,
        "learning_over_memory": learning / memory,
    }


def report_workload(workers: int, more_runs: int | None = None) -> dict:
    """Workload (d): every experiment of the report, cold, with ``workers`` processes.

    Runs ``rl687 report --no-build`` into a fresh results cache and a scratch copy
    of the generated notebooks; returns the wall time, the environment steps the
    experiments took (summed over the cache it filled) and the peak memory of the
    whole process tree. With ``more_runs``, the audit's second judgement rests on
    that many runs (``--set more_runs=...``) instead of ``report.yml``'s: at the
    study's runs (`study.runs`), every page rests on the study's runs alone.
    """
    import subprocess
    import sys
    import tempfile
    import threading
    from pathlib import Path

    import psutil

    from rl687.report.build import find_root

    root = find_root()
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "chunks.jsonl"
        env = dict(
            os.environ,
            RL687_CACHE_DIR=tmp,
            RL687_GENERATED_DIR=str(Path(tmp) / "gen"),
            **{CHUNK_LOG_ENV: str(log)},
        )
        cmd = [sys.executable, "-m", "rl687", "report", "--no-build", "--workers", str(workers)]
        if more_runs is not None:
            cmd += ["--set", f"more_runs={more_runs}"]
        start = time.perf_counter()
        proc = subprocess.Popen(
            cmd, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
        )
        peak = [0]

        def sample() -> None:
            parent = psutil.Process(proc.pid)
            while proc.poll() is None:
                try:
                    tree = [parent, *parent.children(recursive=True)]
                    peak[0] = max(peak[0], sum(p.memory_info().rss for p in tree))
                except psutil.Error:
                    pass
                time.sleep(0.2)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        _, err = proc.communicate()
        elapsed = time.perf_counter() - start
        sampler.join()
        if proc.returncode != 0:
            raise RuntimeError(f"rl687 report failed:\n{err}")
        steps = 0
        for f in Path(tmp).glob("*.npz"):
            with np.load(f, allow_pickle=False) as z:
                steps += int(z["lengths"].sum())
        groups: dict[tuple, int] = {}
        for line in log.read_text().splitlines() if log.exists() else []:
            chunk = json.loads(line)
            key = (chunk["algo"], chunk["env_id"], chunk["features"], chunk["order"])
            groups[key] = groups.get(key, 0) + chunk["steps"]
    return {
        "workers": workers,
        "more_runs": more_runs,
        "seconds": elapsed,
        "steps": steps,
        "us_per_step": elapsed / max(steps, 1) * 1e6,
        "peak_rss_gib": peak[0] / 2**30,
        "groups": [
            dict(zip(("algo", "env_id", "features", "order"), k, strict=True), steps=n)
            for k, n in sorted(groups.items(), key=lambda kv: -kv[1])
        ],
    }


def report_bound(
    groups: list[dict],
    cores: int,
    lanes: int = 10,
    episodes: int = 30,
    least: float = 0.001,
    rates: dict | None = None,
) -> dict:
    """A lower bound of workload (d): the floor and learning of every step it took, over ``cores``.

    ``groups`` are the batch groups of a `report_workload` run with the environment
    steps each took. A group's floor and learning per step are measured on a
    sample of it: ``lanes`` lanes of the study's setting of its algorithm and
    environment at its order, for ``episodes`` episodes (the least of two
    timings). Groups with fewer than a fraction ``least`` of all steps are left
    out (their samples, often diverging within a few steps, would time making a
    batch more than stepping it), and so is the learning of an algorithm
    without a learning kernel here (Sarsa(λ)): both keep the bound a bound.
    Returns the CPU-seconds and the seconds on ``cores`` cores, with no time
    for anything else (the notebooks' own work, their start, their figures),
    the steps left out, and each group's figures. A group already in ``rates``
    (its floor and learning, by algorithm, environment, features and order) is
    not timed again, and a group timed is added to it.
    """
    rates = {} if rates is None else rates
    rows, total, left_out = [], 0.0, 0
    everything = sum(g["steps"] for g in groups)
    for g in groups:
        if g["steps"] < least * everything:
            left_out += g["steps"]
            continue
        key = (g["algo"], g["env_id"], g["features"], g["order"])
        if key not in rates:
            rates[key] = _group_rates(g, lanes, episodes)
        floor, learning = rates[key]
        seconds = g["steps"] * (floor + learning) / 1e6
        total += seconds
        rows.append({**g, "floor_us": floor, "learning_us": learning, "seconds": seconds})
    return {
        "cpu_seconds": total,
        "seconds": total / cores,
        "cores": cores,
        "steps_left_out": left_out,
        "groups": rows,
    }


def _group_rates(group: dict, lanes: int, episodes: int) -> tuple[float, float]:
    """µs per step of a batch group's floor and learning, timed on a sample of it."""
    try:
        setting = dict(study.page(group["algo"], group["env_id"])["setting"])
    except ConfigError:
        setting = {}
    setting.update(order=group["order"], features=group["features"], episodes=episodes)
    config = rl687.make_config(group["algo"], env_id=group["env_id"], **setting)
    w = Workload("sample", [(config, run) for run in range(lanes)], 1, 1)
    warm_up(w)
    _, floor, learning, _ = least_timings(w, 2, learns=config.algo in ("sarsa", "actor-critic"))
    return floor, learning


def default_cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def report_table(cores: int) -> dict:
    """Time (d) and print its table: the report's experiments cold, and their bound.

    (d) proper is the report at the study's runs (`study.runs`, the audit's second
    judgement included), on 1 worker and on ``cores``; then the report as
    ``report.yml`` builds it, whose audit adds more runs of every setting, on
    ``cores``. Each is set against its bound (`report_bound`).
    """
    few = study.runs()
    print(
        "(d) the report's experiments, cold (rl687 report --no-build, empty cache); "
        f"first at the study's {few} runs, then as report.yml builds it"
    )
    print(
        f"{'runs':>14} {'workers':>8} {'seconds':>8} {'steps':>10} {'µs/step':>8} {'peak GiB':>9}"
    )
    runs, rates = [], {}
    for workers, more_runs in [*((w, few) for w in sorted({1, cores})), (cores, None)]:
        r = report_workload(workers, more_runs)
        r["bound"] = report_bound(r["groups"], cores, rates=rates)
        runs.append(r)
        label = f"the study's {few}" if more_runs is not None else "report.yml's"
        print(
            f"{label:>14} {r['workers']:8d} {r['seconds']:8.1f} {r['steps']:10d} "
            f"{r['us_per_step']:8.2f} {r['peak_rss_gib']:9.2f}"
        )
    if cores > 1:
        speedup = runs[0]["seconds"] / runs[1]["seconds"]
        print(f"{cores} workers against 1, at {few} runs: {speedup:.2f}x")
    for r in runs[-2:]:
        bound = r["bound"]
        print(
            f"bound of the {r['steps']:,} steps on {cores} workers: their floor and learning, "
            f"batch group by group, take {bound['cpu_seconds']:.1f} CPU-s, "
            f"{bound['seconds']:.1f} s on {cores} cores with nothing else; "
            f"(d) took {r['seconds'] / bound['seconds']:.2f}x "
            f"({bound['steps_left_out']:,} steps of groups too small to time left out)"
        )
    return {"report": runs}


def _print_row(r: dict) -> None:
    """One line of the workloads table; a workload with no reference timing shows ``-``."""
    timed = "reference_us" in r
    reference = f"{r['reference_us']:10.1f}" if timed else f"{'-':>10}"
    speedup = f"{r['speedup']:7.1f}x" if timed else f"{'':8}"
    print(
        f"{r['workload']:66} {r['steps']:8d} {reference} "
        f"{r['engine_us']:8.3f} {r['floor_us']:8.3f} {r['learning_us']:8.3f} "
        f"{speedup} {r['engine_over_floor']:8.2f}x {r['bound']:5.2f}x "
        f"{r['engine_over_bound']:8.2f}x"
    )


def main(
    quick: bool = False, json_path: str | None = None, report: bool = False, cold: bool = False
) -> int:
    """Print the table of measurements (and write it as JSON if asked).

    With ``report``, also time workload (d), the report's experiments cold, and
    their bound (`report_table`). With ``cold``, first the seconds from a fresh
    process to a first result, from an empty compile cache and warm
    (`rl687.bench.coldstart`).
    """
    gym.logger.min_level = 40
    cores = default_cores()
    print(
        f"rl687 {rl687.__version__} bench on {cores} cores"
        f"{' (quick workloads)' if quick else ''}; µs per environment step"
    )
    cold_rows = None
    if cold:
        cold_rows = coldstart.measure()
        coldstart.print_table(cold_rows)
    rows = measure(quick)
    print(
        f"{'workload':66} {'steps':>8} {'reference':>10} {'engine':>8} {'floor':>8} "
        f"{'learning':>8} {'ref/eng':>8} {'eng/floor':>9} {'bound':>6} {'eng/bound':>9}"
    )
    for r in rows:
        _print_row(r)
    e = many_lanes()
    _print_row(e)
    print(
        f"    (e)'s learning against memory: {e['memory_bound_us']:.2f} µs to move "
        f"{e['bytes_per_step'] / 1e3:.0f} kB a step at {e['bandwidth_gb_s']:.1f} GB/s; "
        f"learning/memory {e['learning_over_memory']:.2f}x, "
        f"engine/memory {e['engine_us'] / e['memory_bound_us']:.2f}x"
    )
    result = {"cores": cores, "version": rl687.__version__, "workloads": rows, "many_lanes": e}
    if cold_rows is not None:
        result["cold"] = cold_rows
    if report:
        result.update(report_table(cores))
    if json_path:
        with open(json_path, "w") as f:
            json.dump(result, f, indent=2)
    return 0
