r"""Statistics over independent runs: intervals that say how sure a number is.

Every number the report states is an aggregate over ``m`` independent runs (one
value per run: a run's mean return over its last episodes, the first episode on
which it reached a return, ...). This module turns such per-run values into an
estimate with a 95% interval, and compares two settings. It follows the advice of
Agarwal et al. (2021), *Deep reinforcement learning at the edge of the statistical
precipice* (NeurIPS): report intervals, not point estimates; prefer the
interquartile mean to the median for few runs; compare settings by the probability
of improvement. (Their library, rliable, is not used: it draws from NumPy's global
generator, so its intervals are not reproducible from a seed.)

The intervals:

- `mean_interval`: Student's t interval of a mean,
  :math:`\bar x \pm t_{0.975,\,m-1}\, s/\sqrt m`, exact for normal data and the
  usual choice for a handful of runs;
- `bootstrap_interval`: the percentile bootstrap of any statistic, from a seeded
  `numpy.random.Generator`, so that the same data and seed give the same interval
  bit for bit; `stratified_bootstrap_interval` resamples runs within each setting;
- `proportion_interval`: the Clopper-Pearson (exact binomial) interval of a
  fraction of runs, e.g. of runs that diverged;
- `difference_interval`: Welch's t interval of a difference of two means.

Every interval can be given the range its quantity can take (``bounds``); it is
clipped to it, so a mean return of CartPole is never said to reach above 500.
A clipped interval says so (`Interval.clipped`).

The same intervals over the tidy results table of `rl687.run` / `rl687.sweep`
(one row per episode): `curve_stats`, the mean over runs at each episode with
its interval; `divergence`, which runs diverged and when; `cumsum_per_run` and
`trailing_mean_per_run`, a run's running sum and trailing mean of a column; and
`sensitivity`, the mean return over the first episodes of each setting of a
sweep. A run that diverged has no return from its divergence episode on (NaN).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy import special as _special

from rl687.analysis.measures import return_range

__all__ = [
    "CONFIDENCE",
    "Interval",
    "bootstrap_interval",
    "by_columns",
    "cumsum_per_run",
    "curve_stats",
    "difference_interval",
    "divergence",
    "groups",
    "iqm",
    "mean_interval",
    "probability_of_improvement",
    "probability_of_improvement_interval",
    "proportion_interval",
    "sensitivity",
    "stratified_bootstrap_interval",
    "t_quantile",
    "trailing_mean_per_run",
    "until_divergence",
]

#: The confidence level of every interval of the report.
CONFIDENCE = 0.95

#: Bootstrap resamples: enough that the interval's ends move by well under 1% of
#: its width from one seed to another.
RESAMPLES = 10_000


class Interval(NamedTuple):
    """An estimate with its interval.

    Attributes
    ----------
    estimate : float
        The statistic on the data (NaN if there are no values).
    low, high : float
        The ends of the interval (NaN if it is undefined, e.g. one value only).
    n : int
        How many values (runs) it rests on.
    method : str
        How the interval was made: ``"t"``, ``"bootstrap"``, ``"clopper-pearson"``,
        ``"welch"`` or ``"exact"`` (no sampling: low = high = estimate).
    clipped : bool
        Whether an end was moved to the range the quantity can take.

    Examples
    --------
    >>> from rl687.analysis.stats import Interval
    >>> interval = Interval(2.0, 1.0, 3.0, n=5, method="t")
    >>> interval.contains(3.0), interval.contains(3.5), interval.clipped
    (True, False, False)
    """

    estimate: float
    low: float
    high: float
    n: int
    method: str
    clipped: bool = False

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the closed interval."""
        return bool(self.low <= value <= self.high)


def _values(x: Sequence[float] | np.ndarray, name: str = "x") -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional; got shape {arr.shape}")
    if np.isnan(arr).any():
        raise ValueError(f"{name} must not contain NaN; drop or replace missing runs first")
    return arr


def _clip(estimate: float, low: float, high: float, n: int, method: str, bounds) -> Interval:
    estimate, low, high = float(estimate), float(low), float(high)
    if bounds is None:
        return Interval(estimate, low, high, n, method, False)
    lo, hi = bounds
    new_low = low if not np.isfinite(low) else max(low, lo)
    new_high = high if not np.isfinite(high) else min(high, hi)
    clipped = bool(new_low != low or new_high != high)
    return Interval(estimate, new_low, new_high, n, method, clipped)


def _check_confidence(confidence: float) -> None:
    if not (isinstance(confidence, float) and 0.0 < confidence < 1.0):
        raise ValueError(f"confidence must be a float in (0, 1); got {confidence!r}")


def t_quantile(dof: int, confidence: float = CONFIDENCE) -> float:
    r"""Return the two-sided quantile :math:`t_{(1+c)/2,\,\nu}` of Student's t.

    Parameters
    ----------
    dof : int
        Degrees of freedom ν, at least 1.
    confidence : float
        The interval's confidence c.

    Returns
    -------
    float

    Examples
    --------
    >>> from rl687.analysis.stats import t_quantile
    >>> round(t_quantile(4), 4), round(t_quantile(4, confidence=0.99), 4)
    (2.7764, 4.6041)
    """
    if not (isinstance(dof, int | np.integer) and dof >= 1):
        raise ValueError(f"dof must be an integer >= 1; got {dof!r}")
    _check_confidence(confidence)
    return float(_special.stdtrit(dof, 0.5 + confidence / 2))


def mean_interval(
    x: Sequence[float] | np.ndarray,
    *,
    confidence: float = CONFIDENCE,
    bounds: tuple[float, float] | None = None,
) -> Interval:
    r"""Return the mean of ``x`` with its Student's t interval.

    .. math:: \bar x \pm t_{(1+c)/2,\, m-1}\, s / \sqrt m

    with ``s`` the sample standard deviation of the ``m`` values. With one value
    the interval is undefined (NaN); with values that are all equal it is a point.

    Parameters
    ----------
    x : array_like(float, ndim=1)
        One value per run.
    confidence : float
        Confidence c of the interval.
    bounds : (float, float), optional
        The range the quantity can take; the interval is clipped to it.

    Returns
    -------
    Interval

    Examples
    --------
    >>> from rl687.analysis.stats import mean_interval
    >>> interval = mean_interval([1.0, 2.0, 3.0, 4.0, 5.0])
    >>> [round(x, 4) for x in interval[:3]], interval.n
    ([3.0, 1.0368, 4.9632], 5)

    CartPole's returns reach 500 at most, and so does their interval:

    >>> interval = mean_interval([490.0, 500.0, 500.0], bounds=(0.0, 500.0))
    >>> round(interval.low, 2), interval.high, interval.clipped
    (482.32, 500.0, True)
    """
    arr = _values(x)
    _check_confidence(confidence)
    m = len(arr)
    if m == 0:
        return Interval(np.nan, np.nan, np.nan, 0, "t")
    mean = float(np.mean(arr))
    if m == 1:
        return _clip(mean, np.nan, np.nan, 1, "t", bounds)
    half = t_quantile(m - 1, confidence) * float(np.std(arr, ddof=1)) / np.sqrt(m)
    return _clip(mean, mean - half, mean + half, m, "t", bounds)


def _generator(seed: int | np.random.Generator) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if not (isinstance(seed, int | np.integer) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0 or a numpy Generator; got {seed!r}")
    return np.random.default_rng(seed)


def bootstrap_interval(
    x: Sequence[float] | np.ndarray,
    statistic: Callable[[np.ndarray], float] = np.mean,
    *,
    confidence: float = CONFIDENCE,
    resamples: int = RESAMPLES,
    seed: int | np.random.Generator = 0,
    bounds: tuple[float, float] | None = None,
) -> Interval:
    """Return ``statistic(x)`` with its percentile bootstrap interval.

    The ``m`` values are resampled with replacement ``resamples`` times from
    ``numpy.random.default_rng(seed)``; the interval runs between the
    ``(1 - c)/2`` and ``(1 + c)/2`` quantiles of the statistic over the resamples
    (Efron & Tibshirani, 1993, ch. 13). It never leaves the range of the statistic
    on the data's own values.

    Parameters
    ----------
    x : array_like(float, ndim=1)
        One value per run.
    statistic : callable
        Maps a 1-d array to a number; it is also given a 2-d array of resamples
        with ``axis=-1`` when it accepts ``axis`` (as NumPy's reductions do).
    confidence : float
    resamples : int
    seed : int or numpy.random.Generator
    bounds : (float, float), optional

    Returns
    -------
    Interval

    Examples
    --------
    The same values and seed give the same interval, bit for bit:

    >>> from rl687.analysis.stats import bootstrap_interval, iqm
    >>> bootstrap_interval([1.0, 2.0, 3.0, 4.0, 10.0], seed=0)
    Interval(estimate=4.0, low=1.8, high=7.0, n=5, method='bootstrap', clipped=False)
    >>> bootstrap_interval([1.0, 2.0, 3.0, 4.0, 10.0], iqm, seed=0)[:3]
    (3.0, 1.3333333333333333, 8.0)
    """
    arr = _values(x)
    vector = _vectorised(statistic)
    return _bootstrap(
        [arr],
        lambda g: statistic(g[0]),
        None if vector is None else (lambda g: vector(g[0])),
        confidence,
        resamples,
        seed,
        bounds,
    )


def _vectorised(statistic) -> Callable[[np.ndarray], np.ndarray] | None:
    """``statistic`` over the rows of a 2-d array, if it takes ``axis`` as NumPy's do."""
    try:
        probe = statistic(np.zeros((2, 3)), axis=-1)
    except TypeError:
        return None
    if np.shape(probe) != (2,):
        return None
    return lambda a: statistic(a, axis=-1)


def stratified_bootstrap_interval(
    groups: Sequence[Sequence[float] | np.ndarray],
    statistic: Callable[[list[np.ndarray]], float],
    *,
    confidence: float = CONFIDENCE,
    resamples: int = RESAMPLES,
    seed: int | np.random.Generator = 0,
    bounds: tuple[float, float] | None = None,
) -> Interval:
    """Return ``statistic(groups)`` with a bootstrap interval that resamples within groups.

    Each group (the runs of one setting or one environment) is resampled with
    replacement on its own, keeping its size, as Agarwal et al. (2021) do across
    tasks; the statistic is computed on the resampled groups together.

    Parameters
    ----------
    groups : sequence of array_like(float, ndim=1)
        The values of each stratum.
    statistic : callable
        Maps a list of 1-d arrays (one per group) to a number.
    confidence, resamples, seed, bounds
        As in `bootstrap_interval`.

    Returns
    -------
    Interval
        ``n`` is the number of values over all groups.

    Examples
    --------
    The mean of two settings' means, the three runs of one and the two of the other
    each resampled among themselves:

    >>> import numpy as np
    >>> from rl687.analysis.stats import stratified_bootstrap_interval
    >>> def mean_of_means(groups):
    ...     return np.mean([np.mean(g) for g in groups])
    >>> groups = [[1.0, 2.0, 3.0], [10.0, 20.0]]
    >>> stratified_bootstrap_interval(groups, mean_of_means, seed=0)[:4]
    (8.5, 5.666666666666667, 11.333333333333334, 5)
    """
    arrays = [_values(g, f"groups[{i}]") for i, g in enumerate(groups)]
    return _bootstrap(arrays, statistic, None, confidence, resamples, seed, bounds)


def _bootstrap(arrays, statistic, vector, confidence, resamples, seed, bounds) -> Interval:
    _check_confidence(confidence)
    if not (isinstance(resamples, int) and resamples >= 100):
        raise ValueError(f"resamples must be an integer >= 100; got {resamples!r}")
    n = sum(len(a) for a in arrays)
    if any(len(a) == 0 for a in arrays):
        return Interval(np.nan, np.nan, np.nan, n, "bootstrap")
    rng = _generator(seed)
    estimate = float(statistic(arrays))
    draws = [a[rng.integers(0, len(a), size=(resamples, len(a)))] for a in arrays]
    if vector is not None:
        values = np.asarray(vector(draws), dtype=float)
    else:
        values = np.array([statistic([d[i] for d in draws]) for i in range(resamples)])
    alpha = (1 - confidence) / 2
    low, high = np.quantile(values, [alpha, 1 - alpha])
    return _clip(estimate, float(low), float(high), n, "bootstrap", bounds)


def iqm(x: Sequence[float] | np.ndarray, axis: int | None = None) -> float | np.ndarray:
    """Return the interquartile mean: the mean of the middle 50% of the values.

    As ``scipy.stats.trim_mean(x, 0.25)``: a quarter of the values is cut from each
    end (rounding the count down). More robust than the mean to one odd run, and
    less noisy than the median (Agarwal et al., 2021, sec. 4).

    Parameters
    ----------
    x : array_like(float)
    axis : int, optional
        Axis along which to compute it (default: over all values).

    Examples
    --------
    >>> from rl687.analysis.stats import iqm
    >>> iqm([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 100.0])  # of 3, 4, 5 and 6
    4.5
    >>> iqm([[1.0, 2.0, 3.0, 4.0], [0.0, 0.0, 8.0, 9.0]], axis=1)
    array([2.5, 4. ])
    """
    arr = np.asarray(x, dtype=float)
    if axis is None:
        return float(_trim_mean(arr.ravel(), 0.25, 0))
    return _trim_mean(arr, 0.25, axis)


def _trim_mean(a: np.ndarray, cut: float, axis: int) -> float | np.ndarray:
    """``scipy.stats.trim_mean(a, cut, axis)``, computed as it does, so the same bits.

    ``int(cut · m)`` values are cut from each end along ``axis`` (found with
    `numpy.partition`, as scipy does) and the rest are averaged in their partitioned
    order. Written here so that the report's pages need not import scipy.stats.
    """
    if a.size == 0:
        return np.nan
    m = a.shape[axis]
    low = int(cut * m)
    high = m - low
    kept = np.partition(a, (low, high - 1), axis)
    middle = [slice(None)] * kept.ndim
    middle[axis] = slice(low, high)
    return np.mean(kept[tuple(middle)], axis=axis)


def probability_of_improvement(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray):
    r"""Return :math:`P(X > Y) + \tfrac12 P(X = Y)` for a run X of one setting and Y of another.

    The Mann-Whitney U statistic over all :math:`m_x m_y` pairs, divided by their
    number (Agarwal et al., 2021, sec. 5): 1 when every run of ``x`` beats every run
    of ``y``, 0.5 when neither setting tends to do better.

    Parameters
    ----------
    x, y : array_like(float, ndim=1)
        One value per run of each setting (higher is better).

    Returns
    -------
    float

    Examples
    --------
    Of the four pairs, ``x`` wins three and ties one (3 against 3):

    >>> from rl687.analysis.stats import probability_of_improvement
    >>> probability_of_improvement([3.0, 4.0], [1.0, 3.0])
    0.875
    """
    a, b = _values(x, "x"), _values(y, "y")
    if len(a) == 0 or len(b) == 0:
        return np.nan
    diff = a[:, None] - b[None, :]
    return float(np.mean((diff > 0) + 0.5 * (diff == 0)))


def probability_of_improvement_interval(
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    *,
    confidence: float = CONFIDENCE,
    resamples: int = 2000,
    seed: int | np.random.Generator = 0,
) -> Interval:
    """`probability_of_improvement` with a stratified bootstrap interval over both's runs.

    Examples
    --------
    >>> from rl687.analysis.stats import probability_of_improvement_interval
    >>> x, y = [3.0, 4.0, 5.0], [1.0, 3.0, 2.0]
    >>> probability_of_improvement_interval(x, y, seed=0)[:3]
    (0.9444444444444444, 0.7777777777777778, 1.0)
    """
    return stratified_bootstrap_interval(
        [x, y],
        lambda g: probability_of_improvement(g[0], g[1]),
        confidence=confidence,
        resamples=resamples,
        seed=seed,
        bounds=(0.0, 1.0),
    )


def proportion_interval(k: int, m: int, *, confidence: float = CONFIDENCE) -> Interval:
    """Return the fraction ``k / m`` with its Clopper-Pearson interval.

    The exact binomial interval: its ends are the Beta quantiles
    ``B((1-c)/2; k, m-k+1)`` and ``B((1+c)/2; k+1, m-k)`` (0 and 1 at the extremes).
    It is conservative: with 5 of 5 runs it runs from 0.478 to 1, so five runs can
    never show that a thing happens in most runs beyond doubt.

    Parameters
    ----------
    k : int
        How many of the runs (0 to ``m``).
    m : int
        Runs, at least 1.
    confidence : float

    Examples
    --------
    >>> from rl687.analysis.stats import proportion_interval
    >>> interval = proportion_interval(5, 5)  # five of five runs
    >>> interval.estimate, round(interval.low, 3), interval.high
    (1.0, 0.478, 1.0)
    """
    if not (isinstance(m, int | np.integer) and m >= 1):
        raise ValueError(f"m must be an integer >= 1; got {m!r}")
    if not (isinstance(k, int | np.integer) and 0 <= k <= m):
        raise ValueError(f"k must be an integer in 0..{m}; got {k!r}")
    _check_confidence(confidence)
    alpha = 1 - confidence
    low = 0.0 if k == 0 else float(_special.betaincinv(k, m - k + 1, alpha / 2))
    high = 1.0 if k == m else float(_special.betaincinv(k + 1, m - k, 1 - alpha / 2))
    return Interval(k / m, low, high, int(m), "clopper-pearson")


def difference_interval(
    x: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    *,
    confidence: float = CONFIDENCE,
) -> Interval:
    r"""Return :math:`\bar x - \bar y` with Welch's t interval.

    .. math::

        \bar x - \bar y \pm t_{(1+c)/2,\,\nu} \sqrt{s_x^2/m_x + s_y^2/m_y},\qquad
        \nu = \frac{(s_x^2/m_x + s_y^2/m_y)^2}
                   {\frac{(s_x^2/m_x)^2}{m_x - 1} + \frac{(s_y^2/m_y)^2}{m_y - 1}}

    When both samples have no spread the difference is exact (a point interval).

    Parameters
    ----------
    x, y : array_like(float, ndim=1)
        At least two values each.
    confidence : float

    Examples
    --------
    >>> from rl687.analysis.stats import difference_interval
    >>> interval = difference_interval([3.0, 4.0, 5.0], [1.0, 2.0, 3.0])
    >>> [round(x, 3) for x in interval[:3]], interval.method
    ([2.0, -0.267, 4.267], 'welch')

    With no spread in either, the difference is exact:

    >>> difference_interval([3.0, 3.0], [1.0, 1.0])[:3]
    (2.0, 2.0, 2.0)
    """
    a, b = _values(x, "x"), _values(y, "y")
    _check_confidence(confidence)
    if len(a) < 2 or len(b) < 2:
        raise ValueError(f"x and y need at least two values each; got {len(a)} and {len(b)}")
    d = float(np.mean(a) - np.mean(b))
    va, vb = np.var(a, ddof=1) / len(a), np.var(b, ddof=1) / len(b)
    se2 = va + vb
    n = len(a) + len(b)
    if se2 == 0:
        return Interval(d, d, d, n, "exact")
    dof = se2**2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1))
    half = float(_special.stdtrit(dof, 0.5 + confidence / 2)) * float(np.sqrt(se2))
    return Interval(d, d - half, d + half, n, "welch")


# -- curves of a results table ----------------------------------------------------------------


def by_columns(by: str | Sequence[str] | None) -> list[str]:
    """The columns that tell settings apart, as a list (``None``: none, one setting).

    Examples
    --------
    >>> from rl687.analysis.stats import by_columns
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
    >>> from rl687.analysis.stats import groups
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
    >>> from rl687.analysis.stats import curve_stats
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
    >>> from rl687.analysis.stats import curve_stats, until_divergence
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
    >>> from rl687.analysis.stats import divergence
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
    >>> from rl687.analysis.stats import cumsum_per_run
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
    >>> from rl687.analysis.stats import trailing_mean_per_run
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

    Examples
    --------
    Two step sizes, two runs each; a run at α = 0.2 diverged in its second episode:

    >>> import numpy as np
    >>> import pandas as pd
    >>> from rl687.analysis.stats import sensitivity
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
