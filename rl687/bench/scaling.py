"""The scaling studies of the performance page: µs per step against features and against lanes.

Each point times the reference loop, the engine and the floor once
(`rl687.bench.timing`); the performance page repeats them for its intervals.
"""

from __future__ import annotations

from rl687.bench.timing import time_engine, time_floor, time_reference, warm_up
from rl687.bench.workloads import Workload, features_config, sarsa_cartpole


def scaling_with_features(orders=(1, 2, 3, 4), lanes: int = 10, episodes: int = 1) -> list[dict]:
    """µs per step against the number of features: actor-critic on Acrobot-v1, order by order.

    The reference loop runs one lane for the same episodes; the engine and floor
    run ``lanes`` lanes.
    """
    rows = []
    for order in orders:
        c = features_config(order, episodes)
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
    c = sarsa_cartpole(episodes, alpha=0.001)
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
