"""The toy algorithm's configuration: n-step SARSA's, under its own name."""

from __future__ import annotations

from dataclasses import dataclass, field

from rl687.learning.algorithms.sarsa.config import SarsaConfig


@dataclass(frozen=True)
class ToySarsaConfig(SarsaConfig):
    """n-step SARSA's fields and checks; results are keyed by the name ``toy-sarsa``."""

    algo: str = field(default="toy-sarsa", init=False)
