r"""The report's figures: learning curves with 95% intervals, sensitivity, GridWorld values.

Every curve takes the tidy DataFrame of `rl687.run` / `rl687.sweep` (one row per
episode: the setting's hyperparameters, ``run``, ``episode``, ``return``,
``length``, ``diverged``) and draws the mean over runs at each episode with a
shaded 95% Student-t interval (`rl687.analysis.curves.curve_stats`),

.. math::

    \bar x \pm t_{0.975,\,m-1} \, s / \sqrt m ,

``m`` the number of runs and ``s`` their sample standard deviation.

A run that diverged has no return from its divergence episode on. A mean over the
surviving runs alone would be biased towards the runs that happened to survive,
so a curve stops at the first episode on which any of its runs diverged
(`rl687.analysis.curves.until_divergence`); the episode is marked with an ``x`` and the
legend says how many runs diverged and by when. Episodes are numbered from 1 in
every figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import matplotlib.pyplot as plt
import matplotlib.transforms as mtransforms
import numpy as np
import pandas as pd

from rl687.analysis.curves import (
    by_columns,
    cumsum_per_run,
    curve_stats,
    divergence,
    groups,
    sensitivity,
    trailing_mean_per_run,
    until_divergence,
)
from rl687.envs import specs
from rl687.report.names import param_text, setting_name

__all__ = [
    "CURVES",
    "FIGSIZE",
    "plot_cumulative_reward",
    "plot_curve",
    "plot_gridworld_values",
    "plot_learning_curve",
    "plot_reward",
    "plot_sensitivity",
    "sensitivity_points",
    "Series",
    "curve_series",
    "divergence_note",
]

#: Size of a single-panel figure, in inches.
FIGSIZE = (6.4, 4.0)

_X_STYLE = {"marker": "x", "markersize": 9, "markeredgewidth": 2, "linestyle": "none"}


def divergence_note(sub: pd.DataFrame) -> str:
    """The legend's note of a setting whose runs diverged: how many, by when ("" if none)."""
    d = divergence(sub)
    k, runs = int(d["diverged"].iloc[0]), int(d["runs"].iloc[0])
    if k == 0:
        return ""
    first, last = int(d["first"].iloc[0]), int(d["last"].iloc[0])
    since = "" if first == last else f", the first at {first}"
    return f" (diverged in {k}/{runs} runs by episode {last}{since})"


# -- curves ---------------------------------------------------------------------------------


def _new_axes(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=FIGSIZE)
    return ax


def _finish(ax, title: str | None, xlabel: str, ylabel: str, n_runs: int) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize="medium")
    legend_title = f"mean of {n_runs} runs, 95% interval"
    # below the axes, so that it never covers a curve
    handles, labels = ax.get_legend_handles_labels()
    # as many columns as fit under the axes: long labels (a divergence note) get one each
    widest = max((len(label) for label in labels), default=0)
    columns = 1 if widest > 32 else 2 if widest > 16 else 3
    legend = ax.legend(
        fontsize="small",
        title=legend_title,
        title_fontsize="small",
        loc="upper center",
        bbox_to_anchor=(0.5, _LEGEND_Y),
        ncol=min(columns, max(1, len(handles))),
        frameon=False,
    )
    ax.grid(alpha=0.3)
    ax.figure.tight_layout()
    _below_xlabel(ax, legend)


#: Where the top of a curve's legend goes, in axes fractions below the axes' bottom edge.
_LEGEND_Y = -0.16

#: Room left between the x-axis label and the legend below it, in pixels at the figure's dpi.
_LEGEND_GAP = 2.0


def _below_xlabel(ax, legend, tries: int = 20) -> None:
    """Move ``legend`` down until its title is under the x-axis label, then lay out again.

    The legend hangs a fixed fraction of the axes' height below them, which is room
    enough for the tick labels and the x-axis label as long as the axes are tall. A
    tall legend (many settings) leaves the axes short after `tight_layout`, and the
    same fraction then puts its title over the label; each try lowers it by the
    overlap of the two texts and lays the figure out again, until the title clears
    the label. A legend whose title clears it at once is left where it is.
    """
    fig = ax.figure
    y = _LEGEND_Y
    for _ in range(tries):
        fig.draw_without_rendering()  # the label's place is known once the figure is laid out
        renderer = fig.canvas.get_renderer()
        label = ax.xaxis.label.get_window_extent(renderer)
        top = legend.get_title().get_window_extent(renderer).y1  # its text, not its padding
        if top <= label.y0:
            return
        height = ax.get_window_extent(renderer).height
        y -= (top - label.y0 + _LEGEND_GAP) / height
        legend.set_bbox_to_anchor((0.5, y), transform=ax.transAxes)
        fig.tight_layout()


def _mark_divergence(ax, x: float, y: float | None, color) -> None:
    """Draw the ``x`` of a divergence at (x, y), or at the bottom of the axes if y is None."""
    if y is None or not np.isfinite(y):
        blend = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
        ax.plot([x], [0.04], color=color, transform=blend, clip_on=False, **_X_STYLE)
    else:
        ax.plot([x], [y], color=color, **_X_STYLE)


class Series(NamedTuple):
    """One setting's curve as a figure draws it: the mean over runs and its 95% interval.

    ``episode`` counts from 1; ``mean``, ``low`` and ``high`` stop before the first
    episode on which a run diverged (``first``, 1-based, None if none did), and the
    interval is clipped as the figure clips it.
    """

    name: str
    note: str
    episode: np.ndarray
    mean: np.ndarray
    low: np.ndarray
    high: np.ndarray
    runs: int
    first: int | None


def _series(df, hue, value_of, bounds=None) -> list[Series]:
    """The curve of each setting of ``df``: ``value_of(rows)`` averaged over runs per episode."""
    keys = by_columns(hue)
    out = []
    for values, sub in groups(df, keys):
        frame = sub.assign(_y=value_of(sub))
        curve, first = until_divergence(curve_stats(frame, value="_y"))
        low, high = curve["low"].to_numpy(), curve["high"].to_numpy()
        if bounds is not None:
            low, high = np.clip(low, *bounds), np.clip(high, *bounds)
        out.append(
            Series(
                name=setting_name(keys, values) if keys else "mean",
                note=divergence_note(sub),
                episode=curve["episode"].to_numpy() + 1,
                mean=curve["mean"].to_numpy(),
                low=low,
                high=high,
                runs=int(sub["run"].nunique()),
                first=None if first is None else first + 1,
            )
        )
    return out


def _reward_value(smooth: int):
    return lambda s: trailing_mean_per_run(s, "return", smooth)


def sweep_bounds(df: pd.DataFrame) -> tuple[float, float] | None:
    """The range of a return in the environment of ``df``'s first row (None: no rows)."""
    return specs.get(df["env_id"].iloc[0]).return_range() if "env_id" in df and len(df) else None


def _reward_bounds(df: pd.DataFrame):
    env_ids = df["env_id"].unique() if "env_id" in df else []
    return specs.get(env_ids[0]).return_range() if len(env_ids) == 1 else None


def curve_series(
    kind: str, df: pd.DataFrame, hue: str | Sequence[str] | None = None, smooth: int = 1
) -> list[Series]:
    """The curves `plot_curve` draws, one `Series` per setting, with the numbers it plots.

    For the reward curve, each run's trailing mean over ``smooth`` episodes with its
    interval clipped to the environment's returns (`plot_reward`); for the cumulative
    return, the running sum (`plot_cumulative_reward`); for the learning curve, the
    actions taken by the end of each episode, whose interval cannot reach below the
    episode's number (`plot_learning_curve`).

    Parameters
    ----------
    kind : {"reward", "learning", "cumulative"}
        Which curve.
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep`.
    hue : str or sequence of str, optional
        Columns that tell settings apart.
    smooth : int
        Trailing mean of the reward curve (ignored by the others).

    Returns
    -------
    list of Series
    """
    if kind == "reward":
        return _series(df, hue, _reward_value(smooth), _reward_bounds(df))
    if kind == "cumulative":
        return _series(df, hue, lambda s: cumsum_per_run(s, "return"))
    if kind == "learning":
        out = _series(df, hue, lambda s: cumsum_per_run(s, "length"))
        # every episode takes at least one action: the interval cannot reach below that
        return [s._replace(low=np.maximum(s.low, s.episode)) for s in out]
    raise ValueError(f"kind must be one of {', '.join(CURVES)}; got {kind!r}")


def _episode_curves(df, hue, ax, title, value_of, ylabel, bounds=None):
    """Shared body of the per-episode curves (reward, cumulative reward).

    ``bounds`` is the range the plotted value can take: its interval is clipped to it.
    """
    ax = _new_axes(ax)
    n_runs = int(df["run"].nunique())
    for i, s in enumerate(_series(df, hue, value_of, bounds)):
        color = f"C{i % 10}"
        ax.plot(s.episode, s.mean, color=color, lw=1.2, label=s.name + s.note)
        ax.fill_between(s.episode, s.low, s.high, color=color, alpha=0.2, lw=0)
        if s.first is not None:
            last = float(s.mean[-1]) if len(s.mean) else None
            _mark_divergence(ax, s.first, last, color)
    _finish(ax, title, "episode", ylabel, n_runs)
    return ax


def plot_reward(
    df: pd.DataFrame,
    hue: str | Sequence[str] | None = None,
    ax: plt.Axes | None = None,
    title: str | None = None,
    smooth: int = 1,
) -> plt.Axes:
    """Plot the return of each episode: the mean over runs with a shaded 95% interval.

    With ``smooth`` = w > 1 each run's returns are first replaced by their mean
    over that run's last w episodes (fewer at the start), which keeps the curve's
    level and removes most of its episode-to-episode noise; the interval is then
    that of the smoothed values. The interval is clipped to the returns the
    environment can give (`rl687.analysis.measures.return_range`): a t-interval over a few
    runs would otherwise reach past CartPole's 500.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep`.
    hue : str or sequence of str, optional
        Columns that tell settings apart; one line per setting.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new 6.4 x 4 inch figure by default.
    title : str, optional
        Axes title, e.g. naming the study's figure.
    smooth : int
        Episodes in each run's trailing mean; 1 plots the raw returns.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ylabel = "return" if smooth == 1 else f"return, mean of the last {smooth} episodes"
    return _episode_curves(df, hue, ax, title, _reward_value(smooth), ylabel, _reward_bounds(df))


def plot_cumulative_reward(
    df: pd.DataFrame,
    hue: str | Sequence[str] | None = None,
    ax: plt.Axes | None = None,
    title: str | None = None,
) -> plt.Axes:
    """Plot the running sum of returns over episodes, mean over runs with a 95% interval.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep`.
    hue : str or sequence of str, optional
        Columns that tell settings apart; one line per setting.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure by default.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.axes.Axes
    """
    return _episode_curves(
        df, hue, ax, title, lambda s: cumsum_per_run(s, "return"), "cumulative return"
    )


def plot_learning_curve(
    df: pd.DataFrame,
    hue: str | Sequence[str] | None = None,
    ax: plt.Axes | None = None,
    title: str | None = None,
) -> plt.Axes:
    """Plot episodes completed against actions taken, averaged over runs.

    For each run the number of actions taken by the end of episode e is the sum of
    the lengths of episodes 1..e; the curve is its mean over runs (x) against e (y),
    with the 95% interval of the mean drawn horizontally. A steeper curve means
    shorter episodes: on CartPole that is a worse policy, on Acrobot and the
    GridWorld a better one.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep`.
    hue : str or sequence of str, optional
        Columns that tell settings apart; one line per setting.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure by default.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_axes(ax)
    n_runs = int(df["run"].nunique())
    for i, s in enumerate(curve_series("learning", df, hue)):
        color = f"C{i % 10}"
        ax.plot(s.mean, s.episode, color=color, lw=1.2, label=s.name + s.note)
        ax.fill_betweenx(s.episode, s.low, s.high, color=color, alpha=0.2, lw=0)
        if s.first is not None:
            if len(s.mean):
                _mark_divergence(ax, float(s.mean[-1]), float(s.episode[-1]), color)
            else:
                _mark_divergence(ax, 0.0, 0.0, color)
    ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
    _finish(ax, title, "actions taken", "episodes completed", n_runs)
    return ax


def sensitivity_points(
    df: pd.DataFrame, param: str, first_n: int, by: str | Sequence[str] | None = None
) -> pd.DataFrame:
    """The points `plot_sensitivity` draws: `sensitivity` with each line's name in ``setting``.

    The name is the line's in the legend (`setting_name` of its ``by`` values, ``mean``
    without ``by``).
    """
    table = sensitivity(df, param, first_n, by, bounds=sweep_bounds(df))
    keys = by_columns(by)
    if not keys:
        return table.assign(setting="mean")
    names = [setting_name(keys, tuple(v)) for v in table[keys].itertuples(index=False)]
    return table.assign(setting=names)


def plot_sensitivity(
    df: pd.DataFrame,
    param: str,
    first_n: int,
    by: str | Sequence[str] | None = None,
    ax: plt.Axes | None = None,
    title: str | None = None,
) -> plt.Axes:
    """Plot the mean return over the first episodes against a step size (log x axis).

    In the manner of Sutton & Barto's parameter studies: one line per value of
    ``by`` (e.g. n), error bars of 95%, and an ``x`` at the bottom of the axes for a
    setting in which a run diverged.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.sweep` over ``param`` (and ``by``).
    param : str
        The swept hyperparameter on the x axis.
    first_n : int
        Episodes averaged, counted from the first.
    by : str or sequence of str, optional
        Columns of the other swept hyperparameters; one line per setting.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure by default.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = _new_axes(ax)
    table = sensitivity_points(df, param, first_n, by)
    keys = by_columns(by)
    n_runs = int(df["run"].nunique())
    blend = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
    groups = list(table.groupby(keys, sort=True)) if keys else [((), table)]
    any_diverged = False
    for i, (values, sub) in enumerate(groups):
        values = values if isinstance(values, tuple) else (values,)
        color = f"C{i % 10}"
        # Lines are spread a little sideways (a few percent of a decade) so that their
        # error bars do not hide one another.
        shift = 10 ** (0.025 * (i - (len(groups) - 1) / 2))
        ok = sub[sub["diverged"] == 0]
        bad = sub[sub["diverged"] > 0]
        ax.errorbar(
            ok[param] * shift,
            ok["mean"],
            yerr=[ok["mean"] - ok["low"], ok["high"] - ok["mean"]],
            color=color,
            marker="o",
            ms=4,
            lw=1.2,
            capsize=3,
            label=setting_name(keys, values) if keys else "mean",
        )
        if len(bad):
            any_diverged = True
            ax.plot(
                bad[param] * shift,
                np.full(len(bad), 0.04 + 0.035 * i),
                color=color,
                transform=blend,
                clip_on=False,
                **_X_STYLE,
            )
    if any_diverged:
        ax.plot([], [], color="0.3", label="a run diverged", **_X_STYLE)
    ax.set_xscale("log")
    _finish(
        ax,
        title,
        param_text(param) + " (log scale)",
        f"mean return, first {first_n} episodes",
        n_runs,
    )
    return ax


#: The curves of `plot_curve`, by name.
CURVES = {
    "reward": "return per episode",
    "learning": "learning curve",
    "cumulative": "cumulative return",
}


def plot_curve(
    kind: str,
    df: pd.DataFrame,
    hue: str | Sequence[str] | None = None,
    ax: plt.Axes | None = None,
    title: str | None = None,
    smooth: int = 1,
) -> plt.Axes:
    """Draw one of the curves by name: `plot_reward`, `plot_learning_curve` or the cumulative.

    Parameters
    ----------
    kind : {"reward", "learning", "cumulative"}
        Which curve.
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep`.
    hue : str or sequence of str, optional
        Columns that tell settings apart.
    ax : matplotlib.axes.Axes, optional
        Where to draw.
    title : str, optional
        Axes title.
    smooth : int
        Trailing mean of the reward curve (ignored by the others).

    Returns
    -------
    matplotlib.axes.Axes
    """
    if kind == "reward":
        return plot_reward(df, hue=hue, ax=ax, title=title, smooth=smooth)
    if kind == "learning":
        return plot_learning_curve(df, hue=hue, ax=ax, title=title)
    if kind == "cumulative":
        return plot_cumulative_reward(df, hue=hue, ax=ax, title=title)
    raise ValueError(f"kind must be one of {', '.join(CURVES)}; got {kind!r}")


# -- the GridWorld --------------------------------------------------------------------------


def plot_gridworld_values(
    v: np.ndarray,
    pi: np.ndarray | None = None,
    ax: plt.Axes | None = None,
    title: str | None = None,
    *,
    correct: np.ndarray | None = None,
    vmin: float | None = None,
    vmax: float | None = None,
    colorbar: bool = True,
    label: str = "state value",
) -> plt.Axes:
    """Draw state values and a policy on the 5 x 5 GridWorld.

    Each cell shows its value (colour and number) and an arrow for the action the
    policy takes there; obstacles are grey, the water and the goal are labelled.

    Parameters
    ----------
    v : ndarray(float, ndim=1)
        Shape ``(23,)``; a value per state index (`rl687.envs.gridworld.CELLS` order).
        The goal's entry is not drawn: a terminal state is worth 0 by definition.
    pi : ndarray(int, ndim=1), optional
        Shape ``(23,)``; an action per state (0 up, 1 down, 2 left, 3 right; any value
        at the goal). No arrows if None.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure by default.
    title : str, optional
        Axes title.
    correct : ndarray(bool, ndim=1), optional
        Shape ``(23,)``; where False the arrow is drawn in red (e.g. not an optimal
        action).
    vmin, vmax : float, optional
        Limits of the colour scale (to put two grids on one scale).
    colorbar : bool
        Add a colour bar.
    label : str
        What the colours show, written on the colour bar.

    Returns
    -------
    matplotlib.axes.Axes
    """
    from rl687.envs.gridworld import CELLS, GOAL_CELL, MOVES, N_COLS, N_ROWS, OBSTACLES, WATER_CELL

    v = np.asarray(v, dtype=float)
    if v.shape != (len(CELLS),):
        raise ValueError(f"v must have shape ({len(CELLS)},); got {v.shape}")
    if pi is not None:
        pi = np.asarray(pi)
        if pi.shape != (len(CELLS),):
            raise ValueError(f"pi must have shape ({len(CELLS)},); got {pi.shape}")
    if ax is None:
        _, ax = plt.subplots(figsize=(5.0, 4.2))
    grid = np.full((N_ROWS, N_COLS), np.nan)
    for i, (r, c) in enumerate(CELLS):
        if (r, c) != GOAL_CELL:  # terminal: its value is 0 by definition, not an estimate
            grid[r, c] = v[i]
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.6")
    image = ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, vmin=vmin, vmax=vmax)
    lo, hi = image.get_clim()
    gr, gc = GOAL_CELL
    ax.add_patch(plt.Rectangle((gc - 0.5, gr - 0.5), 1, 1, facecolor="white", edgecolor="none"))
    ax.text(gc, gr, "goal", ha="center", va="center", fontsize=11, fontweight="bold")
    for i, (r, c) in enumerate(CELLS):
        if (r, c) == GOAL_CELL:
            continue
        shade = (v[i] - lo) / (hi - lo) if hi > lo else 0.5
        ink = "black" if shade > 0.6 else "white"
        ax.text(c, r - 0.27, f"{v[i]:.2f}", ha="center", va="center", fontsize=11, color=ink)
        if (r, c) == WATER_CELL:
            ax.text(c, r + 0.36, "water", ha="center", va="center", fontsize=9, color=ink)
        if pi is not None:
            dr, dc = MOVES[int(pi[i])]
            arrow = "red" if correct is not None and not correct[i] else ink
            ax.annotate(
                "",
                xy=(c + 0.22 * dc, r + 0.05 + 0.22 * dr),
                xytext=(c - 0.22 * dc, r + 0.05 - 0.22 * dr),
                arrowprops={"arrowstyle": "-|>", "color": arrow, "lw": 1.5},
            )
    for r, c in OBSTACLES:
        ax.text(c, r, "obstacle", ha="center", va="center", fontsize=9, color="0.15")
    ax.set_xticks(range(N_COLS))
    ax.set_yticks(range(N_ROWS))
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    if title:
        ax.set_title(title, fontsize="medium")
    if colorbar:
        bar = ax.figure.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
        bar.set_label(label)
    ax.figure.tight_layout()
    return ax
