"""A local pool of worker processes that never outlives its parent.

`map_unordered` runs a function over items in ``workers`` processes and yields
results as they finish. Workers ignore SIGINT (the parent decides what an
interrupt means) and die of SIGTERM, and each watches its parent's pid: when the parent is gone,
killed by SIGKILL or otherwise, the worker exits within a fraction of a second.
If the caller stops early (an interrupt, an error, a closed generator), the
workers are terminated at once rather than left to finish their work.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed

#: Seconds between a worker's checks that its parent is alive.
WATCH_INTERVAL = 0.2


#: What an interrupt is made of, held back while this process forks.
INTERRUPTS = {signal.SIGINT, signal.SIGTERM}


@contextlib.contextmanager
def interrupts_held_across_fork():
    """Block SIGINT and SIGTERM while the block forks; they are acted on when it is done.

    An interrupt that arrives as the process forks would be raised inside
    Python's own after-fork hooks, which ignore exceptions: the interrupt would
    be lost. Held back, it waits and is raised after the block. A forked child
    inherits the block and must lift it (`release_interrupts`).
    """
    if not hasattr(signal, "pthread_sigmask"):  # no signal masks: nothing to hold
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, INTERRUPTS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def release_interrupts() -> None:
    """In a child forked by `interrupts_held_across_fork`: receive SIGINT and SIGTERM again."""
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, INTERRUPTS)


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
    release_interrupts()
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
        with interrupts_held_across_fork():  # the workers are forked at the first submit
            futures = {pool.submit(fn, item): k for k, item in enumerate(items)}
        for future in as_completed(futures):
            yield futures[future], future.result()
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:
            _terminate(pool)
