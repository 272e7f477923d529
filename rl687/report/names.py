"""How the report writes a setting: hyperparameters, algorithms, environments, intervals.

Tables, figures and page text all name a setting the same way, e.g.
``α = 0.001, n = 8``, and write a mean with its 95% interval as ``m [low, high]``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = [
    "ALGO_NAMES",
    "PARAM_NAMES",
    "SHORT_ALGO_NAMES",
    "env_name",
    "format_value",
    "mean_ci_text",
    "param_text",
    "setting_name",
    "short_env_name",
    "symbol",
]

#: How a hyperparameter is written in legends and tables.
PARAM_NAMES = {
    "alpha": "α",
    "alpha_w": "α_w",
    "alpha_theta": "α_θ",
    "n": "n",
    "order": "order",
    "epsilon": "ε",
    "sigma": "σ",
    "gamma": "γ",
}

#: How an algorithm is written in legends and tables.
ALGO_NAMES = {"sarsa": "n-step SARSA", "actor-critic": "actor-critic"}

#: How a link to a page's figure names its algorithm (the audit's table).
SHORT_ALGO_NAMES = {"sarsa": "SARSA", "actor-critic": "actor-critic", "sarsa-lambda": "Sarsa(λ)"}


def format_value(value) -> str:
    """Write a hyperparameter's value: a float in its shortest form (``0.001``), else ``str``."""
    if isinstance(value, float | np.floating):
        return f"{float(value):g}"
    return str(value)


def param_text(param: str) -> str:
    """Return how a hyperparameter is written, e.g. ``α`` for ``alpha``.

    Parameters
    ----------
    param : str
        A column name.

    Returns
    -------
    str
    """
    return PARAM_NAMES.get(param, param)


def symbol(param: str) -> str:
    """How a hyperparameter is written in running text, its index raised as in Sutton & Barto.

    ``α^w`` for ``alpha_w``, ``α^θ`` for ``alpha_theta``, else as `param_text`.
    """
    return param_text(param).replace("_", "^")


def setting_name(keys: Sequence[str], values: Sequence) -> str:
    """Name a setting by its hyperparameter values, e.g. ``α = 0.001, n = 8``.

    Parameters
    ----------
    keys : sequence of str
        Column names (``alpha``, ``n``, ``algo``...).
    values : sequence
        Their values; an algorithm is named without ``algo =``.

    Returns
    -------
    str
    """
    parts = []
    for k, v in zip(keys, values, strict=True):
        if k == "algo":
            parts.append(ALGO_NAMES.get(v, str(v)))
        elif k == "env_id":
            parts.append(str(v))
        else:
            parts.append(f"{param_text(k)} = {format_value(v)}")
    return ", ".join(parts)


def env_name(env_id: str) -> str:
    """How the text names an environment: its gymnasium id, or ``the 687-GridWorld``."""
    from rl687.envs import GRIDWORLD_ID

    return "the 687-GridWorld" if env_id == GRIDWORLD_ID else env_id


def short_env_name(env_id: str) -> str:
    """How a link to a page's figure names an environment: ``CartPole``, ``GridWorld``."""
    from rl687.envs import GRIDWORLD_ID

    return "GridWorld" if env_id == GRIDWORLD_ID else env_id.split("-")[0]


def mean_ci_text(m: float, lo: float, hi: float, digits: int) -> str:
    """``m [lo, hi]``: a mean and its 95% interval (the mean alone if there is none)."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"
