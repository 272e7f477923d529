"""Random numbers of a run: its seeds, and its uniforms and start states drawn ahead in blocks.

Run r of a setting with base seed s draws from two generators, the agent's and
the environment's, both spawned from ``SeedSequence(s, spawn_key=(r,))``
(`lane_seeds`). The engine hands their numbers out from blocks drawn ahead
(`UniformBuffer`, `StartBuffer`), in the order the generator gives them, so a
lane sees exactly the numbers its reference loop would draw one at a time.
"""

from __future__ import annotations

import numpy as np


def lane_seeds(seed: int, run: int) -> tuple[int, int]:
    """Return the (agent, environment) seeds of run ``run`` under base seed ``seed``.

    Both come from ``SeedSequence(seed, spawn_key=(run,))``, so runs are
    independent streams and a run's numbers do not depend on any other run.
    """
    agent, env = np.random.SeedSequence(seed, spawn_key=(run,)).generate_state(2, np.uint32)
    return int(agent), int(env)


class UniformBuffer:
    """Per-lane blocks of U[0, 1) draws, consumed in order as the generator would give them.

    ``rng.random(k)`` returns the same numbers as k calls of ``rng.random()``, so
    drawing a block ahead and handing it out ``draws_per_step`` at a time gives each
    lane exactly its generator's sequence, with Python only when a block runs out.
    """

    def __init__(self, rngs: list[np.random.Generator], block: int, draws_per_step: int) -> None:
        self.rngs = rngs
        self.k = draws_per_step
        self.block = block - block % draws_per_step
        self.buf = np.empty((len(rngs), self.block // self.k, self.k))
        for r, row in zip(rngs, self.buf, strict=True):
            r.random(out=row.reshape(-1))
        self.pos = np.zeros(len(rngs), dtype=np.int64)
        self._lanes = np.arange(len(rngs))

    def take(self, mask: np.ndarray) -> np.ndarray:
        """Return the next ``draws_per_step`` uniforms of every lane, advancing ``mask`` lanes."""
        u = self.buf[self._lanes, self.pos]
        self.pos += mask
        full = self.pos == self.buf.shape[1]
        if np.count_nonzero(full):
            for i in np.flatnonzero(full):
                self.rngs[i].random(out=self.buf[i].reshape(-1))
                self.pos[i] = 0
        return u

    def refill(self) -> None:
        """Draw the next block for every lane whose block is used up (``pos`` at its end)."""
        for i in np.flatnonzero(self.pos == self.buf.shape[1]):
            self.rngs[i].random(out=self.buf[i].reshape(-1))
            self.pos[i] = 0

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array, increasing), in that order.

        In place: lane ``keep[j]`` moves to row j, and of its block only the
        uniforms not used yet (from ``pos`` on) are copied; the rows become the
        first ``len(keep)`` of the same array.
        """
        for j, i in enumerate(keep):
            if i != j:
                k = self.pos[i]
                self.buf[j, k:] = self.buf[i, k:]
                self.pos[j] = k
        self.rngs = [self.rngs[i] for i in keep]
        self.buf, self.pos = self.buf[: len(keep)], self.pos[: len(keep)].copy()
        self._lanes = np.arange(len(keep))


class StartBuffer:
    """Per-lane blocks of start states, drawn ahead from each lane's env generator.

    The env generator of CartPole and Acrobot is used for nothing but the start
    states, and ``draw(rng, k)`` makes one call for k of them that returns what k
    calls for one each would (numpy fills a sized draw in order). So a lane's
    episodes start where gymnasium's would, with Python only when a block runs out.
    """

    def __init__(self, rngs: list[np.random.Generator], draw, block: int = 64) -> None:
        self.rngs, self.draw, self.block = rngs, draw, block
        self.buf = np.stack([draw(r, block) for r in rngs])
        self.pos = np.zeros(len(rngs), dtype=np.int64)

    def take(self, lanes: np.ndarray) -> np.ndarray:
        """The next start of each of ``lanes`` (distinct), one row each."""
        out = self.buf[lanes, self.pos[lanes]]
        self.pos[lanes] += 1
        self.refill()
        return out

    def refill(self) -> None:
        """Draw the next block for every lane whose block is used up."""
        for i in np.flatnonzero(self.pos == self.block):
            self.buf[i] = self.draw(self.rngs[i], self.block)
            self.pos[i] = 0

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        self.rngs = [self.rngs[i] for i in keep]
        self.buf, self.pos = self.buf[keep], self.pos[keep]
