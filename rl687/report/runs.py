"""The report's runs, known before any notebook executes, and computed in one batch.

Every page declares the configurations whose runs it reads (`rl687.report.pages.page.Page.planned`,
from the parameters `rl687.report.checks.check_executions` has checked). `planned`
gathers those of the executions about to run, each configuration once; `compute_planned`
computes them with `rl687.running.compute.compute` — the lanes of every page batched
together wherever they share algorithm, environment and feature shape, on every
worker — into the results cache the notebooks then read. A notebook executed alone
still computes whatever it lacks: the plan makes the report faster, never different,
as a run's numbers do not depend on the batch it ran in.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

from rl687.report.plan import Execution


def planned(executions: list[Execution], checked: dict[str, tuple[type, tuple, dict[str, Any]]]):
    """The configurations the pages of ``executions`` read, each once, in the pages' order."""
    out: dict = {}
    for e in executions:
        if e.name in checked:
            page, args, params = checked[e.name]
            for config in page.planned(params, *args):
                out.setdefault(config, None)
    return list(out)


def compute_planned(configs: list, root: Path, workers: int) -> dict[str, float]:
    """Compute every run of ``configs`` into the results cache the notebooks of ``root`` read.

    The notebooks run in ``root``, so the cache is ``root``'s unless ``RL687_CACHE_DIR``
    names another. Returns the runs, the runs read from the cache, the environment steps
    computed and the seconds taken.
    """
    from rl687.running.cache import CACHE_ENV, cache_dir
    from rl687.running.compute import compute
    from rl687.running.progress import Progress

    runs = sum(c.runs for c in configs)
    print(f"computing the pages' runs: {len(configs)} settings, {runs} runs, {workers} workers")
    stats: dict = {}
    start = time.perf_counter()
    previous = os.environ.get(CACHE_ENV)
    os.environ[CACHE_ENV] = str(root / cache_dir()) if previous is None else previous
    try:
        compute(configs, workers=workers, cache=True, stats=stats, progress=Progress())
    finally:
        if previous is None:
            os.environ.pop(CACHE_ENV, None)
    seconds = time.perf_counter() - start
    cached = stats.get("cached", 0)
    print(f"runs: {seconds:.0f} s ({cached} of {runs} runs from the cache)")
    return {"runs": runs, "cached": cached, "seconds": seconds}
