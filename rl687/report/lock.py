"""One ``rl687 report`` at a time in a checkout: a lock on a file at its root.

Two builds of one checkout would write the same executed notebooks and the
same figure data (``book/_generated/``), each with its own overrides, and leave a
book that mixes them. So a build holds an exclusive ``flock`` on `LOCK_FILE` at
the repository's root for as long as it runs; a second build refuses at once, in
one line naming the first (its process, when it started and its command), which
the first writes into the file. The lock belongs to the open file, not to the
file's existence: a build that is killed, even with SIGKILL, holds it no more,
since its process's files are closed by the system, and the file left behind
locks nothing. A process that holds the lock may take it again (``rl687 report
--pdf`` holds it over the execution, the PDF and the site).
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator
from pathlib import Path

from rl687.errors import ConfigError

try:
    import fcntl
except ImportError:  # pragma: no cover - not on POSIX: one build at a time is on the user
    fcntl = None

#: The file locked by a build, at the repository's root (ignored by git).
LOCK_FILE = ".rl687-report.lock"

_held: dict[Path, int] = {}


@contextlib.contextmanager
def one_build(root: Path, command: str = "rl687 report") -> Iterator[None]:
    """Hold the build lock of the checkout at ``root`` while the block runs.

    Parameters
    ----------
    root : Path
        The repository's root.
    command : str
        What this build is, as a second build names it.

    Raises
    ------
    ConfigError
        If another build of this checkout holds the lock; the message names it.
    """
    path = (root / LOCK_FILE).resolve()
    if fcntl is None or path in _held:
        yield
        return
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as err:
        raise ConfigError(
            f"the report writes in {root}, which cannot be written ({err.strerror or err})"
        ) from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        holder = os.pread(fd, 1000, 0).decode("utf-8", "replace").strip()
        os.close(fd)
        raise ConfigError(
            f"another build of this checkout is running ({holder or 'a process'}); "
            f"wait for it to end, or stop it, then run this again"
        ) from None
    try:
        os.ftruncate(fd, 0)
        since = time.strftime("%H:%M:%S", time.localtime())
        os.pwrite(fd, f"pid {os.getpid()}, since {since}: {command}\n".encode(), 0)
        _held[path] = fd
        yield
    finally:
        _held.pop(path, None)
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
        os.close(fd)  # closing the file is what releases the lock
