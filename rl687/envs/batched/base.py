"""The base classes of batched environments, and the three functions compiled loops step them by.

A batched environment holds L independent copies of one environment, its
*lanes*, as gymnasium's ``VectorEnv`` holds ``num_envs`` copies: `BatchedEnv`
is that interface, cut down to what the engine asks of it. Each lane keeps its
own generator, so what happens in a lane does not depend on which other lanes
share the batch; and a lane whose step does not count (``mask``) is left as it is.

A *native* environment (`NativeBatch`) also runs inside the compiled loops of
the engine. It gives them its arrays as a ``typing.NamedTuple`` of its own
(``Arrays``, returned by `NativeBatch.kernel_args`) and three compiled functions
of it (``kernels``, a `Kernels`). The compiled loops call

``step_native(env, actions, mask) -> bool``
    step the lanes (the environment's own ``kernels.step``);
``reset_native(env, i) -> bool``
    start lane i's next episode (``kernels.reset``);
``observe_native(env)``
    every lane's observation, as the features read it (``kernels.observations``):
    (L, d) floats, or (L,) integer states of a ``Discrete`` environment;

and read the fields ``env.reward``, ``env.terminated``, ``env.truncated``, which
every ``Arrays`` has. Which environment's function runs is decided when numba
compiles the loop, from the type of ``env``: each of the three is a numba
``overload`` that looks the environment up by its ``Arrays`` class, so a
compiled loop has one specialisation per environment, with no test of a kind at
run time and no field an environment does not use. From Python, the same three
functions look the environment up at call time.

numba's on-disk cache records a compiled loop's argument types, an ``Arrays``
class among them, by module and name: an ``Arrays`` must be defined at the top
level of a module that any process running the loop can import.
"""

from __future__ import annotations

import abc
from typing import ClassVar, NamedTuple

import gymnasium as gym
import numpy as np
from numba.core.errors import TypingError
from numba.extending import overload

from rl687.numerics.jit import INNER, JIT


class BatchedEnv(abc.ABC):
    """L lanes of one environment, stepped together (gymnasium's ``VectorEnv``, cut down).

    Attributes
    ----------
    n_lanes : int
        L, the number of lanes (``VectorEnv.num_envs``).
    single_observation_space, single_action_space : gymnasium.Space
        The spaces of one lane; the actions are ``Discrete``.
    n_actions : int
        The number of actions of one lane.
    reward : ndarray(float, ndim=1)
        R_{t+1} of every lane's last step, shape (L,).
    terminated, truncated : ndarray(bool, ndim=1)
        Whether that step ended the episode in a terminal state, or by the time limit.
    env_id : str or None
        The gymnasium id it batches, as `rl687.envs.batched.make_batched` was given
        it (None for a batch made from its class directly).
    closed : bool
        Whether `close` has been called.

    As gymnasium's environments, a batch is closed with `close` when done with,
    or by a ``with`` block.
    """

    n_lanes: int
    single_observation_space: gym.Space
    single_action_space: gym.Space
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    env_id: str | None = None
    closed: bool = False

    def close(self) -> None:
        """Release what the batch holds (gymnasium's ``close``); closing twice does nothing."""
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def __repr__(self) -> str:
        """Its class, the id it batches and its number of lanes (L): ``BatchedCartPole(...)``."""
        named = "" if self.env_id is None else f"{self.env_id!r}, "
        closed = ", closed" if self.closed else ""
        return f"{type(self).__name__}({named}n_lanes={self.n_lanes}{closed})"

    @property
    def n_actions(self) -> int:
        """The number of actions of one lane."""
        return int(self.single_action_space.n)

    @property
    @abc.abstractmethod
    def observations(self) -> np.ndarray:
        """The current observation of every lane, with a leading lane axis."""

    @abc.abstractmethod
    def reset_lanes(self, lanes) -> np.ndarray:
        """Start a new episode in each of ``lanes`` (an index array); return `observations`."""

    @abc.abstractmethod
    def step(self, actions: np.ndarray, mask: np.ndarray | None = None) -> tuple:
        """Step the lanes in ``mask`` (all by default) with ``actions``, one per lane.

        Returns ``(observations, reward, terminated, truncated)``, each with a
        leading lane axis; ``truncated`` is the time limit of the registered env.
        """

    @abc.abstractmethod
    def refill(self) -> None:
        """Draw new blocks of the random numbers drawn ahead, for the lanes that used theirs up."""


class Kernels(NamedTuple):
    """The compiled functions of a native environment, each of its ``Arrays`` ``env``.

    ``step(env, actions, mask) -> bool``
        step the lanes (those in ``mask``, or all of them if the environment has
        no use for it) and write each one's reward, terminated and truncated;
        True when some lane's random numbers drawn ahead are used up.
    ``reset(env, i) -> bool``
        start lane i's next episode; True when its start states drawn ahead are used up.
    ``observations(env)``
        the array of every lane's observation that the features read: (L, d)
        floats, or (L,) integer states.
    """

    step: object
    reset: object
    observations: object


#: The kernels of every native environment, by its ``Arrays`` class.
_KERNELS: dict[type, Kernels] = {}


class NativeBatch(BatchedEnv):
    """A batched environment that also steps inside the engine's compiled loops.

    A subclass sets

    ``env_class``
        the gymnasium environment it batches (its spaces, its entry point);
    ``Arrays``
        a ``typing.NamedTuple`` of the arrays and numbers its kernels take, with
        the fields ``reward``, ``terminated`` and ``truncated`` (L,) at least;
    ``kernels``
        its `Kernels`;
    ``_LANE_ARRAYS``
        the names of its lane arrays beyond those of every native batch, for `compact`;
    ``views``
        the batches of it that observe another of its declared observations
        (`rl687.envs.specs.Observation`), by the observation's name, if any: each a
        subclass that computes it in its compiled code;

    and defines `kernel_args`, `observations` and `reset_lanes`. Lanes are set
    up by `__init__`: one generator each and a time limit.
    """

    env_class: ClassVar[type[gym.Env]]
    Arrays: ClassVar[type]
    kernels: ClassVar[Kernels]
    _LANE_ARRAYS: ClassVar[tuple[str, ...]] = ()
    views: ClassVar[dict[str, type[NativeBatch]]] = {}

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if "Arrays" not in cls.__dict__ and "kernels" not in cls.__dict__:
            return
        if "Arrays" not in cls.__dict__:
            raise TypeError(f"{cls.__name__} defines kernels but no Arrays of its own")
        if not isinstance(cls.kernels, Kernels):
            raise TypeError(f"{cls.__name__}.kernels must be a Kernels; got {cls.kernels!r}")
        missing = {"reward", "terminated", "truncated"} - set(cls.Arrays._fields)
        if missing:
            raise TypeError(f"{cls.__name__}.Arrays lacks the fields {sorted(missing)}")
        _KERNELS[cls.Arrays] = cls.kernels

    @classmethod
    def entry_point(cls) -> str:
        """The gymnasium entry point of `env_class`, ``"module:Class"``."""
        return f"{cls.env_class.__module__}:{cls.env_class.__qualname__}"

    def __init__(self, rngs: list[np.random.Generator], max_episode_steps: int = 500) -> None:
        self.single_env = self.env_class()
        self.single_observation_space = self.single_env.observation_space
        self.single_action_space = self.single_env.action_space
        self.rngs = rngs
        self.n_lanes = len(rngs)
        self.max_episode_steps = max_episode_steps
        self.elapsed = np.zeros(self.n_lanes, dtype=np.int64)
        self.reward = np.zeros(self.n_lanes)
        self.terminated = np.zeros(self.n_lanes, dtype=bool)
        self.truncated = np.zeros(self.n_lanes, dtype=bool)

    @abc.abstractmethod
    def kernel_args(self):
        """The batch's arrays for the compiled loops, as its ``Arrays``."""

    def close(self) -> None:
        """Close the one environment it keeps for its spaces; its arrays stay as they are."""
        if not self.closed:
            self.single_env.close()
        super().close()

    def step(self, actions: np.ndarray, mask: np.ndarray | None = None) -> tuple:
        """Step the lanes with the environment's compiled step (see `BatchedEnv.step`)."""
        mask = np.ones(self.n_lanes, dtype=bool) if mask is None else mask
        if self.kernels.step(self.kernel_args(), actions, mask):
            self.refill()
        return self.observations, self.reward, self.terminated, self.truncated

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        self.rngs = [self.rngs[i] for i in keep]
        self.n_lanes = len(keep)
        for name in ("elapsed", "reward", "terminated", "truncated", *self._LANE_ARRAYS):
            setattr(self, name, getattr(self, name)[keep])


def _kernels_of(env, function: str, error: type[Exception] = TypeError) -> Kernels:
    """The kernels of the environment whose ``Arrays`` type (numba's, or Python's) is ``env``."""
    kernels = _KERNELS.get(getattr(env, "instance_class", env))
    if kernels is None:
        raise error(
            f"{function} takes the kernel_args() of a NativeBatch environment (its Arrays "
            f"NamedTuple); got {env}"
        )
    return kernels


def step_native(env, actions, mask) -> bool:
    """Step a native environment, given as its ``Arrays`` ``env``, with its own compiled step.

    Lanes step as the environment's ``kernels.step`` says (those in ``mask``, or
    all of them). Returns True when some lane's random numbers drawn ahead are used up.
    """
    return _kernels_of(type(env), "step_native").step(env, actions, mask)


def reset_native(env, i) -> bool:
    """Start lane i's next episode in a native environment ``env`` (its ``Arrays``).

    Returns True when the lane's start states drawn ahead are used up.
    """
    return _kernels_of(type(env), "reset_native").reset(env, i)


def observe_native(env):
    """Every lane's observation in a native environment ``env``, as the features read it."""
    return _kernels_of(type(env), "observe_native").observations(env)


# In compiled code each of the three is the environment's own function, chosen by
# the type of ``env``. The overloads are compiled as functions of their own, not
# inlined: with ``inline="always"``, the writes of an inlined reset to arrays
# the loop had `rl687.numerics.jit.borrowed` were lost (numba 0.68).


@overload(step_native, jit_options={**JIT, **INNER})
def _step_native(env, actions, mask):
    step = _kernels_of(env, "step_native", TypingError).step

    def impl(env, actions, mask):
        return step(env, actions, mask)

    return impl


@overload(reset_native, jit_options={**JIT, **INNER})
def _reset_native(env, i):
    reset = _kernels_of(env, "reset_native", TypingError).reset

    def impl(env, i):
        return reset(env, i)

    return impl


@overload(observe_native, jit_options={**JIT, **INNER})
def _observe_native(env):
    observations = _kernels_of(env, "observe_native", TypingError).observations

    def impl(env):
        return observations(env)

    return impl
