"""A study's claims: the schema of ``claims.yml``, reading it, and the runs each claim needs.

The claims are data, in the study folder's ``claims.yml`` (the CMPSCI 687 study's
header documents every field). `load_claims` reads and checks them against the
study's settings (`rl687.study.settings.setting_keys`), the facts
(`rl687.study.cmpsci687.facts.FACTS`) and the measures (`rl687.study.measuring.MEASURES`);
`check_claims` checks that every setting and sweep value they name is run, and
`needed` lists the (setting, change) pairs a judgement reads.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rl687.errors import ConfigError
from rl687.study import settings as study
from rl687.study.cmpsci687.facts import FACTS
from rl687.study.measuring import MEASURES

__all__ = [
    "SWEEPS",
    "Claim",
    "Part",
    "Reading",
    "as_change",
    "changes_of",
    "check_claims",
    "claims_file",
    "load_claims",
    "needed",
    "paragraph_of",
    "paragraphs",
    "sweep_values",
]

#: The sweeps a claim may name (as study.yml names them), and the hyperparameters each changes.
SWEEPS = {
    "alphas": ("alpha",),
    "ns": ("n",),
    "orders": ("order",),
    "alpha_pairs": ("alpha_w", "alpha_theta"),
    "lams": ("lam",),
}

_RULES = ("equals", "between", "at_least", "at_most", "best", "less", "greater")
_CLAIM_KEYS = {
    "id",
    "section",
    "says",
    "page",
    "figure",
    "parts",
    "readings",
    "judged",
    "fixed",
    "why",
    "found",
    "unmeasurable",
    "key",
}
_PART_KEYS = {"setting", "change", "sweep", "where", "measure", "args", "rule", "label", "fact"}
_READING_KEYS = {"label", "measure", "args", "rule", "fact"}
_SHARED_KEYS = {"measure", "args", "rule"}  # a claim may give these once for all its parts


@dataclass(frozen=True)
class Reading:
    """One way of reading a claim's sentence: the measure its parts are judged by."""

    label: str
    measure: str | None = None
    args: dict = field(default_factory=dict)
    rule: dict = field(default_factory=dict)
    fact: str | None = None


@dataclass(frozen=True)
class Part(Reading):
    """One thing a claim says: a rule on a measure of one setting, a sweep, or a fact."""

    setting: str | None = None
    change: dict = field(default_factory=dict)
    sweep: str | None = None
    where: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Claim:
    """A claim of the study: where it is, what it says, and how it is judged.

    A claim with several `readings` is judged on each; ``judged`` is the index of the
    one that decides, where one does, and ``fixed``
    says why that reading decides (the study's words that name it, or the one reading
    the report gives every claim of its kind of quantity). Otherwise ``judged`` is None
    and every reading counts: the claim is partly true when they split. A ``key`` claim
    is one of the findings the report's first page opens with.
    """

    id: str
    section: str
    says: str
    parts: tuple[Part, ...] = ()
    readings: tuple[Reading, ...] = ()
    judged: int | None = None
    fixed: str = ""
    why: str = ""
    found: str = ""
    unmeasurable: str = ""
    page: str | None = None
    figure: str | None = None
    key: bool = False

    @property
    def measured(self) -> bool:
        """Whether some part of some reading is judged on learning runs (not a fact)."""
        return any(
            p.setting is not None
            for k in range(max(1, len(self.readings)))
            for p in self.resolved(k if self.readings else None)
        )

    @property
    def textual(self) -> bool:
        """Whether the claim is the study's text against itself (verdict: inconsistent)."""
        return bool(self.found)

    @property
    def checkable(self) -> bool:
        """Whether anything here can check the claim.

        Not one about the study's own code or machine, which only its authors could see
        (its verdict is *not checkable*; ``unmeasurable`` says why).
        """
        return not self.unmeasurable

    def resolved(self, reading: int | None) -> list[Part]:
        """The parts with reading ``reading``'s measure, arguments and rule filled in."""
        if reading is None or not self.readings:
            return list(self.parts)
        r = self.readings[reading]
        out = []
        for p in self.parts:
            out.append(
                dataclasses.replace(
                    p,
                    measure=p.measure or r.measure,
                    args={**r.args, **p.args} if not p.measure else p.args,
                    rule=p.rule or r.rule,
                    fact=p.fact or r.fact,
                )
            )
        return out


def _mapping(value: Any, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{where} must be a mapping; got {value!r}")
    return dict(value)


def _check_keys(entry: dict, allowed: set, where: str) -> None:
    extra = sorted(set(entry) - allowed)
    if extra:
        raise ConfigError(
            f"{where}: unknown key(s) {', '.join(extra)}; allowed: {', '.join(sorted(allowed))}"
        )


def _check_rule(rule: dict, where: str) -> None:
    names = [k for k in rule if k != "than"]
    pairwise = names and names[0] in ("less", "greater")
    if len(names) != 1 or names[0] not in _RULES or ("than" in rule) != bool(pairwise):
        raise ConfigError(f"{where}: rule must be one of {', '.join(_RULES)}; got {rule!r}")
    name, value = next(iter(rule.items()))
    if name == "between" and not (
        isinstance(value, list) and len(value) == 2 and value[0] <= value[1]
    ):
        raise ConfigError(f"{where}: between must be [low, high] with low <= high; got {value!r}")
    if name in ("less", "greater") and not (isinstance(value, list) and value):
        raise ConfigError(
            f"{where}: {name} must be a non-empty list of sweep values; got {value!r}"
        )


def claims_file(folder: Path | str | None = None) -> Path:
    """The claims file of the study in ``folder`` (None: the CMPSCI 687 study)."""
    return study.folder_of(folder) / "claims.yml"


#: A claim's words as a paragraph gives them: ``[words]{#<claim id>}``.
_MARKED = re.compile(r"\[([^\]]+)\]\{#([a-z0-9-]+)\}")
#: A claim's ``says`` that quotes a paragraph's marked words: ``{paragraphs:<claim id>}``.
_QUOTE = re.compile(r"\{paragraphs:([a-z0-9-]+)\}")


def paragraphs(algo: str, folder: Path | str | None = None) -> dict[str, dict[str, str]]:
    """The study's paragraphs of ``algo``'s pages, as the pages print them.

    A paragraph of ``paragraphs.yml`` (`rl687.study.settings.paragraphs`) may mark the
    words of a claim, ``[words]{#<claim id>}``, which that claim's ``says`` quotes
    (`load_claims`), so that words both give are written once; the mark is not printed.
    """
    raw = study.paragraphs(algo, folder)
    return {
        env_id: {section: _MARKED.sub(r"\1", text) for section, text in by.items()}
        for env_id, by in raw.items()
    }


def _marked_words(folder: Path | str | None) -> dict[str, str]:
    """Every claim's words that a paragraph of the study marks, by claim id."""
    return {
        m.group(2): m.group(1)
        for algo in dict.fromkeys(a for a, _ in study.pages(folder))
        for by in study.paragraphs(algo, folder).values()
        for text in by.values()
        for m in _MARKED.finditer(text)
    }


def paragraph_of(claim: Claim, folder: Path | str | None = None) -> str | None:
    """The paragraph of the page section a claim is judged on, or None if it names none.

    A claim's ``page`` is a setting of the study and the first word of its ``figure``
    a section of that setting's page; the study's paragraph of that section
    (`paragraphs`) is what the page prints of it.
    """
    if not (claim.page and claim.figure):
        return None
    algo, env_id = study.setting_keys(folder)[claim.page]
    section = claim.figure.split("_")[0]
    return paragraphs(algo, folder).get(env_id, {}).get(section)


def load_claims(path: Path | str | None = None, folder: Path | str | None = None) -> list[Claim]:
    """Read and check a claims file against the settings of the study in ``folder``.

    Parameters
    ----------
    path : path, optional
        The claims file; by default the study's own (`claims_file`).
    folder : path, optional
        The study folder whose settings the claims name (None: the CMPSCI 687 study).

    Raises
    ------
    ConfigError
        Naming the claim and the field that is wrong.
    """
    path = Path(path) if path is not None else claims_file(folder)
    keys = study.setting_keys(folder)
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or not isinstance(data.get("claims"), list):
        raise ConfigError(f"{path} must be a mapping with a list 'claims'")
    claims: list[Claim] = []
    marked: dict[str, str] | None = None  # the paragraphs' marked words, read when quoted
    for i, entry in enumerate(data["claims"]):
        where = f"{path.name}, claim {i + 1}"
        if not isinstance(entry, dict):
            raise ConfigError(f"{where} must be a mapping")
        where = f"{path.name}, claim {entry.get('id', i + 1)}"
        _check_keys(entry, _CLAIM_KEYS | _SHARED_KEYS, where)
        for key in ("id", "section", "says"):
            if not isinstance(entry.get(key), str) or not entry[key]:
                raise ConfigError(f"{where}: {key} must be a non-empty string")
        if any(c.id == entry["id"] for c in claims):
            raise ConfigError(f"{where}: id {entry['id']!r} is used twice")
        shared = {k: entry[k] for k in _SHARED_KEYS if k in entry}
        readings = []
        for j, r in enumerate(entry.get("readings") or []):
            _check_keys(r, _READING_KEYS, f"{where}, reading {j + 1}")
            readings.append(
                Reading(
                    label=str(r.get("label", f"reading {j + 1}")),
                    measure=r.get("measure"),
                    args=_mapping(r.get("args"), f"{where}, reading {j + 1}, args"),
                    rule=_mapping(r.get("rule"), f"{where}, reading {j + 1}, rule"),
                    fact=r.get("fact"),
                )
            )
        parts = []
        for j, p in enumerate(entry.get("parts") or []):
            pw = f"{where}, part {j + 1}"
            _check_keys(p, _PART_KEYS, pw)
            p = {**shared, **p}
            parts.append(
                Part(
                    label=str(p.get("label", f"part {j + 1}")),
                    setting=p.get("setting"),
                    change=_mapping(p.get("change"), f"{pw}, change"),
                    sweep=p.get("sweep"),
                    where=_mapping(p.get("where"), f"{pw}, where"),
                    measure=p.get("measure"),
                    args=_mapping(p.get("args"), f"{pw}, args"),
                    rule=_mapping(p.get("rule"), f"{pw}, rule"),
                    fact=p.get("fact"),
                )
            )
        found = entry.get("found") or ""
        unmeasurable = entry.get("unmeasurable") or ""
        if (bool(parts) + bool(found) + bool(unmeasurable)) != 1:
            raise ConfigError(
                f"{where}: give one of parts (to judge), found (the study against itself) or "
                "unmeasurable (why nothing here can check it)"
            )
        judged, fixed = entry.get("judged"), " ".join(str(entry.get("fixed") or "").split())
        if (judged is None) != (not fixed) or (fixed and not readings):
            raise ConfigError(
                f"{where}: judged and fixed go together, on a claim with readings: fixed quotes "
                "the study's sentence that fixes the reading, judged its index"
            )
        if judged is not None and not (
            isinstance(judged, int) and not isinstance(judged, bool) and 0 <= judged < len(readings)
        ):
            raise ConfigError(
                f"{where}: judged must be the index of a reading, 0..{len(readings) - 1}"
            )
        says, quote = entry["says"], _QUOTE.fullmatch(entry["says"])
        if quote:
            marked = _marked_words(folder) if marked is None else marked
            if quote.group(1) not in marked:
                raise ConfigError(f"{where}: says quotes {says}, which no paragraph marks")
            says = marked[quote.group(1)]
        claim = Claim(
            id=entry["id"],
            section=entry["section"],
            says=says,
            parts=tuple(parts),
            readings=tuple(readings),
            judged=judged,
            fixed=fixed,
            why=" ".join(str(entry.get("why", "")).split()),
            found=" ".join(str(found).split()),
            unmeasurable=" ".join(str(unmeasurable).split()),
            page=entry.get("page"),
            figure=entry.get("figure"),
            key=bool(entry.get("key", False)),
        )
        for k in range(max(1, len(readings))) if parts else []:
            for j, part in enumerate(claim.resolved(k if readings else None)):
                _check_part(
                    part,
                    keys,
                    f"{where}, part {j + 1}" + (f", reading {k + 1}" if readings else ""),
                )
        claims.append(claim)
    return claims


def _check_part(part: Part, keys: dict, where: str) -> None:
    if (part.fact is None) == (part.setting is None):
        raise ConfigError(f"{where}: a part needs exactly one of fact and setting")
    if part.fact is not None:
        if part.fact not in FACTS:
            raise ConfigError(
                f"{where}: unknown fact {part.fact!r}; known: {', '.join(sorted(FACTS))}"
            )
    else:
        if part.setting not in keys:
            raise ConfigError(
                f"{where}: unknown setting {part.setting!r}; known: {', '.join(keys)}"
            )
        if part.measure not in MEASURES:
            raise ConfigError(
                f"{where}: measure must be one of {', '.join(MEASURES)}; got {part.measure!r}"
            )
        if part.sweep is not None and part.sweep not in SWEEPS:
            raise ConfigError(
                f"{where}: sweep must be one of {', '.join(SWEEPS)}; got {part.sweep!r}"
            )
    _check_rule(part.rule, where)
    name = next(iter(part.rule))
    if (name in ("best", "less", "greater")) != (part.sweep is not None):
        raise ConfigError(f"{where}: the rules best, less and greater need a sweep, and only they")


# -- settings, sweeps and the runs they need ------------------------------------------------


def as_change(sweep: str, value: Any) -> dict:
    """The hyperparameter change of one value of sweep ``sweep``, e.g. ``{"alpha": 0.01}``."""
    names = SWEEPS[sweep]
    values = list(value) if len(names) > 1 else [value]
    if len(values) != len(names):
        raise ConfigError(f"a value of sweep {sweep} must give {', '.join(names)}; got {value!r}")
    return dict(zip(names, values, strict=True))


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def sweep_values(part: Part, sweeps: dict) -> list:
    """The values of the sweep a part names, as the page runs them, filtered by ``where``.

    Raises
    ------
    ConfigError
        If the page has no such sweep, or a value the rule names is not in it exactly.
    """
    have = (sweeps.get(part.setting) or {}).get(part.sweep)
    if not isinstance(have, list) or not have:
        raise ConfigError(
            f"claim part {part.label!r}: the page of {part.setting} has no sweep {part.sweep!r}"
        )
    values = [
        v for v in have if all(as_change(part.sweep, v)[k] == x for k, x in part.where.items())
    ]
    name, named = next(iter(part.rule.items()))
    wanted = [named] if name == "best" else [*named, *part.rule.get("than", [])]
    for value in wanted:
        if not any(_same(value, v) for v in values):
            raise ConfigError(
                f"claim part {part.label!r} names {', '.join(SWEEPS[part.sweep])} = {value!r}, "
                f"which is not in the sweep {part.sweep} of {part.setting}"
                f"{' where ' + str(part.where) if part.where else ''}: {values!r}"
            )
    return values


def check_claims(claims: Iterable[Claim], settings: dict, sweeps: dict) -> None:
    """Check that every setting and sweep value the claims name is run by the report.

    Raises
    ------
    ConfigError
        Naming the claim and the missing setting; never substitutes a neighbour.
    """
    for claim in claims:
        for k in range(max(1, len(claim.readings))):
            for part in claim.resolved(k if claim.readings else None):
                if part.setting is None:
                    continue
                if part.setting not in settings:
                    raise ConfigError(f"claim {claim.id}: settings has no {part.setting!r}")
                if part.sweep is not None:
                    try:
                        sweep_values(part, sweeps)
                    except ConfigError as err:
                        raise ConfigError(f"claim {claim.id}: {err}") from None


def changes_of(part: Part, sweeps: dict) -> list[dict]:
    """The hyperparameter changes of every setting a part is judged on."""
    if part.sweep is None:
        return [dict(part.change)]
    return [{**part.change, **as_change(part.sweep, v)} for v in sweep_values(part, sweeps)]


def needed(claims: Iterable[Claim], sweeps: dict) -> list[tuple[str, dict]]:
    """Every (setting, change) the claims are judged on, each once, in order."""
    out: list[tuple[str, dict]] = []
    for claim in claims:
        for k in range(max(1, len(claim.readings))):
            for part in claim.resolved(k if claim.readings else None):
                if part.setting is None:
                    continue
                for change in changes_of(part, sweeps):
                    if (part.setting, change) not in out:
                        out.append((part.setting, change))
    return out
