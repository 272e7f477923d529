"""What the layers above ask of an environment, declared once per id.

Gymnasium's `EnvSpec` says how to make an environment and when its episodes are cut
(``gymnasium.spec(id).max_episode_steps``); an `Environment` says the rest that
rl687's pages, measures and features ask of it: how the text names it, the bounds
its Fourier basis scales the observation by, the range of an episode's return, the
discount its exact model is solved at, which dimensions of its observation are
angles, whether it has an exact model, and the other observations it offers, each
a function of gymnasium's (`Observation`: Acrobot's four-number state). Code above
this module asks `get`, never compares an id.

An environment nobody declared still runs (any gymnasium id with ``Discrete``
actions): `get` derives its declaration from gymnasium's spec, its names from its
id, its basis bounds from its ``Box`` observation space, and an unbounded return.
A declaration from outside the package is `register`-ed, or named in the
``rl687.environments`` entry-point group of an installed distribution
(``name = "package.module:ENVIRONMENT"``), as gymnasium finds its plug-ins.

>>> from rl687.envs import specs
>>> spec = specs.get("rl687/GridWorld687-v0")
>>> spec.name, spec.short, spec.slug, spec.return_range()
('the 687-GridWorld', 'GridWorld', 'gridworld', (-5000.0, 10.0))
>>> specs.get("MountainCar-v0").short, specs.get("MountainCar-v0").return_range()
('MountainCar', (-200.0, -1.0))
>>> undeclared = specs.get("MountainCarContinuous-v0")
>>> undeclared.short, undeclared.return_range()
('MountainCarContinuous', (-inf, inf))
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from importlib.metadata import entry_points

from rl687.errors import ConfigError

#: The entry-point group from which installed distributions add their declarations.
ENTRY_POINT_GROUP = "rl687.environments"

#: The name of gymnasium's own observation of an environment, which every one has.
OBSERVATION = "observation"


@dataclass(frozen=True)
class Observation:
    """An observation an environment offers besides gymnasium's, computed from gymnasium's.

    A configuration asks for it by name (its ``observation`` field). The reference
    loops see it through a gymnasium wrapper (`rl687.envs.observed.Observed`); a
    batched environment computes it in its compiled code where it can (its
    ``views``), else through the same wrapper. Either way the numbers are those of
    ``transform``, one compiled function.

    >>> from rl687.envs import specs
    >>> state = specs.get("Acrobot-v1").observation("state")
    >>> state.transform, len(state.bounds)
    ('rl687.envs.batched.acrobot:state_of', 4)
    >>> specs.get("Acrobot-v1").observation("observation") is None  # gymnasium's own
    True
    """

    name: str
    """Its name, the value of a configuration's ``observation`` that asks for it."""
    bounds: tuple[tuple[float, float], ...]
    """The (low, high) of each of its dimensions: its ``Box``, and its Fourier basis's bounds."""
    transform: str
    """Where its function is, ``"module:function"``: a compiled function ``(obs, out) -> out``
    that writes it into ``out`` (float64) from one of gymnasium's observations ``obs``."""


@dataclass(frozen=True)
class Environment:
    """One environment as rl687's layers know it, beside gymnasium's own spec of ``id``."""

    id: str
    """Its gymnasium id, registered with `gymnasium.register` (or gymnasium's own)."""
    name: str = ""
    """How a sentence names it, ``the 687-GridWorld`` (its id if empty)."""
    short: str = ""
    """Its short name in headings and tables, ``GridWorld`` (its id up to the version if empty)."""
    slug: str = ""
    """Its part of page and figure labels, ``gridworld`` (if empty: its short name in lower
    case, or if that is empty too its id, ``mountaincar-v0``)."""
    bounds: tuple[tuple[float, float], ...] | None = None
    """The (low, high) of each input of its Fourier basis; None: its ``Box`` observation space."""
    reward_range: tuple[float, float] = (-math.inf, math.inf)
    """The least and the most reward of one step."""
    best_return: float | None = None
    """The most an episode can return, where a step's rewards and the time limit say more
    (a reward that ends the episode; a cost on every step, of which an episode has one
    at least); None: the most reward of a step times the time limit (0 if not positive)."""
    discount: float = 1.0
    """The discount γ its task is posed at, and its exact model solved at."""
    angles: tuple[int, ...] = ()
    """The dimensions of its observation that are angles, in radians."""
    model: bool = False
    """Whether its unwrapped environment has the exact model, ``P`` and ``R``, dynamic
    programming solves (`rl687.analysis.dp`)."""
    own_time_limit: bool = False
    """Whether its time limit is rl687's, not the task's (which has none): its pages say
    how many episodes the limit cut."""
    cells: bool = False
    """Whether its ``Discrete`` observation is a cell of a grid whose (row, column) the
    Fourier basis takes as its inputs (else only one-hot features are defined for it)."""
    observations: tuple[Observation, ...] = ()
    """The observations it offers besides gymnasium's (`OBSERVATION`), each by its name."""

    def __post_init__(self) -> None:
        if not self.name:
            object.__setattr__(self, "name", self.id)
        if not self.slug:
            slug = self.short.lower() if self.short else self.id.lower()
            object.__setattr__(self, "slug", re.sub(r"[^a-z0-9]+", "-", slug).strip("-"))
        if not self.short:
            object.__setattr__(self, "short", self.id.rsplit("/", 1)[-1].split("-")[0])

    def observation_names(self) -> tuple[str, ...]:
        """The names a configuration's ``observation`` may take: `OBSERVATION`, and its own."""
        return (OBSERVATION, *(o.name for o in self.observations))

    def observation(self, name: str) -> Observation | None:
        """Its observation ``name``; None for gymnasium's own (`OBSERVATION`).

        A `ConfigError` for a name it does not declare.
        """
        if name == OBSERVATION:
            return None
        for view in self.observations:
            if view.name == name:
                return view
        raise ConfigError(
            f"observation must be one of {self.observation_names()} for {self.id}; got {name!r}"
        )

    @property
    def time_limit(self) -> int | None:
        """Its registered time limit, ``gymnasium.spec(id).max_episode_steps``."""
        import gymnasium as gym

        import rl687.envs  # noqa: F401  (registers the GridWorld)

        return gym.spec(self.id).max_episode_steps

    def return_range(self) -> tuple[float, float]:
        """The range of an episode's undiscounted return: a step's rewards over the time limit.

        An episode has at most the time limit of steps, so the return lies between the
        least reward a step times the limit (0 if that reward is not negative) and the
        most times the limit (0 if it is not positive), or `best_return`.
        """
        cap = float(self.time_limit or math.inf)
        low, high = self.reward_range
        least = low * cap if low < 0 else 0.0
        most = high * cap if high > 0 else 0.0
        if self.best_return is not None:
            most = self.best_return
        return (float(least), float(most))


#: The declared environments, by id.
ENVIRONMENTS: dict[str, Environment] = {}

_loaded_entry_points = False


def register(spec: Environment) -> Environment:
    """Declare ``spec`` for its id; a `ConfigError` if the id is declared already."""
    if not isinstance(spec, Environment):
        raise TypeError(f"spec must be an Environment; got {spec!r}")
    if spec.id in ENVIRONMENTS:
        raise ConfigError(f"an environment with id {spec.id!r} is declared already")
    ENVIRONMENTS[spec.id] = spec
    return spec


def load_entry_points() -> None:
    """Declare every environment of the ``rl687.environments`` entry-point group (once)."""
    global _loaded_entry_points
    if _loaded_entry_points:
        return
    _loaded_entry_points = True
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        spec = ep.load()
        if isinstance(spec, Environment) and spec.id not in ENVIRONMENTS:
            register(spec)


def get(env_id: str) -> Environment:
    """The declaration of ``env_id``: its own, else one derived from gymnasium's spec of it.

    An undeclared id registered with the entry point of a declared one and no extra
    arguments (CartPole-v0, say) is that environment under another time limit, and
    takes its declaration; with extra arguments, which may change its dynamics or
    rewards, it takes the basis bounds alone; any other takes the defaults of
    `Environment`.
    """
    if env_id not in ENVIRONMENTS:
        load_entry_points()
    spec = ENVIRONMENTS.get(env_id)
    if spec is None:
        spec = _alike(env_id) or Environment(env_id)
    return spec


def _alike(env_id: str) -> Environment | None:
    import gymnasium as gym

    import rl687.envs  # noqa: F401  (registers the GridWorld)

    if env_id not in gym.registry:
        return None
    mine = gym.spec(env_id)
    for spec in ENVIRONMENTS.values():
        if spec.id in gym.registry and gym.spec(spec.id).entry_point == mine.entry_point:
            if mine.kwargs:  # its dynamics or rewards may differ: what its observations are alone
                return Environment(
                    env_id, bounds=spec.bounds, angles=spec.angles, observations=spec.observations
                )
            return dataclasses.replace(spec, id=env_id, name="", short="", slug="")
    return None


def declared() -> tuple[Environment, ...]:
    """Every declared environment, in the order of declaration."""
    load_entry_points()
    return tuple(ENVIRONMENTS.values())


# -- the environments rl687 batches natively ------------------------------------------------

register(
    Environment(
        "CartPole-v1",
        short="CartPole",
        # x, v, θ, θ̇: the study's ranges (the observation space leaves v and θ̇ unbounded)
        bounds=((-4.8, 4.8), (-4.0, 4.0), (-0.418, 0.418), (-2.5, 2.5)),
        reward_range=(1.0, 1.0),
        angles=(2,),
    )
)
register(
    Environment(
        "Acrobot-v1",
        short="Acrobot",
        # a step costs −1 until the one that reaches the goal, which pays 0
        reward_range=(-1.0, 0.0),
        observations=(
            # (θ₁, θ₂, θ̇₁, θ̇₂), the state of Sutton (1996) and Konidaris et al. (2011):
            # the angles from (cos θ, sin θ) by atan2, in gymnasium's [−π, π]; the
            # velocities within gymnasium's bounds, 4π and 9π
            Observation(
                "state",
                bounds=(
                    (-math.pi, math.pi),
                    (-math.pi, math.pi),
                    (-4 * math.pi, 4 * math.pi),
                    (-9 * math.pi, 9 * math.pi),
                ),
                transform="rl687.envs.batched.acrobot:state_of",
            ),
        ),
    )
)
register(
    Environment(
        "MountainCar-v0",
        short="MountainCar",
        # (x, v): its Box, [−1.2, 0.6] × [−0.07, 0.07]; −1 on every step, the goal's too,
        # so an episode of one step at least and 200 at most returns −1 to −200
        reward_range=(-1.0, -1.0),
        best_return=-1.0,
    )
)
register(
    Environment(
        "rl687/GridWorld687-v0",
        name="the 687-GridWorld",
        short="GridWorld",
        # (row, column) of the cell
        bounds=((0.0, 4.0), (0.0, 4.0)),
        # −10 for a step into the water, +10 for the one into the goal, which ends it
        reward_range=(-10.0, 10.0),
        best_return=10.0,
        discount=0.9,
        model=True,
        own_time_limit=True,
        cells=True,
    )
)
