"""Lanes: independent runs (one hyperparameter setting × one seed) stepped together.

A batch holds lanes that share the algorithm, the environment and the shape of
their features; everything else (step sizes, γ, ε schedule, σ, number of
episodes, seed) may differ from lane to lane. Each lane has its own agent and
environment generators (`rl687.rng.lane_seeds`), so its result is the
same whatever else shares its batch, and the same as the reference loop's.
"""

from __future__ import annotations

import numpy as np

from rl687.envs.batched import NativeBatch, make_batched, observe_native, reset_native
from rl687.episodes import Episodes
from rl687.features import features_into, make_features, step_sizes
from rl687.jit import compiled
from rl687.rng import UniformBuffer, lane_seeds

#: Uniforms drawn ahead per lane for the agent's decisions.
BLOCK = 16384

#: What a compiled iteration reports back, as bits of its return value: an
#: episode finished, a lane diverged, a lane's block of the agent's uniforms ran
#: out, or of the environment's, an episode is left for Python to start.
FINISHED, BAD, REFILL, ENV_REFILL, START = 1, 2, 4, 8, 16

#: Iterations a compiled run may go on for: until something needs Python.
FOREVER = 1 << 62


def batch_key(config) -> tuple:
    """Lanes whose configurations share this key can step in one batch."""
    return (config.algo, config.env_id, config.features, config.order, config.bounds)


@compiled(inline=True)
def record_episode(i, record, G0, length, active, done):
    """`LaneBatch.record` of lane i in compiled code; True if it has episodes left.

    ``record`` is (episode, episodes, ids, returns, lengths) of the batch. A lane
    with none left is made inactive and marked ``done``, for Python to collect.
    """
    episode, episodes, ids, returns, lengths = record
    returns[ids[i], episode[i]], lengths[ids[i], episode[i]] = G0[i], length
    episode[i] += 1
    G0[i] = 0.0
    if episode[i] < episodes[i]:
        return True
    active[i], done[i] = False, True
    return False


@compiled(inline=True)
def observe(env, feat, phi):
    """φ of every lane's current observation into ``phi`` (one row per lane)."""
    features_into(feat, observe_native(env), phi)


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
    of their configuration for the environment's observation space.
    """
    config = lanes[0][0]
    if env_seeds is None:
        env_seeds = [lane_seeds(c.seed, run)[1] for c, run in lanes]
    env = make_batched(config.env_id, env_seeds)
    return env, make_features(config, env.single_observation_space)


class LaneBatch:
    """The state common to both algorithms for a batch of (config, run) lanes.

    Attributes
    ----------
    env : batched environment (`rl687.envs.batched`)
    features : feature map, applied to the whole batch at once
    results : list of `Episodes`, one per lane
    active : ndarray(bool) — lanes still running (not finished, not diverged)
    """

    def __init__(self, lanes: list[tuple], draws_per_decision: int) -> None:
        configs = [c for c, _ in lanes]
        if len({batch_key(c) for c in configs}) != 1:
            raise ValueError("all lanes of a batch must share batch_key")
        self.configs = configs
        self.L = len(lanes)
        seeds = [lane_seeds(c.seed, run) for c, run in lanes]
        self.env, self.features = make_env_and_features(lanes, [e for _, e in seeds])
        self.n_actions = self.env.n_actions
        self.F = self.features.n_features
        self.u = UniformBuffer(
            [np.random.default_rng(a) for a, _ in seeds], BLOCK, draws_per_decision
        )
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
        self.steps = 0
        # natively batched environments run in the compiled loops, given these
        self.native = isinstance(self.env, NativeBatch)
        self.env_args = self.env.kernel_args() if self.native else None
        self.feat = self.features.kernel_args()
        self.done = np.zeros(self.L, dtype=bool)  # finished in compiled code, for Python

    @property
    def record_arrays(self) -> tuple:
        """(episode, episodes, ids, returns, lengths): what `record_episode` writes to."""
        return self.episode, self.episodes, self.ids, self._returns, self._lengths

    def compact(self, arrays: dict, rings: dict) -> tuple[dict, dict] | None:
        """Drop lanes that are no longer active, when enough are, from the batch and arrays.

        Returns the compacted ``arrays`` (indexed by lane on their first axis) and
        ``rings`` (on their second), or None when nothing was dropped. Lanes keep
        their order, their streams and their state, so no number changes; only the
        work of dead lanes stops.
        """
        dead = self.L - int(self.active.sum())
        if dead == 0 or dead < self.L // 4 or not self.native:
            return None
        keep = np.flatnonzero(self.active)
        self.env.compact(keep)
        self.u.compact(keep)
        self.configs = [self.configs[i] for i in keep]
        for name in ("gamma", "episodes", "episode", "active", "G0", "ids", "done"):
            setattr(self, name, getattr(self, name)[keep])
        self.L = len(keep)
        self.idx = np.arange(self.L)
        self.env_args = self.env.kernel_args() if self.native else None
        return {k: v[keep] for k, v in arrays.items()}, {
            k: np.ascontiguousarray(v[:, keep]) for k, v in rings.items()
        }

    def service(self, status: int, bad: np.ndarray, **weights: np.ndarray) -> None:
        """Do what a compiled run returned to Python for, but episode ends.

        New blocks of uniforms (the agent's, the environment's) for the lanes that
        used theirs up, and for diverged lanes (``bad``, cleared here) `diverge`
        and their parameters ``weights`` kept.
        """
        if status & REFILL:
            self.u.refill()
        if status & ENV_REFILL:
            self.env.refill()
        if status & BAD:
            i = np.flatnonzero(bad)
            bad[i] = False
            self.diverge(i)
            self.keep_weights(i, **weights)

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

    def keep_weights(self, lanes: np.ndarray, **weights: np.ndarray) -> None:
        """Store the learned parameters of ``lanes`` (positions) in their results."""
        for i in lanes:
            self.results[self.ids[i]].weights = {k: v[i].copy() for k, v in weights.items()}

    def diverge(self, lanes: np.ndarray) -> None:
        """Stop ``lanes``: their current episode and all later ones are marked diverged."""
        for i in lanes:
            self.results[self.ids[i]].mark_diverged(int(self.episode[i]))
        self.active[lanes] = False
