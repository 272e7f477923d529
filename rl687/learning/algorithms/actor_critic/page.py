"""What the report's page of the one-step actor-critic shows of it (`rl687.report.pages.algorithm`).

Its sweeps (the two step sizes as pairs, the Fourier order), the weights of its
greedy policy (the actor's preferences, ``theta``), and its check against the
GridWorld's exact model: the critic v̂ against the value v_π of the softmax policy
it judges (policy evaluation), v_π against v*, and the preferred actions against π*.
"""

from __future__ import annotations

import numpy as np

from rl687.analysis import dp
from rl687.envs.gridworld import START
from rl687.learning.algorithms import GridCheck, PageSpec, Sweep
from rl687.numerics.formulas import softmax


def gridworld_check(result, model, config) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray]:
    """A run's critic v̂ against v_π of its softmax policy (temperature σ), and v*, π*."""
    env, solution, live = model.env, model.solution, model.live
    theta, w = result.weights["theta"], result.weights["w"]
    h = np.sum(model.phi[:, None, :] * theta[None, :, :], axis=-1)  # preferences
    pi = softmax(h, config.sigma)
    v_hat = np.sum(model.phi * w, axis=-1)
    v_pi = dp.policy_evaluation(env.P, env.R, model.gamma, env.terminal, pi)
    greedy = h.argmax(axis=1)
    good = model.optimal[np.arange(len(greedy)), greedy]
    cells = {
        "v̂ vs v_π: mean |error|": f"{np.abs(v_hat - v_pi)[live].mean():.3f}",
        "v_π vs v*: mean gap": f"{(solution.v - v_pi)[live].mean():.3f}",
        "preferred action optimal": f"{good[live].sum()}/{live.sum()} states",
        "v_π at start": f"{v_pi[START]:.3f}",
        "v* at start": f"{solution.v[START]:.3f}",
    }
    return cells, v_hat, greedy, good


def softmax_policy(weights: dict, phi: np.ndarray, config) -> np.ndarray:
    """The actor's policy: π(a | s) = softmax over a of θ_aᵀφ(s) / σ, in every state (§13.7)."""
    h = np.sum(phi[:, None, :] * weights["theta"][None, :, :], axis=-1)  # preferences
    return softmax(h, config.sigma)


PAGE = PageSpec(
    parameters=(
        "env_id",
        "alpha_w",
        "alpha_theta",
        "sigma",
        "order",
        "gamma",
        "episodes",
        "runs",
        "seed",
        "alpha_pairs",
        "orders",
        "target",
        "curves",
        "smooth",
        "eval_episodes",
        "figures",
    ),
    sweeps={
        "alpha": Sweep("alpha_pairs", ("alpha_w", "alpha_theta"), "step sizes", "step-size sweep"),
        "order": Sweep("orders", ("order",), "Fourier order", "sweep of the Fourier order"),
    },
    greedy_weights="theta",
    greedy_text="The greedy version of each run's final policy",
    gridworld=GridCheck(
        gridworld_check,
        first="v̂ vs v_π: mean |error|",
        label="critic v̂(s)",
        title="run {r}: critic v̂, preferred actions\n(red: not an optimal action)",
        caption="the critic's v̂(s) in each cell and the actor's preferred action",
        alt="the critic's values and the actor's preferred actions",
    ),
    policy=softmax_policy,
)
