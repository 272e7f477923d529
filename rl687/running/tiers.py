"""Runs that begin before their engine is compiled: the reference loops, meanwhile.

Compiling the batched engine for a new (algorithm, environment) takes numba
6–9 s (``rl687 bench --cold``, on two cores); a short run needs far less than
that in the single-run reference loops of `rl687.learning.algorithms`, which give the
same numbers bit for bit (``tests/learning/test_equivalence.py``). So a run whose engine
is not yet on disk starts it compiling in a process of its own
(`rl687.running.warmup.BackgroundCompile`) and runs its lanes, one by one, in the
reference loops, until the engine is ready; the lanes left then go to the
engine. Which loop ran a lane changes how long it
took, never its numbers.

A lane goes to a reference loop only if it is sure to be short: at most
`REFERENCE_SECONDS` by `reference_seconds`, an upper bound from the number of
episodes, the environment's time limit and the size of the weights. Longer
lanes wait for the engine.
"""

from __future__ import annotations

import gymnasium as gym

from rl687.learning.algorithms import get
from rl687.learning.episodes import Episodes, StepCounter

#: The most seconds a lane may take in a reference loop (`reference_seconds`) while the
#: engine compiles. About what compiling takes, so that a lane started just before the
#: engine is ready ends about when a lane waiting for the engine would have.
REFERENCE_SECONDS = 8.0

#: A reference loop's cost of an environment step in µs, before `PER_WEIGHT_US` per weight.
#: Twice what ``rl687 bench`` measures (12–15 µs on this project's small workloads,
#: 53 µs on actor-critic with 4 × 4096 weights), so that the bound holds on a slower machine.
PER_STEP_US = 30.0

#: A reference loop's cost of an environment step in µs for each weight (see `PER_STEP_US`).
PER_WEIGHT_US = 0.005


#: The batched engine's cost of one lane's environment step in µs, before `ENGINE_WEIGHT_US` per
#: weight, at 16 lanes or more: about what ``rl687 bench`` and the performance page measure
#: (0.9–1.2 µs on SARSA with 243 weights, 1.1 µs on actor-critic with 256, 8 µs with 16,384),
#: rounded up. What `engine_seconds` estimates a sweep's time and its chunks' from.
ENGINE_STEP_US = 1.5

#: The batched engine's cost of one lane's environment step in µs for each weight.
ENGINE_WEIGHT_US = 0.0005


def step_limit(config) -> int | None:
    """The steps after which gymnasium cuts an episode of ``config``'s environment (None: never)."""
    return gym.spec(config.env_id).max_episode_steps


def engine_step_seconds(config, n_features: int, n_actions: int) -> float:
    """The cost model's seconds of one lane's environment step on the batched engine.

    ``(ENGINE_STEP_US + ENGINE_WEIGHT_US × weights) × 1e-6``, with ``features ×
    (actions + 1)`` weights.
    """
    return (ENGINE_STEP_US + ENGINE_WEIGHT_US * n_features * (n_actions + 1)) * 1e-6


def engine_seconds(config, n_features: int, n_actions: int) -> float:
    """The seconds one run of ``config`` takes on the batched engine, about, at most.

    Every episode is counted at the environment's time limit (1,000 steps where it
    has none), so that a chunk cut by this estimate takes no longer than it says:
    ``episodes × limit`` steps at `engine_step_seconds`.
    """
    limit = step_limit(config) or 1000
    weights = n_features * (n_actions + 1)
    return config.episodes * limit * (ENGINE_STEP_US + ENGINE_WEIGHT_US * weights) * 1e-6


def reference_seconds(config, n_features: int, n_actions: int) -> float | None:
    """An upper bound on the seconds a reference loop takes for one run of ``config``.

    Every episode is counted at the environment's time limit; None when the
    environment has none (no bound).
    """
    limit = step_limit(config)
    if limit is None:
        return None
    weights = n_features * (n_actions + 1)
    return config.episodes * limit * (PER_STEP_US + PER_WEIGHT_US * weights) * 1e-6


def reference_lane(lane: tuple) -> tuple[Episodes, int]:
    """Run one (config, run) lane in its algorithm's reference loop: its `Episodes` and steps."""
    config, run = lane
    env = StepCounter(gym.make(config.env_id))
    try:
        episodes = get(config.algo).reference(config, run, env=env)
    finally:
        env.close()
    return episodes, env.steps
