"""Judging a study's comparisons: settings of a sweep against each other, within a margin.

A part with a sweep (`rl687.study.claims.Part.sweep`) says that one setting is the
best (``best``) or that some are below or above others (``less``, ``greater``). Each
pair is judged on the interval of one setting's advantage over the other and the
margin of its kind of measure on its environment (`rl687.study.margins`):

- a return, a spread or a fraction: the paired t interval of the per-run
  differences (`rl687.analysis.paired`), since run r of every setting starts from
  the same streams; a setting with a diverged run ranks below one without;
- a time to a target: the bootstrap interval of the difference of the Kaplan–Meier
  median times, resampling the runs in pairs (`rl687.analysis.survival`); a run
  that never reaches (a diverged one included) is later than every one that does.

A difference whose interval excludes 0, between settings whose own intervals lie
apart, counts as a difference even within the margin (`apart`): the margin says when
two settings are tied, and the runs show these are not.

"X is best" holds when X beats every rival by more than the margin, is *partly*
true when X ties the best within the margin, and does not hold when a rival beats
X by more than the margin; else it is undecided. "X below Y" holds for a pair when
X is below by more than the margin, and does not hold when they are tied within it
or Y is below.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from rl687.analysis import intervals, paired, survival
from rl687.study.claims import SWEEPS, Part, as_change, changes_of
from rl687.study.margins import margin_of, pair_verdict
from rl687.study.measuring import MEASURES, TIMES, Values, interval_text, measure_setting

__all__ = ["Pair", "advantage", "apart", "best_verdict", "combine", "judge_sweep", "setting_name"]

#: How a finding writes a hyperparameter: its name's symbol.
Symbol = Callable[[str], str]


def setting_name(change: dict, sweep: str, symbol: Symbol = str) -> str:
    """A sweep's setting as the audit writes it, e.g. ``α = 0.001`` or ``(α^w, α^θ) = (…)``."""
    names = SWEEPS[sweep]
    vals = [change[k] for k in names]
    if len(names) == 1:
        return f"{symbol(names[0])} = {vals[0]:g}"
    return (
        "("
        + ", ".join(symbol(k) for k in names)
        + ") = ("
        + ", ".join(f"{x:g}" for x in vals)
        + ")"
    )


class Pair:
    """One setting against another: x's advantage over y, its margin and its verdict."""

    def __init__(self, x: str, y: str, interval: intervals.Interval, how: str, verdict: str):
        self.x, self.y, self.interval, self.how, self.verdict = x, y, interval, how, verdict

    def text(self, kind: str, margin: float) -> str:
        """``x − y: d [lo, hi] (how; margin ±m): verdict``."""
        i = self.interval
        if i.method == "diverged":
            return f"{self.x} vs {self.y}: {self.how}: {self.verdict}"
        if i.method == "bootstrap" and np.isnan(i.estimate):
            return (
                f"{self.x} vs {self.y}: neither has a median time (over half of each never "
                f"reached it), so the runs cannot order them ({self.how}): {self.verdict}"
            )
        return (
            f"{self.x} vs {self.y}: advantage {_signed(i, kind)} ({self.how}; "
            f"margin ±{margin:,g}): {self.verdict}"
        )


def _num(x: float, kind: str) -> str:
    if x == np.inf:
        return "∞"
    if x == -np.inf:
        return "−∞"
    if np.isnan(x):
        return "?"
    digits = {"episode": 0, "steps": 0, "fraction": 2, "divergence": 2}.get(kind, 1)
    x = 0.0 if round(x, digits) == 0 else x  # no "−0.0"
    return f"{x:+,.{digits}f}".replace("-", "−")


def _signed(i: intervals.Interval, kind: str) -> str:
    if i.method == "exact":
        return f"{_num(i.estimate, kind)} (exact)"
    return f"{_num(i.estimate, kind)} [{_num(i.low, kind)}, {_num(i.high, kind)}]"


def advantage(x: Values, y: Values, kind: str, lower_is_better: bool) -> tuple:
    """The interval of x's advantage over y (> 0: x better), and how it was computed.

    Returns ``(interval, how)``; a ``diverged`` interval (method) for a comparison
    of returns decided by divergence alone, whose estimate is +1 (x better) or -1.
    """
    if kind in TIMES:
        a, b = (y.values, x.values) if lower_is_better else (x.values, y.values)
        same = len(a) == len(b)
        c = survival.median_difference(a, b, paired=same)
        p = "" if np.isnan(c.logrank_p) else f", log-rank p = {c.logrank_p:.2g}"
        how = (
            f"difference of Kaplan–Meier medians, {'paired ' if same else ''}bootstrap over "
            f"{len(a)} runs; {x.censoring} for the first, {y.censoring} for the second{p}"
        )
        return c.interval, how
    ok_x, ok_y = bool(np.isfinite(x.values).all()), bool(np.isfinite(y.values).all())
    if not (ok_x and ok_y):
        if ok_x != ok_y:
            sign = 1.0 if ok_x else -1.0
            who = "the second" if ok_x else "the first"
            return intervals.Interval(sign, sign, sign, 0, "diverged"), (
                f"{who} has diverged runs and ranks below"
            )
        nan = float("nan")
        return intervals.Interval(nan, nan, nan, 0, "diverged"), "both have diverged runs"
    a, b = (y.values, x.values) if lower_is_better else (x.values, y.values)
    i = paired.paired_difference_interval(a, b)
    how = f"{'paired' if i.method != 'welch' else 'Welch'} over {i.n} runs"
    return i, how


def apart(x: Values, y: Values, lower_is_better: bool) -> int:
    """+1 when x's own 95% interval lies wholly on the better side of y's, −1 when on the worse.

    0 when they overlap (or an end is unknown). For a time the intervals are those of
    the Kaplan–Meier medians, whose upper end may be unbounded.
    """
    a, b = x.interval, y.interval
    if any(np.isnan(v) for v in (a.low, a.high, b.low, b.high)):
        return 0
    above = a.low > b.high
    below = a.high < b.low
    if not (above or below):
        return 0
    return (1 if below else -1) if lower_is_better else (1 if above else -1)


def _verdict_of(
    i: intervals.Interval, margin: float, x: Values, y: Values, lower_is_better: bool
) -> str:
    """A pair's verdict (`rl687.study.margins.pair_verdict`), where the runs show a difference.

    A difference whose interval excludes 0, of two settings whose own intervals lie
    apart, is a difference whatever the margin: it is never left undecided, because the
    margin is for calling two settings tied, and these are not.
    """
    if i.method == "diverged":
        return {1.0: "better", -1.0: "worse"}.get(i.estimate, "undecided")
    verdict = pair_verdict(i, margin)
    if verdict == "undecided" and not (np.isnan(i.low) or np.isnan(i.high)):
        side = apart(x, y, lower_is_better)
        if side > 0 and i.low > 0:
            return "better"
        if side < 0 and i.high < 0:
            return "worse"
    return verdict


def combine(verdicts: list[str]) -> str:
    """The verdict of a claim (or a rule over pairs) from the verdicts of its parts.

    Holds when every part holds; partly when some hold and some do not; does not
    hold when one does not and none holds; undecided otherwise.
    """
    if not verdicts:
        raise ValueError("combine needs at least one verdict")
    if all(v == "holds" for v in verdicts):
        return "holds"
    if "holds" in verdicts and ("does not hold" in verdicts or "partly" in verdicts):
        return "partly"
    if "partly" in verdicts:
        return "partly"
    if "does not hold" in verdicts:
        return "does not hold"
    return "undecided"


def best_verdict(pairs: list[str]) -> str:
    """The verdict of "X is best" from its pairs' verdicts (`rl687.study.margins.pair_verdict`).

    Does not hold if a rival is better; undecided if one cannot be told apart; partly if
    X ties a rival within the margin (and beats the rest); holds if it beats every one.
    """
    if "worse" in pairs:
        return "does not hold"
    if "undecided" in pairs:
        return "undecided"
    if "tied" in pairs:
        return "partly"
    return "holds"


#: A pair of an order rule ("x below y") as a verdict: a tie within the margin is not "below".
_ORDER = {"better": "holds", "worse": "does not hold", "tied": "does not hold"}


def judge_sweep(
    part: Part,
    fetch: Callable[[str, dict], pd.DataFrame],
    sweeps: dict,
    runs: int,
    env_id: str,
    *,
    symbol: Symbol = str,
    folder: Path | str | None = None,
) -> tuple[str, str, str, str, str]:
    """Judge a part with a sweep: ``(verdict, text, deciding number, value, test)``.

    ``text`` lists every setting's value and every pair's difference interval with
    its margin; the deciding number is that of the pair the verdict turns on
    (`_deciding`), with its margin and runs; ``value`` is it without them, and ``test``
    the margin with how many rivals or pairs went each way (`_tally`).
    """
    m = MEASURES[part.measure]
    frames = {
        setting_name(c, part.sweep, symbol): fetch(part.setting, c)
        for c in changes_of(part, sweeps)
    }
    found = {k: measure_setting(df, part.measure, part.args, env_id) for k, df in frames.items()}
    # the margin, scaled to what is compared (`rl687.study.margins.margin_of`)
    estimates = [abs(v.interval.estimate) for v in found.values()]
    margin = margin_of(
        env_id,
        m.kind,
        folder,
        episodes=max(int(df["episode"].max()) + 1 for df in frames.values()),
        largest=max((e for e in estimates if np.isfinite(e)), default=0.0),
    )
    name, named = next(iter(part.rule.items()))

    def label(value) -> str:
        return setting_name(as_change(part.sweep, value), part.sweep, symbol)

    def listed(k: str, v: Values) -> str:
        extra = f" ({v.censoring})" if v.reached is not None else ""
        return f"{k}: {interval_text(v.interval, m.kind)}{extra}"

    listing = "; ".join(listed(k, v) for k, v in found.items())
    first = next(iter(found.values()))
    head = f"{part.label}, {m.text.format(**first.args)} ({runs} runs each): {listing}"
    pairs: list[Pair] = []
    if name == "best":
        x = label(named)
        for y in (k for k in found if k != x):
            i, how = advantage(found[x], found[y], m.kind, m.better == "lower")
            lower = m.better == "lower"
            pairs.append(Pair(x, y, i, how, _verdict_of(i, margin, found[x], found[y], lower)))
        verdict = best_verdict([p.verdict for p in pairs])
        word = "advantage of the named setting over each rival"
    else:
        # less: the first list's values are lower (earlier, for a time); greater: higher
        lower = name == "less"
        for x in (label(v) for v in named):
            for y in (label(v) for v in part.rule["than"]):
                i, how = advantage(found[x], found[y], m.kind, lower)
                pairs.append(Pair(x, y, i, how, _verdict_of(i, margin, found[x], found[y], lower)))
        verdict = combine([_ORDER.get(p.verdict, "undecided") for p in pairs])
        word = f"how far each is {'below' if lower else 'above'} the other"
    tail = f" — {word}, 95% intervals: " + "; ".join(p.text(m.kind, margin) for p in pairs)
    closest = _deciding(pairs, name == "best")
    neither = closest.interval.method == "bootstrap" and np.isnan(closest.interval.estimate)
    value = (
        f"{closest.x} vs {closest.y}: {closest.how}"
        if closest.interval.method == "diverged"
        else f"{closest.x} vs {closest.y}: neither has a median time"
        if neither
        else f"{closest.x} vs {closest.y}: ahead by {_signed(closest.interval, m.kind)}"
        + _UNITS.get(m.kind, "")
    )
    number = value if closest.interval.method == "diverged" else f"{value}, margin ±{margin:,g}"
    number += f", {runs} runs"
    if m.kind in TIMES:
        never = [f"{found[k].never} ({k})" for k in (closest.x, closest.y)]
        number += "; " + ", ".join(never)
        value += "".join(
            f", {found[k].never} ({k})"
            for k in (closest.x, closest.y)
            if found[k].reached is not None and found[k].reached.estimate < 1.0
        )
    return verdict, head + tail, number, value, f"margin ±{margin:,g}; {_tally(pairs, name)}"


#: The unit of a time's advantage, as the deciding number writes it.
_UNITS = {"episode": " episodes", "steps": " actions"}

#: How the overview counts a rule's pairs: for "best" each rival, for an order each pair.
_RIVALS = (("better", "beaten"), ("tied", "tied"), ("undecided", "undecided"), ("worse", "ahead"))
_PAIRS = (("holds", "hold"), ("does not hold", "fail"), ("undecided", "undecided"))


def _tally(pairs: list[Pair], rule: str) -> str:
    """How many rivals (``best``) or pairs (``less``, ``greater``) went each way, in words.

    The verdict follows from these counts alone (`best_verdict`, `combine`), so that a
    reader, or a test, recomputes it from the row: ``rivals: 3 beaten, 1 tied``.
    """
    if rule == "best":
        seen = [p.verdict for p in pairs]
        parts = [f"{seen.count(v)} {word}" for v, word in _RIVALS if v in seen]
        return "rivals: " + ", ".join(parts)
    seen = [_ORDER.get(p.verdict, "undecided") for p in pairs]
    parts = [f"{seen.count(v)} {word}" for v, word in _PAIRS if v in seen]
    return f"pairs: {', '.join(parts)} of {len(seen)}"


def _deciding(pairs: list[Pair], best: bool) -> Pair:
    """The pair a row shows: the one its verdict turns on.

    For "best", a rival ahead if any, else one that cannot be told apart, else a tied one,
    else the closest beaten one; for an order, the closest pair when every pair holds,
    else the first that fails, else the first undecided.
    """
    if best:
        for want in ("worse", "undecided", "tied"):
            hit = [p for p in pairs if p.verdict == want]
            if hit:
                return min(hit, key=lambda p: _low(p.interval))
        return min(pairs, key=lambda p: _low(p.interval))
    seen = [_ORDER.get(p.verdict, "undecided") for p in pairs]
    if all(v == "holds" for v in seen):
        return min(pairs, key=lambda p: _low(p.interval))
    for want in ("does not hold", "undecided"):
        hit = [p for p, v in zip(pairs, seen, strict=True) if v == want]
        if hit:
            return min(hit, key=lambda p: _low(p.interval))
    raise AssertionError("unreachable")


def _low(i: intervals.Interval) -> float:
    if i.method == "diverged":
        return -np.inf if np.isnan(i.estimate) else i.estimate * np.inf
    return -np.inf if np.isnan(i.low) else i.low
