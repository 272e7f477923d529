"""``rl687 report``: the plan checked, its runs computed, the notebooks executed, the book built.

The steps are modules of their own: `rl687.report.plan` reads ``report.yml`` and
the ``--set`` overrides, `rl687.report.checks` checks every execution's parameters
before any notebook runs, `rl687.report.runs` computes in one batch every run the
pages of the stale executions read, `rl687.report.execution` executes the
executions that `rl687.report.freshness` finds stale, from the warm results cache,
and `rl687.report.book` builds the book.
Overrides make the executions whose parameters they change stale, and no other;
``--no-cache`` executes everything again. One build runs at a time in a checkout
(`rl687.report.lock`).
"""

from __future__ import annotations

import sys
import time

from rl687.errors import ConfigError
from rl687.report.book import build_book, built_overrides, record_inputs, site_is_current
from rl687.report.checks import check_executions
from rl687.report.execution import (
    cache_notices,
    execute,
    failures_notice,
    notices_path,
    write_timing,
)
from rl687.report.freshness import stale_reasons
from rl687.report.lock import one_build
from rl687.report.plan import (
    apply_overrides,
    find_root,
    load_report,
    output_dir,
    parse_overrides,
)


def main(overrides: list[str], build: bool, cache: bool, workers: int | None) -> int:
    """Execute the report's notebooks and build the book (``rl687 report``).

    Parameters
    ----------
    overrides : list of str
        ``KEY=VALUE`` strings applied to every execution whose notebook has ``KEY``.
    build : bool
        Build the book after executing the notebooks.
    cache : bool
        Use the results cache (False sets ``RL687_NO_CACHE=1`` for the notebooks).
    workers : int, optional
        Notebooks executed at once, and engine workers per notebook; default all cores.

    Returns
    -------
    int
        0 on success, 1 if a notebook or the build failed.

    Raises
    ------
    ConfigError
        For a bad ``report.yml``, override or ``workers``, or another build of the
        checkout running (`rl687.report.lock`), before any work.
    """
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"--workers must be an integer >= 1; got {workers!r}")
    root = find_root()
    with one_build(root, command(overrides)):
        return _main(root, overrides, build, cache, workers)


def command(overrides: list[str]) -> str:
    """The command line of a build, as another build names it."""
    return " ".join(["rl687 report", *(f"--set {o}" for o in overrides)])


def _main(root, overrides: list[str], build: bool, cache: bool, workers: int | None) -> int:
    """`main` with its build lock held."""
    from rl687.running.compute import default_workers

    began = time.perf_counter()
    #: the build's wall time by phase: planning (reading, checking, gathering the runs),
    #: the runs, the notebooks after them, the book
    phases = {"plan": 0.0, "runs": 0.0, "notebooks": 0.0, "book": 0.0}
    planned = load_report(root)
    parsed = parse_overrides(overrides)
    executions = apply_overrides(planned, parsed, root)
    # the executions that will run: those whose inputs changed (all, without the cache);
    # an up-to-date page's parameters were checked when it ran, and are the same
    stale = [e for e in executions if stale_reasons(e, root)] if cache else executions
    checked = check_executions(stale, root, parsed)
    if cache:  # refused here in one line, not by every kernel in turn
        from rl687.running.cache import cache_dir, check_writable

        check_writable(cache_dir())
    if parsed:
        print("overrides: " + ", ".join(f"{k}={v!r}" for k, v in parsed.items()))
    start, since = time.perf_counter(), time.time()
    configs = []
    if cache:  # without the cache every notebook computes its own runs afresh
        from rl687.report import runs

        configs = runs.planned(stale, checked)
    phases["plan"] = time.perf_counter() - began
    if configs:
        phases["runs"] = runs.compute_planned(configs, root, workers or default_workers())[
            "seconds"
        ]
    timings: dict[str, float] = {}
    counted: dict[str, int] = {}

    def done(name: str, seconds: float) -> None:
        # written as each notebook ends, so the performance page (last) sees the others
        timings[name] = seconds
        write_timing(root, timings, time.perf_counter() - start, since, counted, phases)

    notices = notices_path(root)  # what the kernels could not cache: said here, once
    try:
        notices.parent.mkdir(parents=True, exist_ok=True)
        notices.write_text("", encoding="utf-8")
    except OSError:
        notices = None
    failures = execute(
        executions,
        root,
        workers=workers or default_workers(),
        cache=cache,
        force=not cache,
        on_done=done,
        notices=notices,
    )
    executed = time.perf_counter() - start
    phases["notebooks"] = executed - phases["runs"]
    print(f"notebooks: {phases['notebooks']:.0f} s")
    if notices is not None:
        for line in cache_notices(notices):
            print(f"rl687 report: warning: {line}", file=sys.stderr)
        notices.unlink(missing_ok=True)
    if failures:
        for name, message in failures:
            print(
                f"{name} failed ({output_dir(root) / (name + '.ipynb')}): {message}",
                file=sys.stderr,
            )
        print(f"{len(failures)} notebook(s) failed; the book was not built", file=sys.stderr)
    notice = failures_notice(root)
    if notice:
        print(notice, file=sys.stderr)
    if failures:
        return 1
    if not build:
        if timings:
            write_timing(root, timings, executed, since, counted, phases)
        return 0
    start = time.perf_counter()
    shown = built_overrides(planned, root)
    if shown:
        print("the book says on every page that it was built with " + ", ".join(shown))
    if site_is_current(root, shown):  # nothing the book reads changed since it was built
        print(f"book: up to date ({root / '_build' / 'html' / 'index.html'})")
        return 0
    status = build_book(root, shown)
    if status == 0:
        record_inputs(root, shown)
    built = time.perf_counter() - start
    phases["book"] = built
    if timings:  # the record of this build's executions, with the book's time now
        write_timing(root, timings, executed, since, counted, phases)
    print(f"book: {built:.0f} s")
    if status != 0:
        print(f"jupyter-book build failed with exit status {status}", file=sys.stderr)
        return 1
    print(f"the report is at {root / '_build' / 'html' / 'index.html'}")
    print(
        f"total: {sum(phases.values()):.0f} s (plan {phases['plan']:.0f} s, runs "
        f"{phases['runs']:.0f} s, notebooks {phases['notebooks']:.0f} s, book {built:.0f} s)"
    )
