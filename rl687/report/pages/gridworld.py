"""The GridWorld page of the report: its exact model, solved by dynamic programming.

`GridWorldPage` is the page, a method per part of it, each calling one function
here: `show_model` (the map and the outcomes of one
action), `solve` (value iteration, checked by policy iteration; Sutton & Barto
§4.4 and §4.3), `show_values` (a figure and a table of state values), `water_notes`
(what π* does around the water) and `random_policy` (the value of the uniformly
random policy, by policy evaluation, §4.1).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from rl687.analysis import dp
from rl687.envs import GRIDWORLD_ID
from rl687.envs.gridworld import (
    ACTION_NAMES,
    CELLS,
    GOAL_CELL,
    MOVES,
    N_COLS,
    N_ROWS,
    OBSTACLES,
    START,
    WATER_CELL,
    format_policy,
)
from rl687.errors import ConfigError
from rl687.report.figures import plot_gridworld_values
from rl687.report.names import env_name, setting_name
from rl687.report.pages import common as pages
from rl687.report.pages.page import Page

__all__ = [
    "GridWorldPage",
    "Model",
    "as_grid",
    "check_parameters",
    "random_policy",
    "show_model",
    "show_values",
    "solve",
    "water_notes",
]


class Model(NamedTuple):
    """The GridWorld's model: transition probabilities, rewards and terminal states."""

    P: np.ndarray  #: ``(states, actions, next states)``
    R: np.ndarray  #: the reward of entering each state
    terminal: np.ndarray  #: bool, per state


def check_parameters(gamma, tol) -> None:
    """Check the page's parameters: γ in [0, 1) (value iteration needs γ < 1), tol > 0.

    Raises
    ------
    ConfigError
        Naming the parameter and what it may be.
    """
    ok = isinstance(gamma, int | float) and not isinstance(gamma, bool) and 0 <= gamma < 1
    if not ok:
        raise ConfigError(f"gamma must be a number in [0, 1) for value iteration; got {gamma!r}")
    ok = isinstance(tol, int | float) and not isinstance(tol, bool) and 0 < tol < math.inf
    if not ok:
        raise ConfigError(f"tol must be a finite number > 0; got {tol!r}")


def as_grid(values, fmt: str = "{:.4f}") -> pd.DataFrame:
    """A 5 x 5 table of per-state values, with the obstacles and the goal named."""
    grid = [["" for _ in range(N_COLS)] for _ in range(N_ROWS)]
    for i, (r, c) in enumerate(CELLS):
        grid[r][c] = "goal" if (r, c) == GOAL_CELL else fmt.format(values[i])
    for r, c in OBSTACLES:
        grid[r][c] = "obstacle"
    return pd.DataFrame(
        grid, index=[f"row {r}" for r in range(N_ROWS)], columns=[f"col {c}" for c in range(N_COLS)]
    )


def show_model() -> Model:
    """Print the map and the model's shape, and show the outcomes of moving right at the start.

    Returns
    -------
    Model
    """
    env = gym.make(GRIDWORLD_ID, render_mode="ansi").unwrapped
    env.reset(seed=0)
    print(env.render())
    P, R, terminal = env.P, env.R, env.terminal
    print(
        f"P: {P.shape[0]} states x {P.shape[1]} actions x {P.shape[2]} next states; "
        f"every P[s, a] sums to 1: {bool(np.allclose(P.sum(axis=2), 1))}"
    )
    s, a = START, ACTION_NAMES.index("AR")
    outcomes = pd.DataFrame(
        {
            "next cell": [str(CELLS[t]) for t in np.flatnonzero(P[s, a])],
            "probability": [f"{p:.2f}" for p in P[s, a][P[s, a] > 0]],
            "reward": [f"{R[t]:g}" for t in np.flatnonzero(P[s, a])],
        }
    )
    print(f"From the start {CELLS[s]}, attempting to move right (AR):")
    pages.show(outcomes)
    return Model(P, R, terminal)


def solve(model: Model, gamma: float, tol: float):
    """Solve the model by value iteration and check the answer by policy iteration.

    Prints the sweeps taken, v*(start), whether policy iteration's values agree to
    within 1e-9 and its policy is optimal in every state, the states where actions
    tie, and π*.

    Returns
    -------
    rl687.analysis.dp.DPSolution
        Value iteration's values ``v``, action values ``q`` and policy ``pi``.
    """
    P, R, terminal = model
    vi = dp.value_iteration(P, R, gamma, terminal, tol=tol)
    pi_check = dp.policy_iteration(P, R, gamma, terminal)
    best = dp.optimal_actions(vi.q, terminal=terminal)
    ties = [CELLS[s] for s in np.flatnonzero(best.sum(axis=1) > 1)]
    print(f"value iteration: {vi.iterations} sweeps to a change below {tol:g}")
    print(f"v*(start) = {vi.v[START]:.4f}")
    gap = np.max(np.abs(vi.v - pi_check.v))
    print(
        f"policy iteration: {pi_check.iterations} improvement steps; "
        f"values agree to within 1e-9: {bool(gap < 1e-9)}"
    )
    same = bool(np.all(best[np.flatnonzero(~terminal), pi_check.pi[~terminal]]))
    print(f"its policy takes an optimal action in every state: {same}")
    print(f"states with more than one optimal action: {ties if ties else 'none'}")
    print()
    print("π* (↑ AU, ↓ AD, ← AL, → AR):")
    print(format_policy(vi.pi))
    return vi


def show_values(v, pi, *, label: str, name: str, caption: str, alt: str) -> None:
    """Show state values (and a policy's arrows) as a captioned heatmap, then as a table.

    Parameters
    ----------
    v : ndarray(float, ndim=1)
        A value per state.
    pi : ndarray(int, ndim=1) or None
        An action per state, or None for no arrows.
    label : str
        What the colours show.
    name : str
        The figure's label, e.g. ``fig-gridworld-optimal``.
    caption, alt : str
        Its caption and alt text (`rl687.report.pages.common.figure`).
    """
    from rl687.report import interactive
    from rl687.report.plan import generated_dir

    fig, ax = plt.subplots(figsize=(6.4, 5.4))
    plot_gridworld_values(v, pi, ax=ax, label=label)
    if pages.in_book():
        rows = interactive.grid_rows({label: (v, pi)})
        caption += " " + interactive.save_csv(rows, generated_dir(), name)
    pages.figure(fig, name, caption, alt)
    pages.show(as_grid(v), index=True)


def water_notes(vi) -> None:
    """Say in Markdown what π* does in each cell next to the water, and in it."""
    from IPython.display import Markdown, display

    lines = []
    for s, (r, c) in enumerate(CELLS):
        dr, dc = MOVES[int(vi.pi[s])] if s != CELLS.index(GOAL_CELL) else (0, 0)
        if abs(r - WATER_CELL[0]) + abs(c - WATER_CELL[1]) == 1:
            into = (r + dr, c + dc) == WATER_CELL
            lines.append(
                f"- from {(r, c)}, next to the water, π* takes {ACTION_NAMES[vi.pi[s]]}"
                f"{', straight into it' if into else ', away from or past it'}"
                f" (v* = {vi.v[s]:.2f})"
            )
    s = CELLS.index(WATER_CELL)
    lines.append(
        f"- in the water {WATER_CELL} itself it takes {ACTION_NAMES[vi.pi[s]]} (v* = {vi.v[s]:.2f})"
    )
    display(Markdown("\n".join(lines)))


def random_policy(model: Model, vi, gamma: float) -> None:
    r"""The values of the uniformly random policy, :math:`\pi(a \mid s) = 1/4`, set beside v*."""
    P, R, terminal = model
    uniform = np.full((len(CELLS), len(ACTION_NAMES)), 1 / len(ACTION_NAMES))
    v_random = dp.policy_evaluation(P, R, gamma, terminal, uniform)
    print(f"v_random(start) = {v_random[START]:.4f} against v*(start) = {vi.v[START]:.4f}")
    show_values(
        v_random,
        None,
        label="value of the random policy v(s)",
        name="fig-gridworld-random",
        caption=(
            f"**Not in the study.** The state values of the uniformly random policy at "
            f"{setting_name(['gamma'], [gamma])} (policy evaluation on the exact model), for "
            "comparison with v*."
        ),
        alt=(
            "A 5 by 5 grid heatmap of the random policy's state values, lowest next to the "
            "water; obstacles grey, the goal white."
        ),
    )


class GridWorldPage(Page):
    """The GridWorld page, a method per part of it, from its parameters γ and ``tol``.

    Raises
    ------
    ConfigError
        For a bad γ or ``tol`` (`check_parameters`), before anything is computed.
    """

    PARAMETERS = ("gamma", "tol")

    def __init__(self, params: dict) -> None:
        super().__init__(params)
        self.gamma, self.tol = self.params["gamma"], self.params["tol"]
        self.model: Model | None = None
        self.solution = None

    @classmethod
    def check(cls, params: dict) -> dict:
        """γ in [0, 1) and ``tol`` > 0 (`check_parameters`)."""
        check_parameters(params["gamma"], params["tol"])
        return params

    def show_model(self) -> None:
        """The map, the model's shape and the outcomes of one action (`show_model`)."""
        self.model = show_model()

    def solve(self) -> None:
        """Value iteration, checked by policy iteration (`solve`)."""
        self.solution = solve(self.model, self.gamma, self.tol)

    def optimal_values(self) -> None:
        """The figure and table of v* and π* (`show_values`)."""
        vi = self.solution
        show_values(
            vi.v,
            vi.pi,
            label="optimal value v*(s)",
            name="fig-gridworld-optimal",
            caption=f"**Not in the study.** The optimal state values v* of "
            f"{env_name(GRIDWORLD_ID)} at {setting_name(['gamma'], [self.gamma])} (colour and "
            "number in each cell) "
            "and an optimal action in each (arrow), by value iteration on the exact model.",
            alt="A 5 by 5 grid heatmap of the optimal values with an arrow per cell showing the "
            "optimal move; the two obstacles are grey, the goal in the bottom right corner is "
            "white, the water below the obstacles is labelled.",
        )

    def water_notes(self) -> None:
        """What π* does next to the water, and in it (`water_notes`)."""
        water_notes(self.solution)

    def random_policy(self) -> None:
        """The uniformly random policy's values beside v* (`random_policy`)."""
        random_policy(self.model, self.solution, self.gamma)
