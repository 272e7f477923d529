"""Judging a study's claims: rules on measured intervals, verdicts, and the runs they read.

A part of a claim (`rl687.study.claims.Part`) is measured on its setting's runs
(`rl687.study.measuring`) or read off an environment (`rl687.study.facts`), and
its rule turns the 95% interval into a verdict:

- *holds* when the interval supports the claim,
- *does not hold* when it contradicts it,
- *partly* when the parts of a compound claim split (some hold, some do not),
- *undecided* when the interval allows both, and
- *inconsistent* when the study's own text disagrees with itself.

Judging the same claims on the study's 5 runs and on more runs shows which
verdicts rest on too few runs: a verdict that changes is a finding in itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from rl687.analysis import intervals
from rl687.study import settings as study
from rl687.study.claims import SWEEPS, Claim, Part, as_change, changes_of
from rl687.study.facts import fact
from rl687.study.measuring import MEASURES, Values, interval_text, measure_setting

__all__ = [
    "VERDICTS",
    "Finding",
    "Judgement",
    "combine",
    "combine_readings",
    "config_of",
    "counts",
    "fetcher",
    "judge",
    "judge_part",
    "rule_text",
    "scalar_verdict",
]

#: The verdicts, in the order the table counts them.
VERDICTS = ("holds", "partly", "undecided", "does not hold", "inconsistent")

#: How a finding writes a hyperparameter: its name's symbol, e.g. ``alpha -> α`` (the report's
#: names, `rl687.report.names`, are passed in by the page; by default the name itself).
Symbol = Callable[[str], str]


@dataclass
class Finding:
    """A verdict and what it rests on, in words (numbers with intervals and runs)."""

    verdict: str
    text: str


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


def scalar_verdict(interval: intervals.Interval, rule: dict) -> str:
    """Judge an interval against a rule on one value (equals, between, at_least, at_most)."""
    name, value = next(iter(rule.items()))
    lo, hi = interval.low, interval.high
    if not (np.isfinite(interval.estimate)):
        return "does not hold"
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "undecided"
    if name == "equals":
        a = b = float(value)
    elif name == "between":
        a, b = float(value[0]), float(value[1])
    elif name == "at_least":
        a, b = float(value), math.inf
    elif name == "at_most":
        a, b = -math.inf, float(value)
    else:
        raise ValueError(f"{name} is not a rule on one value")
    close = 1e-9 * max(1.0, abs(a) if np.isfinite(a) else 1.0, abs(b) if np.isfinite(b) else 1.0)
    if lo >= a - close and hi <= b + close:
        return "holds"
    if hi < a - close or lo > b + close:
        return "does not hold"
    return "undecided"


def _text_of(part: Part, v: Values, runs: int) -> str:
    m = MEASURES[part.measure]
    note = f"; {v.note}" if v.note else ""
    text = m.text.format(**v.args)
    return f"{text}: {interval_text(v.interval, m.kind)} ({runs} runs{note})"


def _setting_name(change: dict, sweep: str, symbol: Symbol = str) -> str:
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


def _advantage(x: Values, y: Values, better: str) -> intervals.Interval:
    """Interval of how much better x is than y (> 0: x better), by Welch's t."""
    a, b = x.values, y.values
    return (
        intervals.difference_interval(a, b)
        if better == "higher"
        else intervals.difference_interval(b, a)
    )


def _pair_verdict(adv: intervals.Interval) -> str:
    if adv.method == "exact" and adv.estimate == 0:
        return "does not hold"
    if adv.low > 0:
        return "holds"
    if adv.high < 0:
        return "does not hold"
    return "undecided"


def rule_text(rule: dict) -> str:
    """What a scalar rule asks, in words: what the interval must do for the verdict to hold."""
    name, value = next(iter(rule.items()))
    if name == "equals":
        return f"the study says {value:g}"
    if name == "between":
        return f"holds if the interval lies within [{value[0]:g}, {value[1]:g}]"
    if name == "at_least":
        return f"holds if the interval lies at or above {value:g}"
    if name == "at_most":
        return f"holds if the interval lies at or below {value:g}"
    raise ValueError(f"{name} is not a rule on one value")


def judge_part(
    part: Part,
    fetch: Callable[[str, dict], pd.DataFrame],
    sweeps: dict,
    runs: int,
    *,
    symbol: Symbol = str,
    folder: Path | str | None = None,
) -> Finding:
    """Judge one part of a claim; ``fetch(setting, change)`` returns that setting's runs.

    ``symbol`` writes a hyperparameter's name in the finding's text; ``folder`` is the
    study whose settings the part names (None: the CMPSCI 687 study).
    """
    if part.fact is not None:
        value, how = fact(part.fact)
        interval = intervals.Interval(value, value, value, 0, "exact")
        verdict = scalar_verdict(interval, part.rule)
        return Finding(verdict, f"{part.label}: {value:g} ({how}; exact); {rule_text(part.rule)}")
    env_id = study.setting_keys(folder)[part.setting][1]
    m = MEASURES[part.measure]
    if part.sweep is None:
        v = measure_setting(fetch(part.setting, dict(part.change)), part.measure, part.args, env_id)
        return Finding(
            scalar_verdict(v.interval, part.rule),
            f"{part.label}: {_text_of(part, v, runs)}; {rule_text(part.rule)}",
        )
    changes = changes_of(part, sweeps)
    found = {
        _setting_name(c, part.sweep, symbol): measure_setting(
            fetch(part.setting, c), part.measure, part.args, env_id
        )
        for c in changes
    }
    name, named = next(iter(part.rule.items()))

    def label(value) -> str:
        return _setting_name(as_change(part.sweep, value), part.sweep, symbol)

    def ok(v: Values) -> bool:
        return bool(np.isfinite(v.values).all())

    listing = "; ".join(f"{k}: {interval_text(v.interval, m.kind)}" for k, v in found.items())
    first = next(iter(found.values()))
    head = f"{part.label}, {m.text.format(**first.args)} ({runs} runs each): {listing}"
    pairs: list[tuple[str, str, str]] = []  # (verdict, x, y)
    if name == "best":
        x = label(named)
        others = [k for k in found if k != x]
        for y in others:
            if not ok(found[x]):
                pairs.append(("does not hold", x, y))
            elif not ok(found[y]):
                pairs.append(("holds", x, y))
            else:
                adv = _advantage(found[x], found[y], m.better)
                pairs.append((_pair_verdict(adv), x, y))
    else:
        firsts = [label(v) for v in named]
        seconds = [label(v) for v in part.rule["than"]]
        # less: the first list's values are lower; for a lower-is-better measure that is "better"
        direction = "lower" if name == "less" else "higher"
        for x in firsts:
            for y in seconds:
                adv = (
                    intervals.difference_interval(found[y].values, found[x].values)
                    if direction == "lower"
                    else intervals.difference_interval(found[x].values, found[y].values)
                )
                pairs.append((_pair_verdict(adv), x, y))
    if name == "best":
        # best is one statement, not one per rival: it fails on any rival it does not beat
        verdicts = {p[0] for p in pairs}
        verdict = (
            "does not hold"
            if "does not hold" in verdicts
            else "undecided"
            if "undecided" in verdicts
            else "holds"
        )
    else:
        verdict = combine([p[0] for p in pairs])
    beaten = [f"{y}" for v, x, y in pairs if v == "holds"]
    lost = [f"{y}" for v, x, y in pairs if v == "does not hold"]
    tied = [f"{y}" for v, x, y in pairs if v == "undecided"]
    if name == "best":
        why = []
        if beaten:
            why.append(f"better than {', '.join(beaten)}")
        if lost:
            why.append(f"not better than {', '.join(lost)}")
        if tied:
            why.append(f"not told apart from {', '.join(tied)}")
        tail = (
            f" — {label(named)} is " + "; ".join(why) + " (95% Welch intervals of the differences)"
        )
    else:
        word = "below" if name == "less" else "above"
        tail = " — " + "; ".join(f"{x} {word} {y}: {v}" for v, x, y in pairs)
    return Finding(verdict, head + tail)


@dataclass
class Judgement:
    """A claim's verdict at one number of runs, each reading's findings, and which one counts.

    ``judged`` is the index of the reading the study's text fixes, or None when every
    reading counts.
    """

    verdict: str
    readings: list[tuple[str, str, list[Finding]]]  # (label, verdict, findings)
    judged: int | None


def judge(
    claim: Claim,
    fetch: Callable[[str, dict], pd.DataFrame],
    sweeps: dict,
    runs: int,
    *,
    symbol: Symbol = str,
    folder: Path | str | None = None,
) -> Judgement:
    """Judge a claim on ``runs`` runs of each setting (``fetch`` gives them).

    A claim read several ways is judged on every reading, and its verdict combines
    theirs (`combine_readings`: partly when they split), unless the study's text fixes the
    reading (`rl687.study.claims.Claim.fixed`): then that reading's verdict is the
    claim's. ``symbol`` and ``folder`` are those of `judge_part`.
    """
    if claim.textual:
        return Judgement("inconsistent", [], None)
    readings = []
    for k in range(max(1, len(claim.readings))):
        reading = k if claim.readings else None
        findings = [
            judge_part(p, fetch, sweeps, runs, symbol=symbol, folder=folder)
            for p in claim.resolved(reading)
        ]
        label = claim.readings[k].label if claim.readings else ""
        readings.append((label, combine([f.verdict for f in findings]), findings))
    if claim.judged is not None:  # the study's own text fixes the reading (`Claim.fixed`)
        return Judgement(readings[claim.judged][1], readings, claim.judged)
    # every reading counts: partly when they split (`combine_readings`)
    return Judgement(combine_readings([r[1] for r in readings]), readings, None)


def counts(judgements: dict[str, Judgement]) -> dict[str, int]:
    """How many claims got each verdict."""
    tally = {v: 0 for v in VERDICTS}
    for j in judgements.values():
        tally[j.verdict] += 1
    return tally


def config_of(
    key: str,
    settings: dict,
    change: dict,
    runs: int,
    seed: int,
    folder: Path | str | None = None,
):
    """The configuration of setting ``key`` with ``change``, ``runs`` runs and ``seed``.

    ``key`` is a setting of the study in ``folder`` (None: the CMPSCI 687 study).
    """
    from rl687.learning.algorithms import make_config

    algo, env_id = study.setting_keys(folder)[key]
    return make_config(algo, env_id=env_id, runs=runs, seed=seed, **{**settings[key], **change})


def fetcher(configs: dict, results: dict, runs: int) -> Callable[[str, dict], pd.DataFrame]:
    """A ``fetch(setting, change)`` for `judge` over computed results, keyed as `needed` gives.

    ``configs`` and ``results`` map ``(setting, sorted change items)`` to a
    configuration and its runs (`rl687.running.compute.compute`); ``fetch`` gives the
    first ``runs`` of them. Run r depends on (seed, r) alone, so the first 5 of 30
    runs are the 5 runs of the same setting: one computation serves both judgements.
    """
    from rl687.running.experiment import to_frame

    frames: dict = {}

    def fetch(key: str, change: dict) -> pd.DataFrame:
        k = (key, tuple(sorted(change.items())))
        if k not in frames:
            config = configs[k]
            if runs > config.runs:
                raise ValueError(f"runs must be at most the {config.runs} computed; got {runs}")
            frames[k] = to_frame(config.replace(runs=runs), results[k][:runs])
        return frames[k]

    return fetch


def combine_readings(verdicts: list[str]) -> str:
    """The verdict of a claim from the verdicts of its readings, every one of which counts.

    Unlike the parts of a claim, which must all hold (`combine`), the readings are ways
    the same sentence may be meant: the claim holds when it holds on every reading,
    does not hold when it fails on every one, and is partly true when some reading
    holds and another fails, or one is partly true. A reading left undecided may go
    either way: with the others all holding, or all failing, the claim is undecided.
    """
    if not verdicts:
        raise ValueError("combine_readings needs at least one verdict")
    seen = set(verdicts)
    if seen in ({"holds"}, {"does not hold"}):
        return verdicts[0]
    if "partly" in seen or {"holds", "does not hold"} <= seen:
        return "partly"
    return "undecided"
