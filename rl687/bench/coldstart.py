"""How long a new user waits: seconds from a fresh process to the first result of a run.

`measure` starts a new Python process for each algorithm and environment, with
numba's cache pointed at an empty directory (``NUMBA_CACHE_DIR``), and times,
from outside, two moments of it:

*first result*
    the first result of a one-episode, one-run ``rl687.run`` with the results
    cache off. With nothing compiled, that run goes through the reference loop
    while the engine compiles in the background (`rl687.running.tiers`);
*engine*
    the engine compiled and loaded in the same process (`rl687.running.warmup`), when
    the compiling started by that run is done: what a long first run would
    have waited for.

A second process with the same, now filled, directory gives the same run on
the engine loaded from disk (*warm*). All are the wall time the user sees,
imports included.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

from rl687.bench.workloads import FIRST_RUNS

_CODE = """
import sys
import rl687
from rl687.running import warmup
from rl687.learning.algorithms import make_config
rl687.run(sys.argv[1], sys.argv[2], episodes=1, runs=1, cache=False)
print("result", flush=True)
warmup.ensure_compiled([make_config(sys.argv[1], env_id=sys.argv[2], episodes=1)])
print("engine", flush=True)
"""


def first_result_seconds(algo: str, env_id: str, cache_dir: str) -> dict:
    """Wall seconds of a fresh process from its start to its first result, and to its engine.

    The process runs one episode of ``algo`` on ``env_id``, then makes sure the
    engine is compiled; numba keeps (and looks for) compiled code under
    ``cache_dir``. Returns ``{"result": s, "engine": s}``.
    """
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir, "PYTHONWARNINGS": "ignore"}
    start = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-c", _CODE, algo, env_id],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    seconds = {}
    for line in proc.stdout:
        seconds[line.strip()] = time.perf_counter() - start
    if proc.wait() != 0 or set(seconds) != {"result", "engine"}:
        raise RuntimeError(f"the first run of {algo} on {env_id} failed (exit {proc.returncode})")
    return seconds


def measure(first_runs=FIRST_RUNS) -> list[dict]:
    """Cold and warm seconds to the first result of each of ``first_runs``, each its own cache."""
    rows = []
    for algo, env_id in first_runs:
        with tempfile.TemporaryDirectory(prefix="rl687-cold-") as cache_dir:
            cold = first_result_seconds(algo, env_id, cache_dir)
            warm = first_result_seconds(algo, env_id, cache_dir)
        rows.append(
            {
                "algo": algo,
                "env_id": env_id,
                "cold_s": cold["result"],
                "engine_s": cold["engine"],
                "warm_s": warm["result"],
            }
        )
    return rows


def print_table(rows: list[dict]) -> None:
    """Print the rows of `measure` as a table."""
    print(
        "seconds from a fresh process to the first result of a one-episode run: empty compile "
        "cache (and to its engine compiled), then warm"
    )
    print(f"{'algorithm':14} {'environment':24} {'cold':>7} {'engine':>7} {'warm':>7}")
    for r in rows:
        print(
            f"{r['algo']:14} {r['env_id']:24} {r['cold_s']:7.2f} {r['engine_s']:7.2f} "
            f"{r['warm_s']:7.2f}"
        )
