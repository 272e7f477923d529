"""Lanes: independent runs (one hyperparameter setting × one seed) stepped together.

A batch holds lanes that share the algorithm, the environment and the shape of
their features; everything else (step sizes, γ, ε schedule, σ, number of
episodes, seed) may differ from lane to lane. Each lane has its own agent and
environment generators (`rl687.numerics.rng.lane_seeds`), so its result is the
same whatever else shares its batch, and the same as the reference loop's.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

from rl687.envs import specs
from rl687.envs.batched import NativeBatch, make_batched, observe_native, reset_native
from rl687.learning.episodes import Episodes
from rl687.learning.features import features_into, make_features, step_sizes
from rl687.numerics.jit import compiled
from rl687.numerics.rng import lane_seeds, next_uniform, pcg64_states

#: What a compiled iteration reports back, as bits of its return value: an
#: episode finished (from `rl687.learning.engine.driver.run_native`: a lane's last one),
#: a lane diverged, a lane's block of the environment's random numbers ran out.
FINISHED, BAD, ENV_REFILL = 1, 2, 4

#: Iterations a compiled run may go on for: until something needs Python.
FOREVER = 1 << 62


def batch_key(config) -> tuple:
    """Lanes whose configurations share this key can step in one batch."""
    return (
        config.algo, config.env_id, config.features, config.order, config.bounds,
        config.observation,
    )  # fmt: skip


class Lanes(NamedTuple):
    """What the driver keeps for every lane, whatever the algorithm: the compiled code's view.

    Every array is indexed by lane position on its first axis, except ``returns``
    and ``lengths`` (indexed by ``ids``, the lane's row of results, which no
    compaction moves) and ``steps`` (one counter for the batch). An algorithm's
    compiled step reads and writes these by name.
    """

    action: np.ndarray  # (L,) int64: A_t, the action each lane takes at its next step
    acting: np.ndarray  # (L,) bool: the lanes whose environment steps next
    active: np.ndarray  # (L,) bool: the lanes not yet finished with all episodes, nor diverged
    G0: np.ndarray  # (L,) the undiscounted return of the current episode so far
    finished: np.ndarray  # (L,) bool: the episode's last update is done; to record
    bad: np.ndarray  # (L,) bool: diverged in this iteration (`stop_diverged`)
    done: np.ndarray  # (L,) bool: for Python, its last episode recorded in compiled code
    rng: np.ndarray  # (L, 4) uint64: the state of each lane's agent generator (`uniform`)
    episode: np.ndarray  # (L,) the current episode of each lane, from 0
    episodes: np.ndarray  # (L,) how many each lane runs
    ids: np.ndarray  # (L,) lane position -> row of ``returns``, ``lengths``
    returns: np.ndarray  # (lanes at the start, longest) G_0 of each recorded episode
    lengths: np.ndarray  # (lanes at the start, longest) T of each
    steps: np.ndarray  # (1,) int64: environment steps taken


@compiled(inline=True)
def uniform(lanes, i):
    """The next U[0, 1) of lane i's agent generator, as its reference loop's ``rng.random()``.

    Drawn in compiled code from the generator's state (`rl687.numerics.rng.next_uniform`).
    """
    return next_uniform(lanes.rng, i)


@compiled(inline=True)
def stop_diverged(lanes, i):
    """Stop lane i, whose update diverged, for Python to mark (`LaneBatch.diverge`); BAD."""
    lanes.bad[i] = True
    lanes.acting[i] = False
    return BAD


@compiled(inline=True)
def record_episode(i, lanes, length):
    """`LaneBatch.record` of lane i in compiled code; True if it has episodes left.

    The episode's return G0 and ``length`` go to the lane's row of results. A
    lane with none left is made inactive and marked ``done``, for Python to collect.
    """
    row, e = lanes.ids[i], lanes.episode[i]
    lanes.returns[row, e], lanes.lengths[row, e] = lanes.G0[i], length
    lanes.episode[i] = e + 1
    lanes.G0[i] = 0.0
    if e + 1 < lanes.episodes[i]:
        return True
    lanes.active[i], lanes.done[i] = False, True
    return False


@register_jitable
def worth_dropping(dead, lanes):
    """Whether a batch of ``lanes`` lanes drops its ``dead`` ones: some, and a quarter or more.

    Fewer are not worth the copying; `LaneBatch.compact` and the floor of
    `rl687.bench.bound`, which drops its lanes as the engine does, both ask this.
    """
    return dead > 0 and dead >= lanes // 4


@compiled(inline=True)
def observe(env, feat, phi, stepped):
    """φ of the current observation of each lane that ``stepped`` into its row of ``phi``.

    The rows of the other lanes keep what they held: a lane that did not step
    (its episode over, or the lane itself) reads no φ of this iteration.
    """
    features_into(feat, observe_native(env), phi, stepped)


@compiled(inline=True)
def reset_lane(env, feat, i, phi):
    """Start lane i's next episode in its environment and put φ(S_0) in ``phi[i]``.

    Returns True when its block of start states is used up (`reset_native`).
    """
    refill = reset_native(env, i)
    features_into(feat, observe_native(env)[i : i + 1], phi[i : i + 1])
    return refill


def make_env_and_features(lanes: list[tuple], env_seeds: list[int] | None = None) -> tuple:
    """The batched environment of ``lanes`` (lane i's env stream from its seed) and their features.

    ``lanes`` are (config, run) pairs sharing `batch_key`; ``env_seeds`` their
    environment seeds, if already drawn (`lane_seeds`). The feature map is that
    of their configuration for the environment's observation space; the batch observes
    the configuration's ``observation`` (`rl687.envs.specs.Observation`).
    """
    config = lanes[0][0]
    if env_seeds is None:
        env_seeds = [lane_seeds(c.seed, run)[1] for c, run in lanes]
    view = specs.get(config.env_id).observation(config.observation)
    env = make_batched(config.env_id, env_seeds, view)
    return env, make_features(config, env.single_observation_space)


class LaneBatch:
    """What every algorithm keeps for a batch of (config, run) lanes, and their results.

    Attributes
    ----------
    env : batched environment (`rl687.envs.batched`)
    features : feature map, applied to the whole batch at once
    results : list of `Episodes`, one per lane
    active : ndarray(bool) — lanes still running (not finished, not diverged)

    Its per-lane arrays are those of `Lanes`, which `lanes` gives the compiled
    code; `compact` drops finished lanes from all of them at once.
    """

    #: Its arrays indexed by lane position: what `compact` keeps the rows of.
    LANE_ARRAYS = (
        "gamma", "episodes", "episode", "active", "G0", "ids", "done",
        "action", "acting", "finished", "bad", "rng",
    )  # fmt: skip

    def __init__(self, lanes: list[tuple]) -> None:
        configs = [c for c, _ in lanes]
        if len({batch_key(c) for c in configs}) != 1:
            raise ValueError("all lanes of a batch must share batch_key")
        self.configs = configs
        self.L = len(lanes)
        seeds = [lane_seeds(c.seed, run) for c, run in lanes]
        self.env, self.features = make_env_and_features(lanes, [e for _, e in seeds])
        self.n_actions = self.env.n_actions
        self.F = self.features.n_features
        self.rng = pcg64_states([np.random.default_rng(a) for a, _ in seeds])
        self.gamma = np.array([c.gamma for c in configs])
        self.episodes = np.array([c.episodes for c in configs])
        # one row per lane; each lane's `Episodes` holds views of its row
        longest = int(self.episodes.max())
        self._returns = np.full((self.L, longest), np.nan)
        self._lengths = np.zeros((self.L, longest), dtype=np.int64)
        self._diverged = np.zeros((self.L, longest), dtype=bool)
        self.results = [
            Episodes(self._returns[i, :E], self._lengths[i, :E], self._diverged[i, :E])
            for i, E in enumerate(self.episodes)
        ]
        self.episode = np.zeros(self.L, dtype=np.int64)
        self.active = np.ones(self.L, dtype=bool)
        self.G0 = np.zeros(self.L)
        self.idx = np.arange(self.L)
        self.ids = np.arange(self.L)  # lane position -> index into ``results``
        self.action = np.zeros(self.L, dtype=np.int64)
        self.acting = np.zeros(self.L, dtype=bool)
        self.finished = np.zeros(self.L, dtype=bool)
        self.bad = np.zeros(self.L, dtype=bool)
        self.done = np.zeros(self.L, dtype=bool)  # finished in compiled code, for Python
        self.steps = 0
        self.step_counter = np.zeros(1, dtype=np.int64)  # counted in compiled code
        # natively batched environments run in the compiled loops, given these
        self.native = isinstance(self.env, NativeBatch)
        self.env_args = self.env.kernel_args() if self.native else None
        self.feat = self.features.kernel_args()

    def close(self) -> None:
        """Close the batch's environment when its run ends; its results stay.

        For the gymnasium vector fallback (`rl687.envs.batched.BatchedGymVector`)
        this closes the vector environment the batch opened, and every lane's copy.
        """
        self.env.close()

    def lanes(self) -> Lanes:
        """The batch's per-lane arrays for compiled code (the same arrays, not copies)."""
        return Lanes(
            self.action, self.acting, self.active, self.G0, self.finished, self.bad, self.done,
            self.rng, self.episode, self.episodes, self.ids, self._returns,
            self._lengths, self.step_counter,
        )  # fmt: skip

    def compact(self) -> np.ndarray | None:
        """Drop lanes that are no longer active, when enough are; return the positions kept.

        None when nothing was dropped (fewer than a quarter of the lanes are dead,
        or the environment cannot drop lanes). Lanes keep their order, their
        streams and their state, so no number changes; only the work of dead
        lanes stops. The caller drops the same positions from its own arrays.
        """
        dead = self.L - int(self.active.sum())
        if not (self.native and worth_dropping(dead, self.L)):
            return None
        keep = np.flatnonzero(self.active)
        self.env.compact(keep)
        self.configs = [self.configs[i] for i in keep]
        for name in self.LANE_ARRAYS:
            setattr(self, name, getattr(self, name)[keep])
        self.L = len(keep)
        self.idx = np.arange(self.L)
        self.env_args = self.env.kernel_args() if self.native else None
        return keep

    def service(self, status: int, weights: dict[str, np.ndarray]) -> None:
        """Do what a compiled run returned to Python for, but episode ends.

        New blocks of the environment's random numbers for the lanes that used
        theirs up, and for diverged lanes (``bad``, cleared here) `diverge` and
        their parameters ``weights`` kept.
        """
        if status & ENV_REFILL:
            self.env.refill()
        if status & BAD:
            i = np.flatnonzero(self.bad)
            self.bad[i] = False
            self.diverge(i)
            self.keep_weights(i, weights)

    def step_sizes(self, name: str) -> np.ndarray:
        """Per-lane step sizes from config field ``name``: (L, F), or (L, 1) when none is scaled.

        Unscaled, every feature of a lane has the same α, so α ⊙ φ needs one number
        per lane and gives the same values as the per-feature vector.
        """
        if not any(c.alpha_scaling for c in self.configs):
            return np.array([getattr(c, name) for c in self.configs], dtype=float)[:, None]
        return np.stack(
            [step_sizes(self.features, getattr(c, name), c.alpha_scaling) for c in self.configs]
        )

    def record(self, lanes: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        """Store the finished episode of ``lanes``; return those with episodes left."""
        rows, e = self.ids[lanes], self.episode[lanes]
        self._returns[rows, e] = self.G0[lanes]
        self._lengths[rows, e] = lengths
        self.episode[lanes] += 1
        self.G0[lanes] = 0.0
        done = lanes[self.episode[lanes] >= self.episodes[lanes]]
        self.active[done] = False
        return lanes[self.episode[lanes] < self.episodes[lanes]]

    def keep_weights(self, lanes: np.ndarray, weights: dict[str, np.ndarray]) -> None:
        """Store the learned parameters ``weights`` of ``lanes`` (positions) in their results."""
        for i in lanes:
            self.results[self.ids[i]].weights = {k: v[i].copy() for k, v in weights.items()}

    def diverge(self, lanes: np.ndarray) -> None:
        """Stop ``lanes``: their current episode and all later ones are marked diverged."""
        for i in lanes:
            self.results[self.ids[i]].mark_diverged(int(self.episode[i]))
        self.active[lanes] = False
        self.acting[lanes] = False
