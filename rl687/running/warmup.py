"""Compile (or load) the engine once per process, before it takes any lanes.

numba compiles a function the first time it is called with new types, and
writes the result to its on-disk cache (`rl687.numerics.jit.CACHE_DIR`). Several
processes compiling and writing the same cache at once can crash (numba issue
4807), so `ensure_compiled` runs one tiny lane per batch group under a file lock:
the first process compiles and writes the cache, the others wait and then load
it. A forked child inherits what its parent compiled, so a local pool whose
parent has warmed up compiles nothing.

An engine made ready leaves a mark beside the cache, one per algorithm,
environment and kind of features (`is_ready`), so that a later process knows,
without compiling anything, whether its engine would load from disk;
`BackgroundCompile` makes engines ready in a process of their own
(``python -m rl687.running.warmup``) while this one goes on with other work.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import pickle
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from pathlib import Path

from rl687.envs.specs import OBSERVATION
from rl687.learning.algorithms import run_lanes
from rl687.learning.engine import batch_key
from rl687.numerics import jit
from rl687.running import pool

_ready: set[tuple] = set()


def engine_on_disk() -> bool:
    """Whether numba's cache already holds compiled code of this version of the engine."""
    if not jit.CACHE_DIR:
        return False
    directory = Path(jit.CACHE_DIR)
    return directory.is_dir() and any(directory.rglob("*.nbi"))


def _mark(config) -> Path | None:
    """The file whose presence says that ``config``'s engine is compiled on disk.

    One per algorithm, environment, kind of features and observation: what decides
    the types numba compiles for (the order or the bounds of the features do not).
    Gymnasium's own observation is marked as before it could be another.
    """
    if not jit.CACHE_DIR:
        return None
    compiled_for = (config.algo, config.env_id, config.features)
    if config.observation != OBSERVATION:
        compiled_for += (config.observation,)
    name = hashlib.sha256(repr(compiled_for).encode()).hexdigest()[:20]
    return Path(jit.CACHE_DIR) / "ready" / name


def is_ready(config) -> bool:
    """Whether ``config``'s engine is compiled, here or on disk: running it compiles nothing."""
    mark = _mark(config)
    return batch_key(config) in _ready or (mark is not None and mark.exists())


def _set_ready(config) -> None:
    _ready.add(batch_key(config))
    mark = _mark(config)
    if mark is not None:
        with contextlib.suppress(OSError):  # a mark that cannot be written costs a wait, no more
            mark.parent.mkdir(parents=True, exist_ok=True)
            mark.touch()


@contextlib.contextmanager
def _compile_lock():
    try:
        import fcntl
    except ImportError:  # no file locks: compile without one
        fcntl = None
    if fcntl is None or not jit.CACHE_DIR:  # nothing shared on disk: nothing to guard
        yield
        return
    lock = Path(jit.CACHE_DIR + ".lock")
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:  # an unwritable cache: numba compiles in memory, nothing to share
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def ensure_compiled(configs: Iterable, announce: Callable[[str], None] | None = None) -> None:
    """Compile or load the engine for each batch group of ``configs`` not yet ready here.

    ``announce`` is told, once, when the engine is about to be compiled rather
    than loaded from numba's cache.
    """
    for config in configs:
        key = batch_key(config)
        if key in _ready:
            continue
        with _compile_lock():
            if announce is not None and not engine_on_disk():
                announce("compiling the engine (the first run only; about 10 s)")
                announce = None
            run_lanes([(config.replace(episodes=1, runs=1), 0)])
            _set_ready(config)


def compile_configs(configs: Iterable, announce: Callable[[str], None] | None = print) -> int:
    """Compile (or load) the engine for the batch group of each of ``configs``, saying how long.

    What ``rl687 compile`` (and so ``make venv``) runs for the study's settings,
    so that a new user's first run loads compiled code instead of compiling it.
    Returns how many batch groups were made ready.
    """
    groups = {batch_key(c): c for c in configs}
    for config in groups.values():
        start = time.perf_counter()
        ensure_compiled([config])
        if announce is not None:
            seconds = time.perf_counter() - start
            announce(f"the engine for {config.algo} on {config.env_id}: ready in {seconds:.1f} s")
    return len(groups)


class BackgroundCompile:
    """`ensure_compiled` for some configurations, in a process of its own.

    The process is started in a session of its own, so that it goes on filling
    numba's cache when this one ends or is interrupted: the next run loads the
    engine instead of compiling it.
    """

    def __init__(self, configs: Iterable):
        groups = list({batch_key(c): c for c in configs}.values())
        fd, path = tempfile.mkstemp(prefix="rl687-compile-", suffix=".pkl")
        with os.fdopen(fd, "wb") as f:
            pickle.dump(groups, f)
        with pool.interrupts_held_across_fork():
            self._process = subprocess.Popen(
                [sys.executable, "-m", "rl687.running.warmup", path],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )

    def running(self) -> bool:
        """Whether it is still compiling."""
        return self._process.poll() is None

    def wait(self) -> None:
        """Wait until it is done (whether it succeeded or not: `ensure_compiled` will tell)."""
        self._process.wait()


def _main(path: str) -> None:
    """Compile the engine for the configurations pickled in ``path`` (then removed)."""
    pool.release_interrupts()
    try:
        with open(path, "rb") as f:
            configs = pickle.load(f)
    finally:
        os.unlink(path)
    ensure_compiled(configs)


if __name__ == "__main__":
    _main(sys.argv[1])
