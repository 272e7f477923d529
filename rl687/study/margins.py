"""Margins of practical equivalence: how far apart two settings must be to count as different.

A comparison of a study ("α = 0.001 gives the best results", "orders 3 and 4
converge in fewer episodes") is judged against a margin: two settings whose
difference is known to lie within ± the margin are tied, and one beats the other
only when the difference is known to exceed the margin. The margins are data, in
the ``margins`` mapping of the study's ``claims.yml``: for each environment, a
margin for each kind of measure (`rl687.study.measuring.Measure.kind`), each scaled
to what it compares, and the reason for each in ``margin_reasons``. A margin is a
number in the measure's units, e.g. 10 for a return on CartPole (2% of its range of
0 to 500), or a share of what the comparison is about (`Scale`): 2% of the episodes
a run has, for a time in episodes (10 of 500, 20 of 1000); 2% of the largest of the
times compared, for a time in actions, which spans orders of magnitude.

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

__all__ = [
    "KINDS",
    "PAIR_VERDICTS",
    "SCALES",
    "margin_of",
    "margin_reasons",
    "margins",
    "pair_verdict",
]

#: The kinds of measure a margin is given for.
KINDS = ("return", "difference", "spread", "episode", "steps", "fraction", "divergence")

#: What a margin given as a share is a share of: the episodes of a run, or the largest
#: of the values compared (in absolute value).
SCALES = ("episodes", "largest")

#: What `pair_verdict` can say of "x is better than y".
PAIR_VERDICTS = ("better", "tied", "worse", "undecided")


@cache
def _read(path: Path) -> dict[str, dict[str, float | dict]]:
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    table = data.get("margins")
    if not isinstance(table, dict) or not table:
        raise ConfigError(
            f"{path.name} must have a mapping 'margins': environment -> kind -> margin"
        )
    out: dict[str, dict[str, float | dict]] = {}
    for env_id, row in table.items():
        if not isinstance(row, dict):
            raise ConfigError(f"{path.name}, margins of {env_id}: must map kinds to numbers")
        for kind, value in row.items():
            if kind not in KINDS:
                raise ConfigError(
                    f"{path.name}, margins of {env_id}: kind must be one of {', '.join(KINDS)}; "
                    f"got {kind!r}"
                )
            if isinstance(value, dict):
                share = value.get("share")
                if not (
                    set(value) == {"share", "of"}
                    and value["of"] in SCALES
                    and isinstance(share, int | float)
                    and math.isfinite(share)
                    and 0 <= share <= 1
                ):
                    raise ConfigError(
                        f"{path.name}, margins of {env_id}, {kind}: a share must be "
                        f"{{share: 0..1, of: {' | '.join(SCALES)}}}; got {value!r}"
                    )
            elif not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ConfigError(
                    f"{path.name}, margins of {env_id}, {kind}: must be a number >= 0 or a "
                    f"share; got {value!r}"
                )
        out[str(env_id)] = {
            str(k): dict(v) if isinstance(v, dict) else float(v) for k, v in row.items()
        }
    return out


@cache
def _reasons(path: Path) -> dict[str, str]:
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    reasons = data.get("margin_reasons") or {}
    missing = [k for k in KINDS if not isinstance(reasons.get(k), str)]
    if missing:
        raise ConfigError(
            f"{path.name} must give the reason of every kind's margin under margin_reasons; "
            f"missing: {', '.join(missing)}"
        )
    return {k: " ".join(reasons[k].split()) for k in KINDS}


def margin_reasons(folder: Path | str | None = None) -> dict[str, str]:
    """Why each kind's margin is what it is, by kind (`KINDS`), as the study's claims file says."""
    return _reasons(claims_file(folder))


def margins(folder: Path | str | None = None) -> dict[str, dict[str, float | dict]]:
    """The margins of the study in ``folder`` (None: the CMPSCI 687 study), by environment."""
    return _read(claims_file(folder))


def margin_of(
    env_id: str,
    kind: str,
    folder: Path | str | None = None,
    *,
    episodes: int | None = None,
    largest: float | None = None,
) -> float:
    """The margin of a ``kind`` of measure on ``env_id``, for what is compared.

    A margin given as a share (`SCALES`) is that share of ``episodes``, the episodes of
    a run of the settings compared, or of ``largest``, the largest of their values in
    absolute value (0 if none is finite).

    Raises
    ------
    ConfigError
        If the claims file gives none: every comparison must state its margin.

    Examples
    --------
    >>> from rl687.study.margins import margin_of
    >>> margin_of("CartPole-v1", "return")
    10.0
    >>> margin_of("CartPole-v1", "episode", episodes=500)
    10.0
    >>> margin_of("Acrobot-v1", "episode", episodes=1000)
    20.0
    """
    try:
        given = margins(folder)[env_id][kind]
    except KeyError:
        raise ConfigError(
            f"claims.yml gives no margin for {kind} on {env_id}; add it under margins"
        ) from None
    if not isinstance(given, dict):
        return given
    scale = {"episodes": episodes, "largest": largest}[given["of"]]
    if scale is None:
        raise ValueError(f"the margin of {kind} on {env_id} is a share of {given['of']}: give it")
    scale = abs(scale) if math.isfinite(scale) else 0.0
    return given["share"] * scale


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
