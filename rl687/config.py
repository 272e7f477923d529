"""Experiment configurations: one frozen dataclass per algorithm.

A configuration holds every knob of one learning run: the environment, the
hyperparameters of the algorithm, the feature construction, and the budget
(episodes, runs, seed). It is what a notebook's ``parameters`` cell fills in,
what the command line builds, and what the results cache hashes. Every field is
checked in ``__post_init__``, so a bad value is refused before any work, with a
message that names the parameter and what is allowed.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym

from rl687 import GRIDWORLD_ID

#: The most features a basis may have; ``(order + 1) ** d`` above this is refused.
MAX_FEATURES = 20_000

#: Algorithms by the names used in results, on the command line and in notebooks.
ALGORITHMS = ("sarsa", "actor-critic")

#: Feature constructions.
FEATURES = ("fourier", "onehot")


class ConfigError(ValueError):
    """A parameter outside what is allowed; the message names the parameter."""


def _check(ok: bool, name: str, allowed: str, value: Any) -> None:
    if not ok:
        raise ConfigError(f"{name} must be {allowed}; got {value!r}")


def _positive_float(name: str, value: Any) -> None:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    _check(ok and math.isfinite(value) and value > 0, name, "a finite number > 0", value)


def _int_at_least(name: str, value: Any, low: int) -> None:
    ok = isinstance(value, int) and not isinstance(value, bool)
    _check(ok and value >= low, name, f"an integer >= {low}", value)


def _unit_interval(name: str, value: Any, *, closed_right: bool = True) -> None:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    high = "1]" if closed_right else "1)"
    inside = ok and 0 <= value and (value <= 1 if closed_right else value < 1)
    _check(inside, name, f"a number in [0, {high}", value)


def env_spaces(env_id: str) -> tuple[gym.Space, gym.Space]:
    """Return the observation and action spaces of a registered environment.

    Raises
    ------
    ConfigError
        If ``env_id`` is not registered, or its spaces are not a ``Box`` or
        ``Discrete`` observation with ``Discrete`` actions.
    """
    import rl687  # noqa: F401  (registers the GridWorld)

    if env_id not in gym.registry:
        raise ConfigError(
            f"env_id must be a registered gymnasium environment with Discrete "
            f"actions (e.g. CartPole-v1, Acrobot-v1, MountainCar-v0, "
            f"rl687/GridWorld687-v0); got {env_id!r}"
        )
    try:
        env = gym.make(env_id)
    except gym.error.DependencyNotInstalled as err:
        reason = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise ConfigError(
            f"env_id {env_id!r} needs an optional package that is not installed: {reason}"
        ) from None
    try:
        obs_space, act_space = env.observation_space, env.action_space
    finally:
        env.close()
    _check(
        isinstance(act_space, gym.spaces.Discrete),
        "env_id",
        "an environment with Discrete actions",
        f"{env_id} (actions {act_space})",
    )
    ok = isinstance(obs_space, gym.spaces.Discrete) or (
        isinstance(obs_space, gym.spaces.Box) and len(obs_space.shape) == 1
    )
    _check(
        ok,
        "env_id",
        "an environment with a 1-D Box or a Discrete observation",
        f"{env_id} (observations {obs_space})",
    )
    return obs_space, act_space


@dataclass(frozen=True)
class _Common:
    env_id: str = "CartPole-v1"
    """Gymnasium id of the environment (``rl687/GridWorld687-v0`` for the grid)."""
    order: int = 1
    """Order k of the Fourier basis: (k + 1) ** d features."""
    gamma: float = 1.0
    """Discount factor γ in [0, 1]."""
    features: str = "fourier"
    """``fourier`` (cosine basis) or ``onehot`` (one feature per state, Discrete envs)."""
    alpha_scaling: bool = False
    """Scale each feature's step size by 1 / ‖c_i‖ (Konidaris et al., 2011)."""
    bounds: tuple[tuple[float, float], ...] | None = None
    """Per-dimension (low, high) used to scale observations; None: the defaults."""
    episodes: int = 500
    """Episodes per run."""
    runs: int = 5
    """Independent runs (seeds) per setting."""
    seed: int = 0
    """Base seed; run r of every setting uses the stream derived from (seed, r)."""

    def _validate_common(self) -> None:
        _check(isinstance(self.env_id, str), "env_id", "a string", self.env_id)
        obs_space, _ = env_spaces(self.env_id)
        _int_at_least("order", self.order, 0)
        _unit_interval("gamma", self.gamma)
        _check(self.features in FEATURES, "features", f"one of {FEATURES}", self.features)
        _check(
            isinstance(self.alpha_scaling, bool),
            "alpha_scaling",
            "True or False",
            self.alpha_scaling,
        )
        if isinstance(obs_space, gym.spaces.Discrete) and self.env_id != GRIDWORLD_ID:
            _check(
                self.features == "onehot",
                "features",
                f"'onehot' for {self.env_id} (Fourier inputs are defined for the "
                f"GridWorld's cells only)",
                self.features,
            )
        if self.features == "onehot":
            _check(
                isinstance(obs_space, gym.spaces.Discrete),
                "features",
                "'fourier' for an environment with Box observations",
                self.features,
            )
        else:
            d = obs_space.shape[0] if isinstance(obs_space, gym.spaces.Box) else 2
            n_features = (self.order + 1) ** d
            _check(
                n_features <= MAX_FEATURES,
                "order",
                f"at most {_max_order(d)} for a {d}-dimensional state "
                f"((order + 1) ** {d} <= {MAX_FEATURES} features)",
                self.order,
            )
        if self.bounds is not None:
            from rl687.features import check_bounds

            check_bounds(self.bounds, obs_space)
        _int_at_least("episodes", self.episodes, 1)
        _int_at_least("runs", self.runs, 1)
        _int_at_least("seed", self.seed, 0)

    def replace(self, **changes: Any):
        """Return a copy with ``changes`` applied (and validated)."""
        return dataclasses.replace(self, **changes)

    def hyperparameters(self) -> dict[str, Any]:
        """Return every field but the budget (``episodes``, ``runs``, ``seed``)."""
        d = dataclasses.asdict(self)
        for k in ("episodes", "runs", "seed"):
            d.pop(k)
        return d


def _max_order(d: int) -> int:
    k = 0
    while (k + 2) ** d <= MAX_FEATURES:
        k += 1
    return k


@dataclass(frozen=True)
class SarsaConfig(_Common):
    """Episodic semi-gradient n-step SARSA (Sutton & Barto, 2018, §10.2).

    ε follows the study's schedule: ε_e = max(epsilon_min, epsilon −
    epsilon_decay · ⌊e / decay_every⌋) in episode e (counted from 0).
    """

    alpha: float = 0.001
    """Step size α > 0."""
    n: int = 8
    """Number of steps n >= 1 in the n-step return."""
    epsilon: float = 0.9
    """Initial exploration probability ε in [0, 1]."""
    epsilon_decay: float = 0.0
    """Amount subtracted from ε every ``decay_every`` episodes, in [0, 1]."""
    decay_every: int = 50
    """Episodes between two decrements of ε."""
    epsilon_min: float = 0.0
    """Floor of ε, in [0, 1]."""
    algo: str = field(default="sarsa", init=False)

    def __post_init__(self) -> None:
        self._validate_common()
        _positive_float("alpha", self.alpha)
        _int_at_least("n", self.n, 1)
        _unit_interval("epsilon", self.epsilon)
        _unit_interval("epsilon_decay", self.epsilon_decay)
        _int_at_least("decay_every", self.decay_every, 1)
        _unit_interval("epsilon_min", self.epsilon_min)


@dataclass(frozen=True)
class ActorCriticConfig(_Common):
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
        _positive_float("alpha_w", self.alpha_w)
        _positive_float("alpha_theta", self.alpha_theta)
        _positive_float("sigma", self.sigma)


CONFIGS = {"sarsa": SarsaConfig, "actor-critic": ActorCriticConfig}


def make_config(algo: str, **params: Any) -> SarsaConfig | ActorCriticConfig:
    """Build and validate the configuration of ``algo`` from keyword parameters.

    Raises
    ------
    ConfigError
        For an unknown algorithm, an unknown parameter, or a value not allowed.
    """
    _check(algo in CONFIGS, "algo", f"one of {ALGORITHMS}", algo)
    cls = CONFIGS[algo]
    names = {f.name for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(params) - names)
    if unknown:
        raise ConfigError(
            f"unknown parameter(s) for {algo}: {', '.join(unknown)}; "
            f"allowed: {', '.join(sorted(names))}"
        )
    if params.get("bounds") is not None:
        try:
            params["bounds"] = tuple(tuple(float(v) for v in b) for b in params["bounds"])
        except (TypeError, ValueError):
            raise ConfigError(
                f"bounds must be (low, high) pairs of numbers, one per dimension of the "
                f"observation; got {params['bounds']!r}"
            ) from None
    return cls(**params)
