r"""Figures and tables of the report: learning curves with 95% intervals, sensitivity, grids.

Every function here takes the tidy DataFrame of `rl687.run` / `rl687.sweep` (one
row per episode: the setting's hyperparameters, ``run``, ``episode``, ``return``,
``length``, ``diverged``). A curve is the mean over runs at each episode with a
95% Student-t interval,

.. math::

    \bar x \pm t_{0.975,\,m-1} \, s / \sqrt m ,

``m`` the number of runs and ``s`` their sample standard deviation.

A run that diverged has no return from its divergence episode on. A mean over the
surviving runs alone would be biased towards the runs that happened to survive,
so a curve stops at the first episode on which any of its runs diverged; the
episode is marked with an ``x`` and the legend says how many runs diverged and by
when. Episodes are numbered from 1 in every figure and table.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import matplotlib.transforms as mtransforms
import numpy as np
import pandas as pd

from rl687.measures import converged_episode, matrices, return_range
from rl687.stats import mean_interval, t_quantile

__all__ = [
    "CURVES",
    "FIGSIZE",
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

#: Size of a single-panel figure, in inches.
FIGSIZE = (6.4, 4.0)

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

_X_STYLE = {"marker": "x", "markersize": 9, "markeredgewidth": 2, "linestyle": "none"}


def _keys(by: str | Sequence[str] | None) -> list[str]:
    if by is None:
        return []
    return [by] if isinstance(by, str) else list(by)


def _half_width(std: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Half-width of the 95% t-interval; NaN where fewer than two values."""
    count = np.asarray(count, dtype=int)
    quantile = {c: t_quantile(int(c) - 1) for c in np.unique(count[count >= 2])}
    t = np.array([quantile.get(c, np.nan) for c in count], dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return t * np.asarray(std, dtype=float) / np.sqrt(count)


def _format_value(value) -> str:
    if isinstance(value, float | np.floating):
        return f"{float(value):g}"
    return str(value)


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
            parts.append(f"{PARAM_NAMES.get(k, k)} = {_format_value(v)}")
    return ", ".join(parts)


def _groups(df: pd.DataFrame, by: str | Sequence[str] | None):
    """Yield ``(values, frame)`` per setting, in sorted order; one group if ``by`` is None."""
    keys = _keys(by)
    if not keys:
        yield (), df
        return
    for values, sub in df.groupby(keys, sort=True):
        yield (values if isinstance(values, tuple) else (values,)), sub


# -- statistics -------------------------------------------------------------------------------


def curve_stats(
    df: pd.DataFrame, by: str | Sequence[str] | None = None, value: str = "return"
) -> pd.DataFrame:
    """Mean over runs and 95% t-interval of ``value`` at each episode of each setting.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep` (``run``, ``episode`` and ``value`` columns).
    by : str or sequence of str, optional
        Columns that tell settings apart (e.g. ``"alpha"``); None: one setting.
    value : str
        The column to average, ``"return"`` by default.

    Returns
    -------
    DataFrame
        One row per (``by``..., ``episode``): ``mean``, ``low``, ``high`` (the 95%
        interval; NaN with fewer than two runs), ``runs`` (rows) and ``alive`` (runs
        with a finite value, i.e. not diverged). ``mean`` averages the ``alive`` runs.
    """
    keys = _keys(by)
    grouped = df.groupby([*keys, "episode"], sort=True)[value]
    out = grouped.agg(["mean", "std", "count", "size"]).reset_index()
    out = out.rename(columns={"count": "alive", "size": "runs"})
    half = _half_width(out["std"].to_numpy(), out["alive"].to_numpy())
    out["low"] = out["mean"] - half
    out["high"] = out["mean"] + half
    return out[[*keys, "episode", "mean", "low", "high", "runs", "alive"]]


def divergence(df: pd.DataFrame, by: str | Sequence[str] | None = None) -> pd.DataFrame:
    """Per setting: how many runs diverged, and on which episodes (numbered from 1).

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep`.
    by : str or sequence of str, optional
        Columns that tell settings apart.

    Returns
    -------
    DataFrame
        One row per setting: ``runs``, ``diverged`` (runs that diverged), ``first``
        and ``last`` (earliest and latest divergence episode among them, 1-based;
        NaN if none diverged).
    """
    keys = _keys(by)
    rows = []
    for values, sub in _groups(df, keys):
        runs = sub.groupby("run")
        hit = sub[sub["diverged"]].groupby("run")["episode"].min() + 1
        rows.append(
            {
                **dict(zip(keys, values, strict=True)),
                "runs": runs.ngroups,
                "diverged": len(hit),
                "first": float(hit.min()) if len(hit) else np.nan,
                "last": float(hit.max()) if len(hit) else np.nan,
            }
        )
    return pd.DataFrame(rows, columns=[*keys, "runs", "diverged", "first", "last"])


def _divergence_note(sub: pd.DataFrame) -> str:
    d = divergence(sub)
    k, runs = int(d["diverged"].iloc[0]), int(d["runs"].iloc[0])
    if k == 0:
        return ""
    first, last = int(d["first"].iloc[0]), int(d["last"].iloc[0])
    since = "" if first == last else f", the first at {first}"
    return f" (diverged in {k}/{runs} runs by episode {last}{since})"


def _cumsum_per_run(df: pd.DataFrame, column: str) -> pd.Series:
    """Sum ``column`` over the episodes of each run, cumulatively; NaN from a divergence on."""
    ordered = df.sort_values(["run", "episode"], kind="stable")
    values = ordered[column].to_numpy(dtype=float).copy()
    values[ordered["diverged"].to_numpy()] = np.nan
    out = np.empty_like(values)
    for idx in ordered.groupby("run", sort=False).indices.values():
        out[idx] = np.cumsum(values[idx])
    return pd.Series(out, index=ordered.index).reindex(df.index)


def _trailing_mean_per_run(df: pd.DataFrame, column: str, window: int) -> pd.Series:
    """Mean of ``column`` over each run's last ``window`` episodes; NaN from a divergence on."""
    if not (isinstance(window, int) and window >= 1):
        raise ValueError(f"smooth must be an integer >= 1; got {window!r}")
    total = _cumsum_per_run(df, column)
    if window == 1:
        return df[column].where(~df["diverged"])
    ordered = df.sort_values(["run", "episode"], kind="stable")
    c = total.reindex(ordered.index).to_numpy()
    out = np.empty_like(c)
    for idx in ordered.groupby("run", sort=False).indices.values():
        run_c = c[idx]
        shifted = np.concatenate([np.zeros(window), run_c[:-window]])[: len(run_c)]
        count = np.minimum(np.arange(1, len(run_c) + 1), window)
        out[idx] = (run_c - shifted) / count
    return pd.Series(out, index=ordered.index).reindex(df.index)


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
    ax.legend(
        fontsize="small",
        title=legend_title,
        title_fontsize="small",
        loc="upper center",
        bbox_to_anchor=(0.5, -0.16),
        ncol=min(columns, max(1, len(handles))),
        frameon=False,
    )
    ax.grid(alpha=0.3)
    ax.figure.tight_layout()


def _cut(stats: pd.DataFrame) -> tuple[pd.DataFrame, int | None]:
    """Episodes before the first one with a diverged run, and that episode (0-based)."""
    broken = stats.index[stats["alive"].to_numpy() < stats["runs"].to_numpy()]
    if len(broken) == 0:
        return stats, None
    first = int(stats.loc[broken[0], "episode"])
    return stats[stats["episode"] < first], first


def _mark_divergence(ax, x: float, y: float | None, color) -> None:
    """Draw the ``x`` of a divergence at (x, y), or at the bottom of the axes if y is None."""
    if y is None or not np.isfinite(y):
        blend = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
        ax.plot([x], [0.04], color=color, transform=blend, clip_on=False, **_X_STYLE)
    else:
        ax.plot([x], [y], color=color, **_X_STYLE)


def _episode_curves(df, hue, ax, title, value_of, ylabel, bounds=None):
    """Shared body of the per-episode curves (reward, cumulative reward).

    ``bounds`` is the range the plotted value can take: its interval is clipped to it.
    """
    ax = _new_axes(ax)
    keys = _keys(hue)
    n_runs = int(df["run"].nunique())
    for i, (values, sub) in enumerate(_groups(df, keys)):
        color = f"C{i % 10}"
        frame = sub.assign(_y=value_of(sub))
        stats, first = _cut(curve_stats(frame, value="_y"))
        note = _divergence_note(sub)
        name = setting_name(keys, values) if keys else "mean"
        x = stats["episode"].to_numpy() + 1
        ax.plot(x, stats["mean"], color=color, lw=1.2, label=name + note)
        low, high = stats["low"].to_numpy(), stats["high"].to_numpy()
        if bounds is not None:
            low, high = np.clip(low, *bounds), np.clip(high, *bounds)
        ax.fill_between(x, low, high, color=color, alpha=0.2, lw=0)
        if first is not None:
            last = float(stats["mean"].iloc[-1]) if len(stats) else None
            _mark_divergence(ax, first + 1, last, color)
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
    environment can give (`rl687.measures.return_range`): a t-interval over a few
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
    env_ids = df["env_id"].unique() if "env_id" in df else []
    bounds = return_range(env_ids[0]) if len(env_ids) == 1 else None
    return _episode_curves(
        df, hue, ax, title, lambda s: _trailing_mean_per_run(s, "return", smooth), ylabel, bounds
    )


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
        df, hue, ax, title, lambda s: _cumsum_per_run(s, "return"), "cumulative return"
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
    keys = _keys(hue)
    n_runs = int(df["run"].nunique())
    for i, (values, sub) in enumerate(_groups(df, keys)):
        color = f"C{i % 10}"
        frame = sub.assign(_x=_cumsum_per_run(sub, "length"))
        stats, first = _cut(curve_stats(frame, value="_x"))
        note = _divergence_note(sub)
        name = setting_name(keys, values) if keys else "mean"
        y = stats["episode"].to_numpy() + 1
        ax.plot(stats["mean"], y, color=color, lw=1.2, label=name + note)
        # every episode takes at least one action: the interval cannot reach below that
        low = np.maximum(stats["low"].to_numpy(), y)
        ax.fill_betweenx(y, low, stats["high"], color=color, alpha=0.2, lw=0)
        if first is not None:
            if len(stats):
                _mark_divergence(ax, float(stats["mean"].iloc[-1]), float(y[-1]), color)
            else:
                _mark_divergence(ax, 0.0, 0.0, color)
    ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
    _finish(ax, title, "actions taken", "episodes completed", n_runs)
    return ax


# -- parameter sensitivity ------------------------------------------------------------------


def sensitivity(
    df: pd.DataFrame, param: str, first_n: int, by: str | Sequence[str] | None = None
) -> pd.DataFrame:
    """Mean return over the first ``first_n`` episodes, per setting, with a 95% interval.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.sweep` over ``param`` (and ``by``).
    param : str
        The swept hyperparameter on the x axis, e.g. ``"alpha"``.
    first_n : int
        Episodes averaged, counted from the first; at most the episodes run.
    by : str or sequence of str, optional
        Columns of the other swept hyperparameters (one line each), e.g. ``"n"``.

    Returns
    -------
    DataFrame
        One row per (``by``..., ``param``): ``mean``, ``low``, ``high`` over the runs
        (NaN if any run diverged within the first ``first_n`` episodes), ``runs`` and
        ``diverged`` (runs that diverged within them).
    """
    episodes = int(df["episode"].max()) + 1
    if not (isinstance(first_n, int) and 1 <= first_n <= episodes):
        raise ValueError(f"first_n must be an integer in 1..{episodes}; got {first_n!r}")
    keys = [*_keys(by), param]
    bounds = return_range(df["env_id"].iloc[0]) if "env_id" in df and len(df) else None
    head = df[df["episode"] < first_n]
    per_run = head.groupby([*keys, "run"], sort=True).agg(
        value=("return", lambda s: float(np.mean(s.to_numpy()))),
        diverged=("diverged", "any"),
    )
    rows = []
    for values, sub in per_run.groupby(level=keys, sort=True):
        values = values if isinstance(values, tuple) else (values,)
        k = int(sub["diverged"].sum())
        x = sub["value"].to_numpy()
        if k or len(x) == 0:
            mean = low = high = np.nan
        else:
            mean, low, high = mean_interval(x, bounds=bounds)[:3]
        rows.append(
            {
                **dict(zip(keys, values, strict=True)),
                "mean": mean,
                "low": low,
                "high": high,
                "runs": len(x),
                "diverged": k,
            }
        )
    return pd.DataFrame(rows)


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
    table = sensitivity(df, param, first_n, by)
    keys = _keys(by)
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


# -- tables ---------------------------------------------------------------------------------


def summarize(
    df: pd.DataFrame,
    by: str | Sequence[str] | None = None,
    *,
    window: int | None = None,
    target: float | None = None,
) -> pd.DataFrame:
    """Key numbers of each setting: early and late mean return, divergence, time to a target.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep`.
    by : str or sequence of str, optional
        Columns that tell settings apart.
    window : int, optional
        Episodes averaged at the start and at the end; default 10% of the episodes.
    target : float, optional
        A return to reach (e.g. 500 on CartPole); adds the runs reaching it and the
        median first episode on which they did.

    Returns
    -------
    DataFrame
        One row per setting: ``episodes``, ``runs``, ``diverged`` (runs),
        ``diverged_by`` (the latest episode on which one of them diverged, 1-based),
        ``first_mean``/``first_low``/``first_high`` and ``last_mean``/``last_low``/
        ``last_high`` (mean over runs of each run's mean return over the first/last
        ``window`` episodes, and its 95% t-interval clipped to the returns the
        environment can give; NaN if a run diverged), ``best_mean`` (highest
        mean-over-runs return of any episode before a divergence), ``best`` (highest
        return of any single episode), ``window``; with ``target``: ``reached`` (runs) and
        ``first_reach`` (median over those runs of the first such episode, 1-based),
        where the target is the best return there is (CartPole's 500) also
        ``converged`` (runs whose 10-episode mean return stays at least
        ``converged_floor``, the target less 1% of the return range, from some
        episode on) and ``converged_mean``/``_low``/``_high`` (the mean over runs of
        that episode, `rl687.measures.converged_episode`, with its 95% interval; a
        run that never converges counts as one episode after the last).
    """
    keys = _keys(by)
    rows = []
    for values, sub in _groups(df, keys):
        bounds = return_range(sub["env_id"].iloc[0]) if "env_id" in sub else None
        episodes = int(sub["episode"].max()) + 1
        w = window or max(1, episodes // 10)
        if not (isinstance(w, int) and 1 <= w <= episodes):
            raise ValueError(f"window must be an integer in 1..{episodes}; got {window!r}")
        d = divergence(sub)
        row = {
            **dict(zip(keys, values, strict=True)),
            "episodes": episodes,
            "runs": int(d["runs"].iloc[0]),
            "diverged": int(d["diverged"].iloc[0]),
            "diverged_by": float(d["last"].iloc[0]),
            "window": w,
        }
        for name, part in (
            ("first", sub[sub["episode"] < w]),
            ("last", sub[sub["episode"] >= episodes - w]),
        ):
            per_run = part.groupby("run")["return"].apply(lambda s: float(np.mean(s.to_numpy())))
            x = per_run.to_numpy()
            if np.all(np.isfinite(x)) and len(x):
                ci = mean_interval(x, bounds=bounds)
                row[f"{name}_mean"], row[f"{name}_low"], row[f"{name}_high"] = ci[:3]
            else:
                row[f"{name}_mean"] = row[f"{name}_low"] = row[f"{name}_high"] = np.nan
        stats, _ = _cut(curve_stats(sub))
        row["best_mean"] = float(stats["mean"].max()) if len(stats) else np.nan
        row["best"] = float(sub["return"].max()) if sub["return"].notna().any() else np.nan
        if target is not None:
            hits = sub[sub["return"] >= target].groupby("run")["episode"].min() + 1
            row["reached"] = len(hits)
            row["first_reach"] = float(np.median(hits.to_numpy())) if len(hits) else np.nan
            row["converged"] = 0
            row["converged_mean"] = row["converged_low"] = row["converged_high"] = np.nan
            row["converged_floor"] = np.nan
            if bounds is not None and np.isfinite(bounds).all() and target == bounds[1]:
                # a target that is the best return there is (CartPole's 500): converged
                # when the 10-episode mean stays within 1% of the return range of it
                g, _ = matrices(sub)
                tolerance = 0.01 * (bounds[1] - bounds[0])
                settled = converged_episode(
                    g, target, window=min(10, episodes), tolerance=tolerance
                )
                row["converged"] = int((settled <= episodes).sum())
                ci = mean_interval(settled, bounds=(1.0, episodes + 1.0))
                row["converged_mean"], row["converged_low"], row["converged_high"] = ci[:3]
                row["converged_floor"] = target - tolerance
        rows.append(row)
    return pd.DataFrame(rows)


def format_table(
    summary: pd.DataFrame, digits: int = 1, target: float | None = None
) -> pd.DataFrame:
    """Turn a `summarize` table into readable strings with a fixed number of decimals.

    Parameters
    ----------
    summary : DataFrame
        The result of `summarize`.
    digits : int
        Decimals of returns.
    target : float, optional
        The target given to `summarize`, for the column names.

    Returns
    -------
    DataFrame
        Strings only, so that the text is the same on every execution: a mean is
        written ``m [low, high]`` (the 95% interval), ``diverged`` where a run diverged.
    """
    fixed = (
        "episodes",
        "runs",
        "diverged",
        "diverged_by",
        "window",
        "first_mean",
        "first_low",
        "first_high",
        "last_mean",
        "last_low",
        "last_high",
        "best_mean",
        "best",
        "reached",
        "first_reach",
        "converged",
        "converged_mean",
        "converged_low",
        "converged_high",
        "converged_floor",
    )
    keys = [c for c in summary.columns if c not in fixed]
    out = pd.DataFrame(index=summary.index)
    for k in keys:
        if k == "algo":
            out["algorithm"] = [ALGO_NAMES.get(v, v) for v in summary[k]]
        else:
            out[param_text(k)] = [_format_value(v) for v in summary[k]]

    def mean_ci(m, lo, hi):
        return "diverged" if not np.isfinite(m) else _mean_ci_text(m, lo, hi, digits)

    def num(v):
        return "–" if not np.isfinite(v) else f"{v:.{digits}f}"

    w = summary["window"].tolist()
    same = len(set(w)) == 1
    first = f"first {w[0]} ep." if same else "first 10% ep."
    last = f"last {w[0]} ep." if same else "last 10% ep."
    for name, text in (("first", first), ("last", last)):
        out[f"mean return, {text}"] = [
            mean_ci(*v)
            for v in zip(
                summary[f"{name}_mean"],
                summary[f"{name}_low"],
                summary[f"{name}_high"],
                strict=True,
            )
        ]
    out["best mean return"] = [num(v) for v in summary["best_mean"]]
    out["diverged runs"] = [
        f"{d}/{r}" for d, r in zip(summary["diverged"], summary["runs"], strict=True)
    ]
    if "reached" in summary:
        t = _format_value(target) if target is not None else "target"
        out[f"runs reaching {t}"] = [
            f"{k}/{r}" for k, r in zip(summary["reached"], summary["runs"], strict=True)
        ]
        out[f"median first episode ≥ {t}"] = [
            "–" if not np.isfinite(v) else f"{v:.0f}" for v in summary["first_reach"]
        ]
    if "converged" in summary and summary["converged_floor"].notna().any():
        out["converged from episode (runs)"] = [
            f"{_mean_ci_text(m, lo, hi, 0)} ({k}/{r})"
            for m, lo, hi, k, r in zip(
                summary["converged_mean"],
                summary["converged_low"],
                summary["converged_high"],
                summary["converged"],
                summary["runs"],
                strict=True,
            )
        ]
    return out.reset_index(drop=True)


def _mean_ci_text(m: float, lo: float, hi: float, digits: int) -> str:
    """``m [lo, hi]``: a mean and its 95% interval (the mean alone if there is none)."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def describe(
    summary: pd.DataFrame,
    by: str | Sequence[str] | None = None,
    target: float | None = None,
    digits: int = 1,
) -> str:
    """Say in Markdown what a `summarize` table shows, one bullet per setting.

    Parameters
    ----------
    summary : DataFrame
        The result of `summarize`.
    by : str or sequence of str, optional
        The columns that tell its settings apart (as given to `summarize`).
    target : float, optional
        The target given to `summarize`.
    digits : int
        Decimals of returns.

    Returns
    -------
    str
        A bullet list (CommonMark), then which setting has the highest mean return
        over the last episodes, if there is more than one.
    """
    keys = _keys(by)
    lines = []
    for _, row in summary.iterrows():
        name = setting_name(keys, [row[k] for k in keys]) if keys else "This setting"
        runs, k, w = int(row["runs"]), int(row["diverged"]), int(row["window"])
        if k == runs:
            lines.append(
                f"- **{name}**: every run diverged, the last one by episode "
                f"{int(row['diverged_by'])}."
            )
            continue
        parts = []
        if np.isfinite(row["last_mean"]):
            parts.append(
                f"mean return over the last {w} episodes "
                f"{_mean_ci_text(row['last_mean'], row['last_low'], row['last_high'], digits)} "
                f"(first {w}: "
                f"{_mean_ci_text(row['first_mean'], row['first_low'], row['first_high'], digits)})"
            )
        parts.append(f"best single episode {row['best']:.{digits}f}")
        if target is not None and "reached" in row:
            t = _format_value(target)
            if int(row["reached"]):
                parts.append(
                    f"{int(row['reached'])}/{runs} runs reached {t}, at a median episode of "
                    f"{row['first_reach']:.0f}"
                )
            else:
                parts.append(f"no run reached {t}")
            if int(row["converged"]):
                since = _mean_ci_text(
                    row["converged_mean"], row["converged_low"], row["converged_high"], 0
                )
                parts.append(
                    f"the 10-episode mean stays at {row['converged_floor']:g} or more from "
                    f"episode {since} "
                    f"on ({int(row['converged'])}/{runs} runs; a run that never does counts as "
                    f"episode {int(row['episodes']) + 1})"
                )
        if k:
            parts.append(f"{k}/{runs} runs diverged, the last by episode {int(row['diverged_by'])}")
        lines.append(f"- **{name}**: " + "; ".join(parts) + ".")
    ranked = summary[np.isfinite(summary["last_mean"].to_numpy(dtype=float))]
    if keys and len(ranked) > 1:
        # Compared as shown: settings that print the same mean share the first place.
        shown = ranked["last_mean"].round(digits)
        top = ranked[shown == shown.max()]
        names = [f"**{setting_name(keys, [row[k] for k in keys])}**" for _, row in top.iterrows()]
        lines.append("")
        if len(top) == len(ranked):
            some = "" if len(ranked) == len(summary) else " without a diverged run"
            which = f"Every setting{some}"
            lines.append(f"{which} ends with the same mean return over the last episodes.")
        elif len(top) > 1:
            lines.append(
                "The highest mean return over the last episodes is shared by "
                + ", ".join(names[:-1])
                + f" and {names[-1]}."
            )
        else:
            lines.append(f"The highest mean return over the last episodes is that of {names[0]}.")
    return "\n".join(lines)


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
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("0.6")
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
