"""The report's cost, workload (d) of ``rl687 bench --report``: its experiments cold, their bound.

`report_workload` runs ``rl687 report --no-build`` in a child process, into a
fresh results cache, and returns its wall time and its phases (planning, the
runs, the notebooks after them: what the build records, `rl687.report.build`), the
environment steps its experiments took (what the cache it filled records,
`rl687.running.cache`), the peak memory of the process tree and the steps of each
batch group (from the chunk log, ``RL687_CHUNK_LOG``). `report_bound` bounds the
runs' time from below by the floor and learning (`rl687.bench.bound`) of every step
they took; `book_seconds` times the book step alone; `report_table` prints them all.
It sits above the report's build, whose root it runs in, and above
the benchmark, whose timers it uses.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import psutil

import rl687
from rl687.bench.timing import least_timings, warm_up
from rl687.bench.workloads import Workload
from rl687.errors import ConfigError
from rl687.learning.algorithms import get
from rl687.report.build import find_root
from rl687.running.cache import CACHE_ENV, recorded_steps
from rl687.running.compute import CHUNK_LOG_ENV
from rl687.study import settings as study


def report_workload(workers: int, more_runs: int | None = None) -> dict:
    """Workload (d): every experiment of the report, cold, with ``workers`` processes.

    Runs ``rl687 report --no-build`` into a fresh results cache and a scratch copy
    of the generated notebooks; returns the wall time, the environment steps the
    experiments took (summed over the cache it filled) and the peak memory of the
    whole process tree. With ``more_runs``, the audit's second judgement rests on
    that many runs (``--set more_runs=...``) instead of ``report.yml``'s: at the
    study's runs (`study.runs`), every page rests on the study's runs alone.
    """
    root = find_root()
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "chunks.jsonl"
        env = dict(
            os.environ,
            RL687_GENERATED_DIR=str(Path(tmp) / "gen"),
            **{CACHE_ENV: tmp, CHUNK_LOG_ENV: str(log)},
        )
        cmd = [sys.executable, "-m", "rl687", "report", "--no-build", "--workers", str(workers)]
        if more_runs is not None:
            cmd += ["--set", f"more_runs={more_runs}"]
        start = time.perf_counter()
        proc = subprocess.Popen(
            cmd, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
        )
        peak = [0]

        def sample() -> None:
            parent = psutil.Process(proc.pid)
            while proc.poll() is None:
                try:
                    tree = [parent, *parent.children(recursive=True)]
                    peak[0] = max(peak[0], sum(p.memory_info().rss for p in tree))
                except psutil.Error:
                    pass
                time.sleep(0.2)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        _, err = proc.communicate()
        elapsed = time.perf_counter() - start
        sampler.join()
        if proc.returncode != 0:
            raise RuntimeError(f"rl687 report failed:\n{err}")
        steps = recorded_steps(Path(tmp))
        groups = chunk_groups(log)
        timing = Path(tmp) / "gen" / "report_timing.json"
        phases = json.loads(timing.read_text())["phase seconds"] if timing.exists() else {}
    return {
        "workers": workers,
        "more_runs": more_runs,
        "seconds": elapsed,
        "phases": phases,
        "steps": steps,
        "us_per_step": elapsed / max(steps, 1) * 1e6,
        "peak_rss_gib": peak[0] / 2**30,
        "groups": groups,
    }


def book_seconds() -> float | None:
    """The book step alone: ``jupyter-book build`` of the checkout's executed notebooks, cold.

    Into a scratch folder (``--path-output``), so that nothing of the checkout's own
    build is read or replaced. None if the report has not been executed here (an
    execution of ``report.yml`` without its notebook in ``book/_generated``).
    """
    from rl687.report.book import build_command
    from rl687.report.plan import load_report

    root = find_root()
    if not all(e.output(root).exists() for e in load_report(root)):
        return None
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        status = subprocess.run(
            [*build_command(root), "--path-output", tmp],
            cwd=root,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            check=False,
        ).returncode
        seconds = time.perf_counter() - start
    return seconds if status == 0 else None


def chunk_groups(log: Path) -> list[dict]:
    """The steps of each batch group in a chunk log, most first (none if there is no log).

    A group is an algorithm, environment, features and order; each line of the log
    (`rl687.running.experiment.CHUNK_LOG_ENV`) is a chunk with its steps.
    """
    groups: dict[tuple, int] = {}
    for line in log.read_text().splitlines() if log.exists() else []:
        chunk = json.loads(line)
        key = (chunk["algo"], chunk["env_id"], chunk["features"], chunk["order"])
        groups[key] = groups.get(key, 0) + chunk["steps"]
    return [
        dict(zip(("algo", "env_id", "features", "order"), k, strict=True), steps=n)
        for k, n in sorted(groups.items(), key=lambda kv: -kv[1])
    ]


def report_bound(
    groups: list[dict],
    cores: int,
    lanes: int = 10,
    episodes: int = 30,
    least: float = 0.001,
    rates: dict | None = None,
) -> dict:
    """A lower bound of workload (d): the floor and learning of every step it took, over ``cores``.

    ``groups`` are the batch groups of a `report_workload` run with the environment
    steps each took. A group's floor and learning per step are measured on a
    sample of it: ``lanes`` lanes of the study's setting of its algorithm and
    environment at its order, for ``episodes`` episodes (the least of two
    timings). Groups with fewer than a fraction ``least`` of all steps are left
    out (their samples, often diverging within a few steps, would time making a
    batch more than stepping it), and so is the learning of an algorithm
    without a learning kernel here (Sarsa(λ)): both keep the bound a bound.
    Returns the CPU-seconds and the seconds on ``cores`` cores, with no time
    for anything else (the notebooks' own work, their start, their figures),
    the steps left out, and each group's figures. A group already in ``rates``
    (its floor and learning, by algorithm, environment, features and order) is
    not timed again, and a group timed is added to it.
    """
    rates = {} if rates is None else rates
    rows, total, left_out = [], 0.0, 0
    everything = sum(g["steps"] for g in groups)
    for g in groups:
        if g["steps"] < least * everything:
            left_out += g["steps"]
            continue
        key = (g["algo"], g["env_id"], g["features"], g["order"])
        if key not in rates:
            rates[key] = _group_rates(g, lanes, episodes)
        floor, learning = rates[key]
        seconds = g["steps"] * (floor + learning) / 1e6
        total += seconds
        rows.append({**g, "floor_us": floor, "learning_us": learning, "seconds": seconds})
    return {
        "cpu_seconds": total,
        "seconds": total / cores,
        "cores": cores,
        "steps_left_out": left_out,
        "groups": rows,
    }


def _group_rates(group: dict, lanes: int, episodes: int) -> tuple[float, float]:
    """µs per step of a batch group's floor and learning, timed on a sample of it."""
    try:
        setting = dict(study.page(group["algo"], group["env_id"])["setting"])
    except ConfigError:
        setting = {}
    setting.update(order=group["order"], features=group["features"], episodes=episodes)
    config = rl687.make_config(group["algo"], env_id=group["env_id"], **setting)
    w = Workload("sample", [(config, run) for run in range(lanes)], 1, 1)
    warm_up(w)
    learns = get(config.algo).learning_bound is not None
    _, floor, learning, _ = least_timings(w, 2, learns=learns)
    return floor, learning


def report_table(cores: int) -> dict:
    """Time (d) and print its table: the report's experiments cold, and their bound.

    (d) proper is the report at the study's runs (`study.runs`, the audit's second
    judgement included), on 1 worker and on ``cores``; then the report as
    ``report.yml`` builds it, whose audit adds more runs of every setting, on
    ``cores``. Each is set against its bound (`report_bound`).
    """
    few = study.runs()
    print(
        "(d) the report's experiments, cold (rl687 report --no-build, empty cache); "
        f"first at the study's {few} runs, then as report.yml builds it"
    )
    print(
        f"{'runs':>14} {'workers':>8} {'seconds':>8} {'steps':>10} {'µs/step':>8} {'peak GiB':>9}"
    )
    runs, rates = [], {}
    for workers, more_runs in [*((w, few) for w in sorted({1, cores})), (cores, None)]:
        r = report_workload(workers, more_runs)
        r["bound"] = report_bound(r["groups"], cores, rates=rates)
        runs.append(r)
        label = f"the study's {few}" if more_runs is not None else "report.yml's"
        print(
            f"{label:>14} {r['workers']:8d} {r['seconds']:8.1f} {r['steps']:10d} "
            f"{r['us_per_step']:8.2f} {r['peak_rss_gib']:9.2f}"
        )
    if cores > 1:
        speedup = runs[0]["seconds"] / runs[1]["seconds"]
        print(f"{cores} workers against 1, at {few} runs: {speedup:.2f}x")
    for r in runs[-2:]:
        bound = r["bound"]
        print(
            f"bound of the {r['steps']:,} steps on {cores} workers: their floor and learning, "
            f"batch group by group, take {bound['cpu_seconds']:.1f} CPU-s, "
            f"{bound['seconds']:.1f} s on {cores} cores with nothing else; "
            f"(d) took {r['seconds'] / bound['seconds']:.2f}x "
            f"({bound['steps_left_out']:,} steps of groups too small to time left out)"
        )
    last = runs[-1]
    book = book_seconds()
    phases = dict(last["phases"], book=book)
    if last["phases"]:
        shown = ", ".join(
            f"{k} {v:.1f} s" if v is not None else f"{k} (not built here)"
            for k, v in phases.items()
        )
        print(f"report.yml's build by phase, on {cores} workers: {shown}")
        runs_s, bound_s = last["phases"]["runs"], last["bound"]["seconds"]
        print(
            f"its runs against their bound (the same steps, the per-step cost of each batch "
            f"group measured in this run, on {cores} cores): {runs_s:.1f} s against "
            f"{bound_s:.1f} s, {runs_s / bound_s:.2f}x"
        )
    return {"report": runs, "phases": phases}
