r"""What a learning run did, as one number per run: the measures the audit judges claims by.

Each function takes the episodes of one setting — an array of returns of shape
``(runs, episodes)``, with NaN from a run's divergence on (as
`rl687.run` reports it), and where needed the episode lengths — and returns one
value per run. `rl687.analysis.intervals` turns those values into an estimate with an interval.

Episodes are numbered from 1. A run that never reaches what is asked is given
``episodes + 1`` by the episode measures, and ``inf`` by `steps_to_reach`: a mark
for "later than the run's end", not a value. Such a time is censored: it is never
averaged; `rl687.analysis.survival` turns the marks into ``inf`` and gives the
fraction of runs that reached the target and the Kaplan–Meier median time
(`censored` counts the marks). A diverged run never reaches anything.

The measures and the claims they answer:

- `first_reaching`: the first episode whose return reaches a target (*"reaches
  500 at episode ..."*, read as the first time it happens);
- `converged_episode`: the first episode after which the mean of every
  ``window`` consecutive episodes stays within ``tolerance`` of the target
  (*"converges to 500 at around episode ..."*); `settled_episode`, the first
  after which every single episode is at the target;
- `steps_to_reach`: the actions taken until `first_reaching` (the x axis of a
  learning curve);
- `final_mean`, `initial_mean`, `improvement`: mean return of the last / first
  ``k`` episodes and their difference (*"learns"*, *"gives good results"*);
- `final_spread`: the standard deviation of the return within a run's last ``k``
  episodes (*"converges with little deviation"*);
- `mean_return`: the mean return over all episodes, the area under the reward
  curve divided by its length (*"gives the best results"*);
- `truncated_fraction`: the fraction of episodes cut by the time limit;
- `goal_fraction`: the fraction of episodes that end before the time limit;
- `diverged`: whether the run diverged (1) or not (0).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = [
    "censored",
    "converged_episode",
    "diverged",
    "divergence_episode",
    "final_mean",
    "final_spread",
    "first_reaching",
    "goal_fraction",
    "improvement",
    "initial_mean",
    "matrices",
    "max_return",
    "max_smoothed_return",
    "mean_return",
    "settled_episode",
    "steps_to_reach",
    "truncated_fraction",
]


def matrices(df: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Return the returns and lengths of one setting's rows as ``(runs, episodes)`` arrays.

    Parameters
    ----------
    df : DataFrame
        The rows of one setting of `rl687.run` (columns ``run``, ``episode``,
        ``return``, ``length``).

    Returns
    -------
    returns : ndarray(float, ndim=2)
        NaN from a run's divergence on.
    lengths : ndarray(float, ndim=2)
    """
    for column in ("run", "episode", "return", "length"):
        if column not in df:
            raise ValueError(f"df must have a column {column!r}; it has {list(df.columns)}")
    ordered = df.sort_values(["run", "episode"])
    runs, episodes = ordered["run"].nunique(), ordered["episode"].nunique()
    if len(ordered) != runs * episodes:
        raise ValueError(
            f"df must hold one setting, every run with the same episodes; got {len(ordered)} "
            f"rows for {runs} runs of {episodes} episodes"
        )
    shape = (runs, episodes)
    returns = ordered["return"].to_numpy(dtype=float).reshape(shape)
    lengths = ordered["length"].to_numpy(dtype=float).reshape(shape)
    return returns, lengths


def _returns(returns) -> np.ndarray:
    arr = np.asarray(returns, dtype=float)
    if arr.ndim != 2 or arr.shape[1] == 0:
        raise ValueError(f"returns must have shape (runs, episodes); got {arr.shape}")
    return arr


def _window(k: int, episodes: int, name: str = "k") -> int:
    if not (isinstance(k, int | np.integer) and 1 <= k <= episodes):
        raise ValueError(f"{name} must be an integer in 1..{episodes}; got {k!r}")
    return int(k)


def first_reaching(returns, target: float) -> np.ndarray:
    """The first episode (1-based) whose return is at least ``target``, per run.

    Parameters
    ----------
    returns : ndarray(float, ndim=2)
        Shape ``(runs, episodes)``.
    target : float

    Returns
    -------
    ndarray(float, ndim=1)
        ``episodes + 1`` for a run that never reaches it.
    """
    g = _returns(returns)
    hit = g >= target  # NaN (diverged) compares False
    return np.where(hit.any(axis=1), hit.argmax(axis=1) + 1, g.shape[1] + 1).astype(float)


def _first_from_which(ok: np.ndarray, offset: int) -> np.ndarray:
    """First index i (1-based, plus ``offset``) with ``ok[i:]`` all True; end + 1 if none."""
    runs, length = ok.shape
    # the last False, from the right: everything after it is True
    bad = ~ok
    last_bad = np.where(bad.any(axis=1), length - 1 - bad[:, ::-1].argmax(axis=1), -1)
    first = last_bad + 1  # 0-based index of the first of the all-True tail
    return np.where(first < length, first + 1 + offset, length + 1 + offset).astype(float)


def converged_episode(
    returns, target: float, *, window: int = 10, tolerance: float = 0.0
) -> np.ndarray:
    r"""The first episode from which the ``window``-episode mean stays near ``target``.

    With :math:`\bar G_e` the mean return of episodes :math:`e - w + 1 \dots e`, the
    value is the smallest :math:`e \ge w` such that :math:`\bar G_{e'} \ge
    \text{target} - \text{tolerance}` for every :math:`e' \ge e` up to the last
    episode. A run that diverged never converges.

    Parameters
    ----------
    returns : ndarray(float, ndim=2)
        Shape ``(runs, episodes)``.
    target : float
    window : int
        Episodes in the trailing mean (1: every single episode).
    tolerance : float
        How far below the target the mean may be (>= 0).

    Returns
    -------
    ndarray(float, ndim=1)
        ``episodes + 1`` for a run that does not end converged.
    """
    g = _returns(returns)
    w = _window(window, g.shape[1], "window")
    if not (np.isfinite(tolerance) and tolerance >= 0):
        raise ValueError(f"tolerance must be a finite number >= 0; got {tolerance!r}")
    kernel = np.ones(w) / w
    means = np.array([np.convolve(row, kernel, mode="valid") for row in g])  # episodes w..E
    ok = means >= target - tolerance  # NaN compares False
    first = _first_from_which(ok, w - 1)
    return np.minimum(first, g.shape[1] + 1)


def settled_episode(returns, target: float) -> np.ndarray:
    """The first episode from which every episode's return is at least ``target``, per run.

    `converged_episode` with a window of 1 and no tolerance.
    """
    return converged_episode(returns, target, window=1, tolerance=0.0)


def steps_to_reach(returns, lengths, target: float) -> np.ndarray:
    """The actions taken up to and including the first episode reaching ``target``, per run.

    On a learning curve (episodes against actions) this is where the run first
    completes an episode of return ``target``. A run that never does gets ``inf``:
    not its total actions plus one, which would make a run that diverged in its first
    episode, having taken almost no actions, look the fastest.
    """
    g = _returns(returns)
    n = np.nan_to_num(np.asarray(lengths, dtype=float))
    first = first_reaching(g, target).astype(int)
    total = np.cumsum(n, axis=1)
    out = np.empty(len(g))
    for i, e in enumerate(first):
        out[i] = total[i, e - 1] if e <= g.shape[1] else np.inf
    return out


def censored(values, episodes: int) -> int:
    """How many of ``values`` (from `first_reaching` and the like) mean "never" (> episodes)."""
    return int(np.sum(np.asarray(values) > episodes))


def final_mean(returns, k: int) -> np.ndarray:
    """The mean return of the last ``k`` episodes, per run (NaN for a run that diverged)."""
    g = _returns(returns)
    k = _window(k, g.shape[1])
    return g[:, -k:].mean(axis=1)


def initial_mean(returns, k: int) -> np.ndarray:
    """The mean return of the first ``k`` episodes, per run (NaN if a run diverged in them)."""
    g = _returns(returns)
    k = _window(k, g.shape[1])
    return g[:, :k].mean(axis=1)


def improvement(returns, k: int) -> np.ndarray:
    """`final_mean` minus `initial_mean` over ``k`` episodes, per run: > 0 where a run learned."""
    return final_mean(returns, k) - initial_mean(returns, k)


def final_spread(returns, k: int) -> np.ndarray:
    """The standard deviation (ddof 1) of the return within each run's last ``k`` episodes."""
    g = _returns(returns)
    k = _window(k, g.shape[1])
    if k < 2:
        raise ValueError(f"k must be at least 2 for a spread; got {k!r}")
    return g[:, -k:].std(axis=1, ddof=1)


def max_return(returns) -> np.ndarray:
    """The best single return of each run (-inf for a run that completed no episode)."""
    g = _returns(returns)
    return np.nanmax(np.where(np.isnan(g), -np.inf, g), axis=1)


def max_smoothed_return(returns, window: int) -> np.ndarray:
    """The highest mean return over ``window`` consecutive episodes of each run.

    -inf for a run that diverged within its first ``window`` episodes.
    """
    g = _returns(returns)
    w = _window(window, g.shape[1], "window")
    kernel = np.ones(w) / w
    return np.array(
        [
            np.max(np.convolve(row, kernel, "valid"), initial=-np.inf)
            if np.isfinite(row[:w]).all()
            else -np.inf
            for row in np.where(np.isnan(g), -np.inf, g)
        ]
    )


def mean_return(returns) -> np.ndarray:
    """The mean return over all episodes, per run (NaN for a run that diverged)."""
    return _returns(returns).mean(axis=1)


def truncated_fraction(lengths, cap: int) -> np.ndarray:
    """The fraction of each run's completed episodes that the time limit ``cap`` cut off.

    An episode of length ``cap`` counts as cut: for CartPole it may also have failed
    on that last step, which changes nothing here. A diverged episode (NaN length)
    counts as neither.
    """
    n = np.asarray(lengths, dtype=float)
    if not (isinstance(cap, int | np.integer) and cap >= 1):
        raise ValueError(f"cap must be an integer >= 1; got {cap!r}")
    done = np.isfinite(n) & (n > 0)
    with np.errstate(invalid="ignore"):
        cut = (n >= cap) & done
        return np.where(done.sum(axis=1) > 0, cut.sum(axis=1) / done.sum(axis=1), 0.0)


def goal_fraction(lengths, cap: int) -> np.ndarray:
    """The fraction of each run's episodes that end before the time limit ``cap``.

    Over all the run's episodes: those after a divergence count as not ending.
    """
    n = np.asarray(lengths, dtype=float)
    if not (isinstance(cap, int | np.integer) and cap >= 1):
        raise ValueError(f"cap must be an integer >= 1; got {cap!r}")
    ended = np.isfinite(n) & (n > 0) & (n < cap)
    return ended.mean(axis=1)


def diverged(returns) -> np.ndarray:
    """1.0 for a run whose weights diverged (a NaN return), else 0.0."""
    return np.isnan(_returns(returns)).any(axis=1).astype(float)


def divergence_episode(returns) -> np.ndarray:
    """The episode (1-based) on which each run diverged; NaN for a run that did not."""
    bad = np.isnan(_returns(returns))
    return np.where(bad.any(axis=1), bad.argmax(axis=1) + 1, np.nan).astype(float)
