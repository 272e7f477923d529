"""Judging a study's claims: rules on measured intervals, verdicts, and the runs they read.

A part of a claim (`rl687.study.claims.Part`) is measured on its setting's runs
(`rl687.study.measuring`) or read off an environment (`rl687.study.cmpsci687.facts`), and
its rule turns the 95% interval into a verdict:

- *holds* when the interval supports the claim,
- *does not hold* when it contradicts it,
- *partly* when the parts of a compound claim split (some hold, some do not),
- *undecided* when the interval allows both, and
- *inconsistent* when the study's own text disagrees with itself, and
- *not checkable* when the claim is about the study's own code or machine, which
  nothing here can see (`rl687.study.claims.Claim.unmeasurable` says why).

Judging the same claims on the study's 5 runs and on more runs shows which
verdicts rest on too few runs: a verdict that changes is a finding in itself.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from rl687.analysis import intervals
from rl687.study import comparing
from rl687.study import settings as study
from rl687.study.claims import Claim, Part
from rl687.study.cmpsci687.facts import TIMED, TIMED_OUTCOMES, fact
from rl687.study.comparing import combine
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
    "rule_short",
    "rule_text",
    "scalar_verdict",
    "timed_facts",
    "undecidable",
]

#: The verdicts, in the order the table counts them.
VERDICTS = ("holds", "partly", "undecided", "does not hold", "inconsistent", "not checkable")

#: How a finding writes a hyperparameter: its name's symbol, e.g. ``alpha -> α`` (the report's
#: names, `rl687.report.names`, are passed in by the page; by default the name itself).
Symbol = Callable[[str], str]


@dataclass
class Finding:
    """A verdict and what it rests on, in words (numbers with intervals and runs).

    ``number`` is the number that decides the verdict, short, with its interval and
    runs (the findings print it); ``caveat`` says why the runs cannot decide the
    rule whatever they show, where that is so. ``value`` is that number without the
    runs (the overview's column names them) and ``test`` what the rule asks of it, so
    that the verdict follows from the two alone: ``in [300, 400]``, ``≥ 450``, or for
    a comparison its margin and how many pairs (or rivals) went each way.
    """

    verdict: str
    text: str
    number: str = ""
    caveat: str = ""
    label: str = ""
    value: str = ""
    test: str = ""


def scalar_verdict(interval: intervals.Interval, rule: dict, *, dtype=None) -> str:
    """Judge an interval against a rule on one value (equals, between, at_least, at_most).

    ``dtype`` is the precision of an exact value read off an environment: with
    ``float32`` the rule's numbers are rounded to float32 and compared exactly, so that
    CartPole's bound 4.8000002 (float32 4.8) equals the study's 4.8. Otherwise ends
    within a relative 1e-9 count as equal. An infinite end (a median time the runs do
    not show) is allowed; a NaN estimate (every run diverged) does not hold.
    """
    name, value = next(iter(rule.items()))
    lo, hi = interval.low, interval.high
    if np.isnan(interval.estimate):
        return "does not hold"
    if np.isnan(lo) or np.isnan(hi):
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
    if dtype is not None and np.dtype(dtype) == np.float32:
        a, b = float(np.float32(a)), float(np.float32(b))
        close = 0.0
    else:
        finite = [abs(x) for x in (a, b) if np.isfinite(x)]
        close = 1e-9 * max([1.0, *finite])
    if lo >= a - close and hi <= b + close:
        return "holds"
    if hi < a - close or lo > b + close:
        return "does not hold"
    return "undecided"


def undecidable(rule: dict, runs: int) -> str:
    """Why a rule on a fraction of ``runs`` runs cannot be decided whatever they do; else empty.

    A fraction of runs has a Clopper–Pearson interval, and with few runs even the
    most extreme outcome leaves it wide: 5 of 5 runs gives [0.48, 1] and 0 of 5 gives
    [0, 0.52], so 5 runs can neither show nor refute that most runs do a thing.
    """
    name, value = next(iter(rule.items()))
    all_low = intervals.proportion_interval(runs, runs).low
    none_high = intervals.proportion_interval(0, runs).high
    a, b = {
        "at_least": (value, 1.0),
        "at_most": (0.0, value),
        "between": tuple(value) if name == "between" else (0.0, 1.0),
        "equals": (value, value),
    }.get(name, (0.0, 1.0))
    every = f"{runs} of {runs} gives [{all_low:.2f}, 1]"
    none = f"0 of {runs} gives [0, {none_high:.2f}]"
    # can the interval lie inside [a, b] (holds), and can it lie outside (does not hold)?
    holds = (a <= 0 or all_low >= a) and (b >= 1 or none_high <= b)
    fails = (a > 0 and none_high < a) or (b < 1 and all_low > b)
    threshold = f"{a:g}" if b >= 1 else f"{b:g}" if a <= 0 else f"[{a:g}, {b:g}]"
    if not holds and not fails:
        return f"{runs} runs cannot decide a fraction against {threshold}: {every}, {none}"
    if not holds:
        side = f"at least {a:g}: {every}" if a > 0 and all_low < a else f"at most {b:g}: {none}"
        return f"{runs} runs cannot show a fraction of {side}"
    return ""


def _text_of(part: Part, v: Values, runs: int) -> str:
    m = MEASURES[part.measure]
    note = f"; {v.note}" if v.note else ""
    text = m.text.format(**v.args)
    return f"{text}: {interval_text(v.interval, m.kind)} ({runs} runs{note})"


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


def rule_short(rule: dict) -> str:
    """A scalar rule in symbols, as the overview writes it: ``= 4``, ``in [300, 400]``, ``≥ 9``."""
    name, value = next(iter(rule.items()))
    if name == "equals":
        return f"= {value:g}"
    if name == "between":
        return f"in [{value[0]:g}, {value[1]:g}]"
    if name == "at_least":
        return f"≥ {value:g}"
    if name == "at_most":
        return f"≤ {value:g}"
    raise ValueError(f"{name} is not a rule on one value")


def _fact_value(value) -> tuple[str, object]:
    """How a fact's value is written, at its own precision, and its dtype (float32 or None)."""
    if isinstance(value, np.floating) and value.dtype == np.float32:
        return f"{float(value):.8g}", np.float32
    return f"{float(value):g}", None


def _judge_fact(part: Part) -> Finding:
    value, how = fact(part.fact)
    interval = intervals.Interval(float(value), float(value), float(value), 0, "exact")
    shown, dtype = _fact_value(value)
    verdict = scalar_verdict(interval, part.rule, dtype=dtype)
    precision = ""
    if dtype is not None:
        name, said = next(iter(part.rule.items()))
        said = said if isinstance(said, list) else [said]
        as32 = ", ".join(f"{float(np.float32(x)):.8g}" for x in said)
        precision = (
            f"; float32, compared at float32 precision: the study's "
            f"{', '.join(f'{x:g}' for x in said)} is {as32} in float32"
        )
    if part.fact in TIMED:
        # a time is the machine's: the page shows its outcome against the rule, which
        # reproduces, and the measured value apart (`timed_facts`)
        shown = _timed_outcome(verdict, part.rule)
        how = "timed on this machine; the measured times are under “Timings”"
        exact = "timed, not exact"
    else:
        exact = "timed, not exact" if part.fact in TIMED_OUTCOMES else "exact"
    return Finding(
        verdict,
        f"{part.label}: {shown} ({how}; {exact}{precision}); {rule_text(part.rule)}",
        f"{shown} ({exact})",
        label=part.label,
        value=shown + (" (float32)" if dtype is not None else ""),
        test="" if part.fact in TIMED else rule_short(part.rule),
    )


def _timed_outcome(verdict: str, rule: dict) -> str:
    """A timed value written as its side of the rule's threshold, e.g. ``at or above 2``."""
    name, value = next(iter(rule.items()))
    sides = {"at_least": ("at or above", "below"), "at_most": ("at or below", "above")}
    if name not in sides:
        raise ValueError(f"a timed fact takes an at_least or at_most rule; got {name}")
    held, failed = sides[name]
    return f"{held if verdict == 'holds' else failed} {value:g}"


def timed_facts(claims) -> list[tuple[str, str, float, str]]:
    """Each timed fact the claims read: ``(claim id, label, value, how it was timed)``.

    These values differ from one execution to the next (they are the machine's); the
    verdict table gives only their side of the rule's threshold.
    """
    out = []
    for c in claims:
        for k in range(max(1, len(c.readings))):
            for p in c.resolved(k if c.readings else None):
                if p.fact in TIMED:
                    value, how = fact(p.fact)
                    out.append((c.id, p.label, float(value), how))
    return out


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
    study whose settings (and margins, `rl687.study.margins`) the part names (None: the
    CMPSCI 687 study).
    """
    if part.fact is not None:
        return _judge_fact(part)
    env_id = study.setting_keys(folder)[part.setting][1]
    m = MEASURES[part.measure]
    if part.sweep is None:
        v = measure_setting(fetch(part.setting, dict(part.change)), part.measure, part.args, env_id)
        caveat = undecidable(part.rule, runs) if m.kind == "divergence" else ""
        value = interval_text(v.interval, m.kind)
        number = f"{value}, {runs} runs"
        if v.reached is not None:
            number += f", {v.never}"
            if not v.reached.estimate == 1.0:
                value += f", {v.never}"
        return Finding(
            scalar_verdict(v.interval, part.rule),
            f"{part.label}: {_text_of(part, v, runs)}; {rule_text(part.rule)}"
            + (f" — {caveat}" if caveat else ""),
            number,
            caveat,
            part.label,
            value,
            rule_short(part.rule),
        )
    verdict, text, number, value, test = comparing.judge_sweep(
        part, fetch, sweeps, runs, env_id, symbol=symbol, folder=folder
    )
    return Finding(verdict, text, number, label=part.label, value=value, test=test)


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
    if not claim.checkable:
        return Judgement("not checkable", [], None)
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


def _learned(runs: list, config) -> tuple[list, object]:
    return runs, config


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
            # what the runs learned, for a measure against an exact model: a function, which
            # pandas passes on as it is where it copies a frame's attrs
            frames[k].attrs["learned"] = functools.partial(
                _learned, results[k][:runs], config.replace(runs=runs)
            )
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
