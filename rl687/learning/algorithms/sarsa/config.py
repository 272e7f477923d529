"""The configuration of n-step SARSA: its step size, n and ε schedule."""

from __future__ import annotations

from dataclasses import dataclass, field

from rl687.learning.config import (
    TIES,
    CommonConfig,
    int_at_least,
    one_of,
    positive_float,
    unit_interval,
)


@dataclass(frozen=True)
class SarsaConfig(CommonConfig):
    """Episodic semi-gradient n-step SARSA (Sutton & Barto, 2018, §10.2).

    ε follows the study's schedule: ε_e = max(epsilon_min, epsilon −
    epsilon_decay · ⌊e / decay_every⌋) in episode e (counted from 0).
    """

    alpha: float = field(default=0.001, metadata={"symbol": "α"})
    """Step size α > 0."""
    n: int = field(default=8, metadata={"symbol": "n"})
    """Number of steps n >= 1 in the n-step return."""
    epsilon: float = field(default=0.9, metadata={"symbol": "ε"})
    """Initial exploration probability ε in [0, 1]."""
    epsilon_decay: float = 0.0
    """Amount subtracted from ε every ``decay_every`` episodes, in [0, 1]."""
    decay_every: int = 50
    """Episodes between two decrements of ε."""
    epsilon_min: float = 0.0
    """Floor of ε, in [0, 1]."""
    ties: str = "first"
    """How a greedy choice breaks a tie: ``first`` (the lowest action) or ``random``
    (one of the tied actions, uniformly: Sutton & Barto, 2018, §2.4)."""
    algo: str = field(default="sarsa", init=False)

    def lane_state(self, n_features: int, n_actions: int) -> dict[str, tuple[int, str]]:
        """The ring of the last n + 1 feature vectors φ(S_τ) … φ(S_τ+n) of the n-step return."""
        return {"n-step ring": ((self.n + 1) * n_features, "n")}

    def __post_init__(self) -> None:
        self._validate_common()
        positive_float("alpha", self.alpha)
        int_at_least("n", self.n, 1)
        unit_interval("epsilon", self.epsilon)
        unit_interval("epsilon_decay", self.epsilon_decay)
        int_at_least("decay_every", self.decay_every, 1)
        unit_interval("epsilon_min", self.epsilon_min)
        one_of("ties", self.ties, TIES)
