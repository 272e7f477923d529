"""The algorithms rl687 runs, one registry entry each.

An algorithm is one folder, ``rl687/learning/algorithms/<name>/``, with three modules:

``config.py``
    its configuration, a frozen dataclass on `rl687.learning.config.CommonConfig`;
``reference.py``
    its single-run loop against the gymnasium environment, written from the
    book's pseudocode: the statement of the algorithm and the engine's oracle;
``lanes.py``
    the same algorithm for a batch of lanes, on the engine's lane driver;
``page.py`` (optional)
    ``PAGE``, a `PageSpec`: what its report page (`rl687.report.pages.algorithm`)
    shows of it, its sweeps, its greedy weights and its check on the GridWorld;
``bound.py`` (optional)
    ``learning_run`` and ``learning_args``: the arithmetic on its weights of one
    step, alone, which the benchmark's bound adds to the floor (`rl687.bench.bound`).

Its configuration declares the rest that the layers above ask of it: its
parameters' symbols (each field's ``metadata["symbol"]``, `symbols`), the weights a
run keeps (``weight_shapes``) and the state a lane keeps while it runs
(``lane_state``), from which the cache checks entries and the budget counts memory.

and one line below (or `register` from outside the package). Nothing is imported
until it is asked for, so listing the algorithms (the command line's help, say)
loads neither numba nor gymnasium. `make_config` builds the configuration of an
algorithm named here, and `run_lanes` runs a batch of its lanes on the engine.

Every name of an algorithm the report and the command line write (its title, its
label in legends and tables, ...) is a field of its entry, written once here.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

from rl687.errors import ConfigError

if TYPE_CHECKING:
    from rl687.learning.engine import LaneBatch


class Sweep(NamedTuple):
    """A section of an algorithm's page that varies its base setting, one value at a time.

    ``noun`` and ``name`` may name parameters by their field in braces (``step size
    {alpha}``): the page writes each with its symbol (`symbols`).
    """

    parameter: str  #: the page's parameter that lists the values, e.g. ``alphas``
    fields: tuple[str, ...]  #: the configuration fields a value sets; two: a value is a pair
    noun: str  #: what tells its curves apart, e.g. ``step size {alpha}`` ("by step size α")
    name: str  #: the sweep itself, e.g. ``step-size sweep`` ("no step-size sweep")


class GridCheck(NamedTuple):
    """What an algorithm's page checks of its learned weights against the GridWorld's model.

    ``check(result, model, config)`` returns ``(cells, v_hat, greedy, good)``: the
    table row of a run (a dict of strings, ``first`` its first key), the learned
    state values, the greedy action of each state and whether it is optimal; ``model``
    has the exact model (``env``, ``gamma``, ``solution``, ``optimal``, the feature
    table ``phi``, ``live``). The strings draw and describe the right panel.
    """

    check: Callable
    first: str  #: the first column of the table, "diverged" in a run that diverged
    label: str  #: the right panel's colour bar
    title: str  #: the right panel's title, ``{r}`` the run
    caption: str  #: what the right panel shows, in the caption
    alt: str  #: what the right panel shows, in the alt text


@dataclass(frozen=True)
class PageSpec:
    """What differs between the report pages of two algorithms (`rl687.report.pages.algorithm`)."""

    parameters: tuple[str, ...]
    """The names of the page's ``parameters`` cell, in its order."""
    sweeps: Mapping[str, Sweep]
    """The sections after the base setting, by name (``alpha``, ``n``, ...), in page order."""
    greedy_weights: str
    """The weights whose product with φ(s) orders the actions of the greedy policy."""
    greedy_text: str
    """How the page introduces the test episodes of the final greedy policies."""
    gridworld: GridCheck | None = None
    """Its check of the learned weights on the GridWorld, if any."""
    sensitivity: tuple[str, str] | None = None
    """Two sweeps for Sutton & Barto's parameter study: the x axis's (log scale), and one
    line per value of the other's; None: the page has no parameter study."""
    policy: Callable | None = None
    """``(weights, phi, config) -> pi``: the policy a run's learned weights define, which a
    model's exact values judge: ``pi`` an action per state, or its probabilities, for the
    feature table ``phi`` (states × features) and the run's final ``weights``; None: none."""

    @property
    def sections(self) -> tuple[str, ...]:
        """Every section of the page: ``base``, the sweeps, ``sensitivity`` if it has one."""
        return ("base", *self.sweeps, *(("sensitivity",) if self.sensitivity else ()))


@dataclass(frozen=True)
class Algorithm:
    """One algorithm: its name, how it is written, and where its parts live."""

    name: str
    """The name used in results, on the command line and in notebooks."""
    title: str
    """How the report's headings and captions and the command line's help call it."""
    package: str
    """The package of its folder, holding ``config``, ``reference`` and ``lanes``."""
    config_name: str
    """Its configuration class, in ``<package>.config``."""
    reference_name: str
    """Its reference loop, ``(config, run) -> Episodes``, in ``<package>.reference``."""
    lanes_name: str
    """Its batched run, ``list[(config, run)] -> LaneBatch``, in ``<package>.lanes``."""
    label: str = ""
    """How legends and tables name it (its title if empty)."""
    abbreviation: str = ""
    """How a table's narrow columns name it (its label if empty)."""
    subject: str = ""
    """How a sentence names it as its subject, ``the actor-critic ends higher`` (its label
    if empty)."""
    slug: str = ""
    """Its part of the labels of its pages and figures, ``sarsa-cartpole`` (its name if empty)."""
    page: str | None = None
    """The module of its folder that holds ``PAGE``, its `PageSpec`; None: no such page."""
    against: str | None = None
    """The algorithm its report page sets it against, each at the study's setting of that
    algorithm (Sarsa(λ)'s: n-step SARSA, `rl687.report.pages.sarsa_lambda`); None: no such page."""
    bound: str | None = None
    """The module of its folder that holds its ``learning_run`` and ``learning_args`` for
    the benchmark's bound; None: the bound counts no learning for it."""

    def __post_init__(self) -> None:
        for name, default in (
            ("label", self.title),
            ("abbreviation", self.label or self.title),
            ("subject", self.label or self.title),
            ("slug", self.name),
        ):
            if not getattr(self, name):
                object.__setattr__(self, name, default)

    def _load(self, module: str, name: str):
        return getattr(importlib.import_module(f"{self.package}.{module}"), name)

    @property
    def config(self) -> type:
        """The configuration class."""
        return self._load("config", self.config_name)

    @property
    def reference(self):
        """The reference loop."""
        return self._load("reference", self.reference_name)

    @property
    def lanes(self):
        """The batched run of a list of (config, run) lanes."""
        return self._load("lanes", self.lanes_name)

    @property
    def learning_bound(self) -> tuple[Callable, Callable] | None:
        """Its ``(learning_run, learning_args)`` for the benchmark's bound, if it has them."""
        if self.bound is None:
            return None
        return self._load(self.bound, "learning_run"), self._load(self.bound, "learning_args")

    @property
    def page_spec(self) -> PageSpec:
        """Its report page's `PageSpec`; a `ConfigError` if it has no such page."""
        if self.page is None:
            raise ConfigError(
                f"{self.name} has no algorithm page; algorithms with one: "
                f"{', '.join(a.name for a in ALGORITHMS.values() if a.page)}"
            )
        return self._load(self.page, "PAGE")


ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in (
        Algorithm("sarsa", "n-step SARSA", "rl687.learning.algorithms.sarsa",
                  "SarsaConfig", "sarsa_reference", "run_sarsa_batch",
                  abbreviation="SARSA", page="page", bound="bound"),
        Algorithm("actor-critic", "one-step actor-critic", "rl687.learning.algorithms.actor_critic",
                  "ActorCriticConfig", "actor_critic_reference", "run_actor_critic_batch",
                  label="actor-critic", abbreviation="AC", subject="the actor-critic", slug="ac",
                  page="page", bound="bound"),
        Algorithm("sarsa-lambda", "Sarsa(λ)", "rl687.learning.algorithms.sarsa_lambda",
                  "SarsaLambdaConfig", "sarsa_lambda_reference", "run_sarsa_lambda_batch",
                  against="sarsa"),
    )
}  # fmt: skip


def register(algorithm: Algorithm) -> None:
    """Add an algorithm from outside the package (its folder anywhere on the path).

    Raises
    ------
    ConfigError
        If an algorithm of that name is registered already.
    """
    if algorithm.name in ALGORITHMS:
        raise ConfigError(f"an algorithm called {algorithm.name!r} is registered already")
    ALGORITHMS[algorithm.name] = algorithm


#: The entry-point group from which installed distributions add their algorithms.
ENTRY_POINT_GROUP = "rl687.algorithms"

_loaded_entry_points = False


def load_entry_points() -> None:
    """Register every `Algorithm` of the ``rl687.algorithms`` entry-point group (once).

    A distribution names each in its metadata, ``my-algo = "my_package:ALGORITHM"``
    (``[project.entry-points."rl687.algorithms"]`` in its ``pyproject.toml``).
    """
    global _loaded_entry_points
    if _loaded_entry_points:
        return
    _loaded_entry_points = True
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        algorithm = ep.load()
        if isinstance(algorithm, Algorithm) and algorithm.name not in ALGORITHMS:
            register(algorithm)


def algorithms() -> dict[str, Algorithm]:
    """Every registered algorithm by name, those of the entry-point group included."""
    load_entry_points()
    return ALGORITHMS


def symbols() -> dict[str, str]:
    """How each parameter is written, from its field's ``metadata["symbol"]``: ``alpha`` is α.

    Over the fields every configuration shares and those of every registered algorithm.
    """
    load_entry_points()
    return _symbols(tuple(ALGORITHMS.values()))


@functools.cache
def _symbols(algorithms: tuple[Algorithm, ...]) -> dict[str, str]:
    from rl687.learning.config import CommonConfig

    out: dict[str, str] = {}
    for cls in (CommonConfig, *(a.config for a in algorithms)):
        for f in dataclasses.fields(cls):
            if "symbol" in f.metadata:
                out.setdefault(f.name, f.metadata["symbol"])
    return out


def get(name: str) -> Algorithm:
    """The algorithm called ``name``; a `ConfigError` naming the known ones otherwise."""
    if name not in ALGORITHMS:
        load_entry_points()
    if name not in ALGORITHMS:
        raise ConfigError(f"algo must be one of {tuple(ALGORITHMS)}; got {name!r}")
    return ALGORITHMS[name]


def run_lanes(lanes: list[tuple]) -> LaneBatch:
    """Run a batch of (config, run) lanes that share `~rl687.learning.engine.batch_key`.

    The batch goes to the lanes of its algorithm (`Algorithm.lanes`), which run
    on the engine's one lane driver; the returned `~rl687.learning.engine.LaneBatch`
    holds each lane's `~rl687.learning.episodes.Episodes`, in the order given.
    """
    return get(lanes[0][0].algo).lanes(lanes)


def make_config(algo: str, **params: Any):
    """Build and validate the configuration of ``algo`` from keyword parameters.

    Parameters
    ----------
    algo : str
        A name in `ALGORITHMS`: ``"sarsa"``, ``"actor-critic"``, ``"sarsa-lambda"``.
    **params
        Any init field of the algorithm's configuration; the others keep their
        defaults.

    Raises
    ------
    ConfigError
        For an unknown algorithm, an unknown parameter, or a value not allowed.

    Examples
    --------
    >>> from rl687.learning.algorithms import make_config
    >>> config = make_config("sarsa", env_id="CartPole-v1", alpha=0.01, n=4)
    >>> type(config).__name__, config.alpha, config.n, config.episodes
    ('SarsaConfig', 0.01, 4, 500)
    >>> make_config("sarsa", alpha=-1)
    Traceback (most recent call last):
        ...
    rl687.errors.ConfigError: alpha must be a finite number > 0; got -1
    """
    cls = get(algo).config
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
