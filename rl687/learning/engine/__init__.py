"""The batched engine: many lanes of one algorithm stepped together in compiled loops.

`LaneBatch` and `Lanes` (`rl687.learning.engine.lanes`) hold what every algorithm keeps
per lane; `LaneAlgorithm` (`rl687.learning.engine.driver`) is how an algorithm plugs
into the one driver that runs them all.
"""

from rl687.learning.engine.lanes import LaneBatch, Lanes, batch_key


def run_lanes(lanes: list[tuple]) -> LaneBatch:
    """Run a batch of (config, run) lanes that share `batch_key`; return the batch."""
    from rl687.learning.algorithms import get

    return get(lanes[0][0].algo).lanes(lanes)


__all__ = ["LaneBatch", "Lanes", "batch_key", "run_lanes"]
