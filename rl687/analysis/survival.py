r"""Times to a target as censored data: who got there, the median time, and two settings compared.

A time to a target (the first episode of return 500, the actions taken until
then) is only observed for the runs that reach it; of a run that never does we
know only that its time is later than the run's end. Such a time is *right
censored*, and averaging a stand-in for it ("episodes + 1") gives a number that is
neither the mean nor a bound on it. Here a time is given as a float per run with
``inf`` for "never reached" (a diverged run never reaches), and

- `reached` gives the fraction of runs that reached it, with its Clopper–Pearson
  interval (`rl687.analysis.intervals.proportion_interval`);
- `median_time` the Kaplan–Meier median with its 95% interval, undefined (``inf``)
  when more than half the runs never reach;
- `median_difference` the difference of two settings' Kaplan–Meier medians with a
  percentile bootstrap interval, resampling the runs in pairs where the settings
  share their seeds (run r of each starts from the same stream).

The Kaplan–Meier estimate of the survival function (Kaplan & Meier 1958) is

.. math::

    \hat S(t) = \prod_{t_i \le t} \Bigl(1 - \frac{d_i}{n_i}\Bigr),

with :math:`d_i` the runs reaching the target at :math:`t_i` and :math:`n_i` those
not yet there; its pointwise interval is Greenwood's variance on the log-log scale
(Kalbfleisch & Prentice 2002, §1.4), as `scipy.stats.ecdf` computes it. The median
is the first :math:`t` with :math:`\hat S(t) \le 1/2`; its interval is the set of
:math:`t` whose pointwise interval contains 1/2 (Brookmeyer & Crowley 1982): from
the first :math:`t` where the lower band drops to 1/2 to the first where the upper
band does (``inf`` if it never does: later than the runs show).

Every censored time here is censored at the run's end, after every observed time,
so the Kaplan–Meier estimate is the empirical distribution of all the runs and its
median is the :math:`\lceil m/2 \rceil`-th smallest of the :math:`m` times; the
bootstrap uses that form (`km_median`), and the tests check it against scipy.

Examples
--------
>>> import numpy as np
>>> from rl687.analysis import survival
>>> t = np.array([3.0, 5.0, np.inf, 7.0, np.inf])  # two runs never reached it
>>> survival.km_median(t), survival.median_time(t).estimate
(7.0, 7.0)
>>> survival.km_median(np.array([3.0, np.inf, np.inf]))  # more than half never reach
inf
"""

from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np
from scipy import stats

from rl687.analysis.intervals import CONFIDENCE, Interval, proportion_interval

__all__ = [
    "Comparison",
    "km_median",
    "median_difference",
    "median_time",
    "reached",
    "times",
]


def times(values, never: float) -> np.ndarray:
    """Per-run times with every value above ``never`` (and NaN) made ``inf``: not reached.

    `rl687.analysis.measures.first_reaching` and the like write "never" as
    ``episodes + 1``; this turns that mark into ``inf``, so that no imputed value can
    be averaged by mistake.
    """
    t = np.asarray(values, dtype=float)
    if t.ndim != 1 or len(t) == 0:
        raise ValueError(f"values must be a non-empty 1-d array; got shape {t.shape}")
    return np.where(np.isnan(t) | (t > never), np.inf, t)


def _times(t) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) == 0 or np.isnan(t).any():
        raise ValueError(f"times must be a non-empty 1-d array without NaN; got {t!r}")
    return t


def reached(t, *, confidence: float = CONFIDENCE) -> Interval:
    """The fraction of runs whose time is finite (reached), with its Clopper–Pearson interval."""
    t = _times(t)
    return proportion_interval(int(np.isfinite(t).sum()), len(t), confidence=confidence)


def km_median(t, axis: int = -1) -> float | np.ndarray:
    r"""The Kaplan–Meier median of times censored only after the last observed one.

    The :math:`\lceil m/2 \rceil`-th smallest of the :math:`m` times; ``inf`` when more
    than half are ``inf`` (never reached). Works along ``axis`` of a 2-d array.
    """
    a = np.sort(np.asarray(t, dtype=float), axis=axis)
    m = a.shape[axis]
    median = np.take(a, (m + 1) // 2 - 1, axis=axis)
    return float(median) if np.ndim(median) == 0 else median


def median_time(t, *, confidence: float = CONFIDENCE) -> Interval:
    """The Kaplan–Meier median time with its Brookmeyer–Crowley interval (`scipy.stats.ecdf`).

    Parameters
    ----------
    t : array_like(float, ndim=1)
        A time per run, ``inf`` for a run that never reached the target.

    Returns
    -------
    Interval
        ``estimate`` and ``high`` are ``inf`` when undefined (more than half never
        reached; the upper band never drops to 1/2); ``n`` is the runs; the method is
        ``kaplan-meier``.
    """
    t = _times(t)
    hit = t[np.isfinite(t)]
    if len(hit) == 0:
        return Interval(np.inf, np.inf, np.inf, len(t), "kaplan-meier")
    horizon = float(hit.max()) + 1.0  # any time after every observed one gives the same estimate
    data = stats.CensoredData(uncensored=hit, right=np.full(len(t) - len(hit), horizon))
    sf = stats.ecdf(data).sf
    with warnings.catch_warnings():
        # the band is undefined where the estimate is 0 or 1; it is then the estimate itself
        warnings.simplefilter("ignore", RuntimeWarning)
        band = sf.confidence_interval(confidence, method="log-log")
    q, s = sf.quantiles, sf.probabilities
    lo = np.where(np.isnan(band.low.probabilities), s, band.low.probabilities)
    hi = np.where(np.isnan(band.high.probabilities), s, band.high.probabilities)
    observed = q < horizon

    def first(curve: np.ndarray) -> float:
        below = observed & (curve <= 0.5)
        return float(q[below.argmax()]) if below.any() else np.inf

    return Interval(first(s), first(lo), first(hi), len(t), "kaplan-meier")


class Comparison(NamedTuple):
    """A difference of two settings' median times, with how it was computed."""

    interval: Interval
    paired: bool
    logrank_p: float


def median_difference(
    x,
    y,
    *,
    paired: bool = True,
    confidence: float = CONFIDENCE,
    resamples: int = 4000,
    seed: int = 0,
) -> Comparison:
    r"""The Kaplan–Meier median of ``x`` minus that of ``y``, with a percentile bootstrap interval.

    Runs are resampled with replacement, the same indices in both settings when
    ``paired`` (runs share seeds; both must have as many runs). A median that is
    undefined (more than half never reached) is ``inf``: later than every defined
    one. Where both are undefined the difference is unknown, and counts as
    :math:`-\infty` for the lower end and :math:`+\infty` for the upper. The log-rank
    test's p-value (`scipy.stats.logrank`, unpaired) is given beside it.

    Examples
    --------
    >>> import numpy as np
    >>> from rl687.analysis.survival import median_difference
    >>> c = median_difference(np.array([5.0, 6, 7, 8, 9]), np.array([1.0, 2, 3, 4, 5]))
    >>> c.interval.estimate, c.paired
    (4.0, True)
    """
    a, b = _times(x), _times(y)
    if paired and len(a) != len(b):
        raise ValueError(f"paired times need as many runs each; got {len(a)} and {len(b)}")
    if not (isinstance(resamples, int) and resamples >= 100):
        raise ValueError(f"resamples must be an integer >= 100; got {resamples!r}")
    rng = np.random.default_rng(seed)
    ia = rng.integers(0, len(a), size=(resamples, len(a)))
    ib = ia if paired else rng.integers(0, len(b), size=(resamples, len(b)))
    with np.errstate(invalid="ignore"):
        d = km_median(a[ia], axis=1) - km_median(b[ib], axis=1)
        estimate = float(km_median(a) - km_median(b))
    tail = (1 - confidence) / 2
    low = float(np.quantile(np.where(np.isnan(d), -np.inf, d), tail, method="inverted_cdf"))
    high = float(np.quantile(np.where(np.isnan(d), np.inf, d), 1 - tail, method="inverted_cdf"))
    return Comparison(
        Interval(estimate, low, high, len(a) + len(b), "bootstrap"), paired, _logrank(a, b)
    )


def _logrank(a: np.ndarray, b: np.ndarray) -> float:
    """The log-rank test's two-sided p-value; NaN when neither setting reached the target."""
    if not (np.isfinite(a).any() or np.isfinite(b).any()):
        return float("nan")
    horizon = float(max(a[np.isfinite(a)].max(initial=0), b[np.isfinite(b)].max(initial=0))) + 1

    def data(t: np.ndarray) -> stats.CensoredData:
        return stats.CensoredData(
            uncensored=t[np.isfinite(t)], right=np.full(int((~np.isfinite(t)).sum()), horizon)
        )

    return float(stats.logrank(data(a), data(b)).pvalue)
