"""What CartPole, Acrobot and MountainCar share: a float64 state, float32 observations, starts.

Each draws from a lane's generator only its start states, so these are drawn
ahead in blocks (`rl687.numerics.rng.StartBuffer`), each followed by its first
observation; starting an episode copies the next one into the lane, in Python
(`StartedBatch.reset_lanes`) or in the compiled loops (`reset_from_start`).
"""

from __future__ import annotations

import numpy as np

from rl687.envs.batched.base import NativeBatch
from rl687.numerics.jit import compiled
from rl687.numerics.rng import StartBuffer


class StartedBatch(NativeBatch):
    """A native batch whose lanes start from the start states of a `StartBuffer`.

    Its ``Arrays`` have the fields of `reset_from_start`; a subclass's
    ``__init__`` calls `_setup_state` with the widths of its state and
    observation and the draw of its start states.
    """

    _LANE_ARRAYS = ("state", "obs")

    def _setup_state(self, state_width: int, obs_width: int, draw) -> None:
        self.state = np.zeros((self.n_lanes, state_width))
        self.obs = np.zeros((self.n_lanes, obs_width), dtype=np.float32)
        self._starts = StartBuffer(self.rngs, draw)

    @property
    def observations(self) -> np.ndarray:
        """The float32 observations of every lane."""
        return self.obs

    def reset_lanes(self, lanes) -> np.ndarray:
        """Start each of ``lanes`` from its next start state (see `StartBuffer`)."""
        lanes = np.asarray(lanes, dtype=np.int64)
        start = self._starts.take(lanes)
        d = self.obs.shape[1]
        self.state[lanes, : start.shape[1] - d] = start[:, :-d]
        self.elapsed[lanes] = 0
        self.obs[lanes] = start[:, -d:]
        return self.obs

    def refill(self) -> None:
        """Draw new blocks of start states for the lanes that have used theirs up."""
        self._starts.refill()

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        super().compact(keep)
        self._starts.compact(keep)


@compiled(inline=True)
def reset_from_start(env, i):
    """`StartedBatch.reset_lanes` of lane i in compiled code; True when its block is used up.

    ``env`` has the fields ``state`` (L, k), ``obs`` (L, d), ``elapsed`` (L,),
    and ``starts`` (L, B, k + d) and ``spos`` (L,), the `StartBuffer`'s blocks
    and how many of each are used.
    """
    env.elapsed[i] = 0
    k = env.spos[i]
    start, d = env.starts[i, k], env.obs.shape[1]
    width = start.shape[0] - d
    for j in range(width):
        env.state[i, j] = start[j]
    for j in range(d):
        env.obs[i, j] = start[width + j]
    env.spos[i] = k + 1
    return k + 1 == env.starts.shape[1]
