"""Margins of practical equivalence: how far apart two settings must be to count as different.

A comparison of a study ("α = 0.001 gives the best results", "orders 3 and 4
converge in fewer episodes") is judged against a margin: two settings whose
difference is known to lie within ± the margin are tied, and one beats the other
only when the difference is known to exceed the margin. The margins are data, in
the ``margins`` mapping of the study's ``claims.yml``: for each environment, a
margin for each kind of measure (`rl687.study.measuring.Measure.kind`), e.g. 2% of
CartPole's return range of 500 for a return, ten episodes for a time.

`pair_verdict` turns the interval of one difference and its margin into a verdict
on "x is better than y" (the two one-sided tests of equivalence, read on the 95%
interval: Schuirmann 1987; Lakens 2017, *Equivalence tests*, Soc. Psychol. Pers. Sci.).
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import yaml

from rl687.analysis.intervals import Interval
from rl687.errors import ConfigError
from rl687.study.claims import claims_file

__all__ = ["KINDS", "PAIR_VERDICTS", "margin_of", "margins", "pair_verdict"]

#: The kinds of measure a margin is given for.
KINDS = ("return", "difference", "spread", "episode", "steps", "fraction", "divergence")

#: What `pair_verdict` can say of "x is better than y".
PAIR_VERDICTS = ("better", "tied", "worse", "undecided")


@cache
def _read(path: Path) -> dict[str, dict[str, float]]:
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    table = data.get("margins")
    if not isinstance(table, dict) or not table:
        raise ConfigError(
            f"{path.name} must have a mapping 'margins': environment -> kind -> margin"
        )
    out: dict[str, dict[str, float]] = {}
    for env_id, row in table.items():
        if not isinstance(row, dict):
            raise ConfigError(f"{path.name}, margins of {env_id}: must map kinds to numbers")
        for kind, value in row.items():
            if kind not in KINDS:
                raise ConfigError(
                    f"{path.name}, margins of {env_id}: kind must be one of {', '.join(KINDS)}; "
                    f"got {kind!r}"
                )
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ConfigError(
                    f"{path.name}, margins of {env_id}, {kind}: must be a number >= 0; "
                    f"got {value!r}"
                )
        out[str(env_id)] = {str(k): float(v) for k, v in row.items()}
    return out


def margins(folder: Path | str | None = None) -> dict[str, dict[str, float]]:
    """The margins of the study in ``folder`` (None: the CMPSCI 687 study), by environment."""
    return _read(claims_file(folder))


def margin_of(env_id: str, kind: str, folder: Path | str | None = None) -> float:
    """The margin of a ``kind`` of measure on ``env_id``.

    Raises
    ------
    ConfigError
        If the claims file gives none: every comparison must state its margin.
    """
    try:
        return margins(folder)[env_id][kind]
    except KeyError:
        raise ConfigError(
            f"claims.yml gives no margin for {kind} on {env_id}; add it under margins"
        ) from None


def pair_verdict(advantage: Interval, margin: float) -> str:
    """Judge "x is better than y" from the interval of x's advantage over y and a margin.

    - ``better`` when the whole interval lies above ``+margin``;
    - ``worse`` when it lies below ``-margin`` (y better by more than the margin);
    - ``tied`` when it lies within ``[-margin, +margin]`` (equivalent in practice);
    - ``undecided`` otherwise (a NaN end included).

    Examples
    --------
    >>> from rl687.analysis.intervals import Interval
    >>> from rl687.study.margins import pair_verdict
    >>> pair_verdict(Interval(4.6, -2.0, 9.0, 5, "paired t"), 10.0)
    'tied'
    >>> pair_verdict(Interval(30.0, 12.0, 48.0, 5, "paired t"), 10.0)
    'better'
    >>> pair_verdict(Interval(-30.0, -48.0, -12.0, 5, "paired t"), 10.0)
    'worse'
    >>> pair_verdict(Interval(10.0, 2.0, 18.0, 5, "paired t"), 10.0)
    'undecided'
    """
    lo, hi = advantage.low, advantage.high
    if math.isnan(lo) or math.isnan(hi):
        return "undecided"
    if lo > margin:
        return "better"
    if hi < -margin:
        return "worse"
    if -margin <= lo and hi <= margin:
        return "tied"
    return "undecided"
