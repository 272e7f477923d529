r"""Differences between two settings whose runs share their seeds: the paired t interval.

Run r of every setting starts from the streams of (seed, r)
(`rl687.numerics.rng.lane_seeds`), so run r of one setting and run r of another
meet the same start states and the same first draws: their values are paired, and
the difference is judged on the per-run differences :math:`d_r = x_r - y_r`,

.. math:: \bar d \pm t_{(1+c)/2,\, m-1}\, s_d / \sqrt m ,

Student's paired t interval (e.g. Wasserman, *All of Statistics*, §10.9). It is
never wider than Welch's interval when the pairs are positively correlated, and
throws nothing away. With one pair it is undefined; with differences that are all
equal it is exact (a point).
"""

from __future__ import annotations

import numpy as np

from rl687.analysis.intervals import CONFIDENCE, Interval, difference_interval, t_quantile

__all__ = ["paired_difference_interval"]


def paired_difference_interval(x, y, *, confidence: float = CONFIDENCE) -> Interval:
    """Return the mean of ``x - y`` over paired runs with its paired t interval.

    Falls back to Welch's interval (`rl687.analysis.intervals.difference_interval`)
    when ``x`` and ``y`` do not have as many runs (they cannot be paired).

    Examples
    --------
    >>> from rl687.analysis.paired import paired_difference_interval
    >>> i = paired_difference_interval([3.0, 5.0, 7.0], [2.0, 4.0, 5.0])
    >>> round(i.estimate, 3), round(i.low, 3), round(i.high, 3), i.method
    (1.333, -0.101, 2.768, 'paired t')
    >>> paired_difference_interval([3.0, 4.0], [1.0, 2.0])[:3]  # every pair differs by 2
    (2.0, 2.0, 2.0)
    """
    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if a.ndim != 1 or b.ndim != 1 or len(a) < 2 or len(b) < 2:
        raise ValueError(f"x and y need at least two values each; got {a.shape} and {b.shape}")
    if len(a) != len(b):
        return difference_interval(a, b, confidence=confidence)
    d = a - b
    mean = float(d.mean())
    s = float(d.std(ddof=1))
    if s == 0:
        return Interval(mean, mean, mean, len(d), "exact")
    half = t_quantile(len(d) - 1, confidence) * s / np.sqrt(len(d))
    return Interval(mean, float(mean - half), float(mean + half), len(d), "paired t")
