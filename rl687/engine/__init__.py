"""The batched engine: many lanes of one algorithm stepped together in compiled loops."""

from rl687.engine.actor_critic import run_actor_critic_batch
from rl687.engine.lanes import LaneBatch, batch_key
from rl687.engine.sarsa import run_sarsa_batch

RUNNERS = {"sarsa": run_sarsa_batch, "actor-critic": run_actor_critic_batch}


def run_lanes(lanes: list[tuple]) -> LaneBatch:
    """Run a batch of (config, run) lanes that share `batch_key`; return the batch."""
    return RUNNERS[lanes[0][0].algo](lanes)


__all__ = [
    "LaneBatch",
    "RUNNERS",
    "batch_key",
    "run_actor_critic_batch",
    "run_lanes",
    "run_sarsa_batch",
]
