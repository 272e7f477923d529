"""The 687-GridWorld (`rl687.envs.gridworld`), batched: one uniform per lane and step.

The next cell is the first s' with u < Σ_{x <= s'} P(x | s, a), the rule of
`GridWorld687Env.step`; reward R(s'); terminated on the goal. Each lane draws
its uniforms in compiled code from a copy of its generator's state
(`rl687.numerics.rng.next_uniform`): the numbers the env would draw one at a time.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rl687.envs.batched.base import Kernels, NativeBatch
from rl687.envs.gridworld import GridWorld687Env
from rl687.numerics.jit import borrowed, compiled
from rl687.numerics.rng import next_uniform, pcg64_states


class GridWorldArrays(NamedTuple):
    """A batch of GridWorld lanes as the compiled loops take it."""

    cells: np.ndarray  # (L,) int64: each lane's cell, its observation
    elapsed: np.ndarray  # (L,) steps into the episode
    max_steps: int  # the time limit
    P_cumsum: np.ndarray  # (23, 4, 23) cumulative P(s' | s, a) over s'
    R: np.ndarray  # (23,) R(s'), the reward on entering s'
    terminal: np.ndarray  # (23,) bool
    rng: np.ndarray  # (L, 4) uint64: the state of each lane's generator (`pcg64_states`)
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray


@compiled
def step(env, actions, mask):
    """`GridWorld687Env.step` in each lane of ``mask``: s' = the first cell with u < cdf(s').

    As the env (``argmax`` of ``cdf > u``), cell 0 if there is none. The cdf
    never decreases (a cumulative sum of probabilities), so the first cell with
    u < cdf(s') is the number of cells with cdf(s') <= u: counted without a
    branch. Returns False: no numbers are drawn ahead. Its arrays are
    `borrowed` for the call, so that a lane's row of the cdf is a view at no cost.
    """
    env, actions, mask = borrowed((env, actions, mask))
    s, P_cumsum, R, terminal = env.cells, env.P_cumsum, env.R, env.terminal
    elapsed, max_steps = env.elapsed, env.max_steps
    reward, terminated, truncated = env.reward, env.terminated, env.truncated
    n_cells = P_cumsum.shape[2]
    for i in range(s.shape[0]):
        if not mask[i]:
            continue
        u = next_uniform(env.rng, i)
        cdf = P_cumsum[s[i], actions[i]]
        below = 0
        for x in range(n_cells):
            below += cdf[x] <= u
        nxt = below if below < n_cells else 0
        s[i] = nxt
        reward[i], terminated[i] = R[nxt], terminal[nxt]
        elapsed[i] += 1
        truncated[i] = elapsed[i] >= max_steps
    return False


@compiled(inline=True)
def reset(env, i):
    """`BatchedGridWorld.reset_lanes` of lane i: the start cell, no random draw; returns False."""
    env.elapsed[i] = 0
    env.cells[i] = 0
    return False


@compiled(inline=True)
def observations(env):
    """The cell of every lane, (L,) integers: the features are a table over the cells."""
    return env.cells


class BatchedGridWorld(NativeBatch):
    """The 687-GridWorld, batched: lanes of `GridWorldArrays` stepped by `step`."""

    env_class = GridWorld687Env
    Arrays = GridWorldArrays
    kernels = Kernels(step, reset, observations)
    _LANE_ARRAYS = ("s", "rng")

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        super().__init__(rngs, max_episode_steps)
        self.P_cumsum = self.single_env.P_cumsum
        self.R = self.single_env.R
        self.terminal = self.single_env.terminal
        self.start = 0
        self.s = np.zeros(self.n_lanes, dtype=np.int64)
        self.rng = pcg64_states(rngs)

    @property
    def observations(self) -> np.ndarray:
        """The cell of every lane."""
        return self.s

    def reset_lanes(self, lanes) -> np.ndarray:
        """Put each of ``lanes`` on the start cell (no random draw, as the env)."""
        lanes = np.asarray(lanes, dtype=np.int64)
        self.s[lanes] = self.start
        self.elapsed[lanes] = 0
        return self.s

    def refill(self) -> None:
        """Nothing: the lanes draw their uniforms in compiled code, none ahead."""

    def kernel_args(self) -> GridWorldArrays:
        """The batch's arrays for the compiled loops."""
        return GridWorldArrays(
            self.s, self.elapsed, self.max_episode_steps, self.P_cumsum, self.R, self.terminal,
            self.rng, self.reward, self.terminated, self.truncated,
        )  # fmt: skip
