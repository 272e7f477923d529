"""The toy algorithm's reference loop: n-step SARSA's."""

from rl687.learning.algorithms.sarsa.reference import sarsa_reference as toy_reference

__all__ = ["toy_reference"]
