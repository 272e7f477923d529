"""A new native environment plugs in by subclassing `NativeBatch`: one module and `register`."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from typing import NamedTuple

import numpy as np
import pytest

from rl687.envs.batched import Kernels, NativeBatch, register, step_native

#: A module of its own, as a native environment must be (numba's cache names its
#: Arrays by module): a four-cell chain, its gymnasium env and its batched class.
CHAIN = '''
"""A chain of four cells: action 1 moves right, 0 left; −1 a step; the last cell ends it."""

from typing import NamedTuple

import gymnasium as gym
import numpy as np

from rl687.envs.batched import Kernels, NativeBatch, register
from rl687.numerics.jit import compiled

N = 4


class ChainEnv(gym.Env):
    observation_space = gym.spaces.Discrete(N)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = 0
        return self.s, {}

    def step(self, action):
        self.s = min(self.s + 1, N - 1) if action == 1 else max(self.s - 1, 0)
        return self.s, -1.0, self.s == N - 1, False, {}


class ChainArrays(NamedTuple):
    cells: np.ndarray
    elapsed: np.ndarray
    max_steps: int
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray


@compiled
def step(env, actions, mask):
    for i in range(env.cells.shape[0]):
        if mask[i]:
            s = env.cells[i] + 1 if actions[i] == 1 else env.cells[i] - 1
            env.cells[i] = min(max(s, 0), N - 1)
            env.terminated[i] = env.cells[i] == N - 1
            env.elapsed[i] += 1
            env.truncated[i] = env.elapsed[i] >= env.max_steps
    return False


@compiled(inline=True)
def reset(env, i):
    env.cells[i], env.elapsed[i] = 0, 0
    return False


@compiled(inline=True)
def observations(env):
    return env.cells


@register
class BatchedChain(NativeBatch):
    env_class = ChainEnv
    Arrays = ChainArrays
    kernels = Kernels(step, reset, observations)
    _LANE_ARRAYS = ("cells",)

    def __init__(self, rngs, max_episode_steps=50):
        super().__init__(rngs, max_episode_steps)
        self.reward[:] = -1.0
        self.cells = np.zeros(self.n_lanes, dtype=np.int64)

    @property
    def observations(self):
        return self.cells

    def reset_lanes(self, lanes):
        self.cells[lanes], self.elapsed[lanes] = 0, 0
        return self.cells

    def refill(self):
        return None

    def kernel_args(self):
        return ChainArrays(
            self.cells, self.elapsed, self.max_episode_steps, self.reward, self.terminated,
            self.truncated,
        )


gym.register("chain/Chain-v0", entry_point="chain_env:ChainEnv", max_episode_steps=50)
'''

#: Run in a process of its own, with a numba cache of its own: no cache the
#: project's processes read ever names the chain's module.
RUN = """
import numpy as np

import chain_env
import rl687
from rl687.learning.algorithms.sarsa.reference import sarsa_reference
from rl687.learning.algorithms import run_lanes
from rl687.envs.batched import make_batched, step_native

params = dict(env_id="chain/Chain-v0", features="onehot", alpha=0.1, n=2, epsilon=0.3,
              gamma=1.0, episodes=15, runs=3, seed=7)
config = rl687.make_config("sarsa", **params)

env = make_batched("chain/Chain-v0", [0, 1])
assert isinstance(env, chain_env.BatchedChain), type(env)
env.reset_lanes([0, 1])
assert not step_native(env.kernel_args(), np.array([1, 0]), np.array([True, True]))
assert env.cells.tolist() == [1, 0] and env.elapsed.tolist() == [1, 1], env.cells

batch = run_lanes([(config, run) for run in range(3)])
assert batch.native
frame = rl687.run("sarsa", workers=1, cache=False, **params)
for run in range(3):
    ref = sarsa_reference(config, run)
    np.testing.assert_array_equal(batch.results[run].returns, ref.returns)
    np.testing.assert_array_equal(batch.results[run].lengths, ref.lengths)
    np.testing.assert_array_equal(batch.results[run].weights["w"], ref.weights["w"])
    rows = frame[frame["run"] == run].sort_values("episode")
    np.testing.assert_array_equal(rows["return"].to_numpy(), ref.returns)
assert len(set(np.concatenate([r.lengths for r in batch.results]))) > 1  # learning, not a rut
print("ok")
"""


def test_a_native_environment_in_a_module_of_its_own_runs_as_its_reference_loop(tmp_path):
    (tmp_path / "chain_env.py").write_text(CHAIN)
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]),
        NUMBA_CACHE_DIR=str(tmp_path / "numba"),
        RL687_CACHE_DIR=str(tmp_path / "results"),
    )
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(RUN)],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("ok")


class _Counter(NamedTuple):
    """The arrays of a batch that counts its steps, for the checks of the base class."""

    n: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray


def test_the_base_class_refuses_arrays_without_the_step_results():
    class Incomplete(NamedTuple):
        n: np.ndarray

    missing = r"lacks the fields \['reward', 'terminated', 'truncated'\]"
    with pytest.raises(TypeError, match=missing):

        class Bad(NativeBatch):
            Arrays = Incomplete
            kernels = Kernels(None, None, None)


def test_register_and_step_native_name_what_they_take():
    with pytest.raises(TypeError, match="cls must be a NativeBatch subclass"):
        register(dict)
    with pytest.raises(TypeError, match="step_native takes the kernel_args"):
        step_native(_Counter(*(np.zeros(1) for _ in range(4))), np.zeros(1), np.ones(1, bool))
