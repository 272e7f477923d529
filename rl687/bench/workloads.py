"""The workloads ``rl687 bench`` times: which lanes (a), (b), (c), (e) and (f) run.

A `Workload` is a list of ``(config, run)`` lanes and how much of it the
reference loop runs. (a) SARSA on CartPole-v1, (b) the actor-critic on
Acrobot-v1 and (c) SARSA on the GridWorld are the fixed workloads (`workloads`);
(e) is the actor-critic of (b) on many lanes, whose weights no longer stay in the
caches (`many_lanes_workload`); (f) is (a) on MountainCar-v0, with as many
features (`mountain_car_workload`). Workload (d), the report's experiments, is the
report's to run (`rl687.report.cost`).
"""

from __future__ import annotations

from dataclasses import dataclass

import rl687
from rl687.study import settings as study

#: The cold start's first runs (`rl687.bench.coldstart`): (algorithm, environment), each
#: one episode of one run with the results cache off.
FIRST_RUNS = (
    ("sarsa", "CartPole-v1"),
    ("actor-critic", "CartPole-v1"),
    ("sarsa", "Acrobot-v1"),
    ("actor-critic", "Acrobot-v1"),
    ("sarsa", "rl687/GridWorld687-v0"),
    ("actor-critic", "rl687/GridWorld687-v0"),
)


@dataclass
class Workload:
    """A named set of lanes and how many of them the reference loop runs."""

    name: str
    lanes: list
    reference_lanes: int
    reference_episodes: int


def sarsa_cartpole(episodes: int, **params):
    """SARSA on CartPole-v1 with the study's order, n, ε schedule and γ (`rl687.study.settings`).

    ``params`` (the step size) replace the study's.
    """
    setting = study.page("sarsa", "CartPole-v1")["setting"]
    kept = {
        k: setting[k] for k in ("order", "n", "epsilon", "epsilon_decay", "decay_every", "gamma")
    }
    return rl687.make_config("sarsa", env_id="CartPole-v1", episodes=episodes, **kept, **params)


def workloads(quick: bool = False) -> list[Workload]:
    """The fixed workloads: (a) SARSA CartPole, (b) actor-critic Acrobot, (c) SARSA GridWorld.

    Their lanes run 200, 10 and 300 episodes; ``quick``, at most 20.
    """

    def episodes(full: int) -> int:
        return min(full, 20) if quick else full

    sarsa = sarsa_cartpole(episodes(200))
    a = [
        (sarsa.replace(alpha=alpha), run)
        for alpha in (0.0001, 0.0005, 0.001, 0.002)
        for run in range(5)
    ]
    ac = rl687.make_config(
        "actor-critic",
        env_id="Acrobot-v1",
        order=3,
        alpha_w=0.001,
        alpha_theta=0.001,
        sigma=1.0,
        gamma=1.0,
        episodes=episodes(10),
    )
    b = [(ac, run) for run in range(10)]
    grid = rl687.make_config(
        "sarsa",
        env_id=rl687.GRIDWORLD_ID,
        order=1,
        n=8,
        alpha=0.01,
        epsilon=0.9,
        epsilon_decay=0.1,
        decay_every=50,
        gamma=0.9,
        episodes=episodes(300),
    )
    c = [(grid, run) for run in range(20)]
    return [
        Workload("(a) SARSA · CartPole-v1, order 2, n 8, 20 lanes", a, 2, episodes(200)),
        Workload(
            "(b) actor-critic · Acrobot-v1, order 3 (4096 features), 10 lanes", b, 1, episodes(3)
        ),
        Workload("(c) SARSA · GridWorld, order 1, n 8, 20 lanes", c, 2, episodes(300)),
    ]


def features_config(order: int, episodes: int):
    """The performance page's cost against features: the actor-critic of (b) at ``order``."""
    return rl687.make_config(
        "actor-critic",
        env_id="Acrobot-v1",
        order=order,
        alpha_w=0.001,
        alpha_theta=0.001,
        episodes=episodes,
    )


def many_lanes_workload(lanes: int = 1000, episodes: int = 1) -> Workload:
    """Workload (e): the actor-critic on Acrobot-v1, order 3 (4096 features), ``lanes`` lanes."""
    c = rl687.make_config(
        "actor-critic", env_id="Acrobot-v1", order=3, alpha_w=0.001, alpha_theta=0.001,
        episodes=episodes,
    )  # fmt: skip
    return Workload(f"{lanes} lanes", [(c, run) for run in range(lanes)], 1, episodes)


#: The order of (f)'s basis: (8 + 1)² = 81 features over MountainCar's (x, v), as many as
#: (a)'s order 2 over CartPole's four numbers, (2 + 1)⁴.
MOUNTAIN_CAR_ORDER = 8


def mountain_car_workload(quick: bool = False) -> Workload:
    """Workload (f): the lanes of (a), SARSA with the study's n and ε schedule, on MountainCar-v0.

    The same 20 lanes (four step sizes, five runs each) and episodes as (a), with as many
    features (`MOUNTAIN_CAR_ORDER`), so that its µs per step stands beside (a)'s.
    """
    (a, *_) = workloads(quick)
    lanes = [
        (c.replace(env_id="MountainCar-v0", order=MOUNTAIN_CAR_ORDER), run) for c, run in a.lanes
    ]
    name = f"(f) SARSA · MountainCar-v0, order {MOUNTAIN_CAR_ORDER} (81 features), n 8, 20 lanes"
    return Workload(name, lanes, 1, min(a.reference_episodes, 10))
