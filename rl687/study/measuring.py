"""What the audit measures on a setting's runs: a value per run and its 95% interval.

Each measure of `MEASURES` is one of `rl687.analysis.measures`, with the range its
value can take (`Measure.kind`), which way is better, and how it is written.
`measure_setting` measures one setting's runs and puts an interval on the values
(`rl687.analysis.intervals`), clipped to that range; `interval_text` writes it.

A time to a target (kinds ``episode`` and ``steps``) is censored data: a run that
never reaches the target has no time, only "later than its end". Its values are
the per-run times with ``inf`` for never (`rl687.analysis.survival.times`), its
interval the Kaplan–Meier median's, and beside it the fraction of runs that
reached the target with its Clopper–Pearson interval (`Values.reached`). No
stand-in for a never-reached time is averaged.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pandas as pd

from rl687.analysis import intervals, measures, survival
from rl687.envs import specs

__all__ = [
    "MEASURES",
    "TIMES",
    "Measure",
    "Values",
    "interval_text",
    "measure_setting",
    "resolved_args",
]

#: The kinds of measure that are times to a target: censored where a run never gets there.
TIMES = ("episode", "steps")


@dataclass(frozen=True)
class Measure:
    """A measure of `rl687.analysis.measures` as the audit uses it.

    Attributes
    ----------
    function : callable
        ``(returns, lengths, args) -> values``, one value per run.
    kind : str
        ``episode``, ``steps``, ``return``, ``difference``, ``spread``, ``fraction``
        or ``divergence``: what range the value has and how it is written.
    better : str
        ``higher`` or ``lower``: which way a sweep ranks it.
    text : str
        How it is written, formatted with its arguments.
    """

    function: Callable[[np.ndarray, np.ndarray, dict], np.ndarray] | None
    kind: str
    better: str
    text: str
    learned: Callable[[list, object, dict], np.ndarray] | None = None
    """Instead of ``function``: ``(runs, config, args) -> values`` of what each run learned
    (its `rl687.learning.episodes.Episodes`, weights included), for a measure against
    an exact model."""


def value_gap(runs: list, config, args: dict) -> np.ndarray:
    r"""Per run: how far below the optimum the policy its learned weights define is.

        gap = v_*(s_0) − v_π(s_0)

    for π the policy of the run's final weights as its algorithm declares it (its
    page's ``policy``: the greedy policy of q̂ for SARSA, the softmax policy of the
    actor's preferences for the actor-critic), s_0 the state an episode starts in, and
    both values exact: value iteration and policy evaluation on the environment's model
    at the configuration's γ (`rl687.analysis.dp`; Sutton & Barto, 2018, §4.1 and
    §4.4). NaN for a run that diverged. The environment must declare an exact model
    (`rl687.envs.specs.Environment.model`), the algorithm a policy.
    """
    from rl687.analysis import dp
    from rl687.learning import algorithms
    from rl687.learning.features import make_features

    if not specs.get(config.env_id).model:
        raise ValueError(f"{config.env_id} has no exact model to measure a policy's value on")
    policy = algorithms.get(config.algo).page_spec.policy
    if policy is None:
        raise ValueError(f"{config.algo} declares no policy of its weights to evaluate")
    env = gym.make(config.env_id).unwrapped
    start, _ = env.reset(seed=0)
    optimal = dp.value_iteration(env.P, env.R, config.gamma, env.terminal).v[start]
    phi = make_features(config, env.observation_space).table  # (states, features)
    out = []
    for run in runs:
        if run.diverged.any():
            out.append(np.nan)
            continue
        pi = policy(run.weights, phi, config)
        if pi.ndim == 1:
            pi = np.where(env.terminal, -1, pi)
        v = dp.policy_evaluation(env.P, env.R, config.gamma, env.terminal, pi)
        out.append(optimal - v[start])
    return np.asarray(out, dtype=float)


MEASURES: dict[str, Measure] = {
    "first_reaching": Measure(
        lambda g, n, a: measures.first_reaching(g, a["target"]),
        "episode",
        "lower",
        "first episode with return ≥ {target:g}",
    ),
    "converged_episode": Measure(
        lambda g, n, a: measures.converged_episode(
            g, a["target"], window=a.get("window", 10), tolerance=a.get("tolerance", 0.0)
        ),
        "episode",
        "lower",
        "episode from which the {window}-episode mean stays ≥ {floor:g}",
    ),
    "settled_episode": Measure(
        lambda g, n, a: measures.settled_episode(g, a["target"]),
        "episode",
        "lower",
        "episode from which every return is ≥ {target:g}",
    ),
    "steps_to_reach": Measure(
        lambda g, n, a: measures.steps_to_reach(g, n, a["target"]),
        "steps",
        "lower",
        "actions taken until the first return ≥ {target:g}",
    ),
    "final_mean": Measure(
        lambda g, n, a: measures.final_mean(g, a["k"]),
        "return",
        "higher",
        "mean return of the last {k} episodes",
    ),
    "improvement": Measure(
        lambda g, n, a: measures.improvement(g, a["k"]),
        "difference",
        "higher",
        "mean return of the last {k} episodes minus that of the first {k}",
    ),
    "final_spread": Measure(
        lambda g, n, a: measures.final_spread(g, a["k"]),
        "spread",
        "lower",
        "standard deviation of the return within a run's last {k} episodes",
    ),
    "mean_return": Measure(
        lambda g, n, a: measures.mean_return(g),
        "return",
        "higher",
        "mean return over all episodes",
    ),
    "max_return": Measure(
        lambda g, n, a: measures.max_return(g),
        "return",
        "higher",
        "best single return of a run",
    ),
    "max_smoothed_return": Measure(
        lambda g, n, a: measures.max_smoothed_return(g, a["window"]),
        "return",
        "higher",
        "highest {window}-episode mean return of a run",
    ),
    "truncated_fraction": Measure(
        lambda g, n, a: measures.truncated_fraction(n, a["cap"]),
        "fraction",
        "lower",
        "fraction of episodes cut at the {cap}-step cap",
    ),
    "goal_fraction": Measure(
        lambda g, n, a: measures.goal_fraction(n, a["cap"]),
        "fraction",
        "higher",
        "fraction of episodes ending before the {cap}-step limit",
    ),
    "diverged": Measure(
        lambda g, n, a: measures.diverged(g), "divergence", "lower", "fraction of runs diverged"
    ),
    "value_gap": Measure(
        None,
        "return",
        "lower",
        "v*(s₀) − v_π(s₀) of the learned policy at the start, exact on the model",
        learned=value_gap,
    ),
}


def _bounds(kind: str, env_id: str, episodes: int) -> tuple[float, float] | None:
    lo, hi = specs.get(env_id).return_range()
    cap = gym.spec(env_id).max_episode_steps or math.inf
    return {
        "episode": (1.0, episodes + 1.0),
        "steps": (1.0, episodes * cap + 1.0),
        "return": (lo, hi),
        "difference": (lo - hi, hi - lo),
        "spread": (0.0, hi - lo),
        "fraction": (0.0, 1.0),
    }.get(kind)


def _fmt(x: float, kind: str) -> str:
    if not np.isfinite(x):
        return "–"
    digits = {"episode": 0, "steps": 0, "fraction": 2, "divergence": 2}.get(kind, 1)
    return f"{x:,.{digits}f}"


def interval_text(i: intervals.Interval, kind: str) -> str:
    """``estimate [low, high]``, as the audit writes a number.

    A Kaplan–Meier median is written ``median m [low, high]``; an undefined one (more
    than half the runs never reached the target) ``no median (over half never
    reached)``, with its lower end where the runs show one (``at least``, or ``later
    than the end of the runs`` when none of them reached it), and an upper end the runs do
    not show as ``later``.
    """
    if i.method == "kaplan-meier":
        if not np.isfinite(i.estimate):
            low = (
                f", at least {_fmt(i.low, kind)}"
                if np.isfinite(i.low)
                else ", later than the end of the runs"
                if i.low == np.inf
                else ""
            )
            return f"no median (over half never reached{low})"
        high = _fmt(i.high, kind) if np.isfinite(i.high) else "later"
        return f"median {_fmt(i.estimate, kind)} [{_fmt(i.low, kind)}, {high}]"
    if i.n == 0 and i.method != "exact":
        return "diverged in every run"
    if i.method == "exact":
        return _fmt(i.estimate, kind)
    if not (np.isfinite(i.low) and np.isfinite(i.high)):
        return f"{_fmt(i.estimate, kind)} (no interval from {i.n} run{'s' * (i.n != 1)})"
    return f"{_fmt(i.estimate, kind)} [{_fmt(i.low, kind)}, {_fmt(i.high, kind)}]"


@dataclass
class Values:
    """One setting's per-run values of a measure, and their interval."""

    values: np.ndarray
    interval: intervals.Interval
    note: str
    args: dict
    #: for a time to a target: the fraction of runs that reached it (Clopper–Pearson)
    reached: intervals.Interval | None = None

    @property
    def censoring(self) -> str:
        """For a time: ``k of m reached`` (and how many never did); else empty."""
        if self.reached is None:
            return ""
        m = self.reached.n
        k = round(self.reached.estimate * m)
        lo, hi = self.reached.low, self.reached.high
        return f"{k} of {m} reached it ({lo:.2f}–{hi:.2f}), {m - k} never"

    @property
    def never(self) -> str:
        """For a time: ``n of m never reached`` (the censoring count, short); else empty."""
        if self.reached is None:
            return ""
        m = self.reached.n
        return f"{m - round(self.reached.estimate * m)} of {m} never reached"


def resolved_args(measure: str, args: dict, episodes: int, env_id: str) -> dict:
    """The arguments ``args`` of the measure ``measure`` with the defaults filled in.

    ``k: null`` becomes 10% of the episodes (at least 2); ``cap``, where a measure
    needs it, the environment's time limit; ``window`` 10 and ``tolerance`` 0.
    """
    args = dict(args)
    if "k" in args and args["k"] is None:
        args["k"] = max(2, episodes // 10)
    if measure in ("truncated_fraction", "goal_fraction") and "cap" not in args:
        args["cap"] = int(gym.spec(env_id).max_episode_steps)
    if measure == "converged_episode":
        args.setdefault("window", 10)
        args.setdefault("tolerance", 0.0)
    return args


def measure_setting(df: pd.DataFrame, measure: str, args: dict, env_id: str) -> Values:
    """Measure a setting's runs by ``measure`` with ``args``, the interval clipped to its range."""
    m = MEASURES[measure]
    g, n = measures.matrices(df)
    episodes = g.shape[1]
    args = resolved_args(measure, args, episodes, env_id)
    if m.learned is not None:  # what each run learned, against the exact model
        if "learned" not in df.attrs:
            raise ValueError(f"{measure} measures learned weights: the frame has none")
        values = np.asarray(m.learned(*df.attrs["learned"](), args), dtype=float)
    else:
        values = np.asarray(m.function(g, n, args), dtype=float)
    notes = []
    if m.kind == "divergence":
        interval = intervals.proportion_interval(int(values.sum()), len(values))
        when = measures.divergence_episode(g)
        when = when[np.isfinite(when)]
        if len(when):
            notes.append(
                f"diverged on episode {int(when.min())}"
                if when.min() == when.max()
                else f"diverged between episodes {int(when.min())} and {int(when.max())}"
            )
    elif m.kind in TIMES:
        never = {"episode": episodes, "steps": math.inf}[m.kind]
        values = survival.times(values, never)
        interval = survival.median_time(values)
        reached = survival.reached(values)
        k = int(np.isfinite(values).sum())
        lost = int(((measures.diverged(g) > 0) & ~np.isfinite(values)).sum())
        notes.append(
            f"{k} of {len(values)} runs reached it (fraction {reached.estimate:.2f} "
            f"[{reached.low:.2f}, {reached.high:.2f}]); {len(values) - k} never did"
            + (f", {lost} of them diverged" if lost else "")
        )
        if "target" in args:
            args["floor"] = args["target"] - args.get("tolerance", 0.0)
        return Values(values, interval, "; ".join(notes), args, reached)
    else:
        finite = values[np.isfinite(values)]
        if len(finite) < len(values):
            notes.append(f"{len(values) - len(finite)} diverged run(s) left out")
        interval = intervals.mean_interval(finite, bounds=_bounds(m.kind, env_id, episodes))
        if interval.clipped:
            notes.append("interval clipped to the possible range")
    if "target" in args:
        args["floor"] = args["target"] - args.get("tolerance", 0.0)
    return Values(values, interval, "; ".join(notes), args)
