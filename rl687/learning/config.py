"""Experiment configurations: the fields and checks every algorithm's configuration shares.

A configuration holds every knob of one learning run: the environment, the
hyperparameters of the algorithm, the feature construction, and the budget
(episodes, runs, seed). It is what a notebook's ``parameters`` cell fills in,
what the command line builds, and what the results cache hashes. Every field is
checked in ``__post_init__``, so a bad value is refused before any work, with a
message that names the parameter and what is allowed.

Each algorithm's configuration is a frozen dataclass on `CommonConfig` in its own
folder (``rl687/learning/algorithms/<name>/config.py``); `rl687.learning.algorithms.make_config`
builds one by the algorithm's name. This module imports nothing of the package
but `rl687.errors`, and gymnasium (with the GridWorld's registration) only when
a configuration is checked: the command line builds its flags and help from
these dataclasses without loading gymnasium, numpy or numba.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from rl687.errors import ConfigError

if TYPE_CHECKING:
    import gymnasium as gym

#: The most features a basis may have; ``(order + 1) ** d`` above this is refused.
MAX_FEATURES = 20_000

#: Feature constructions.
FEATURES = ("fourier", "onehot")

#: How an ε-greedy choice breaks a tie between greedy actions: the lowest index, or at random.
TIES = ("first", "random")


def check(ok: bool, name: str, allowed: str, value: Any) -> None:
    """Raise a `ConfigError` that ``name`` must be ``allowed``, unless ``ok``."""
    if not ok:
        raise ConfigError(f"{name} must be {allowed}; got {value!r}")


def one_of(name: str, value: Any, allowed: tuple[str, ...]) -> None:
    """Check that ``value`` is one of the strings ``allowed``."""
    check(isinstance(value, str) and value in allowed, name, f"one of {allowed}", value)


def positive_float(name: str, value: Any) -> None:
    """Check that ``value`` is a finite number > 0."""
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    check(ok and math.isfinite(value) and value > 0, name, "a finite number > 0", value)


def int_at_least(name: str, value: Any, low: int) -> None:
    """Check that ``value`` is an integer >= ``low``."""
    ok = isinstance(value, int) and not isinstance(value, bool)
    check(ok and value >= low, name, f"an integer >= {low}", value)


def unit_interval(name: str, value: Any, *, closed_right: bool = True) -> None:
    """Check that ``value`` is a number in [0, 1] (in [0, 1) unless ``closed_right``)."""
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    high = "1]" if closed_right else "1)"
    inside = ok and 0 <= value and (value <= 1 if closed_right else value < 1)
    check(inside, name, f"a number in [0, {high}", value)


def check_bounds(bounds: Any, d: int) -> None:
    """Check that ``bounds`` are ``d`` finite (low, high) pairs with low < high."""
    try:
        pairs = [tuple(float(v) for v in pair) for pair in bounds]
    except (TypeError, ValueError):
        pairs = None
    ok = (
        pairs is not None
        and len(pairs) == d
        and all(len(p) == 2 and all(map(math.isfinite, p)) and p[0] < p[1] for p in pairs)
    )
    check(ok, "bounds", f"{d} finite (low, high) pairs with low < high", bounds)


def env_spaces(env_id: str) -> tuple[gym.Space, gym.Space]:
    """Return the observation and action spaces of a registered environment.

    Raises
    ------
    ConfigError
        If ``env_id`` is not registered, or its spaces are not a ``Box`` or
        ``Discrete`` observation with ``Discrete`` actions.
    """
    import gymnasium as gym

    from rl687.envs import specs  # registers the GridWorld

    if env_id not in gym.registry:
        specs.load_entry_points()  # a plug-in's module registers its ids with gymnasium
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
    check(
        isinstance(act_space, gym.spaces.Discrete),
        "env_id",
        "an environment with Discrete actions",
        f"{env_id} (actions {act_space})",
    )
    ok = isinstance(obs_space, gym.spaces.Discrete) or (
        isinstance(obs_space, gym.spaces.Box) and len(obs_space.shape) == 1
    )
    check(
        ok,
        "env_id",
        "an environment with a 1-D Box or a Discrete observation",
        f"{env_id} (observations {obs_space})",
    )
    return obs_space, act_space


@dataclass(frozen=True)
class CommonConfig:
    """The fields every algorithm's configuration has: environment, features, budget."""

    env_id: str = "CartPole-v1"
    """Gymnasium id of the environment (``rl687/GridWorld687-v0`` for the grid)."""
    order: int = field(default=1, metadata={"symbol": "order"})
    """Order k of the Fourier basis: (k + 1) ** d features."""
    gamma: float = field(default=1.0, metadata={"symbol": "γ"})
    """Discount factor γ in [0, 1]."""
    features: str = "fourier"
    """``fourier`` (cosine basis) or ``onehot`` (one feature per state, Discrete envs)."""
    observation: str = "observation"
    """What the features read: ``observation``, gymnasium's, or another the environment
    declares (Acrobot's ``state``, (θ₁, θ₂, θ̇₁, θ̇₂): Sutton, 1996)."""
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
        import gymnasium as gym

        from rl687.envs import specs

        check(isinstance(self.env_id, str), "env_id", "a string", self.env_id)
        obs_space, _ = env_spaces(self.env_id)
        int_at_least("order", self.order, 0)
        unit_interval("gamma", self.gamma)
        check(self.features in FEATURES, "features", f"one of {FEATURES}", self.features)
        spec = specs.get(self.env_id)
        check(
            isinstance(self.observation, str) and self.observation in spec.observation_names(),
            "observation",
            f"one of {spec.observation_names()} for {self.env_id}",
            self.observation,
        )
        view = spec.observation(self.observation)
        check(
            isinstance(self.alpha_scaling, bool),
            "alpha_scaling",
            "True or False",
            self.alpha_scaling,
        )
        if isinstance(obs_space, gym.spaces.Discrete) and not spec.cells:
            check(
                self.features == "onehot",
                "features",
                f"'onehot' for {self.env_id} (Fourier inputs are defined for the "
                f"cells of a grid only)",
                self.features,
            )
        if self.features == "onehot":
            check(
                isinstance(obs_space, gym.spaces.Discrete),
                "features",
                "'fourier' for an environment with Box observations",
                self.features,
            )
        if view is not None:
            d = len(view.bounds)
        else:
            d = obs_space.shape[0] if isinstance(obs_space, gym.spaces.Box) else 2
        if self.features != "onehot":
            n_features = (self.order + 1) ** d
            check(
                n_features <= MAX_FEATURES,
                "order",
                f"at most {_max_order(d)} for a {d}-dimensional state "
                f"((order + 1) ** {d} <= {MAX_FEATURES} features)",
                self.order,
            )
        if self.bounds is not None:
            check_bounds(self.bounds, d)
        int_at_least("episodes", self.episodes, 1)
        int_at_least("runs", self.runs, 1)
        int_at_least("seed", self.seed, 0)

    def weight_shapes(self, n_features: int, n_actions: int) -> dict[str, tuple[int, ...]]:
        """The learned weights a run keeps, by name, with their shapes: q̂'s w, ``(|A|, F)``.

        An algorithm whose weights differ (an actor-critic's w and θ) overrides it; the
        results cache checks an entry against it, and the memory budget counts it.
        """
        return {"w": (n_actions, n_features)}

    def lane_state(self, n_features: int, n_actions: int) -> dict[str, tuple[int, str]]:
        """The numbers a lane keeps besides its weights while it runs, by what they are.

        Each is ``(count, parameter)``: how many numbers, and the parameter that makes
        them many (for the memory budget's message). Here none.
        """
        return {}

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
