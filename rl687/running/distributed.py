"""Lane batches on a Dask cluster (``dask.distributed``), when one machine is not enough.

Only the computation goes to the cluster: each batch of lanes is one task, and
its `Episodes` come back to the client, which reads and writes the results
cache; workers need no shared file system, only rl687 installed. A task whose
worker is lost is run again on another (Dask's own retry), and since a lane's
numbers depend only on its configuration and seed, the result is the same.

A scheduler lost mid-way (it died, or its machine did) raises `SchedulerLost`, naming
its address; the runs finished before are kept, since the client caches each
as it comes back.

Nothing of Dask is imported unless a scheduler is given, as ``client=`` or as
``RL687_SCHEDULER`` / ``--scheduler`` (an address such as ``tcp://host:8786``).
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import os
import re
from collections.abc import Callable, Iterator

from rl687.errors import ConfigError

#: The environment variable naming a scheduler for every `rl687.run` / `sweep`.
SCHEDULER_ENV = "RL687_SCHEDULER"


_clients: dict = {}

#: What a future's result raises when its scheduler is gone: Dask's FutureCancelledError
#: (an asyncio CancelledError) and a closed connection (an OSError) or a timeout.
_LOST = (asyncio.CancelledError, concurrent.futures.CancelledError, OSError, TimeoutError)


class SchedulerLost(Exception):
    """The scheduler of a computation stopped answering before the computation was done."""

    def __init__(self, address: str | None, reason: BaseException | None = None) -> None:
        self.address = address
        why = f" ({type(reason).__name__})" if reason is not None else ""
        super().__init__(
            f"the scheduler at {address or 'an unknown address'} was lost mid-way{why}"
        )


#: The form of a scheduler's address: ``[protocol://]host:port`` (a host name, an IPv4
#: address or an IPv6 one in brackets), or Dask's in-process ``inproc://...``.
_ADDRESS = re.compile(
    r"^(?:(?:tcp|tls|ws|wss|ucx)://)?(?:[A-Za-z0-9_.-]+|\[[0-9A-Fa-f:.]+\]):(\d{1,5})/?$"
    r"|^inproc://\S+$"
)


def check_address(address: str) -> None:
    """Refuse an address that is not of a scheduler's form, before trying to reach it.

    Raises
    ------
    ConfigError
        Naming the address and the form allowed.
    """
    match = _ADDRESS.match(address) if isinstance(address, str) else None
    port = match.group(1) if match else None
    if match is None or (port is not None and not 1 <= int(port) <= 65535):
        raise ConfigError(
            f"scheduler must be an address PROTOCOL://HOST:PORT of a Dask scheduler, with "
            f"PORT in 1..65535 (e.g. tcp://127.0.0.1:8786); got {address!r}"
        )


def connect(address: str, timeout: float = 5.0):
    """A ``distributed.Client`` of the scheduler at ``address`` (one per address and process).

    The address's form is checked first (`check_address`), in no time: a malformed
    one would otherwise leave a half-made client whose clean-up hangs for seconds.

    Raises
    ------
    ConfigError
        If the address is malformed, ``dask.distributed`` is not installed or no
        scheduler answers there.
    """
    check_address(address)
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError(
            "scheduler needs dask.distributed; install it with 'pip install distributed'"
        ) from None
    client = _clients.get(address)
    if client is not None and client.status == "running":
        return client
    try:
        client = _clients[address] = Client(address, timeout=timeout, set_as_default=False)
        return client
    except (OSError, TimeoutError, ValueError, TypeError) as err:
        raise ConfigError(
            f"scheduler must be the address of a running Dask scheduler "
            f"(e.g. tcp://127.0.0.1:8786); got {address!r} ({type(err).__name__}: {err})"
        ) from None


def scheduler_from_env() -> str | None:
    """The address in ``RL687_SCHEDULER``, if set."""
    return os.environ.get(SCHEDULER_ENV, "").strip() or None


def map_unordered(client, fn: Callable, items: list) -> Iterator[tuple[int, object]]:
    """Yield (index of the item, ``fn(item)``) as each task finishes on ``client``'s cluster.

    The tasks still pending are cancelled if the caller stops early.
    """
    from distributed import as_completed

    address = getattr(client.scheduler, "address", None)
    log = logging.getLogger("distributed.client")
    level = log.level
    futures = [client.submit(fn, item, pure=False) for item in items]
    index = {f.key: k for k, f in enumerate(futures)}
    finished = False
    log.setLevel(logging.CRITICAL + 1)  # the loss of the scheduler is told by SchedulerLost
    try:
        try:
            for future in as_completed(futures, loop=client.loop):
                yield index[future.key], future.result()
        except _LOST as err:
            if client.status == "running" and isinstance(err, OSError | TimeoutError):
                raise  # the task's own error, its scheduler still there
            # said once, by SchedulerLost: not again by each of the client's retries
            log.setLevel(logging.CRITICAL + 1)
            level = log.level
            raise SchedulerLost(address, err) from None
        finished = True
    finally:
        log.setLevel(level)
        if not finished and client.status == "running":
            with contextlib.suppress(Exception):  # a scheduler gone has nothing to cancel
                client.cancel(futures)
