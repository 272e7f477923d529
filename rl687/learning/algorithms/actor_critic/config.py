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

    alpha_w: float = field(default=0.001, metadata={"symbol": "α_w"})
    """Critic step size α^w > 0."""
    alpha_theta: float = field(default=0.001, metadata={"symbol": "α_θ"})
    """Actor step size α^θ > 0."""
    sigma: float = field(default=1.0, metadata={"symbol": "σ"})
    """Softmax temperature σ > 0."""
    algo: str = field(default="actor-critic", init=False)

    def weight_shapes(self, n_features: int, n_actions: int) -> dict[str, tuple[int, ...]]:
        """The critic's w (F,) of v̂(s, w) = w·φ(s) and the actor's θ, ``(|A|, F)``."""
        return {"w": (n_features,), "theta": (n_actions, n_features)}

    def __post_init__(self) -> None:
        self._validate_common()
        positive_float("alpha_w", self.alpha_w)
        positive_float("alpha_theta", self.alpha_theta)
        positive_float("sigma", self.sigma)
