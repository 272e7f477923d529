"""How long a new user waits: seconds from a fresh process to the first result of a run.

`measure` starts a new Python process for each algorithm and environment, with
numba's cache pointed at an empty directory (``NUMBA_CACHE_DIR``), and times it
from its start to the first result of a one-episode, one-run ``rl687.run``
with the results cache off: that is the compiling a first run pays (*cold*). A
second process with the same, now filled, directory gives the same run loading
the compiled code from disk (*warm*). Both are the wall time the user sees,
imports included, measured from outside the process.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

#: The first run of each: (algorithm, environment). One-episode, one-run, no results cache.
FIRST_RUNS = (
    ("sarsa", "CartPole-v1"),
    ("actor-critic", "CartPole-v1"),
    ("sarsa", "Acrobot-v1"),
    ("actor-critic", "Acrobot-v1"),
    ("sarsa", "rl687/GridWorld687-v0"),
    ("actor-critic", "rl687/GridWorld687-v0"),
)

_CODE = "import rl687, sys; rl687.run(sys.argv[1], sys.argv[2], episodes=1, runs=1, cache=False)"


def first_result_seconds(algo: str, env_id: str, cache_dir: str) -> float:
    """Wall seconds of a fresh process from its start to the first result of ``algo`` on ``env_id``.

    numba keeps (and looks for) compiled code under ``cache_dir``.
    """
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir, "PYTHONWARNINGS": "ignore"}
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", _CODE, algo, env_id],
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
    )
    return time.perf_counter() - start


def measure(first_runs=FIRST_RUNS) -> list[dict]:
    """Cold and warm seconds to the first result of each of ``first_runs``, each its own cache."""
    rows = []
    for algo, env_id in first_runs:
        with tempfile.TemporaryDirectory(prefix="rl687-cold-") as cache_dir:
            cold = first_result_seconds(algo, env_id, cache_dir)
            warm = first_result_seconds(algo, env_id, cache_dir)
        rows.append({"algo": algo, "env_id": env_id, "cold_s": cold, "warm_s": warm})
    return rows


def print_table(rows: list[dict]) -> None:
    """Print the rows of `measure` as a table."""
    print(
        "first result of a one-episode run in a fresh process (s): empty compile cache, then warm"
    )
    print(f"{'algorithm':14} {'environment':24} {'cold':>7} {'warm':>7} {'cold/warm':>9}")
    for r in rows:
        print(
            f"{r['algo']:14} {r['env_id']:24} {r['cold_s']:7.2f} {r['warm_s']:7.2f} "
            f"{r['cold_s'] / r['warm_s']:8.1f}x"
        )
