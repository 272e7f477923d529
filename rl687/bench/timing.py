"""The timers of ``rl687 bench``: µs per environment step of each loop, the least of repeats.

reference
    the single-run reference loop (`rl687.learning.algorithms`) on a sample of the
    lanes (`time_reference`);
engine
    the batched engine on all lanes (`time_engine`);
floor and learning
    the two parts of the bound (`rl687.bench.bound`): `time_floor`, `time_learning`.

Before the timings, `warm_up` runs one short episode in each loop, so that
compiling (or loading the compiled functions from numba's cache) is not counted;
`least_timings` keeps the least of repeated timings, as ``timeit`` does.
"""

from __future__ import annotations

import os
import time

import numpy as np

from rl687.bench import bound
from rl687.bench.workloads import Workload
from rl687.learning.algorithms import get, run_lanes


def warm_up(w: Workload) -> None:
    """Run one short episode of ``w`` in each loop, so that no timing includes compiling.

    The compiled functions are built (or loaded from numba's cache) on first use.
    """
    short = [(c.replace(episodes=1), run) for c, run in w.lanes[:2]]
    _, _, lengths = time_engine(Workload(w.name, short, 1, 1))
    time_floor(Workload(w.name, short, 1, 1), lengths)
    get(short[0][0].algo).reference(short[0][0], 0)


def time_reference(w: Workload) -> float:
    """µs per environment step of the reference loop on the first lanes of ``w``."""
    steps, start = 0, time.perf_counter()
    for config, run in w.lanes[: w.reference_lanes]:
        out = get(config.algo).reference(config.replace(episodes=w.reference_episodes), run)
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


def time_floor(w: Workload, episode_lengths: list[np.ndarray]) -> float:
    """µs per environment step of the batched env and the features alone, random actions.

    Each lane replays the episode lengths the engine's run of it had (the same
    steps and the same resets, in a compiled loop like the engine's), under a
    fixed random policy and with no learning (`rl687.bench.bound.replay`).
    """
    seconds, steps = bound.replay(w, episode_lengths)
    return seconds / max(steps, 1) * 1e6


def time_learning(w: Workload, steps: int) -> float:
    """µs per environment step of the arithmetic on the weights alone, for ``w``'s lanes.

    Over about ``steps`` steps of the lanes (`rl687.bench.bound.learning`).
    """
    seconds, taken = bound.learning(w, steps)
    return seconds / taken * 1e6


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


def default_cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
