"""The report's tables: a setting's key numbers, as numbers, as text and in words.

`summarize` computes one row of numbers per setting of a results table (the mean
return over the first and last episodes with 95% intervals, divergence, when a
target return is first reached and where the curve converges to it);
`format_table` writes it as strings, `describe` says it in Markdown.
`sensitivity_grid` lays out a sweep's `rl687.analysis.curves.sensitivity` as a grid, and
`compare_last` sets two algorithms' last episodes side by side.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from rl687.analysis import survival
from rl687.analysis.curves import (
    by_columns,
    curve_stats,
    divergence,
    groups,
    sensitivity,
    until_divergence,
)
from rl687.analysis.intervals import (
    difference_interval,
    mean_interval,
    probability_of_improvement,
)
from rl687.analysis.measures import (
    converged_episode,
    final_mean,
    first_reaching,
    matrices,
)
from rl687.envs import specs
from rl687.report.names import (
    algo_abbreviation,
    algo_label,
    algo_subject,
    format_value,
    mean_ci_text,
    param_text,
    setting_name,
)

__all__ = ["compare_last", "describe", "format_table", "sensitivity_grid", "summarize"]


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
        ``first_reach``/``_low``/``_high`` (the Kaplan–Meier median over all the runs of
        the first such episode, 1-based, with its 95% interval: a run that never reached
        it is censored, not averaged, `rl687.analysis.survival.median_time`; ``inf`` when
        more than half never did), where the target is the best return there is
        (CartPole's 500) also ``converged`` (runs whose 10-episode mean return stays at
        least ``converged_floor``, the target less 1% of the return range, from some
        episode on) and ``converged_median``/``_low``/``_high`` (the Kaplan–Meier median
        of that episode, `rl687.analysis.measures.converged_episode`, censored the same
        way).
    """
    keys = by_columns(by)
    rows = []
    for values, sub in groups(df, keys):
        bounds = specs.get(sub["env_id"].iloc[0]).return_range() if "env_id" in sub else None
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
        curve, _ = until_divergence(curve_stats(sub))
        row["best_mean"] = float(curve["mean"].max()) if len(curve) else np.nan
        row["best"] = float(sub["return"].max()) if sub["return"].notna().any() else np.nan
        if target is not None:
            g, _ = matrices(sub)
            first = survival.times(first_reaching(g, target), never=episodes)
            row["reached"] = int(np.isfinite(first).sum())
            km = survival.median_time(first)
            row["first_reach"], row["first_reach_low"], row["first_reach_high"] = km[:3]
            row["converged"] = 0
            row["converged_median"] = row["converged_low"] = row["converged_high"] = np.nan
            row["converged_floor"] = np.nan
            if bounds is not None and np.isfinite(bounds).all() and target == bounds[1]:
                # a target that is the best return there is (CartPole's 500): converged
                # when the 10-episode mean stays within 1% of the return range of it
                tolerance = 0.01 * (bounds[1] - bounds[0])
                settled = converged_episode(
                    g, target, window=min(10, episodes), tolerance=tolerance
                )
                settled = survival.times(settled, never=episodes)
                row["converged"] = int(np.isfinite(settled).sum())
                km = survival.median_time(settled)
                row["converged_median"], row["converged_low"], row["converged_high"] = km[:3]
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
        "first_reach_low",
        "first_reach_high",
        "converged",
        "converged_median",
        "converged_low",
        "converged_high",
        "converged_floor",
    )
    keys = [c for c in summary.columns if c not in fixed]
    out = pd.DataFrame(index=summary.index)
    for k in keys:
        if k == "algo":
            out["algorithm"] = [algo_label(v) for v in summary[k]]
        else:
            out[param_text(k)] = [format_value(v) for v in summary[k]]

    def mean_ci(m, lo, hi):
        return "diverged" if not np.isfinite(m) else mean_ci_text(m, lo, hi, digits)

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
        t = format_value(target) if target is not None else "target"
        out[f"runs reaching {t}"] = [
            f"{k}/{r}" for k, r in zip(summary["reached"], summary["runs"], strict=True)
        ]
        out[f"median first episode ≥ {t}"] = [
            median_text(m, lo, hi)
            for m, lo, hi in zip(
                summary["first_reach"],
                summary["first_reach_low"],
                summary["first_reach_high"],
                strict=True,
            )
        ]
    if "converged" in summary and summary["converged_floor"].notna().any():
        out["median converged from episode (runs)"] = [
            f"{median_text(m, lo, hi)} ({k}/{r})"
            for m, lo, hi, k, r in zip(
                summary["converged_median"],
                summary["converged_low"],
                summary["converged_high"],
                summary["converged"],
                summary["runs"],
                strict=True,
            )
        ]
    return out.reset_index(drop=True)


def median_text(m: float, lo: float, hi: float) -> str:
    """A Kaplan–Meier median episode and its 95% interval, e.g. ``31 [20, 45]``.

    ``later`` for an upper end the runs do not show; ``–`` when more than half the runs
    never got there (the median is undefined).
    """
    if not np.isfinite(m):
        return "–"
    high = f"{hi:.0f}" if np.isfinite(hi) else "later"
    return f"{m:.0f} [{lo:.0f}, {high}]"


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
    keys = by_columns(by)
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
                f"{mean_ci_text(row['last_mean'], row['last_low'], row['last_high'], digits)} "
                f"(first {w}: "
                f"{mean_ci_text(row['first_mean'], row['first_low'], row['first_high'], digits)})"
            )
        parts.append(f"best single episode {row['best']:.{digits}f}")
        if target is not None and "reached" in row:
            t = format_value(target)
            reached = int(row["reached"])
            if reached:
                median = median_text(
                    row["first_reach"], row["first_reach_low"], row["first_reach_high"]
                )
                parts.append(
                    f"{reached}/{runs} runs reached {t}, at a median episode of {median}"
                    + (f" ({runs - reached} never did)" if reached < runs else "")
                )
            else:
                parts.append(f"no run reached {t}")
            if int(row["converged"]):
                since = median_text(
                    row["converged_median"], row["converged_low"], row["converged_high"]
                )
                parts.append(
                    f"the 10-episode mean stays at {row['converged_floor']:g} or more from a "
                    f"median episode of {since} "
                    f"on ({int(row['converged'])}/{runs} runs; a run that never does is "
                    "censored at the last episode, not counted as a time)"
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


def sensitivity_grid(df: pd.DataFrame, param: str, first_n: int, by: str) -> pd.DataFrame:
    """The mean return over the first episodes of a two-way sweep, as a grid of strings.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.sweep` over ``param`` and ``by``.
    param : str
        The hyperparameter of the columns, e.g. ``"alpha"``.
    first_n : int
        Episodes averaged, counted from the first.
    by : str
        The hyperparameter of the rows, e.g. ``"n"``.

    Returns
    -------
    DataFrame
        A ``by`` column, then one column per value of ``param`` (``α = 0.001``): the
        mean over runs with its 95% interval, ``m [low, high]``, or ``diverged (k/m)``
        where k of the m runs diverged within the first ``first_n`` episodes.
    """
    table = sensitivity(df, param, first_n, by=by, bounds=_bounds(df))
    cells = [
        f"diverged ({row.diverged}/{row.runs})"
        if row.diverged
        else f"{row.mean:.1f} [{row.low:.1f}, {row.high:.1f}]"
        for row in table.itertuples()
    ]
    grid = table.assign(value=cells).pivot(index=by, columns=param, values="value")
    grid.columns = [f"{param_text(param)} = {a:g}" for a in grid.columns]
    return grid.reset_index()


def _last_cell(v: np.ndarray) -> str:
    if not np.all(np.isfinite(v)):
        return "diverged"
    ci = mean_interval(v)
    return mean_ci_text(ci.estimate, ci.low, ci.high, 1)


def _bounds(df: pd.DataFrame) -> tuple[float, float] | None:
    """The range of a return in the environment of ``df``'s first row (None: no rows)."""
    return specs.get(df["env_id"].iloc[0]).return_range() if "env_id" in df and len(df) else None


def compare_last(
    pairs: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]],
    last: int,
    *,
    algos: tuple[str, str],
) -> tuple[pd.DataFrame, str]:
    r"""Compare two settings by each run's mean return over its last ``last`` episodes.

    Per setting, the mean over runs with its 95% t-interval
    (`rl687.analysis.intervals.mean_interval`); then the difference of the two means with
    Welch's interval (`rl687.analysis.intervals.difference_interval`) and the probability that
    a run of the first ends higher than a run of the second
    (`rl687.analysis.intervals.probability_of_improvement`, Agarwal et al., 2021). A
    difference whose interval excludes 0 is stated as one.

    Parameters
    ----------
    pairs : mapping of str to (DataFrame, DataFrame)
        For each row of the table (e.g. an environment's name), the rows of
        `rl687.run` of the first and of the second setting.
    last : int
        Episodes at the end of each run averaged; at most the episodes of either.
    algos : (str, str)
        The two settings' algorithms, named by their labels in the columns, by their
        abbreviations in the difference's columns and as the subject of a sentence
        (``the actor-critic ends higher``) by `rl687.report.names`.

    Returns
    -------
    (DataFrame, str)
        The table (strings), and a Markdown bullet per row saying which ends higher.
    """
    names = tuple(algo_label(a) for a in algos)
    short = tuple(algo_abbreviation(a) for a in algos)
    subjects = tuple(algo_subject(a) for a in algos)
    rows, verdicts = [], []
    for label, (a, b) in pairs.items():
        x = final_mean(matrices(a)[0], last)
        y = final_mean(matrices(b)[0], last)
        runs = int(a["run"].nunique())
        cells = {}
        for name, v, df in ((names[0], x, a), (names[1], y, b)):
            cells[name] = _last_cell(v)
            cells[f"{name} episodes"] = str(int(df["episode"].max()) + 1)
        diff = f"{short[0]} − {short[1]}"
        if np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and min(len(x), len(y)) > 1:
            d = difference_interval(x, y)
            p = probability_of_improvement(x, y)
            cells[diff] = f"{d.estimate:.1f} [{d.low:.1f}, {d.high:.1f}]"
            cells[f"P({short[0]} run > {short[1]} run)"] = f"{p:.2f}"
            if d.low > 0 or d.high < 0:
                better = subjects[0] if d.estimate > 0 else subjects[1]
                lo, hi = sorted((abs(d.low), abs(d.high)))
                verdicts.append(
                    f"- {label}: {better} ends higher, by {abs(d.estimate):.1f} "
                    f"(95% interval {lo:.1f} to {hi:.1f}; {runs} runs each)."
                )
            else:
                verdicts.append(
                    f"- {label}: no difference beyond the spread between "
                    f"runs (the interval {d.low:.1f} to {d.high:.1f} contains 0; {runs} runs each)."
                )
        else:
            cells[diff] = "–"
            verdicts.append(f"- {label}: not compared, a run diverged or too few runs.")
        rows.append({"environment": label, **cells})
    return pd.DataFrame(rows), "\n".join(verdicts)
