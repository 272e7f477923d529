"""The configuration of Sarsa(λ): its step size, λ and ε schedule."""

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
class EpsilonSchedule:
    """The study's ε schedule of an ε-greedy agent, and its ties, as a mixin of a configuration.

    ε_e = max(epsilon_min, epsilon − epsilon_decay · ⌊e / decay_every⌋) in episode e
    (counted from 0), as `rl687.numerics.formulas.epsilon_at` computes it; a tie
    between greedy actions is broken as `rl687.numerics.formulas.epsilon_greedy_action`
    says.
    """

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

    def _validate_schedule(self) -> None:
        unit_interval("epsilon", self.epsilon)
        unit_interval("epsilon_decay", self.epsilon_decay)
        int_at_least("decay_every", self.decay_every, 1)
        unit_interval("epsilon_min", self.epsilon_min)
        one_of("ties", self.ties, TIES)


@dataclass(frozen=True)
class SarsaLambdaConfig(EpsilonSchedule, CommonConfig):
    """Episodic semi-gradient Sarsa(λ) with accumulating traces (Sutton & Barto, 2018, §12.7).

    With ``alpha_scaling`` each feature's step size is α / ‖c_i‖, as Konidaris,
    Osentoski & Thomas (2011) ran Sarsa(λ) with the Fourier basis.
    """

    alpha: float = field(default=0.001, metadata={"symbol": "α"})
    """Step size α > 0."""
    lam: float = field(default=0.9, metadata={"symbol": "λ"})
    """Trace-decay rate λ in [0, 1]: 0 is one-step SARSA, 1 a Monte Carlo-like update."""
    algo: str = field(default="sarsa-lambda", init=False)

    def lane_state(self, n_features: int, n_actions: int) -> dict[str, tuple[int, str]]:
        """The eligibility trace z, ``(|A|, F)``, and the two feature vectors φ(S), φ(S′)."""
        return {
            "eligibility traces": (n_actions * n_features, "order"),
            "feature ring": (2 * n_features, "order"),
        }

    def __post_init__(self) -> None:
        self._validate_common()
        positive_float("alpha", self.alpha)
        unit_interval("lam", self.lam)
        self._validate_schedule()
