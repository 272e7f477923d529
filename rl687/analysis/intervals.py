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

`rl687.analysis.curves` applies them to the results table of `rl687.run` and
`rl687.sweep`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
from scipy import special as _special

__all__ = [
    "CONFIDENCE",
    "Interval",
    "bootstrap_interval",
    "difference_interval",
    "iqm",
    "mean_interval",
    "probability_of_improvement",
    "probability_of_improvement_interval",
    "proportion_interval",
    "stratified_bootstrap_interval",
    "t_quantile",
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
    >>> from rl687.analysis.intervals import Interval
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
    >>> from rl687.analysis.intervals import t_quantile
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
    >>> from rl687.analysis.intervals import mean_interval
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

    >>> from rl687.analysis.intervals import bootstrap_interval, iqm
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
    >>> from rl687.analysis.intervals import stratified_bootstrap_interval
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
    >>> from rl687.analysis.intervals import iqm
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

    >>> from rl687.analysis.intervals import probability_of_improvement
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
    >>> from rl687.analysis.intervals import probability_of_improvement_interval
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
    >>> from rl687.analysis.intervals import proportion_interval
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
    >>> from rl687.analysis.intervals import difference_interval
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
