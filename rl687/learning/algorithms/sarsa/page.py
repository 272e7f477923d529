"""What the report's page of n-step SARSA shows of it (`rl687.report.pages.algorithm`).

Its sweeps (step size, n, Fourier order), Sutton & Barto's parameter study of α
and n, the weights of its greedy policy (q̂'s, ``w``), and its check against the
GridWorld's exact model: the estimate max_a q̂(s, a, w) against v*, its greedy
policy against π*, and that policy's own value v_π (policy evaluation).
"""

from __future__ import annotations

import numpy as np

from rl687.analysis import dp
from rl687.envs.gridworld import START
from rl687.learning.algorithms import GridCheck, PageSpec, Sweep


def gridworld_check(result, model, config) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray]:
    """A run's estimate max_a q̂(s, a) and greedy policy against v* and π*."""
    env, solution, live = model.env, model.solution, model.live
    q_hat = np.sum(model.phi[:, None, :] * result.weights["w"][None, :, :], axis=-1)
    v_hat, greedy = q_hat.max(axis=1), q_hat.argmax(axis=1)
    good = model.optimal[np.arange(len(greedy)), greedy]
    policy = np.where(live, greedy, -1)
    v_greedy = dp.policy_evaluation(env.P, env.R, model.gamma, env.terminal, policy)
    cells = {
        "max q̂ vs v*: mean |error|": f"{np.abs(v_hat - solution.v)[live].mean():.3f}",
        "greedy action optimal": f"{good[live].sum()}/{live.sum()} states",
        "max q̂ at start": f"{v_hat[START]:.3f}",
        "greedy policy's value at start": f"{v_greedy[START]:.3f}",
        "v* at start": f"{solution.v[START]:.3f}",
    }
    return cells, v_hat, greedy, good


def greedy_policy(weights: dict, phi: np.ndarray, config) -> np.ndarray:
    """The greedy policy of the learned action values: argmax_a q̂(s, a, w) in every state."""
    q_hat = np.sum(phi[:, None, :] * weights["w"][None, :, :], axis=-1)
    return q_hat.argmax(axis=1)


PAGE = PageSpec(
    parameters=(
        "env_id",
        "alpha",
        "n",
        "order",
        "epsilon",
        "epsilon_decay",
        "decay_every",
        "gamma",
        "episodes",
        "runs",
        "seed",
        "alphas",
        "ns",
        "orders",
        "sensitivity_episodes",
        "target",
        "curves",
        "smooth",
        "eval_episodes",
        "figures",
    ),
    sweeps={
        "alpha": Sweep("alphas", ("alpha",), "step size {alpha}", "step-size sweep"),
        "n": Sweep("ns", ("n",), "{n}", "sweep of {n}"),
        "order": Sweep("orders", ("order",), "Fourier order", "sweep of the Fourier order"),
    },
    greedy_weights="w",
    greedy_text="The final greedy policy of each run",
    gridworld=GridCheck(
        gridworld_check,
        first="max q̂ vs v*: mean |error|",
        label="max over a of q̂(s, a)",
        title="run {r}: max over a of q̂, greedy policy\n(red: not an optimal action)",
        caption="the largest action value max_a q̂(s, a) in each cell and the greedy action",
        alt="the learned values and greedy policy",
    ),
    sensitivity=("alpha", "n"),
    policy=greedy_policy,
)
