"""``rl687 bench``'s table: the cost of an environment step, batched and not, against its bound.

For each workload (`rl687.bench.workloads`), in one process and one run, the
reference loop, the engine, the floor and the learning (`rl687.bench.timing`,
`rl687.bench.bound`), each in microseconds per environment step, with the ratios
reference/engine (the speed-up), engine/floor (what learning adds), the bound
(floor + learning)/floor, and engine/(floor + learning): what the engine's own
bookkeeping adds to the least it could cost. Workload (e) adds its memory bound
(`rl687.bench.membound`); workload (f), MountainCar-v0 with (a)'s lanes and as
many features, its engine's µs per step against (a)'s; ``--cold`` the seconds to
a first result (`rl687.bench.coldstart`).
"""

from __future__ import annotations

import json
from collections.abc import Callable

import gymnasium as gym

import rl687
from rl687.bench import coldstart, membound
from rl687.bench.bound import against_floor
from rl687.bench.timing import default_cores, least_timings, time_reference, warm_up
from rl687.bench.workloads import Workload, many_lanes_workload, mountain_car_workload, workloads


def measure(quick: bool = False, repeats: int = 3) -> list[dict]:
    """Run every fixed workload; return one row of measurements per workload (`measure_one`)."""
    return [measure_one(w, repeats) for w in workloads(quick)]


def measure_one(w: Workload, repeats: int = 3) -> dict:
    """The row of measurements of ``w``: its reference, engine, floor and learning, and ratios.

    The engine, the floor and the learning are the least of ``repeats`` timings
    (`rl687.bench.timing.least_timings`).
    """
    warm_up(w)
    engine, floor, learning, steps = least_timings(w, repeats)
    reference = time_reference(w)
    return {
        "workload": w.name,
        "steps": steps,
        "reference_us": reference,
        "engine_us": engine,
        "floor_us": floor,
        "learning_us": learning,
        "speedup": reference / engine,
        **against_floor(engine, floor, learning),
    }


def many_lanes(lanes: int = 1000, episodes: int = 1, repeats: int = 2) -> dict:
    """Workload (e): actor-critic on Acrobot-v1, order 3, ``lanes`` lanes, against its memory bound.

    The engine's µs per step beside its floor and learning at this many lanes,
    whose weights no longer stay in the caches, and beside
    `rl687.bench.membound.bound_us`: the bytes a step moves over the bandwidth
    measured now, on this machine. Each is the least of ``repeats`` timings.
    """
    w = many_lanes_workload(lanes, episodes)
    c = w.lanes[0][0]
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
        **against_floor(engine, floor, learning),
        "bytes_per_step": membound.bytes_per_step(n_features, n_actions),
        "bandwidth_gb_s": rate / 1e9,
        "memory_bound_us": memory,
        "learning_over_memory": learning / memory,
    }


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
    quick: bool = False,
    json_path: str | None = None,
    cold: bool = False,
    more: Callable[[int], dict] | None = None,
) -> int:
    """Print the table of measurements (and write it as JSON if asked).

    With ``cold``, first the seconds from a fresh process to a first result,
    from an empty compile cache and warm (`rl687.bench.coldstart`). ``more``,
    called with the cores after the table, times and prints what it adds, whose
    results join the JSON's: ``rl687 bench --report`` passes workload (d), the
    report's experiments cold against their bound (`rl687.report.cost.report_table`,
    in the layer above).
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
    f = measure_one(mountain_car_workload(quick))
    _print_row(f)
    print(
        f"    (f) against (a), the same lanes and as many features: MountainCar's engine "
        f"{f['engine_us']:.3f} µs a step, CartPole's {rows[0]['engine_us']:.3f}: "
        f"{f['engine_us'] / rows[0]['engine_us']:.2f}x"
    )
    e = many_lanes()
    _print_row(e)
    print(
        f"    (e)'s learning against memory: {e['memory_bound_us']:.2f} µs to move "
        f"{e['bytes_per_step'] / 1e3:.0f} kB a step at {e['bandwidth_gb_s']:.1f} GB/s; "
        f"learning/memory {e['learning_over_memory']:.2f}x, "
        f"engine/memory {e['engine_us'] / e['memory_bound_us']:.2f}x"
    )
    result = {
        "cores": cores,
        "version": rl687.__version__,
        "workloads": rows,
        "mountain_car": f,
        "many_lanes": e,
    }
    if cold_rows is not None:
        result["cold"] = cold_rows
    if more is not None:
        result.update(more(cores))
    if json_path:
        with open(json_path, "w") as f:
            json.dump(result, f, indent=2)
    return 0
