"""The batched engine: many lanes of one algorithm stepped together in compiled loops.

`LaneBatch` and `Lanes` (`rl687.learning.engine.lanes`) hold what every algorithm keeps
per lane; `LaneAlgorithm` (`rl687.learning.engine.driver`) is how an algorithm plugs
into the one driver that runs them all. A batch of lanes is run through the
registry of algorithms, `rl687.learning.algorithms.run_lanes`, above this engine.
"""

from rl687.learning.engine.lanes import LaneBatch, Lanes, batch_key

__all__ = ["LaneBatch", "Lanes", "batch_key"]
