"""The two algorithms as plain single-run loops, written from Sutton & Barto's pseudocode.

These loops run one seed against the real gymnasium environment. They are the
readable statement of each algorithm and the oracle the batched engine is tested
against (``tests/test_equivalence.py``).
"""

from rl687.agents.actor_critic import actor_critic_reference
from rl687.agents.sarsa import sarsa_reference

__all__ = ["actor_critic_reference", "sarsa_reference"]
