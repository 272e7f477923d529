r"""Statistics of a results table: curves over episodes and summaries of each setting.

The tidy results table of `rl687.run` / `rl687.sweep` has one row per episode of
each run (``run``, ``episode``, ``return``, ``diverged``, and a column per swept
hyperparameter). A run that diverged has no return from its divergence episode on
(NaN). Over it, with the intervals of `rl687.analysis.intervals`:

- `curve_stats`, the mean over runs at each episode with its 95% t-interval, and
  `until_divergence`, which cuts such a curve where its first run diverged;
- `divergence`, which runs of each setting diverged and when;
- `cumsum_per_run` and `trailing_mean_per_run`, a run's running sum and trailing
  mean of a column;
- `sensitivity`, the mean return over the first episodes of each setting of a
  sweep, with its interval;
- `by_columns` and `groups`, the columns that tell settings apart and the rows of
  each setting.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
import pandas as pd

from rl687.analysis.intervals import mean_interval, t_quantile

__all__ = [
    "by_columns",
    "cumsum_per_run",
    "curve_stats",
    "divergence",
    "groups",
    "sensitivity",
    "trailing_mean_per_run",
    "until_divergence",
]


def by_columns(by: str | Sequence[str] | None) -> list[str]:
    """The columns that tell settings apart, as a list (``None``: none, one setting).

    Examples
    --------
    >>> from rl687.analysis.curves import by_columns
    >>> by_columns("alpha"), by_columns(["alpha", "n"]), by_columns(None)
    (['alpha'], ['alpha', 'n'], [])
    """
    if by is None:
        return []
    return [by] if isinstance(by, str) else list(by)


def groups(
    df: pd.DataFrame, by: str | Sequence[str] | None
) -> Iterator[tuple[tuple, pd.DataFrame]]:
    """Yield ``(values, frame)`` per setting, in sorted order; one group if ``by`` is None.

    Examples
    --------
    >>> import pandas as pd
    >>> from rl687.analysis.curves import groups
    >>> df = pd.DataFrame({"alpha": [0.2, 0.1, 0.2], "return": [1.0, 2.0, 3.0]})
    >>> [(values, len(frame)) for values, frame in groups(df, "alpha")]
    [((0.1,), 1), ((0.2,), 2)]
    """
    keys = by_columns(by)
    if not keys:
        yield (), df
        return
    for values, sub in df.groupby(keys, sort=True):
        yield (values if isinstance(values, tuple) else (values,)), sub


def _half_width(std: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Half-width of the 95% t-interval; NaN where fewer than two values."""
    count = np.asarray(count, dtype=int)
    quantile = {c: t_quantile(int(c) - 1) for c in np.unique(count[count >= 2])}
    t = np.array([quantile.get(c, np.nan) for c in count], dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return t * np.asarray(std, dtype=float) / np.sqrt(count)


def curve_stats(
    df: pd.DataFrame, by: str | Sequence[str] | None = None, value: str = "return"
) -> pd.DataFrame:
    r"""Mean over runs and 95% t-interval of ``value`` at each episode of each setting.

    .. math:: \bar x \pm t_{0.975,\,m-1} \, s / \sqrt m ,

    ``m`` the runs with a finite value at that episode and ``s`` their sample
    standard deviation.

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

    Examples
    --------
    >>> import numpy as np
    >>> import pandas as pd
    >>> df = pd.DataFrame({
    ...     "run": [0, 0, 1, 1],
    ...     "episode": [0, 1, 0, 1],
    ...     "return": [10.0, 20.0, 14.0, np.nan],
    ...     "diverged": [False, False, False, True],
    ... })
    >>> from rl687.analysis.curves import curve_stats
    >>> curve_stats(df).round(2)
       episode  mean    low   high  runs  alive
    0        0  12.0 -13.41  37.41     2      2
    1        1  20.0    NaN    NaN     2      1
    """
    keys = by_columns(by)
    grouped = df.groupby([*keys, "episode"], sort=True)[value]
    out = grouped.agg(["mean", "std", "count", "size"]).reset_index()
    out = out.rename(columns={"count": "alive", "size": "runs"})
    half = _half_width(out["std"].to_numpy(), out["alive"].to_numpy())
    out["low"] = out["mean"] - half
    out["high"] = out["mean"] + half
    return out[[*keys, "episode", "mean", "low", "high", "runs", "alive"]]


def until_divergence(curve: pd.DataFrame) -> tuple[pd.DataFrame, int | None]:
    """Cut a `curve_stats` table of one setting where its first run diverged.

    A mean over the surviving runs alone would be biased towards the runs that
    happened to survive, so a curve stops at the first episode with a diverged run.

    Returns
    -------
    (DataFrame, int or None)
        The rows of the episodes before it, and that episode (0-based; None if no
        run diverged).

    Examples
    --------
    >>> import numpy as np
    >>> import pandas as pd
    >>> df = pd.DataFrame({
    ...     "run": [0, 0, 1, 1],
    ...     "episode": [0, 1, 0, 1],
    ...     "return": [10.0, 20.0, 14.0, np.nan],
    ...     "diverged": [False, False, False, True],
    ... })
    >>> from rl687.analysis.curves import curve_stats, until_divergence
    >>> before, first = until_divergence(curve_stats(df))
    >>> before["episode"].tolist(), first
    ([0], 1)
    """
    broken = curve.index[curve["alive"].to_numpy() < curve["runs"].to_numpy()]
    if len(broken) == 0:
        return curve, None
    first = int(curve.loc[broken[0], "episode"])
    return curve[curve["episode"] < first], first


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

    Examples
    --------
    >>> import numpy as np
    >>> import pandas as pd
    >>> df = pd.DataFrame({
    ...     "run": [0, 0, 1, 1],
    ...     "episode": [0, 1, 0, 1],
    ...     "return": [10.0, 20.0, 14.0, np.nan],
    ...     "diverged": [False, False, False, True],
    ... })
    >>> from rl687.analysis.curves import divergence
    >>> divergence(df)
       runs  diverged  first  last
    0     2         1    2.0   2.0
    """
    keys = by_columns(by)
    rows = []
    for values, sub in groups(df, keys):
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


def cumsum_per_run(df: pd.DataFrame, column: str) -> pd.Series:
    r"""Sum ``column`` over the episodes of each run, cumulatively; NaN from a divergence on.

    .. math:: C_e = \sum_{i=1}^{e} x_i

    Returns
    -------
    Series
        Aligned with ``df``'s index.

    Examples
    --------
    >>> import numpy as np
    >>> import pandas as pd
    >>> df = pd.DataFrame({
    ...     "run": [0, 0, 1, 1],
    ...     "episode": [0, 1, 0, 1],
    ...     "return": [10.0, 20.0, 14.0, np.nan],
    ...     "diverged": [False, False, False, True],
    ... })
    >>> from rl687.analysis.curves import cumsum_per_run
    >>> cumsum_per_run(df, "return").tolist()
    [10.0, 30.0, 14.0, nan]
    """
    ordered = df.sort_values(["run", "episode"], kind="stable")
    values = ordered[column].to_numpy(dtype=float).copy()
    values[ordered["diverged"].to_numpy()] = np.nan
    out = np.empty_like(values)
    for idx in ordered.groupby("run", sort=False).indices.values():
        out[idx] = np.cumsum(values[idx])
    return pd.Series(out, index=ordered.index).reindex(df.index)


def trailing_mean_per_run(df: pd.DataFrame, column: str, window: int) -> pd.Series:
    r"""Mean of ``column`` over each run's last ``window`` episodes; NaN from a divergence on.

    .. math:: \bar x_e = (C_e - C_{e-w}) / \min(e, w),

    ``C`` the running sum (`cumsum_per_run`), ``C_e = 0`` for ``e <= 0``.

    Raises
    ------
    ValueError
        If ``window`` is not an integer >= 1 (named ``smooth``, as the figures call it).

    Examples
    --------
    >>> import numpy as np
    >>> import pandas as pd
    >>> df = pd.DataFrame({
    ...     "run": [0, 0, 1, 1],
    ...     "episode": [0, 1, 0, 1],
    ...     "return": [10.0, 20.0, 14.0, np.nan],
    ...     "diverged": [False, False, False, True],
    ... })
    >>> from rl687.analysis.curves import trailing_mean_per_run
    >>> trailing_mean_per_run(df, "return", window=2).tolist()
    [10.0, 15.0, 14.0, nan]
    """
    if not (isinstance(window, int) and window >= 1):
        raise ValueError(f"smooth must be an integer >= 1; got {window!r}")
    total = cumsum_per_run(df, column)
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


def sensitivity(
    df: pd.DataFrame,
    param: str,
    first_n: int,
    by: str | Sequence[str] | None = None,
    bounds: tuple[float, float] | None = None,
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
    bounds : (low, high), optional
        The range a return can take, to which each interval is clipped.

    Returns
    -------
    DataFrame
        One row per (``by``..., ``param``): ``mean``, ``low``, ``high`` over the runs
        (NaN if any run diverged within the first ``first_n`` episodes), ``runs`` and
        ``diverged`` (runs that diverged within them).

    Examples
    --------
    Two step sizes, two runs each; a run at α = 0.2 diverged in its second episode:

    >>> import numpy as np
    >>> import pandas as pd
    >>> from rl687.analysis.curves import sensitivity
    >>> df = pd.DataFrame({
    ...     "alpha": [0.1] * 4 + [0.2] * 4,
    ...     "run": [0, 0, 1, 1] * 2,
    ...     "episode": [0, 1] * 4,
    ...     "return": [10.0, 20.0, 12.0, 22.0, 30.0, 40.0, 30.0, np.nan],
    ...     "diverged": [False] * 7 + [True],
    ... })
    >>> sensitivity(df, "alpha", first_n=2).round(2)
       alpha  mean   low   high  runs  diverged
    0    0.1  16.0  3.29  28.71     2         0
    1    0.2   NaN   NaN    NaN     2         1
    """
    episodes = int(df["episode"].max()) + 1
    if not (isinstance(first_n, int) and 1 <= first_n <= episodes):
        raise ValueError(f"first_n must be an integer in 1..{episodes}; got {first_n!r}")
    keys = [*by_columns(by), param]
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
