"""Experiments: `run` one setting or `sweep` many, as tidy DataFrames, cached on disk.

A setting is a validated configuration (`rl687.config`); its ``runs`` lanes are
run by the batched engine, grouped with every other lane that can share a batch
and spread over worker processes. Lanes are independent, so how they are grouped
or spread changes no number. One row of the result is one episode::

    algo, env_id, <every hyperparameter>, episodes, runs, seed, run, episode,
    return, length, diverged

Results are cached per setting in ``RL687_CACHE_DIR`` (default ``.rl687-cache`` in
the working directory) as ``.npz`` files, read without pickle, keyed by a hash of
the full configuration, the library version and the source of the modules that
compute results.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import itertools
import json
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd

from rl687 import __version__
from rl687.agents.common import Episodes
from rl687.config import ConfigError, make_config
from rl687.engine import batch_key, run_lanes
from rl687.features import make_features


def cache_dir() -> Path:
    """The results cache directory: ``$RL687_CACHE_DIR`` or ``./.rl687-cache``."""
    return Path(os.environ.get("RL687_CACHE_DIR", ".rl687-cache"))


#: The modules whose code decides a result; the cache key hashes their source too.
RESULT_MODULES = ("agents", "engine", "envs", "features.py", "config.py")


@functools.cache
def code_digest() -> str:
    """A hash of the source of `RESULT_MODULES`, so that changed code never reads stale results."""
    root = Path(__file__).parent
    h = hashlib.sha256()
    for name in RESULT_MODULES:
        path = root / name
        for f in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            h.update(f.relative_to(root).as_posix().encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def config_key(config) -> str:
    """A hash of every field of ``config``, the library version and `code_digest`."""
    fields = dataclasses.asdict(config)
    text = json.dumps(
        {"version": __version__, "code": code_digest(), **fields}, sort_keys=True, default=str
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def _save(path: Path, runs: list[Episodes]) -> None:
    arrays = {
        "returns": np.stack([r.returns for r in runs]),
        "lengths": np.stack([r.lengths for r in runs]),
        "diverged": np.stack([r.diverged for r in runs]),
    }
    for name in runs[0].weights:
        arrays[f"weights_{name}"] = np.stack([r.weights[name] for r in runs])
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez_compressed(tmp, **arrays)
    os.replace(tmp, path)


def _load(path: Path) -> list[Episodes] | None:
    try:
        with np.load(path, allow_pickle=False) as z:
            names = [k[len("weights_") :] for k in z.files if k.startswith("weights_")]
            return [
                Episodes(
                    z["returns"][i],
                    z["lengths"][i],
                    z["diverged"][i],
                    {k: z[f"weights_{k}"][i] for k in names},
                )
                for i in range(len(z["returns"]))
            ]
    except (OSError, ValueError, KeyError):
        return None


def _run_chunk(lanes: list[tuple]) -> tuple[list[Episodes], int]:
    batch = run_lanes(lanes)
    return batch.results, batch.steps


def default_workers() -> int:
    """All cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def compute(
    configs: list, *, workers: int | None = None, cache: bool = True, stats: dict | None = None
) -> list[list[Episodes]]:
    """Return, for each configuration, the `Episodes` of each of its runs.

    Cached settings are read; the others are run by the batched engine, their
    lanes grouped by `rl687.engine.batch_key` and split over ``workers`` processes
    (default: all cores). ``stats``, if given, receives ``steps`` (environment
    steps taken) and ``lanes`` (lanes run).
    """
    workers = default_workers() if workers is None else workers
    if not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers must be an integer >= 1; got {workers!r}")
    out: list[list[Episodes] | None] = [None] * len(configs)
    todo: dict[tuple, list[tuple]] = {}
    for i, c in enumerate(configs):
        if cache and (hit := _load(cache_dir() / f"{config_key(c)}.npz")) is not None:
            out[i] = hit
            continue
        todo.setdefault(batch_key(c), []).extend((c, run, i) for run in range(c.runs))
    chunks = split_batches(
        list(todo.values()), workers, cost=lambda ch: sum(lane_cost(lane) for lane in ch)
    )
    partial: dict[int, dict[int, Episodes]] = {}
    steps = 0
    lane_lists = [[(c, run) for c, run, _ in ch] for ch in chunks]
    for k, (episodes, n_steps) in _map_chunks(lane_lists, workers):
        steps += n_steps
        for (_, run, i), ep in zip(chunks[k], episodes, strict=True):
            runs = partial.setdefault(i, {})
            runs[run] = ep
            if len(runs) == configs[i].runs:  # stored as soon as complete, not at the end
                out[i] = [runs[r] for r in range(configs[i].runs)]
                if cache:
                    _save(cache_dir() / f"{config_key(configs[i])}.npz", out[i])
    if stats is not None:
        stats.update(steps=steps, lanes=sum(len(ch) for ch in chunks))
    return out


def _map_chunks(lane_lists: list[list], workers: int):
    """Run each chunk of lanes, in this process or over a pool of ``workers``.

    Yields (index of the chunk, its result) as each finishes, so that the caller
    can keep what is done even if a later chunk fails or is interrupted.
    """
    if workers == 1 or len(lane_lists) <= 1:
        for k, lanes in enumerate(lane_lists):
            yield k, _run_chunk(lanes)
        return
    with ProcessPoolExecutor(min(workers, len(lane_lists)), mp_context=_context()) as pool:
        futures = {pool.submit(_run_chunk, lanes): k for k, lanes in enumerate(lane_lists)}
        for future in as_completed(futures):
            yield futures[future], future.result()


_N_FEATURES: dict[tuple, int] = {}


def lane_cost(lane: tuple) -> int:
    """A lane's expected work, for sharing it out: episodes × features of its config."""
    c = lane[0]
    key = batch_key(c)
    if key not in _N_FEATURES:
        _N_FEATURES[key] = make_features(c, gym.make(c.env_id).observation_space).n_features
    return c.episodes * _N_FEATURES[key]


def split_batches(groups: list[list], workers: int, cost=len) -> list[list]:
    """Chunks of lanes to run, each within one group, costliest first.

    The costliest chunk is halved while there are fewer chunks than workers, or
    while it alone costs more than a worker's share, so that no worker is left
    with one long batch at the end. ``cost(chunk)`` is a chunk's expected work.
    """
    chunks = [g for g in groups if g]
    share = sum(cost(g) for g in chunks) / workers
    while chunks:
        chunks.sort(key=cost, reverse=True)
        big = chunks[0]
        if len(big) < 2 or (len(chunks) >= workers and cost(big) <= share):
            break
        chunks = chunks[1:] + [big[0::2], big[1::2]]
    return sorted(chunks, key=cost, reverse=True)


def _context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def to_frame(config, runs: list[Episodes]) -> pd.DataFrame:
    """The tidy DataFrame of one setting: one row per (run, episode)."""
    n_runs, episodes = len(runs), config.episodes
    fields = {k: v for k, v in dataclasses.asdict(config).items() if k != "algo"}
    if fields["bounds"] is not None:
        fields["bounds"] = json.dumps(fields["bounds"])
    frame = pd.DataFrame(
        {
            "run": np.repeat(np.arange(n_runs), episodes),
            "episode": np.tile(np.arange(episodes), n_runs),
            "return": np.concatenate([r.returns for r in runs]),
            "length": np.concatenate([r.lengths for r in runs]),
            "diverged": np.concatenate([r.diverged for r in runs]),
        }
    )
    head = pd.DataFrame({"algo": config.algo, **fields}, index=frame.index)
    return pd.concat([head, frame], axis=1)


def settings(algo: str, env_id: str, **params) -> list:
    """All configurations of a sweep: the Cartesian product of every list-valued parameter."""
    grid = {
        k: (v if isinstance(v, list | tuple) and k != "bounds" else [v]) for k, v in params.items()
    }
    for k, values in grid.items():
        if len(values) == 0:
            raise ConfigError(f"{k} must have at least one value; got an empty list")
    names = list(grid)
    return [
        make_config(algo, env_id=env_id, **dict(zip(names, combo, strict=True)))
        for combo in itertools.product(*grid.values())
    ]


def run(
    algo: str, env_id: str, *, workers: int | None = None, cache: bool = True, **params
) -> pd.DataFrame:
    """Run one setting of ``algo`` on ``env_id`` for ``runs`` seeds; one row per episode.

    Parameters
    ----------
    algo : {"sarsa", "actor-critic"}
    env_id : str
        A gymnasium id, e.g. ``"CartPole-v1"`` or ``"rl687/GridWorld687-v0"``.
    workers : int, optional
        Worker processes (default: all cores). Results do not depend on it.
    cache : bool
        Read and write the results cache.
    **params
        Any field of `rl687.config.SarsaConfig` or `rl687.config.ActorCriticConfig`.

    Raises
    ------
    ConfigError
        Before any work, for a parameter outside what is allowed.
    """
    config = make_config(algo, env_id=env_id, **params)
    return to_frame(config, compute([config], workers=workers, cache=cache)[0])


def sweep(
    algo: str, env_id: str, *, workers: int | None = None, cache: bool = True, **params
) -> pd.DataFrame:
    """Run every combination of the list-valued ``params``; the rows of all settings."""
    configs = settings(algo, env_id, **params)
    results = compute(configs, workers=workers, cache=cache)
    return pd.concat(
        [to_frame(c, r) for c, r in zip(configs, results, strict=True)], ignore_index=True
    )


def learned(
    algo: str, env_id: str, *, workers: int | None = None, cache: bool = True, **params
) -> list[Episodes]:
    """Like `run`, but return each run's `Episodes`, learned weights included."""
    config = make_config(algo, env_id=env_id, **params)
    return compute([config], workers=workers, cache=cache)[0]
