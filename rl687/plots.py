"""The report's statistics, tables and figures under their former common name.

Each lives in the module of its job, where it is documented: curve statistics in
`rl687.stats`, tables in `rl687.tables`, figures in `rl687.figures`, the names of
settings in `rl687.names`. This module only gathers them, so that code written
against ``rl687.plots`` keeps working.
"""

from __future__ import annotations

from rl687.figures import (
    CURVES,
    FIGSIZE,
    plot_cumulative_reward,
    plot_curve,
    plot_gridworld_values,
    plot_learning_curve,
    plot_reward,
    plot_sensitivity,
)
from rl687.names import ALGO_NAMES, PARAM_NAMES, param_text, setting_name
from rl687.stats import curve_stats, divergence, sensitivity
from rl687.tables import describe, format_table, summarize

__all__ = [
    "ALGO_NAMES",
    "CURVES",
    "FIGSIZE",
    "PARAM_NAMES",
    "curve_stats",
    "describe",
    "divergence",
    "format_table",
    "param_text",
    "plot_cumulative_reward",
    "plot_curve",
    "plot_gridworld_values",
    "plot_learning_curve",
    "plot_reward",
    "plot_sensitivity",
    "sensitivity",
    "setting_name",
    "summarize",
]
