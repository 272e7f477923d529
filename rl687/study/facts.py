"""Facts of the environments: numbers read off them exactly, with how each was read.

A claim's part that names a ``fact`` (`rl687.study.claims`) is judged on the value
of `FACTS` of that name, exact, with no runs: the size of an observation, a
reward, a threshold or a time limit, read from the gymnasium environment or from
a few episodes of a fixed policy on it; and one time, how much longer the work
of a learning step takes at a higher Fourier order. A value read from the
environment keeps its dtype: a float32 bound is judged at float32 precision.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cache

import gymnasium as gym
import numpy as np

__all__ = ["FACTS", "TIMED", "fact"]

#: The facts that are wall-clock timings: measured, not exact, and not the same on every
#: machine or every build.
TIMED = frozenset({"acrobot_order3_time_ratio"})


@cache
def _acrobot_rollouts(episodes: int = 5, seed: int = 0) -> tuple:
    """`_acrobot_steps`, run once per process and kept: several facts read the same steps."""
    return tuple(_acrobot_steps(episodes, seed))


def _acrobot_steps(episodes: int, seed: int):
    """Steps of a swinging policy on Acrobot-v1 (torque with the second joint's velocity).

    Pushing the actuated joint the way it already turns pumps energy into the
    chain; it reaches the goal in 65 to 122 steps on seeds 0 to 4.
    """
    env = gym.make("Acrobot-v1")
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        done = False
        while not done:
            action = 2 if obs[5] > 0 else 0
            state = np.array(env.unwrapped.state, dtype=float)
            obs, reward, terminated, truncated, _ = env.step(action)
            after = np.array(env.unwrapped.state, dtype=float)
            yield state, after, float(reward), bool(terminated), bool(truncated)
            done = terminated or truncated
    env.close()


@cache
def _cartpole_rollouts(episodes: int, seed: int = 0) -> tuple:
    """`_cartpole_steps`, run once per process and kept: several facts read the same steps."""
    return tuple(_cartpole_steps(episodes, seed))


def _cartpole_steps(episodes: int, seed: int):
    env = gym.make("CartPole-v1")
    rng = np.random.default_rng(seed)
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        done = False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(int(rng.integers(2)))
            yield obs, float(reward), bool(terminated), bool(truncated)
            done = terminated or truncated
    env.close()


def _acrobot_step_reward():
    rewards = {r for _, _, r, term, _ in _acrobot_rollouts() if not term}
    return _single(rewards), "every step of 5 episodes of a swinging policy that did not end one"


def _acrobot_terminal_reward():
    rewards = {r for _, _, r, term, _ in _acrobot_rollouts() if term}
    return _single(rewards), "the step into the goal, on 5 episodes of a swinging policy"


def _acrobot_goal_rule():
    ok = all(
        term == bool(-math.cos(s[0]) - math.cos(s[0] + s[1]) > 1.0)
        for _, s, _, term, _ in _acrobot_rollouts()
    )
    return float(
        ok
    ), "1 if on every step of 5 episodes the episode ended exactly when the height passed 1"


def _single(values: set) -> float:
    return float(next(iter(values))) if len(values) == 1 else math.nan


def _cartpole_step_reward():
    rewards = {r for _, r, term, _ in _cartpole_rollouts(20) if not term}
    return _single(
        rewards
    ), "every step that did not end an episode, 20 episodes of a random policy"


def _cartpole_terminal_reward():
    rewards = {r for _, r, term, _ in _cartpole_rollouts(20) if term}
    return _single(rewards), "the step that ended each of 20 episodes of a random policy"


def _cartpole_max(index: int):
    def read():
        top = max(abs(float(obs[index])) for obs, *_ in _cartpole_rollouts(1000))
        return top, "1000 episodes of a uniformly random policy (seed 0)"

    return read


def _acrobot_internal_state_size():
    env = gym.make("Acrobot-v1")
    env.reset(seed=0)
    size = float(len(env.unwrapped.state))
    env.close()
    return size, "the simulator's state vector (θ₁, θ₂, θ̇₁, θ̇₂)"


def _acrobot_order3_time_ratio(states: int = 2000, repeats: int = 7):
    """How many times longer the work of a learning step takes at order 3 than at order 1.

    A step of n-step SARSA or actor-critic on Acrobot-v1 evaluates the Fourier
    features of the observation and the values of its three actions; this times that
    work for ``states`` observations of the swinging policy, at order 1 and order 3
    (`rl687.learning.features.FourierBasis`), and divides the least of ``repeats``
    timings of each (the least is the one least disturbed by other work on the machine).
    """
    import time

    from rl687.learning.features import FourierBasis, default_bounds

    space = gym.make("Acrobot-v1").observation_space
    bounds = default_bounds("Acrobot-v1", space)
    env = gym.make("Acrobot-v1")
    obs = []
    o, _ = env.reset(seed=0)
    while len(obs) < states:
        o, _, term, trunc, _ = env.step(2 if o[5] > 0 else 0)
        obs.append(o)
        if term or trunc:
            o, _ = env.reset(seed=len(obs))
    env.close()
    s = np.asarray(obs, dtype=float)
    least = {}
    for order in (1, 3):
        basis = FourierBasis(order, bounds)
        w = np.zeros((3, basis.n_features))
        basis(s[:10]) @ w.T  # the first call may compile
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            basis(s) @ w.T
            times.append(time.perf_counter() - start)
        least[order] = min(times)
    ratio = least[3] / least[1]
    return ratio, (
        f"the least of {repeats} timings of the features and the 3 action values of "
        f"{states} observations: {least[3] * 1e3:.1f} ms at order 3 "
        f"(4^6 = 4096 features), {least[1] * 1e3:.2f} ms at order 1 (2^6 = 64); "
        "a wall-clock time, which varies from machine to machine"
    )


#: Facts of the environments: name -> () -> (value, how it was read). A value keeps the
#: environment's own dtype (CartPole's bounds are float32), which sets its precision.
FACTS: dict[str, Callable[[], tuple[float, str]]] = {
    "acrobot_observation_size": lambda: (
        float(gym.make("Acrobot-v1").observation_space.shape[0]),
        "Acrobot-v1's observation space",
    ),
    "acrobot_internal_state_size": _acrobot_internal_state_size,
    "acrobot_actions": lambda: (float(gym.make("Acrobot-v1").action_space.n), "its action space"),
    "acrobot_step_reward": _acrobot_step_reward,
    "acrobot_terminal_reward": _acrobot_terminal_reward,
    "acrobot_goal_rule": _acrobot_goal_rule,
    "acrobot_time_limit": lambda: (
        float(gym.spec("Acrobot-v1").max_episode_steps),
        "the registered time limit",
    ),
    "cartpole_step_reward": _cartpole_step_reward,
    "cartpole_terminal_reward": _cartpole_terminal_reward,
    "cartpole_angle_limit": lambda: (
        math.degrees(gym.make("CartPole-v1").unwrapped.theta_threshold_radians),
        "the environment's threshold, in degrees",
    ),
    "cartpole_position_limit": lambda: (
        float(gym.make("CartPole-v1").unwrapped.x_threshold),
        "the environment's threshold",
    ),
    "cartpole_time_limit": lambda: (
        float(gym.spec("CartPole-v1").max_episode_steps),
        "the registered time limit",
    ),
    "cartpole_x_bound": lambda: (
        gym.make("CartPole-v1").observation_space.high[0],
        "the observation space",
    ),
    "cartpole_theta_bound": lambda: (
        gym.make("CartPole-v1").observation_space.high[2],
        "the observation space",
    ),
    "cartpole_max_speed": _cartpole_max(1),
    "cartpole_max_angular_speed": _cartpole_max(3),
    "acrobot_order3_time_ratio": _acrobot_order3_time_ratio,
}


@cache
def fact(name: str) -> tuple[float, str]:
    """The value of the fact ``name`` and how it was read (computed once per process)."""
    return FACTS[name]()
