"""The memory a request needs, estimated before any work, and refused if it cannot fit.

The estimate adds up what grows with the request:

- the results kept until the end: per run, a record of every episode (return,
  length, divergence: 17 bytes) and the learned weights, and the rows of the
  DataFrame made of them;
- in each worker, the batch of lanes it runs: per lane the numbers its
  environment draws ahead and its generators' states (`AHEAD`), its episode
  records, weights, features, and the state its algorithm keeps per lane
  (``lane_state`` of its configuration: n-step SARSA's ring of the last n + 1
  feature vectors, Sarsa(λ)'s traces).

It is an estimate (within a small factor), meant to refuse at once what could
never fit, rather than to fail after hours or be killed by the system.
"""

from __future__ import annotations

import math

from rl687.errors import ConfigError

#: Numbers a lane holds for its random draws, at most: a block of 64 start states of
#: up to 10 numbers (`rl687.numerics.rng.StartBuffer`), and two generators' states of 4 words.
AHEAD = 64 * 10 + 2 * 4

#: Bytes of one episode's record: return (8), length (8), diverged (1).
RECORD = 17

#: Bytes of one row of a results DataFrame, per column, with the copy ``pd.concat`` makes.
ROW_COLUMN = 16

#: Columns of a results DataFrame besides the configuration's fields.
RESULT_COLUMNS = 5


def _fmt(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError("unreachable")


def weight_count(config, n_features: int, n_actions: int) -> int:
    """Numbers in one run's learned weights, as its configuration declares them.

    Its ``weight_shapes``: q̂'s w; the actor-critic's w and θ.
    """
    return sum(math.prod(shape) for shape in config.weight_shapes(n_features, n_actions).values())


def lane_bytes(config, n_features: int, n_actions: int) -> tuple[int, int, int]:
    """Memory of one lane while a worker runs it: (its algorithm's state, records, the rest).

    The algorithm's state is what its configuration declares a lane keeps (``lane_state``).
    """
    state = 8 * sum(count for count, _ in config.lane_state(n_features, n_actions).values())
    rest = 8 * (AHEAD + 2 * weight_count(config, n_features, n_actions) + 2 * n_features)
    return state, RECORD * config.episodes, rest


def _state_parameter(configs: list, dims) -> str:
    """The parameter that makes the largest per-lane state of ``configs`` large."""
    best, name = -1, "order"
    for c in configs:
        for count, parameter in c.lane_state(*dims(c)).values():
            if count > best:
                best, name = count, parameter
    return name


def estimate(configs: list, chunks: list[list], workers: int, dims) -> list[tuple[str, str, int]]:
    """The parts of the memory a computation needs: (what, parameter to lower, bytes).

    ``chunks`` are the batches of (config, run, ...) lanes still to run, of which
    ``workers`` run at once; ``dims(config)`` gives a configuration's (features,
    actions).
    """
    import dataclasses

    records = weights = 0
    for c in configs:
        n_features, n_actions = dims(c)
        columns = len(dataclasses.fields(c)) + RESULT_COLUMNS
        records += c.runs * c.episodes * (RECORD + ROW_COLUMN * columns)
        weights += c.runs * 8 * weight_count(c, n_features, n_actions)
    per_chunk = [
        [
            sum(parts)
            for parts in zip(*(lane_bytes(lane[0], *dims(lane[0])) for lane in ch), strict=True)
        ]
        for ch in chunks
    ]
    running = sorted(per_chunk, key=sum, reverse=True)[:workers]
    state, lane_records, rest = (sum(p[k] for p in running) for k in range(3))
    runs = sum(c.runs for c in configs)
    longest = max((c.episodes for c in configs), default=0)
    return [
        ("the results of every episode", "runs" if runs > longest else "episodes", records),
        ("the learned weights of every run", "order", weights),
        (
            "the algorithms' state of the lanes running at once",
            _state_parameter(configs, dims),
            state,
        ),
        ("the episode records of the lanes running at once", "episodes", lane_records),
        ("the draws and weights of the lanes running at once", "workers", rest),
    ]


def check_fits(parts: list[tuple[str, str, int]], available: int) -> None:
    """Refuse a request whose estimated memory exceeds ``available`` bytes.

    Raises
    ------
    ConfigError
        Naming the largest part, the parameter that makes it large, and the estimate.
    """
    total = sum(b for _, _, b in parts)
    if total <= available:
        return
    what, param, _ = max(parts, key=lambda p: p[2])
    raise ConfigError(
        f"{param} must be smaller: this request needs about {_fmt(total)} of memory, "
        f"mostly for {what}, and {_fmt(available)} is available"
    )


def available_memory() -> int:
    """Bytes of memory available to this process now."""
    import psutil

    return int(psutil.virtual_memory().available)


def check_configs(configs: list, dims) -> None:
    """Refuse, before anything is computed or read, configurations that could never fit.

    What `estimate` gives whatever the cache holds and however the lanes are
    chunked: the results of every episode and the weights of every run, and the
    largest single lane (its n-step ring and records). `rl687.running.compute.compute`
    checks the full estimate again once it knows the runs left to compute; this is
    what ``rl687 report`` checks for every page before any notebook starts.
    ``dims(config)`` gives a configuration's (features, actions).

    Raises
    ------
    ConfigError
        As `check_fits`: the parameter that makes the request large, and the estimate.
    """
    lanes = [[(c, 0)] for c in configs]
    check_fits(estimate(configs, lanes, 1, dims), available_memory())
