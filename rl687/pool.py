"""A local pool of worker processes that never outlives its parent.

`map_unordered` runs a function over items in ``workers`` processes and yields
results as they finish. Workers ignore SIGINT (the parent decides what an
interrupt means) and die of SIGTERM, and each watches its parent's pid: when the parent is gone,
killed by SIGKILL or otherwise, the worker exits within a fraction of a second.
If the caller stops early (an interrupt, an error, a closed generator), the
workers are terminated at once rather than left to finish their work.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed

#: Seconds between a worker's checks that its parent is alive.
WATCH_INTERVAL = 0.2


def _context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(WATCH_INTERVAL)
    os._exit(1)


def _init_worker(parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler, if it forked one
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _terminate(pool: ProcessPoolExecutor) -> None:
    processes = list(getattr(pool, "_processes", {}).values())
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(timeout=2)
        if p.is_alive():
            p.kill()
            p.join()
    pool.shutdown(wait=False, cancel_futures=True)


def map_unordered(fn: Callable, items: list, workers: int) -> Iterator[tuple[int, object]]:
    """Yield (index of the item, ``fn(item)``) as each finishes, over ``workers`` processes.

    Raises whatever ``fn`` raised, after terminating the workers.
    """
    pool = ProcessPoolExecutor(
        min(workers, len(items)),
        mp_context=_context(),
        initializer=_init_worker,
        initargs=(os.getpid(),),
    )
    finished = False
    try:
        futures = {pool.submit(fn, item): k for k, item in enumerate(items)}
        for future in as_completed(futures):
            yield futures[future], future.result()
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:
            _terminate(pool)
