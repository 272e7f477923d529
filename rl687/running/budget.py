"""The memory a request needs, estimated before any work, and refused if it cannot fit.

The estimate adds up what grows with the request:

- the results kept until the end: per run, a record of every episode (return,
  length, divergence: 17 bytes) and the learned weights, and the rows of the
  DataFrame made of them;
- in each worker, the batch of lanes it runs: per lane the numbers its
  environment draws ahead and its generators' states (`AHEAD`), its episode
  records, weights, features, and for n-step SARSA the ring of the last n + 1
  feature vectors.

It is an estimate (within a small factor), meant to refuse at once what could
never fit, rather than to fail after hours or be killed by the system.
"""

from __future__ import annotations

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
    """Numbers in one run's learned parameters (w; and θ for actor-critic)."""
    return n_actions * n_features + (n_features if config.algo == "actor-critic" else 0)


def lane_bytes(config, n_features: int, n_actions: int) -> tuple[int, int, int]:
    """Memory of one lane while a worker runs it: (n-step ring, episode records, the rest)."""
    ring = 8 * (config.n + 1) * n_features if config.algo == "sarsa" else 0
    rest = 8 * (AHEAD + 2 * weight_count(config, n_features, n_actions) + 2 * n_features)
    return ring, RECORD * config.episodes, rest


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
    ring, lane_records, rest = (sum(p[k] for p in running) for k in range(3))
    runs = sum(c.runs for c in configs)
    longest = max((c.episodes for c in configs), default=0)
    return [
        ("the results of every episode", "runs" if runs > longest else "episodes", records),
        ("the learned weights of every run", "order", weights),
        ("the n-step rings of the lanes running at once", "n", ring),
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
