"""Experiments: `run` one setting or `sweep` many, as tidy DataFrames, cached on disk.

A setting is a validated configuration (`rl687.learning.config`); its ``runs`` lanes are
run by the batched engine, grouped with every other lane that can share a batch
and spread over worker processes, or over a Dask cluster (``client=``), by
`rl687.running.compute.compute`. Lanes are independent, so how they are grouped or
spread changes no number. One row of the result is one episode::

    algo, env_id, <every hyperparameter>, episodes, runs, seed, run, episode,
    return, length, diverged

Each run is cached on its own as soon as its batch finishes (`rl687.running.cache`), so an
interrupted sweep keeps the runs it finished and computes only the rest when asked
again. An entry's key is a hash of the setting's full configuration, the run's
index, the library version and the source of the modules that compute results
(`rl687.running.keys`).

Every value is checked before any work: the configuration's fields by their
configuration and by the range compiled code takes (`rl687.running.ranges`), a −0
read as 0, and the engine's options by `engine_options`: ``cache`` a bool, ``client``
a Dask client or a scheduler's address.
"""

from __future__ import annotations

import dataclasses
import itertools
import json

import numpy as np
import pandas as pd

from rl687.errors import ConfigError
from rl687.learning.algorithms import make_config
from rl687.learning.episodes import Episodes
from rl687.running import budget, ranges
from rl687.running.compute import compute
from rl687.running.keys import dims


def check_memory(configs: list) -> None:
    """Refuse configurations whose results could never fit in memory (`budget.check_configs`)."""
    budget.check_configs(list(configs), dims)


def make_checked(algo: str, **params):
    """`rl687.make_config` of ``params`` (−0 read as 0), then in the range compiled code takes."""
    return ranges.check(make_config(algo, **ranges.canonical(params)))


def engine_options(workers, cache, client) -> dict:
    """The ``workers``, ``cache`` and ``client`` of `compute`, checked before any work.

    ``client`` is a ``distributed.Client``, or the address of a running Dask
    scheduler, which is connected to (`rl687.running.distributed.connect`).

    Raises
    ------
    ConfigError
        For a ``cache`` that is not a bool, or a ``client`` that is neither a Dask
        client nor the address of a scheduler that answers.
    """
    if not isinstance(cache, bool):
        raise ConfigError(f"cache must be True or False; got {cache!r}")
    what = "client must be a distributed.Client or the address of a running Dask scheduler"
    if isinstance(client, str):
        from rl687.running.distributed import connect

        try:
            client = connect(client)
        except ConfigError:
            raise ConfigError(
                f"{what} (e.g. tcp://127.0.0.1:8786); got {client!r}, where none answers"
            ) from None
    elif client is not None:
        try:
            from distributed import Client
        except ImportError:
            Client = None
        if Client is None or not isinstance(client, Client):
            raise ConfigError(f"{what}; got {client!r}")
    return {"workers": workers, "cache": cache, "client": client}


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
        make_checked(algo, env_id=env_id, **dict(zip(names, combo, strict=True)))
        for combo in itertools.product(*grid.values())
    ]


def run(
    algo: str,
    env_id: str,
    *,
    workers: int | None = None,
    cache: bool = True,
    client=None,
    **params,
) -> pd.DataFrame:
    """Run one setting of ``algo`` on ``env_id`` for ``runs`` seeds; one row per episode.

    Parameters
    ----------
    algo : {"sarsa", "actor-critic", "sarsa-lambda"}
    env_id : str
        A gymnasium id, e.g. ``"CartPole-v1"`` or ``"rl687/GridWorld687-v0"``.
    workers : int, optional
        Worker processes (default: all cores). Results do not depend on it.
    cache : bool
        Read and write the results cache (`rl687.running.cache`).
    client : distributed.Client or str, optional
        Run the lanes on this Dask cluster (a client, or its scheduler's address such
        as ``tcp://10.0.0.1:8786``) instead of local processes; the same results, bit
        for bit.
    **params
        Any field of the algorithm's configuration (`rl687.SarsaConfig`,
        `rl687.ActorCriticConfig`, ...).

    Raises
    ------
    ConfigError
        Before any work, for a parameter outside what is allowed.

    Examples
    --------
    Two runs of n-step SARSA on CartPole, three episodes each; a return is the
    episode's number of steps:

    >>> import rl687
    >>> df = rl687.run("sarsa", "CartPole-v1", episodes=3, runs=2, cache=False, workers=1)
    >>> df.shape
    (6, 23)
    >>> list(df.columns[-5:])
    ['run', 'episode', 'return', 'length', 'diverged']
    >>> df.loc[df.run == 0, "length"].tolist()
    [19, 13, 19]
    >>> df.groupby("run")["return"].sum().tolist()
    [51.0, 59.0]
    """
    config = make_checked(algo, env_id=env_id, **params)
    engine = engine_options(workers, cache, client)
    return to_frame(config, compute([config], **engine)[0])


def sweep(
    algo: str,
    env_id: str,
    *,
    workers: int | None = None,
    cache: bool = True,
    client=None,
    **params,
) -> pd.DataFrame:
    """Run every combination of the list-valued ``params``; the rows of all settings.

    ``workers``, ``cache`` and ``client`` are as in `run`. The settings' lanes
    are batched together; each run is the same as `run` of its setting alone.

    Raises
    ------
    ConfigError
        Before any work, for a parameter outside what is allowed or an empty list.

    Examples
    --------
    Four settings of n-step SARSA on CartPole, the products of two lists:

    >>> import rl687
    >>> df = rl687.sweep(
    ...     "sarsa", "CartPole-v1", n=[1, 4], alpha=[0.001, 0.01], episodes=3, runs=1,
    ...     cache=False, workers=1,
    ... )
    >>> df.shape
    (12, 23)
    >>> df.groupby(["n", "alpha"])["return"].mean().round(2).to_dict()
    {(1, 0.001): 28.0, (1, 0.01): 15.33, (4, 0.001): 17.0, (4, 0.01): 17.0}
    """
    configs = settings(algo, env_id, **params)
    return run_settings(configs, workers=workers, cache=cache, client=client)


def run_settings(
    configs: list,
    *,
    workers: int | None = None,
    cache: bool = True,
    client=None,
    stats: dict | None = None,
    progress=None,
) -> pd.DataFrame:
    """The rows of every run of ``configs`` (as `settings` makes them), their lanes batched.

    What `sweep` does once its settings are made, and the command line's ``run`` and
    ``sweep`` after theirs: ``workers``, ``cache`` and ``client`` are as in `run`;
    ``stats`` and ``progress`` are `rl687.running.compute.compute`'s.
    """
    engine = engine_options(workers, cache, client)
    results = compute(configs, **engine, stats=stats, progress=progress)
    return pd.concat(
        [to_frame(c, r) for c, r in zip(configs, results, strict=True)], ignore_index=True
    )


def learned(
    algo: str,
    env_id: str,
    *,
    workers: int | None = None,
    cache: bool = True,
    client=None,
    **params,
) -> list[Episodes]:
    """Like `run`, but return each run's `Episodes`, learned weights included.

    Examples
    --------
    One run of actor-critic on CartPole, with its critic's weights ``w`` and its
    actor's ``theta`` (one row per action) at the end:

    >>> import rl687
    >>> runs = rl687.learned(
    ...     "actor-critic", "CartPole-v1", episodes=3, runs=1, cache=False, workers=1
    ... )
    >>> len(runs), runs[0].returns.tolist()
    (1, [18.0, 18.0, 13.0])
    >>> {name: w.shape for name, w in runs[0].weights.items()}
    {'w': (16,), 'theta': (2, 16)}
    """
    config = make_checked(algo, env_id=env_id, **params)
    engine = engine_options(workers, cache, client)
    return compute([config], **engine)[0]
