"""The configuration of one-step actor-critic: its two step sizes and the softmax temperature."""

from __future__ import annotations

from dataclasses import dataclass, field

from rl687.learning.config import CommonConfig, positive_float


@dataclass(frozen=True)
class ActorCriticConfig(CommonConfig):
    """One-step actor-critic, episodic (Sutton & Barto, 2018, §13.5).

    The actor is a softmax over linear preferences, π(a|s) ∝ exp(θ_a·φ(s) / σ);
    the critic is linear, v̂(s, w) = w·φ(s).
    """

    alpha_w: float = 0.001
    """Critic step size α^w > 0."""
    alpha_theta: float = 0.001
    """Actor step size α^θ > 0."""
    sigma: float = 1.0
    """Softmax temperature σ > 0."""
    algo: str = field(default="actor-critic", init=False)

    def __post_init__(self) -> None:
        self._validate_common()
        positive_float("alpha_w", self.alpha_w)
        positive_float("alpha_theta", self.alpha_theta)
        positive_float("sigma", self.sigma)
