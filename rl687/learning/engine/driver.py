"""The lane driver: the loop every algorithm's batch of lanes runs in.

An algorithm brings its own arithmetic; the driver does the rest. It starts
every lane's first episode, then runs iterations, each the batched
environment's step, the features of each stepped lane's next state and the
algorithm's step, until one needs Python: a lane has finished its episodes or
diverged, or the environment's block of random numbers is used up (the status
bits of `rl687.learning.engine.lanes`). Then it draws the numbers, keeps the weights of
lanes that are done or diverged, drops dead lanes (`LaneBatch.compact`), and
goes on until no lane is active. The agent's random numbers need no Python:
each lane draws its own in compiled code (`rl687.learning.engine.lanes.uniform`). For
the natively batched environments the iterations, and the starts of new
episodes, run in one compiled loop (`run_native`); any other environment is
stepped from Python, one iteration at a time (`iterate`).

An algorithm plugs in as a `LaneAlgorithm`:

``agent``
    a `typing.NamedTuple` class of its per-lane arrays (weights, stores,
    schedules), each indexed by lane on its first axis, except the fields named
    in the class attribute ``RINGS`` (indexed by lane on the second axis) and
    ``SHARED`` (not per lane: room for intermediate values). ``WEIGHTS`` names
    the learned parameters, kept in each lane's results when it stops.
``build(batch)``
    the agent of a new `LaneBatch`, from its configs.
``step(g, lanes, agent, reward, terminated, truncated)``
    iteration g in every lane after its environment stepped (`Lanes` holds the
    driver's arrays, A_t among them); returns status bits. Its random numbers
    are lane i's ``uniform(lanes, i)`` (`rl687.learning.engine.lanes.uniform`).
``start_lane(i, g, lanes, agent)``
    the start of lane i's next episode, φ(S_0) being in ``next_features(agent,
    g)[i]``: its first action in ``lanes.action[i]``, ``lanes.acting[i]`` set.
``next_features(agent, g)``
    the (L, F) array where iteration g puts φ(S_{t+1}).
``episode_length(agent, i)``
    T of lane i's episode just finished.

The four functions are written in the subset of Python numba compiles, as
plain functions or `rl687.numerics.jit.compiled` ones; what they call must be
compiled. The driver compiles them into its loops for lanes of this
``agent``: each loop calls the function of its name below, an overload that
numba chooses by the agent's type, so each loop is compiled once per algorithm
and kept in numba's cache. (The cache's index records the agent's type, so
its class must live at the top level of an importable module.)
``next_features`` and ``episode_length`` also run in Python, on the batch's
numpy arrays.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba.core.dispatcher import Dispatcher
from numba.extending import overload

from rl687.envs.batched import step_native
from rl687.learning.engine.lanes import (
    BAD,
    ENV_REFILL,
    FINISHED,
    FOREVER,
    LaneBatch,
    observe,
    record_episode,
    reset_lane,
)
from rl687.numerics.jit import INNER, JIT, borrowed, compiled

# --- what an algorithm supplies, one overload per agent type --------------------


def step(g, lanes, agent, reward, terminated, truncated):
    """The algorithm's iteration g in every lane after its environment stepped; status bits."""
    raise NotImplementedError("compiled code only: the overload of the lanes' agent")


def start_lane(i, g, lanes, agent):
    """Start lane i's next episode (φ(S_0) in place)."""
    raise NotImplementedError("compiled code only: the overload of the lanes' agent")


def next_features(agent, g):
    """The (L, F) array where iteration g puts φ(S_{t+1}) of every lane."""
    raise NotImplementedError("compiled code only: the overload of the lanes' agent")


def episode_length(agent, i):
    """T of lane i's episode, just finished."""
    raise NotImplementedError("compiled code only: the overload of the lanes' agent")


_OPTIONS = {**{k: v for k, v in JIT.items() if k != "cache"}, **INNER}


def _compiled(fn, inline: bool):
    """``fn`` compiled with rl687's options (inlined where it is called if ``inline``)."""
    return fn if isinstance(fn, Dispatcher) else compiled(inline=inline, inner=True)(fn)


def _implement(algorithm: LaneAlgorithm) -> None:
    """Make the algorithm's functions what the driver's four do for lanes of its agent.

    Each is an overload, chosen when its ``agent`` argument is of the algorithm's
    agent class: a small function that takes its arguments as `borrowed` (as
    every caller holds them for the call) and calls the algorithm's, compiled
    into it (the step only if ``inline_step``). Borrowed where it is compiled,
    the algorithm's function takes views of the arrays at no cost.
    """
    cls = algorithm.agent
    step_fn = _compiled(algorithm.step, algorithm.inline_step)
    start_fn = _compiled(algorithm.start_lane, True)
    features_fn = _compiled(algorithm.next_features, True)
    length_fn = _compiled(algorithm.episode_length, True)

    def ours(agent) -> bool:
        return getattr(agent, "instance_class", None) is cls

    # An inlined step is forced into the driver's loops too: LLVM's own measure of the
    # cost of inlining grows with the agent's fields, and SARSA's agent of 18 arrays was
    # kept as a call, which made a GridWorld step 70% slower than with 17.
    step_options = {**_OPTIONS, "forceinline": True} if algorithm.inline_step else _OPTIONS

    @overload(step, jit_options=step_options)
    def _step(g, lanes, agent, reward, terminated, truncated):
        if not ours(agent):
            return None

        def impl(g, lanes, agent, reward, terminated, truncated):
            lanes, agent, reward, terminated, truncated = borrowed(
                (lanes, agent, reward, terminated, truncated)
            )
            return step_fn(g, lanes, agent, reward, terminated, truncated)

        return impl

    @overload(start_lane, jit_options=_OPTIONS)
    def _start_lane(i, g, lanes, agent):
        if not ours(agent):
            return None

        def impl(i, g, lanes, agent):
            lanes, agent = borrowed((lanes, agent))
            start_fn(i, g, lanes, agent)

        return impl

    @overload(next_features, jit_options=_OPTIONS)
    def _next_features(agent, g):
        if ours(agent):
            return lambda agent, g: features_fn(agent, g)

    @overload(episode_length, jit_options=_OPTIONS)
    def _episode_length(agent, i):
        if ours(agent):
            return lambda agent, i: length_fn(agent, i)


@dataclass(frozen=True)
class LaneAlgorithm:
    """An algorithm as the driver runs it: its agent's arrays and its compiled functions.

    See the module's docstring for what each is. With ``inline_step`` the step
    is compiled into the small function through which the driver's loop calls
    it, where its arguments are borrowed, so that its views of them cost nothing,
    and that function into the driver's loops (LLVM's ``forceinline``); otherwise
    it is called from there. The start of a lane is always compiled in.
    """

    agent: type
    build: Callable[[LaneBatch], tuple]
    step: Callable
    start_lane: Callable
    next_features: Callable
    episode_length: Callable
    inline_step: bool = False

    def __post_init__(self) -> None:
        if not (isinstance(self.agent, type) and issubclass(self.agent, tuple)):
            raise TypeError("agent must be a typing.NamedTuple class")
        fields = set(self.agent._fields)
        for attr in ("RINGS", "SHARED", "WEIGHTS"):
            unknown = set(getattr(self.agent, attr, ())) - fields
            if unknown:
                raise TypeError(f"{self.agent.__name__}.{attr} names no field: {sorted(unknown)}")
        if not getattr(self.agent, "WEIGHTS", ()):
            raise TypeError(f"{self.agent.__name__}.WEIGHTS must name its learned parameters")
        _implement(self)

    def features_at(self, agent, g: int) -> np.ndarray:
        """``next_features(agent, g)`` in Python: the array itself, to write φ(S_0) into."""
        return getattr(self.next_features, "py_func", self.next_features)(agent, g)

    def lengths(self, agent, lanes: np.ndarray) -> np.ndarray:
        """``episode_length`` of each of ``lanes`` (positions), in Python."""
        return getattr(self.episode_length, "py_func", self.episode_length)(agent, lanes)

    def run(self, lanes: list[tuple]) -> LaneBatch:
        """Run every (config, run) lane of ``lanes`` to its last episode; return the batch."""
        return drive(self, lanes)


def weights(agent: NamedTuple) -> dict[str, np.ndarray]:
    """The learned parameters of ``agent``, by name (its class's ``WEIGHTS``)."""
    return {k: getattr(agent, k) for k in type(agent).WEIGHTS}


def compact_agent(agent: NamedTuple, keep: np.ndarray) -> NamedTuple:
    """``agent`` with only the lanes ``keep``: rows of its lane arrays, columns of its rings."""
    cls = type(agent)
    rings, shared = getattr(cls, "RINGS", ()), getattr(cls, "SHARED", ())
    return cls(
        *(
            v if k in shared else np.ascontiguousarray(v[:, keep]) if k in rings else v[keep]
            for k, v in zip(cls._fields, agent, strict=True)
        )
    )


# --- the compiled loops ---------------------------------------------------------------


@compiled(inline=True)
def next_episodes(g, env, feat, lanes, agent):
    """In compiled code, what Python does when episodes finish: record each, start the next.

    A lane with no episodes left is marked ``done`` (and inactive) for Python to
    collect its weights; φ(S_0) of the others goes to ``next_features(agent,
    g)``. Returns the status bits that still need Python. Compiled into
    `run_native`, its one caller, where the arrays are `borrowed`.
    """
    phi = next_features(agent, g)
    status = 0
    for i in range(lanes.finished.shape[0]):
        if not lanes.finished[i]:
            continue
        lanes.finished[i] = False
        lanes.acting[i] = False
        if not record_episode(i, lanes, episode_length(agent, i)):
            status |= FINISHED
            continue
        if reset_lane(env, feat, i, phi):
            status |= ENV_REFILL
        start_lane(i, g, lanes, agent)
    return status


@compiled
def run_native(iterations, g, env, feat, lanes, agent):
    """Iterations g, g + 1, … of a natively batched environment, until one needs Python.

    Each is the environment's step (`rl687.envs.batched.step_native`), the
    features of every lane that stepped into ``next_features(agent, g)`` (a lane
    spending the iteration on its episode's last updates needs none), the algorithm's
    `step`, and for the lanes whose episode finished, `next_episodes`. Returns
    the status bits of the last iteration run and its g. Its arrays are
    `borrowed` for the call.
    """
    env, feat, lanes, agent = borrowed((env, feat, lanes, agent))
    for _ in range(iterations):
        env_refill = step_native(env, lanes.action, lanes.acting)
        observe(env, feat, next_features(agent, g), lanes.acting)
        status = step(g, lanes, agent, env.reward, env.terminated, env.truncated)
        if status & FINISHED:
            status = (status & ~FINISHED) | next_episodes(g, env, feat, lanes, agent)
        if env_refill:
            status |= ENV_REFILL
        if status:
            return status, g
        g += 1
    return 0, g - 1


@compiled
def iterate(g, lanes, agent, reward, terminated, truncated):
    """Iteration g of the algorithm after an environment stepped from Python; status bits."""
    lanes, agent, reward, terminated, truncated = borrowed(
        (lanes, agent, reward, terminated, truncated)
    )
    return step(g, lanes, agent, reward, terminated, truncated)


@compiled
def start_lanes(which, g, lanes, agent):
    """`start_lane` for each lane of ``which``, whose φ(S_0) is in place."""
    for i in which:
        start_lane(i, g, lanes, agent)


# --- the loop in Python ---------------------------------------------------------------


def start_episodes(algorithm: LaneAlgorithm, b: LaneBatch, agent, which: np.ndarray, g: int):
    """Begin the next episode of lanes ``which`` after iteration g: S_0, then A_0."""
    obs = b.env.reset_lanes(which)
    algorithm.features_at(agent, g)[which] = b.features(obs[which])
    start_lanes(which, g, b.lanes(), agent)


def drive(algorithm: LaneAlgorithm, pairs: list[tuple]) -> LaneBatch:
    """Run every (config, run) lane of ``pairs`` on ``algorithm`` to its last episode."""
    b = LaneBatch(pairs)
    agent = algorithm.build(b)
    start_episodes(algorithm, b, agent, b.idx, 0)
    lanes, g = b.lanes(), 1
    running = True
    while running:
        if b.native:
            status, g = run_native(FOREVER, g, b.env_args, b.feat, lanes, agent)
        else:
            obs, reward, terminated, truncated = b.env.step(lanes.action, lanes.acting)
            b.features.batch(obs, algorithm.features_at(agent, g))
            status = iterate(g, lanes, agent, reward, terminated, truncated)
        b.service(status, weights(agent))
        if status & FINISHED:
            if b.native:  # episodes were recorded, and the next ones started, in compiled code
                pos = np.flatnonzero(b.done)
                b.done[pos] = False
            else:
                pos = np.flatnonzero(b.finished)
                b.finished[pos] = False
                b.acting[pos] = False
                going = b.record(pos, algorithm.lengths(agent, pos))
                if len(going):
                    start_episodes(algorithm, b, agent, going, g)
            b.keep_weights(pos[~b.active[pos]], weights(agent))
            keep = b.compact()
            if keep is not None:
                agent = compact_agent(agent, keep)
            lanes = b.lanes()
        if status & (BAD | FINISHED):
            running = bool(np.count_nonzero(b.active))
        g += 1
    b.steps += int(b.step_counter[0])
    b.close()
    return b
