"""Execute the report's notebooks with papermill, several at a time, keeping good outputs.

Executions run in parallel, at most W at a time for W worker processes. The
notebooks run experiments themselves, and each notebook's engine may use all W
(passed in the environment as ``RL687_WORKERS``): the last and longest execution
runs alone with every core, and while several run the system shares the cores.
``RL687_NO_CACHE=1`` turns the results cache off. Inside a
notebook, `rl687.report.pages.common.engine_options` turns both into keyword
arguments of `rl687.run`.

A notebook is written to `rl687.report.plan.partial_path` as it runs and replaces
its output only when every cell ran, with the fingerprint of its inputs in its
metadata (`rl687.report.freshness`); a failed execution's notebook is kept at
`rl687.report.plan.failed_path`, for reading its error, until that page next
executes successfully. Only stale executions run (`rl687.report.freshness`).

An interrupt (Ctrl-C, or SIGTERM, which the command line turns into one) stops
at once: the executions running are killed with their kernels and everything
those started (`stop_workers`), within a fraction of a second, so that none of
them replaces its page afterwards. Every page is then as it was before the
command, or a complete page of this command; the book is not built, and the next
``rl687 report`` executes the pages whose inputs differ before it builds one.
"""

from __future__ import annotations

import json
import os
import signal
import tempfile
import time
import zipfile
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from rl687.report.freshness import fingerprint, set_fingerprint, set_written, stale_reasons
from rl687.report.pages.common import BOOK_ENV, NO_CACHE_ENV, WORKERS_ENV
from rl687.report.plan import (
    FAILED_DIR,
    PARTIAL_DIR,
    Execution,
    failed_path,
    output_dir,
    partial_path,
)

#: Seconds between the lines that say which notebooks are still executing.
PROGRESS_SECONDS = 30.0

#: Attempts at starting a notebook's kernel: two kernels started at the same moment
#: can pick the same free TCP port, and the loser dies before it runs a cell.
KERNEL_STARTS = 3


def write_timing(
    root: Path,
    timings: dict[str, float],
    total: float,
    since: float,
    counted: dict[str, int],
    phases: dict[str, float] | None = None,
) -> None:
    """Record how long the executions took, and the environment steps they computed.

    The steps are those of the results cached since ``since`` (a time stamp): the
    runs that were computed rather than read back. The performance page shows it.
    ``counted`` keeps the steps of each entry already read, so that calling this
    after every notebook reads each new entry once, not the whole cache each time.
    ``phases`` is the build's wall time by phase so far (plan, runs, notebooks, book),
    which ``rl687 bench --report`` reads.
    """
    import numpy as np

    from rl687.running.cache import cache_dir, entries

    for f in entries(cache_dir()):
        if f.name in counted:
            continue
        try:
            if f.stat().st_mtime >= since:
                with np.load(f, allow_pickle=False) as z:
                    counted[f.name] = int(z["lengths"].sum())
        except (OSError, ValueError, KeyError, zipfile.BadZipFile):
            continue  # removed or rewritten since it was listed: not a run of this build
    steps = sum(counted.values())
    record = {
        "notebook seconds": {k: round(v, 1) for k, v in timings.items()},
        "total seconds": round(total, 1),
        "environment steps computed": steps,
    }
    if phases is not None:
        record["phase seconds"] = {k: round(v, 2) for k, v in phases.items()}
    _write_atomically(output_dir(root) / "report_timing.json", json.dumps(record, indent=1) + "\n")


def _write_atomically(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, then move it over ``path``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _shown(path: Path, root: Path) -> str:
    """``path`` relative to ``root`` when it is inside it (``RL687_GENERATED_DIR`` may not be)."""
    try:
        return path.relative_to(root).as_posix()
    except ValueError:
        return str(path)


def kept_failures(root: Path) -> list[str]:
    """The names of the executions whose failed notebook is kept (`failed_path`), sorted."""
    return sorted(p.stem for p in (output_dir(root) / FAILED_DIR).glob("*.ipynb"))


def failures_notice(root: Path) -> str | None:
    """The line that names the kept failed executions, or None if there is none."""
    names = kept_failures(root)
    if not names:
        return None
    many = len(names) != 1
    return (
        f"{len(names)} failed execution{'s' if many else ''} kept in "
        f"{_shown(output_dir(root) / FAILED_DIR, root)}/: "
        f"{', '.join(names)} — rl687 report re-executes {'them' if many else 'it'}"
    )


def notices_path(root: Path) -> Path:
    """The file a build's kernels append cache notices to (`rl687.running.cache.NOTICES_ENV`).

    In the folder of executions running, which the book leaves out.
    """
    return output_dir(root) / PARTIAL_DIR / "cache-notices.tsv"


def cache_notices(path: Path) -> list[str]:
    """What a build's notebooks could not cache, and the damaged entries they met: a line each.

    Read from the notices file its kernels appended to (`notices_path`); the runs not
    cached are counted over every notebook, and said with the commonest reason.
    """
    from rl687.running.cache import read_notices, unwritten_line

    notices = read_notices(path)
    lines = []
    if unwritten := notices.get("unwritten"):
        counts: dict[tuple[str, str], int] = {}
        for count, text in unwritten:
            reason, _, directory = text.partition("\t")
            counts[reason, directory] = counts.get((reason, directory), 0) + count
        (reason, directory), _ = max(counts.items(), key=lambda kv: kv[1])
        total = sum(counts.values())
        lines.append(
            unwritten_line(total, reason, directory, "the pages are complete", "the next build")
        )
    if damaged := notices.get("entry"):
        total = sum(count for count, _ in damaged)
        lines.append(
            f"{total} damaged cache entr{'ies were' if total != 1 else 'y was'} met and "
            f"computed again; the first: {damaged[0][1]}"
        )
    return lines


def _finish(path: Path, inputs: dict[str, Any] | None, folder: Path | None = None) -> None:
    """Finish an executed notebook: its one parameters cell, and its inputs' fingerprint.

    One read and one write: the values used folded into the parameters cell
    (`rl687.report.pages.page.fold_parameters`), ``inputs`` in its metadata
    (`rl687.report.freshness.set_fingerprint`), and the data files its outputs
    link in ``folder`` (its final place's), with their hashes
    (`rl687.report.freshness.set_written`).
    """
    import nbformat

    from rl687.report.pages.page import fold_parameters

    nb = nbformat.read(path, as_version=4)
    fold_parameters(nb)
    if inputs is not None:
        set_fingerprint(nb, inputs)
    set_written(nb, folder or path.parent)
    nbformat.write(nb, path)


#: The environment variable naming the folder of the executed notebooks
#: (`rl687.report.plan.output_dir`), which a kernel reads to write files beside its own.
GENERATED_ENV = "RL687_GENERATED_DIR"


def execute_one(
    name: str,
    notebook: str,
    output: str,
    parameters: dict,
    env: dict,
    cwd: str,
    inputs: dict[str, Any] | None = None,
) -> tuple[str, bool, float, str]:
    """Execute one notebook (in a worker process); return (name, ok, seconds, message).

    The notebook is written to `partial_path` as it runs, and moved over ``output``
    only when every cell ran, with ``inputs`` (its `rl687.report.freshness.fingerprint`,
    taken before it started) in its metadata: a failed or interrupted execution never
    replaces a good notebook. A failed one is kept at `failed_path`, and removed by
    the next execution that succeeds.
    """
    os.environ.update(env)
    # the notebook's own files (its figures' CSV) go beside it, wherever it is written;
    # its kernel reads where from the environment, which is put back after it
    previous = os.environ.get(GENERATED_ENV)
    os.environ[GENERATED_ENV] = str(Path(output).parent)
    try:
        return _execute(name, notebook, output, parameters, cwd, inputs)
    finally:
        if previous is None:
            os.environ.pop(GENERATED_ENV, None)
        else:
            os.environ[GENERATED_ENV] = previous


def _execute(
    name: str,
    notebook: str,
    output: str,
    parameters: dict,
    cwd: str,
    inputs: dict[str, Any] | None,
) -> tuple[str, bool, float, str]:
    """`execute_one` with its environment set."""
    import papermill
    from papermill.exceptions import PapermillExecutionError

    final = Path(output)
    partial = partial_path(final)
    partial.parent.mkdir(parents=True, exist_ok=True)

    def failed(message: str):
        kept = failed_path(final)
        kept.parent.mkdir(parents=True, exist_ok=True)
        if partial.exists():
            os.replace(partial, kept)
        return name, False, time.perf_counter() - start, f"{message} (notebook: {kept})"

    start = time.perf_counter()
    for attempt in range(1, KERNEL_STARTS + 1):
        try:
            papermill.execute_notebook(
                notebook,
                str(partial),
                parameters=parameters,
                kernel_name="python3",
                cwd=cwd,
                progress_bar=False,
                # every cell has run and its outputs are in hand: stop the kernel now. A
                # graceful stop waits for the kernel to exit by itself, and ipykernel at
                # times does not until jupyter_client's SIGTERM, 2.5 s later
                shutdown_kernel="immediate",
                # the kernel process's own log, errors only: ipykernel 7 warns at every
                # start that its local TCP sockets are not encrypted (as every papermill
                # and nbval kernel's are not), once per notebook. A cell's warnings are
                # its outputs, and are kept
                extra_arguments=["--IPKernelApp.log_level=ERROR"],
            )
        except PapermillExecutionError as err:
            return failed(f"{err.ename}: {err.evalue}")
        except RuntimeError as err:
            # no cell has run yet when the kernel dies at start-up: starting again is safe
            if "Kernel died before replying to kernel_info" in str(err) and attempt < KERNEL_STARTS:
                time.sleep(attempt)
                continue
            return failed(f"RuntimeError: {err}")
        except Exception as err:  # reported; the other notebooks go on
            return failed(f"{type(err).__name__}: {err}")
        _finish(partial, inputs, final.parent)
        os.replace(partial, final)
        failed_path(final).unlink(missing_ok=True)
        return name, True, time.perf_counter() - start, ""
    raise AssertionError("unreachable")


def _init_worker() -> None:
    """An execution's process leaves interrupts to its parent, which stops it (`stop_workers`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def stop_workers(pool: ProcessPoolExecutor) -> None:
    """Kill ``pool``'s processes and every process they started: kernels, their engine workers.

    The workers first, so that none moves a notebook into place after this;
    then the rest of each tree (a kernel runs in a session of its own and would
    otherwise go on computing). A background compile of the engine is left to
    finish filling numba's cache, as it is meant to.
    """
    import psutil

    workers = [p for p in getattr(pool, "_processes", {}).values() if p.pid]
    trees: list = []
    for w in workers:
        try:
            trees += psutil.Process(w.pid).children(recursive=True)
        except psutil.Error:
            continue
    for w in workers:
        if w.is_alive():
            w.kill()
    for p in trees:  # killed, not waited for: SIGKILL leaves them nothing to do
        try:
            if "rl687.running.warmup" not in " ".join(p.cmdline()):
                p.kill()
        except psutil.Error:
            continue
    for w in workers:
        w.join(timeout=2)
    pool.shutdown(wait=False, cancel_futures=True)


def _because(reasons: list[str]) -> str:
    """Why an execution runs, on one line: its first reason, and how many more."""
    more = len(reasons) - 1
    return reasons[0] + (f", and {more} more change{'s' if more > 1 else ''}" if more else "")


def execute(
    executions: list[Execution],
    root: Path,
    *,
    workers: int,
    cache: bool,
    force: bool,
    on_done: Callable[[str, float], None] | None = None,
    notices: Path | None = None,
) -> list[tuple[str, str]]:
    """Execute the stale executions (all with ``force``), up to ``workers`` processes in all.

    Each execution that runs says why (`rl687.report.freshness.stale_reasons`). With
    ``notices``, the kernels append what they could not cache to that file
    (`cache_notices`) instead of warning of it in their pages.

    Returns
    -------
    list of (str, str)
        The executions that failed and papermill's message for each.
    """
    why = {e.name: ["forced"] if force else stale_reasons(e, root) for e in executions}
    todo = [e for e in executions if why[e.name]]
    for e in executions:
        if not why[e.name]:
            print(f"  {e.name}: up to date ({_shown(e.output(root), root)})")
    if not todo:
        return []
    output_dir(root).mkdir(parents=True, exist_ok=True)
    # each notebook may use every core for its runs: when one runs alone (the last
    # and longest), it has them all; when two run, the OS shares the cores
    at_once = max(1, min(workers, len(todo)))
    env = {WORKERS_ENV: str(workers), BOOK_ENV: "1"}
    if not cache:
        env[NO_CACHE_ENV] = "1"
    if notices is not None:
        from rl687.running.cache import NOTICES_ENV

        env[NOTICES_ENV] = str(notices)
    print(
        f"executing {len(todo)} notebook(s), {at_once} at a time, "
        f"{env[WORKERS_ENV]} engine worker(s) each{'' if cache else ', cache off'}"
    )
    waiting = {e.name: e for e in todo}
    pending = {e.name for e in todo}
    failures: list[tuple[str, str]] = []
    running: dict[Future, Execution] = {}
    began: dict[str, float] = {}
    pool = ProcessPoolExecutor(at_once, mp_context=get_context("spawn"), initializer=_init_worker)
    try:
        while waiting or running:
            for name, e in list(waiting.items()):
                if len(running) >= at_once:
                    break
                if any(dep in pending for dep in e.after):
                    continue
                del waiting[name]
                print(f"  {name}: executing {e.notebook} ({_because(why[name])}) ...", flush=True)
                future = pool.submit(
                    execute_one,
                    e.name,
                    str(root / e.notebook),
                    str(e.output(root)),
                    e.parameters,
                    env,
                    str(root),
                    fingerprint(e, root),  # the inputs as they are when it starts
                )
                running[future] = e
                began[e.name] = time.perf_counter()
            done, _ = wait(running, timeout=PROGRESS_SECONDS, return_when=FIRST_COMPLETED)
            if not done:  # a long notebook: say that it is still going, and for how long
                now = time.perf_counter()
                print(
                    "  still executing: "
                    + ", ".join(
                        f"{e.name} ({now - began[e.name]:.0f} s)" for e in running.values()
                    ),
                    flush=True,
                )
                continue
            for future in done:
                e = running.pop(future)
                pending.discard(e.name)
                name, ok, seconds, message = future.result()
                if on_done is not None:
                    on_done(name, seconds)
                if ok:
                    print(f"  {name}: done in {seconds:.0f} s", flush=True)
                else:
                    print(f"  {name}: FAILED after {seconds:.0f} s: {message}", flush=True)
                    failures.append((name, message))
    except BaseException:  # an interrupt: stop the executions now, none replaces its page
        held = {s: signal.signal(s, signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            stop_workers(pool)
        finally:
            for s, handler in held.items():
                signal.signal(s, handler)
        for e in running.values():
            partial_path(e.output(root)).unlink(missing_ok=True)
        raise
    pool.shutdown(wait=True)
    return failures
