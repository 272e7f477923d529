"""The toy algorithm's batched run: n-step SARSA's lanes."""

from rl687.learning.algorithms.sarsa.lanes import run_sarsa_batch as run_toy_batch

__all__ = ["run_toy_batch"]
