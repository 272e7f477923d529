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

__all__ = ["FACTS", "TIMED", "TIMED_OUTCOMES", "fact"]

#: The facts that are wall-clock timings: measured, not exact, and not the same on every
#: machine or every build.
TIMED = frozenset({"acrobot_order3_time_ratio"})
#: Facts that are the outcome of a timing (1 if one time is below the others, else 0):
#: their value reproduces where the times are far apart, but it is not exact.
TIMED_OUTCOMES = frozenset({"sarsa_cartpole_order2_step_faster"})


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
    "acrobot_order3_time_ratio": _acrobot_order3_time_ratio,
}


@cache
def fact(name: str) -> tuple[float, str]:
    """The value of the fact ``name`` and how it was read (computed once per process)."""
    return FACTS[name]()


# -- facts read by the claims of the study's definitions and its settings' run time ----------


def _cartpole_actions():
    space = gym.make("CartPole-v1").action_space
    value = float(space.n) if int(space.start) == 0 else math.nan
    return value, f"its action space, Discrete({space.n}) from {int(space.start)}"


def _cartpole_fixed_force(states: int = 200, seed: int = 0):
    """1 if each action pushes the cart with one force of fixed size, 0 left and 1 right.

    From each of ``states`` random states, one Euler step (gymnasium's) is taken with
    each action and with the force set to 0: the change of v that each action adds to
    the unforced one must be the same size, in opposite directions, +v for action 1.
    """
    env = gym.make("CartPole-v1").unwrapped
    rng = np.random.default_rng(seed)
    force = float(env.force_mag)
    ok = True
    for _ in range(states):
        s = rng.uniform([-2.0, -2.0, -0.2, -2.0], [2.0, 2.0, 0.2, 2.0])
        dv = {}
        for key, action, mag in (("left", 0, force), ("right", 1, force), ("none", 1, 0.0)):
            env.reset(seed=0)
            env.state, env.force_mag = s.copy(), mag
            env.step(action)
            dv[key] = float(env.state[1]) - s[1]
        push_right, push_left = dv["right"] - dv["none"], dv["left"] - dv["none"]
        ok &= push_right > 0 and abs(push_right + push_left) <= 1e-12 * abs(push_right)
    env.force_mag = force
    return float(ok), (
        f"one step from each of {states} random states with each action and with no force:"
        f" 1 if action 1 pushes right and action 0 left by the same force ({force:g} N)"
    )


def _discount_specified(env_id: str):
    def read():
        import inspect

        env = gym.make(env_id).unwrapped
        source = inspect.getsource(type(env)).lower()
        named = [
            name
            for name in (*vars(env), *gym.spec(env_id).kwargs, *source.split())
            if "gamma" in name.lower() or "discount" in name.lower()
        ]
        return float(bool(named)), (
            f"1 if gymnasium {gym.__version__}'s {env_id} (its class, its source, its "
            "registration) names a discount; a discount is the agent's choice, not the MDP's"
        )

    return read


def _gridworld():
    return gym.make("rl687/GridWorld687-v0").unwrapped


def _gridworld_states():
    space = _gridworld().observation_space
    return float(space.n), "its observation space: the cells, the goal included"


def _gridworld_move(which: int):
    """The probability of outcome ``which`` (intended, veer right, veer left, stay) in ``P``.

    Read in every state and action whose four outcomes are four different cells (no
    wall or obstacle in the way): the value if it is the same in all of them.
    """
    from rl687.envs import gridworld as gw

    def read():
        P = _gridworld().P
        seen = set()
        for s, cell in enumerate(gw.CELLS):
            if s == gw.GOAL:
                continue
            for a in range(gw.N_ACTIONS):
                ends = [gw._move(cell, d) for d in (a, gw.VEER_RIGHT[a], gw.VEER_LEFT[a])]
                ends.append(cell)
                if len(set(ends)) == 4:
                    seen.add(round(float(P[s, a, gw.cell_to_index(ends[which])]), 12))
        return _single(
            seen
        ), "P of the environment, in every state and action with no wall in the way"

    return read


def _gridworld_blocked_stays():
    from rl687.envs import gridworld as gw

    P, ok = _gridworld().P, True
    for s, cell in enumerate(gw.CELLS):
        if s == gw.GOAL:
            continue
        for a in range(gw.N_ACTIONS):
            dr, dc = gw.MOVES[a]
            target = (cell[0] + dr, cell[1] + dc)
            if target not in gw.CELLS:  # off the grid or an obstacle
                ok &= bool(P[s, a, s] >= gw.P_INTENDED + gw.P_STAY - 1e-12)
    return float(ok), "1 if P keeps the robot in place wherever the attempted move is blocked"


def _gridworld_reward(which: str):
    from rl687.envs import gridworld as gw

    def read():
        R = _gridworld().R
        if which == "water":
            return float(R[gw.WATER]), "R of every transition into state 21, staying in it included"
        if which == "goal":
            return float(R[gw.GOAL]), "R of the transition into state 23"
        others = [float(r) for s, r in enumerate(R) if s not in (gw.WATER, gw.GOAL)]
        return max(abs(r) for r in others), "the largest |R| of a transition into any other state"

    return read


def _gridworld_start():
    env = _gridworld()
    obs, _ = env.reset(seed=0)
    return float(obs) + 1, "the state reset gives, numbered from 1 as the study numbers them"


def _gridworld_terminal():
    ends = np.flatnonzero(_gridworld().terminal)
    value = float(ends[0]) + 1 if len(ends) == 1 else math.nan
    return value, "the environment's one terminal state, numbered from 1"


def _sarsa_cartpole_order_time(order: int, others: tuple[int, ...]):
    """1 if a step of SARSA's engine on CartPole takes less time at ``order`` than at ``others``.

    Each order runs SARSA's defaults (the study's α = 0.001, n = 8 and ε = 0.9, here not
    decayed: the cost of a step does not depend on it) for 8 runs of 150 episodes, each
    order compiled and warmed up first; its time is the least CPU time a step of 5
    timings, the orders timed in turn. Only the order of the times is reported: the
    times themselves are the machine's.
    """

    def read():
        import time

        from rl687.learning.algorithms import make_config, run_lanes

        def lanes(k: int, episodes: int) -> list[tuple]:
            config = make_config(
                "sarsa", env_id="CartPole-v1", order=k, episodes=episodes, runs=8, seed=0
            )
            return [(config, r) for r in range(8)]

        for k in (order, *others):
            run_lanes(lanes(k, 1))  # compiled or loaded before timing
        # the orders in turn, 5 rounds: each order's least CPU time a step (this process's
        # time, not the wall clock's, which counts the other processes of a busy machine)
        best = dict.fromkeys((order, *others), math.inf)
        for _ in range(5):
            for k in best:
                start = time.process_time()
                batch = run_lanes(lanes(k, 150))
                best[k] = min(best[k], (time.process_time() - start) / batch.steps)
        faster = all(best[order] < best[k] for k in others)
        features = ", ".join(f"{(k + 1) ** 4}" for k in (order, *others))
        return float(faster), (
            f"1 if a step of SARSA at order {order} takes less time than at orders "
            f"{', '.join(map(str, others))} ({features} features an action), timed on this "
            "machine: α = 0.001, n = 8, 8 runs of 150 episodes, least CPU time a step of 5 timings"
        )

    return read


FACTS.update(
    {
        "cartpole_actions": _cartpole_actions,
        "cartpole_fixed_force": _cartpole_fixed_force,
        "cartpole_discount_specified": _discount_specified("CartPole-v1"),
        "acrobot_discount_specified": _discount_specified("Acrobot-v1"),
        "gridworld_states": _gridworld_states,
        "gridworld_p_intended": _gridworld_move(0),
        "gridworld_p_veer_right": _gridworld_move(1),
        "gridworld_p_veer_left": _gridworld_move(2),
        "gridworld_p_stay": _gridworld_move(3),
        "gridworld_blocked_stays": _gridworld_blocked_stays,
        "gridworld_water_reward": _gridworld_reward("water"),
        "gridworld_goal_reward": _gridworld_reward("goal"),
        "gridworld_other_reward": _gridworld_reward("other"),
        "gridworld_start": _gridworld_start,
        "gridworld_terminal": _gridworld_terminal,
        "sarsa_cartpole_order2_step_faster": _sarsa_cartpole_order_time(2, (3, 4)),
    }
)
