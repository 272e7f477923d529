"""What the tests share: where the repository is, how to call the command line, and the checks
of a run and of the results cache.

The tests mirror the package (``tests/<folder>/test_<module>.py``); this module and
``conftest.py`` sit at the top of ``tests/``, which pytest puts on ``sys.path``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from rl687.running import cache

#: The repository's root, wherever the test that asks is.
ROOT = Path(__file__).resolve().parents[1]

#: The command line's start of a CartPole run of n-step SARSA.
RUN = ["run", "--algo", "sarsa", "--env", "CartPole-v1"]

#: Parameters whose valid values cost time in proportion: kept small when valid.
COSTLY = {"episodes": 30, "runs": 30, "n": 10**6}


def assert_same_run(a, b) -> None:
    """``a`` and ``b`` (`rl687.learning.episodes.Episodes`) have the same returns, lengths,
    divergences and learned parameters, bit for bit."""
    np.testing.assert_array_equal(a.returns, b.returns)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    np.testing.assert_array_equal(a.diverged, b.diverged)
    assert a.weights.keys() == b.weights.keys()
    for k in a.weights:
        np.testing.assert_array_equal(a.weights[k], b.weights[k])


def run_cli(*args, cwd=None, env=None, **kwargs):
    """Run ``python -m rl687 *args`` in a new process; its output is captured as text."""
    return subprocess.run(
        [sys.executable, "-m", "rl687", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=cwd,
        env=dict(os.environ, **(env or {})),
        **kwargs,
    )


def valid_but_costly(name, value) -> bool:
    """Whether ``value`` is a valid number of a `COSTLY` parameter, and larger than its cap."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return False
    return name in COSTLY and number == number and abs(number) > COSTLY[name]


def assert_cache_entries_sound(directory: Path) -> None:
    """No temporary file is left in ``directory``, and every entry's checksum matches its arrays."""
    assert not list(directory.glob(f"*{cache.TMP_SUFFIX}"))
    for f in directory.glob("*.npz"):
        with np.load(f, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k not in ("key", "checksum")}
            assert str(z["checksum"]) == cache.checksum(arrays), f


def returns_frame(returns):
    """The tidy rows of one setting whose runs returned ``returns`` (runs, episodes)."""
    import pandas as pd

    runs, episodes = returns.shape
    return pd.DataFrame(
        {
            "run": np.repeat(np.arange(runs), episodes),
            "episode": np.tile(np.arange(episodes), runs),
            "return": returns.ravel(),
            "length": np.where(np.isnan(returns), 0, np.abs(returns)).ravel().astype(int),
            "diverged": np.isnan(returns).ravel(),
        }
    )


def judge_sweep_part(part, data: dict, runs: int = 5):
    """Judge ``part`` on ``data``: a sweep over alpha of SARSA on CartPole, runs per value."""
    from rl687.study import judging

    def fetch(setting, change):
        return returns_frame(data[tuple(sorted(change.items()))])

    return judging.judge_part(
        part, fetch, {"sarsa_cartpole": {"alphas": sorted(a for ((_, a),) in data)}}, runs
    )
