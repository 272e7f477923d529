"""The batched engine: many lanes of one algorithm stepped together in compiled loops."""

from rl687.engine.lanes import LaneBatch, batch_key


def run_lanes(lanes: list[tuple]) -> LaneBatch:
    """Run a batch of (config, run) lanes that share `batch_key`; return the batch."""
    from rl687.algorithms import get

    return get(lanes[0][0].algo).lanes(lanes)


__all__ = ["LaneBatch", "batch_key", "run_lanes"]
