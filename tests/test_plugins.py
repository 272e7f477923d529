"""A new algorithm and a new environment from outside the package, as CONTRIBUTING says.

The test writes a package of its own into a temporary folder: an environment (a
corridor, registered with gymnasium and declared to rl687) and an algorithm (n-step
SARSA under another name, its n-step ring included), with a distribution's metadata
that names both in rl687's entry-point groups. Nothing inside ``rl687/`` is told of
them: the command line, the experiment API, the results cache and two worker
processes find them through the entry points alone.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pandas as pd
import pytest
from checks import ROOT

PLUGIN = {
    "corridor/__init__.py": '''
        """A corridor of 5 cells: walk right to the end; each step costs 1."""

        import gymnasium as gym
        import numpy as np

        from rl687.envs.specs import Environment

        ID = "corridor/Corridor-v0"


        class CorridorEnv(gym.Env):
            def __init__(self):
                self.observation_space = gym.spaces.Box(0.0, 4.0, (1,), dtype=np.float64)
                self.action_space = gym.spaces.Discrete(2)

            def reset(self, *, seed=None, options=None):
                super().reset(seed=seed)
                self.x = 0.0
                return np.array([self.x]), {}

            def step(self, action):
                slip = self.np_random.random() < 0.2
                self.x = min(4.0, max(0.0, self.x + (1.0 if action == 1 else -1.0) * (not slip)))
                return np.array([self.x]), -1.0, self.x == 4.0, False, {}


        if ID not in gym.registry:
            gym.register(ID, entry_point="corridor:CorridorEnv", max_episode_steps=30)

        ENVIRONMENT = Environment(ID, short="Corridor", reward_range=(-1.0, -1.0))
    ''',
    "walker/__init__.py": '''
        """n-step SARSA under the name ``walker``: its own configuration, SARSA's loops."""

        from rl687.learning.algorithms import Algorithm

        ALGORITHM = Algorithm(
            "walker", "walking SARSA", "walker",
            "WalkerConfig", "sarsa_reference", "run_sarsa_batch",
        )
    ''',
    "walker/config.py": """
        from dataclasses import dataclass, field

        from rl687.learning.algorithms.sarsa.config import SarsaConfig


        @dataclass(frozen=True)
        class WalkerConfig(SarsaConfig):
            algo: str = field(default="walker", init=False)
    """,
    "walker/reference.py": "from rl687.learning.algorithms.sarsa.reference import *\n",
    "walker/lanes.py": "from rl687.learning.algorithms.sarsa.lanes import *\n",
    "walker_plugins-0.1.dist-info/METADATA": "Metadata-Version: 2.1\nName: walker\nVersion: 0.1\n",
    "walker_plugins-0.1.dist-info/entry_points.txt": """
        [rl687.algorithms]
        walker = walker:ALGORITHM

        [rl687.environments]
        corridor = corridor:ENVIRONMENT
    """,
}

RUN = [
    "--algo", "walker", "--env", "corridor/Corridor-v0", "--alpha", "0.1", "--n", "2",
    "--order", "2", "--epsilon", "0.2", "--episodes", "6", "--runs", "4", "--seed", "3",
]  # fmt: skip


@pytest.fixture(scope="module")
def plugin(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("plugins")
    for name, text in PLUGIN.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text).lstrip(), encoding="utf-8")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(root), str(ROOT), env.get("PYTHONPATH", "")])
    env["RL687_CACHE_DIR"] = str(root / "cache")
    return {"root": root, "env": env}


def _python(plugin: dict, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args], env=plugin["env"], capture_output=True, text=True, timeout=600
    )


def test_the_command_line_runs_a_plug_in_algorithm_on_a_plug_in_environment(plugin) -> None:
    out = plugin["root"] / "two.csv"
    done = _python(plugin, "-m", "rl687", "run", *RUN, "--workers", "2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    df = pd.read_csv(out)
    assert set(df["algo"]) == {"walker"} and set(df["env_id"]) == {"corridor/Corridor-v0"}
    assert len(df) == 4 * 6 and (df["return"] <= -4).all()  # at least 4 steps to the end
    cached = _python(plugin, "-m", "rl687", "cache", "info")
    assert cached.returncode == 0 and "4 runs" in cached.stdout, cached.stdout
    # one worker, from the cache and afresh: the same numbers, bit for bit
    again = plugin["root"] / "one.csv"
    done = _python(plugin, "-m", "rl687", "run", *RUN, "--workers", "1", "--out", str(again))
    assert done.returncode == 0, done.stderr
    fresh = plugin["root"] / "fresh.csv"
    args = ("-m", "rl687", "run", *RUN, "--workers", "1", "--no-cache", "--out", str(fresh))
    assert _python(plugin, *args).returncode == 0
    pd.testing.assert_frame_equal(pd.read_csv(again), df)
    pd.testing.assert_frame_equal(pd.read_csv(fresh), df)


def test_the_experiment_api_finds_both_and_budgets_the_ring_of_n(plugin) -> None:
    code = textwrap.dedent(
        """
        import rl687
        from rl687.envs import specs
        from rl687.report import names
        from rl687.running import budget

        df = rl687.run("walker", "corridor/Corridor-v0", alpha=0.1, n=2, order=2,
                       epsilon=0.2, episodes=6, runs=4, seed=3, workers=2)
        print(df["return"].tolist())
        print(names.algo_title("walker"), "|", names.env_short("corridor/Corridor-v0"))
        print(specs.get("corridor/Corridor-v0").return_range())
        config = rl687.make_config("walker", env_id="corridor/Corridor-v0", n=7, order=2)
        print(budget.lane_bytes(config, 3, 2)[0])
        """
    )
    done = _python(plugin, "-c", code)
    assert done.returncode == 0, done.stderr
    returns, named, bounds, ring = done.stdout.strip().splitlines()
    cli = pd.read_csv(plugin["root"] / "two.csv")
    assert [float(x) for x in returns.strip("[]").split(", ")] == cli["return"].tolist()
    assert named == "walking SARSA | Corridor"
    assert bounds == "(-30.0, 0.0)"
    assert int(ring) == 8 * (7 + 1) * 3  # the ring of n + 1 feature vectors of 3 features
