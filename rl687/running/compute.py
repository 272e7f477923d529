"""Compute the runs of many settings: read from the cache, or run in chunks of lanes.

`compute` is what `rl687.run`, `sweep` and the pages call. It reads each run
that the results cache (`rl687.running.cache`) holds under its key
(`rl687.running.keys`), groups the others' lanes by batch (lanes that can step
together), cuts the groups into chunks (`split_batches`) and runs them in this
process, over a pool of workers (`rl687.running.pool`) or on a Dask cluster
(`rl687.running.distributed`). A chunk whose engine is not compiled yet runs its
short lanes in the reference loops meanwhile (`rl687.running.tiers`). Lanes are
independent, so how they are grouped or spread changes no number.

Each run is cached as soon as its chunk is done, with SIGINT and SIGTERM held
back while an entry and its count are written, so an interrupted request keeps
the runs it finished and computes only the rest when asked again.
"""

from __future__ import annotations

import contextlib
import copy
import json
import os
import signal
import threading
import time

from rl687.errors import ConfigError
from rl687.learning.algorithms import run_lanes
from rl687.learning.engine import batch_key
from rl687.learning.episodes import Episodes
from rl687.numerics import jit
from rl687.running import budget, rates, tiers, warmup
from rl687.running import cache as store
from rl687.running.cache import cache_dir
from rl687.running.distributed import connect, scheduler_from_env
from rl687.running.keys import code_digest, dims, expected_entry, run_key, setting_key
from rl687.running.progress import Progress

#: Chunks per worker that a computation's lanes are cut into, at least (while each keeps
#: `MIN_CHUNK_LANES`): no chunk takes more than 1 / PIECES = 5% of the computation's time, and
#: the work lost to an interrupt is at most the chunks running.
PIECES = 20

#: The fewest lanes a chunk is cut down to for that: smaller batches cost more per step.
MIN_CHUNK_LANES = 8

#: The most seconds a chunk is expected to take (`rl687.running.tiers.engine_seconds`): a
#: longer one is halved while both halves keep `FAST_CHUNK_LANES`, so that an interrupt of a
#: sweep of hours loses about this much of each worker's work, not 5% of the sweep.
CHUNK_SECONDS = 30.0

#: The fewest lanes a chunk is cut down to for `CHUNK_SECONDS`: the engine's cost of a step
#: at 32 lanes is within about 10% of its least (the performance page's lanes study).
FAST_CHUNK_LANES = 32

#: The most lanes in one chunk: bounds a worker's memory, whatever ``runs`` is.
MAX_CHUNK_LANES = 256

#: The environment variable naming a file that each chunk of lanes run appends one
#: JSON line to, with its batch group, lanes, environment steps, seconds and
#: CPU-seconds (its lanes run in the reference loops while the engine compiles get
#: a line of their own), so that one sees where the time of a long request went.
#: Unset, nothing is written.
CHUNK_LOG_ENV = "RL687_CHUNK_LOG"


def _log_chunk(lanes: list[tuple], steps: int, start: float, cpu: float) -> None:
    """Append ``lanes``' line to the chunk log (`CHUNK_LOG_ENV`), if there is one.

    ``start`` and ``cpu`` are `time.perf_counter` and `time.process_time` when
    they began.
    """
    if not (lanes and (path := os.environ.get(CHUNK_LOG_ENV))):
        return
    c = lanes[0][0]
    line = dict(
        algo=c.algo, env_id=c.env_id, features=c.features, order=c.order, lanes=len(lanes),
        steps=steps, seconds=round(time.perf_counter() - start, 4),
        cpu_seconds=round(time.process_time() - cpu, 4),
    )  # fmt: skip
    with open(path, "a") as f:  # one short write: lines of other processes do not mix
        f.write(json.dumps(line) + "\n")


def _run_chunk(lanes: list[tuple]) -> tuple[list[Episodes], int]:
    warmup.ensure_compiled([lanes[0][0]])
    start, cpu = time.perf_counter(), time.process_time()
    batch = run_lanes(lanes)
    _log_chunk(lanes, batch.steps, start, cpu)
    return batch.results, batch.steps


def _run_remote(lanes: list[tuple]) -> tuple[str, tuple[list[Episodes], int]]:
    """`_run_chunk` on a cluster's worker, with the digest of the code it ran."""
    return code_digest(), _run_chunk(lanes)


def default_workers() -> int:
    """All cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def compute(
    configs: list,
    *,
    workers: int | None = None,
    cache: bool = True,
    stats: dict | None = None,
    client=None,
    progress: Progress | None = None,
) -> list[list[Episodes]]:
    """Return, for each configuration, the `Episodes` of each of its runs.

    Cached runs are read; the others are run by the batched engine, their lanes
    grouped by `rl687.learning.engine.batch_key`, cut into chunks and run over ``workers``
    processes (default: all cores), or as tasks of the Dask ``client`` (or of the
    scheduler named by ``RL687_SCHEDULER``). Each run is cached as soon as its
    chunk is done. A run asked for more than once (two equal configurations, as a
    sweep's value that is the base setting's) is read or run once, and each
    asker gets its own copy. ``stats``, if given, is kept up to date as the work
    goes, so that it is right even after an interrupt: ``runs`` (of all settings,
    each distinct run once), ``cached`` (read from the cache), ``saved`` (computed
    and cached), ``steps`` (environment steps taken) and ``lanes`` (lanes run);
    ``unwritten``, at the end, the runs that could not be cached, which one
    `rl687.running.cache.CacheWarning` reports together (a full disk is one line,
    not one a run).

    Raises
    ------
    ConfigError
        Before any work: ``workers`` not a positive integer, a cache directory
        that cannot be written, or a request too large for the memory available.
    """
    workers = default_workers() if workers is None else workers
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise ConfigError(f"workers must be an integer >= 1; got {workers!r}")
    directory = cache_dir()
    if cache:
        store.check_writable(directory)
    if client is None and (address := scheduler_from_env()):
        client = connect(address)
    # on a cluster, the batches run on other machines: count one here, as a worker's share
    running = workers if client is None else 1
    # what the results alone need, before even looking at the cache
    budget.check_fits(budget.estimate(configs, [], running, dims), budget.available_memory())
    stats = {} if stats is None else stats
    stats.update(runs=0, cached=0, saved=0, steps=0, lanes=0)
    out: list[list[Episodes | None]] = [[None] * c.runs for c in configs]
    todo: dict[tuple, list[tuple]] = {}
    first: dict[str, tuple[int, int]] = {}  # run key -> (config, run) that reads or runs it
    again: dict[tuple[int, int], list[tuple[int, int]]] = {}  # -> the others that ask for it
    keys = [setting_key(c) for c in configs]
    seen: dict[int, tuple[int, int]] = {}  # by setting: its runs read, and their steps
    for i, c in enumerate(configs):
        expected = expected_entry(c) if cache else None
        for r in range(c.runs):
            key = run_key(c, r, keys[i])
            if key in first:
                again.setdefault(first[key], []).append((i, r))
                continue
            first[key] = (i, r)
            stats["runs"] += 1
            if cache and (hit := store.load(directory, key, expected)) is not None:
                out[i][r] = hit
                stats["cached"] += 1
                runs, steps = seen.get(i, (0, 0))
                seen[i] = (runs + 1, steps + int(hit.lengths.sum()))
            else:
                todo.setdefault(batch_key(c), []).append((c, r, i))
    for i, r in again:
        if out[i][r] is not None:
            _copy_to(out, i, r, again)
    complete = sum(all(x is not None for x in runs) for runs in out)
    chunks = plan_chunks(list(todo.values()), configs, workers)
    budget.check_fits(budget.estimate(configs, chunks, running, dims), budget.available_memory())
    lane_lists = [[(c, run) for c, run, _ in ch] for ch in chunks]
    say = progress.say if progress is not None else None
    unwritten: list[str] = []  # why each run not cached was not: said once, at the end
    measured = rates.load(directory) if cache else {}
    # the engine's time says what it costs only where nothing compiles meanwhile
    grouped = {batch_key(ch[0][0]): ch[0][0] for ch in chunks}.values()
    warm = client is None and all(warmup.is_ready(c) for c in grouped)
    if client is None:
        results = _local_chunks(lane_lists, workers, say)
    else:
        results = _map_chunks(lane_lists, workers, client)
    if progress is not None:
        estimate, at_most = (None, True)
        if client is None:
            estimate, at_most = rates.estimate(
                [ln for ch in chunks for ln in ch], seen, measured, running
            )
            if at_most:  # some lane at the bound: the bound of them all, as before
                estimate = expected_seconds(chunks, configs, running)
        progress.start(
            len(configs),
            complete,
            stats["runs"],
            stats["cached"],
            estimate,
            workers=running,
            at_most=at_most,
        )
    computed: dict[str, tuple[int, int]] = {}  # by batch group: episodes and steps run
    priced, began = 0.0, time.perf_counter()
    try:
        for k, (episodes, n_steps) in results:
            stats["steps"] += n_steps
            stats["lanes"] += len(episodes)
            c0 = chunks[k][0][0]
            group = rates.group_of(c0)
            e, n = computed.get(group, (0, 0))
            computed[group] = (e + sum(len(ep.lengths) for ep in episodes), n + n_steps)
            priced += n_steps * tiers.engine_step_seconds(c0, *dims(c0))
            with _interrupts_deferred():  # an entry and its count, both or neither
                for (c, run, i), ep in zip(chunks[k], episodes, strict=True):
                    out[i][run] = ep
                    if (i, run) in again:
                        _copy_to(out, i, run, again)
                    if cache and store.save(directory, run_key(c, run, keys[i]), ep, unwritten):
                        stats["saved"] += 1
            if progress is not None:
                progress.update(len(episodes), n_steps)
    finally:
        if progress is not None:
            progress.close()
        stats["unwritten"] = len(unwritten)
        store.report_unwritten(directory, unwritten)
        if cache and computed:  # for the estimate of the next computation
            spent = (time.perf_counter() - began) * min(running, len(chunks))
            rates.record(directory, computed, (spent, priced) if warm else None)
    return out


def _copy_to(out: list[list], i: int, r: int, again: dict) -> None:
    """Give each (config, run) of ``again[(i, r)]`` a copy of ``out[i][r]``: the same run."""
    for j, s in again[(i, r)]:
        out[j][s] = copy.deepcopy(out[i][r])


@contextlib.contextmanager
def _interrupts_deferred():
    """Hold SIGINT and SIGTERM back until the block is done, then act on them as they ask."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held: list[int] = []
    handlers = {
        s: signal.signal(s, lambda signum, frame: held.append(signum))
        for s in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        yield
    finally:
        for s, handler in handlers.items():
            signal.signal(s, handler)
        if held:
            handler = handlers[held[0]]
            if callable(handler):
                handler(held[0], None)
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), held[0])


def _map_chunks(lane_lists: list[list], workers: int, client=None):
    """Run each chunk of lanes: in this process, over ``workers`` processes, or on ``client``.

    Yields (index of the chunk, its result) as each finishes, so that the caller
    can keep what is done even if a later chunk fails or is interrupted.
    """
    if client is not None:
        from rl687.running.distributed import map_unordered as on_cluster

        for k, (digest, result) in on_cluster(client, _run_remote, lane_lists):
            if digest != code_digest():
                raise ConfigError(
                    f"client: its workers run other code of rl687 (digest {digest}, here "
                    f"{code_digest()}); install the same version on the workers"
                )
            yield k, result
        return
    if workers == 1 or len(lane_lists) <= 1:
        for k, lanes in enumerate(lane_lists):
            yield k, _run_chunk(lanes)
        return
    from rl687.running.pool import map_unordered

    yield from map_unordered(_run_chunk, lane_lists, workers)


def _local_chunks(lane_lists: list[list], workers: int, say=None):
    """`_map_chunks` here, compiling the engine first, or in the background (`rl687.running.tiers`).

    If some batch group's engine is not on disk, it compiles in a process of its
    own while the lanes sure to be short run one by one in the reference loops;
    the lanes left then run on the engine, which ``say`` is told of.
    """
    groups = {batch_key(lanes[0][0]): lanes[0][0] for lanes in lane_lists}
    cold = [c for c in groups.values() if not warmup.is_ready(c)]
    compiling = None
    if cold and jit.CACHE_DIR and any(_short(lanes[0]) for lanes in lane_lists):
        if say is not None:
            say(
                "compiling the engine in the background (the first run only; about 10 s); "
                "meanwhile, short runs go through the reference loops, with the same numbers"
            )
        compiling = warmup.BackgroundCompile(cold)
        done: set[int] = set()
        for k, lanes in enumerate(lane_lists):
            if not compiling.running():
                break
            if warmup.is_ready(lanes[0][0]) or not _short(lanes[0]):
                continue
            done.add(k)
            yield k, _reference_chunk(lanes, compiling)
        lane_lists = [lanes if k not in done else [] for k, lanes in enumerate(lane_lists)]
    rest = [k for k, lanes in enumerate(lane_lists) if lanes]
    if not rest:  # all run: the engine goes on compiling, for the next run
        return
    if compiling is not None:
        compiling.wait()
    # the engines the lanes left need; workers forked after this compile nothing
    warmup.ensure_compiled(
        {batch_key(lane_lists[k][0][0]): lane_lists[k][0][0] for k in rest}.values(), announce=say
    )
    for j, result in _map_chunks([lane_lists[k] for k in rest], workers):
        yield rest[j], result


def _short(lane: tuple) -> bool:
    """Whether ``lane`` surely runs alone within `~rl687.running.tiers.REFERENCE_SECONDS`."""
    seconds = tiers.reference_seconds(lane[0], *dims(lane[0]))
    return seconds is not None and seconds <= tiers.REFERENCE_SECONDS


def _reference_chunk(lanes: list[tuple], compiling) -> tuple[list[Episodes], int]:
    """A chunk's results: its lanes in reference loops while ``compiling`` runs, then the engine."""
    results, steps = [], 0
    start, cpu = time.perf_counter(), time.process_time()
    for j, lane in enumerate(lanes):
        if not compiling.running() or not _short(lane):
            _log_chunk(lanes[:j], steps, start, cpu)
            compiling.wait()
            rest, n = _run_chunk(lanes[j:])
            return results + rest, steps + n
        episodes, n = tiers.reference_lane(lane)
        results.append(episodes)
        steps += n
    _log_chunk(lanes, steps, start, cpu)
    return results, steps


def plan_chunks(groups: list[list[tuple]], configs: list, workers: int) -> list[list[tuple]]:
    """The chunks `compute` runs: `split_batches` of ``groups`` of (config, run, index) lanes.

    Priced by `lane_cost`, each chunk is at most 5% of the work's time
    (`PIECES`), or `CHUNK_SECONDS`, whichever is more, while it keeps
    `MIN_CHUNK_LANES` (and `FAST_CHUNK_LANES` for the seconds); no chunk has more
    than `MAX_CHUNK_LANES`. They are in the order they run: the cheapest runs first,
    so that the runs finished grow with the time spent at least as fast as the work
    done, and an interrupt keeps as many as it can. How the lanes are cut and ordered
    changes no number.
    """
    seconds = [lane_cost((c, 0)) for c in configs]  # a run's expected seconds, by setting
    chunks = split_batches(
        groups,
        workers,
        cost=lambda ch: sum(seconds[i] for _, _, i in ch),
        pieces=PIECES,
        min_lanes=MIN_CHUNK_LANES,
        max_lanes=MAX_CHUNK_LANES,
        max_cost=CHUNK_SECONDS,
        fast_lanes=FAST_CHUNK_LANES,
    )
    # the cheapest runs first: an interrupt then keeps the most runs for the time spent
    # (costliest first, a sweep of two orders kept 37% of its runs at 60% of its time)
    return sorted(chunks, key=lambda ch: sum(seconds[i] for _, _, i in ch) / len(ch))


def expected_seconds(chunks: list[list[tuple]], configs: list, workers: int) -> float:
    """The seconds ``chunks`` of (config, run, index) lanes take on ``workers``, about, at most.

    Each chunk priced by `lane_cost`; the work shared out evenly, but no sooner
    than its longest chunk ends.
    """
    seconds = [lane_cost((c, 0)) for c in configs]
    loads = [sum(seconds[i] for _, _, i in ch) for ch in chunks]
    return max(sum(loads) / workers, max(loads, default=0.0))


def lane_cost(lane: tuple) -> float:
    """A lane's expected seconds on the engine (`rl687.running.tiers.engine_seconds`)."""
    c = lane[0]
    return tiers.engine_seconds(c, *dims(c))


def split_batches(
    groups: list[list],
    workers: int,
    cost=len,
    pieces: int = 1,
    min_lanes: int = 1,
    max_lanes: int | None = None,
    max_cost: float | None = None,
    fast_lanes: int = 1,
) -> list[list]:
    """Chunks of lanes to run, each within one group, costliest first.

    A chunk is halved while there are fewer chunks than workers, or while it
    alone costs more than a worker's share, so that no worker is left with one
    long batch at the end; while it has more than ``max_lanes`` lanes; so that
    an interrupt loses little, while it costs more than 1 / ``pieces`` of a
    worker's share and both halves keep at least ``min_lanes`` lanes (a batch of
    few lanes costs more per step); and while it costs more than ``max_cost``
    and both halves keep at least ``fast_lanes`` lanes. ``cost(chunk)`` is a
    chunk's expected work. Halving takes every other lane, so the chunks of a
    group hold alike lanes.
    """
    priced = [(cost(g), g) for g in groups if g]  # each chunk's cost, priced once
    share = sum(c for c, _ in priced) / workers

    def splits(c: float, ch: list) -> bool:
        if max_lanes is not None and len(ch) > max_lanes:
            return True
        if len(ch) >= 2 and (len(priced) < workers or c > share):
            return True
        if max_cost is not None and len(ch) >= 2 * fast_lanes and c > max_cost:
            return True
        return len(ch) >= 2 * min_lanes and c > share / pieces

    while True:
        priced.sort(key=lambda p: p[0], reverse=True)
        k = next((k for k, (c, ch) in enumerate(priced) if splits(c, ch)), None)
        if k is None:
            break
        _, big = priced.pop(k)
        priced += [(cost(half), half) for half in (big[0::2], big[1::2])]
    return [ch for _, ch in priced]
