"""The audit's page: every claim of a study judged twice, rendered as MyST Markdown.

`AuditPage` is what the audit notebook calls: made from the page's parameters, it
checks them (`check_budget`), reads the study's claims, settings and sweeps
(`rl687.study.claims`, `rl687.study.settings`), computes every setting the claims
need once, at ``more_runs`` runs and in one batch, and judges each claim on the
first ``runs`` of them and on all of them (`rl687.study.judging`). With
``other_seed``, every claim judged on runs is judged a third time, on ``more_runs``
runs from that base seed, computed in the same batch: a verdict that differs
between the two base seeds (`seed_flags`) rests on the runs drawn, not on the
study. Its `AuditPage.verdicts` shows the verdict table, `AuditPage.details` each
claim's readings and numbers. `table` and `details` render judgements made anywhere.

Algorithm, environment and hyperparameter names come from `rl687.report.names`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rl687.errors import ConfigError
from rl687.report import names
from rl687.report.pages.common import engine_options, figure_label
from rl687.report.pages.page import Page
from rl687.study import settings as study_data
from rl687.study.claims import Claim, check_claims, load_claims, needed
from rl687.study.judging import (
    Finding,
    Judgement,
    config_of,
    counts,
    fetcher,
    judge,
    timed_facts,
)

__all__ = [
    "BADGES",
    "FINDINGS_FILE",
    "AuditPage",
    "audit_configs",
    "badge",
    "check_budget",
    "compact",
    "deciding",
    "details",
    "exact_table",
    "findings",
    "margins_table",
    "numbers_of",
    "order",
    "overview",
    "seed_flags",
    "text_table",
    "unchecked_table",
]

#: How each verdict is shown (a sphinx-design badge).
BADGES = {
    "holds": "bdg-success",
    "partly": "bdg-warning",
    "undecided": "bdg-secondary",
    "does not hold": "bdg-danger",
    "inconsistent": "bdg-info",
    "not checkable": "bdg-dark",
}


def badge(verdict: str) -> str:
    """A verdict as a coloured badge (MyST, sphinx-design)."""
    return f"{{{BADGES[verdict]}}}`{verdict}`"


def _figure_link(page: str, figure: str, folder: Path | str | None = None) -> str:
    """A link to a page's figure, named by its page and the study's figure number."""
    algo, env_id = study_data.setting_keys(folder)[page]
    number = study_data.page(algo, env_id, folder)["figures"].get(figure)
    name = names.algo_label(algo)
    env = names.env_short(env_id)
    which = f"study fig. {number}" if number is not None else "not in the study"
    return f"{{ref}}`{name} · {env}, {which} <{figure_label(page, figure)}>`"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def deciding(j: Judgement) -> str:
    """The number that decides a judgement: each part's, with its interval and runs.

    For a comparison it is the closest pair's difference with its margin, for a time
    the median with how many runs never reached it; where the runs cannot decide the
    rule whatever they show, the reason follows. A claim judged on several readings
    gives each reading's numbers, after its verdict (the study's text fixing one: that
    one's alone).
    """
    if not j.readings:
        return ""
    chosen = [j.readings[j.judged]] if j.judged is not None else j.readings

    def numbers(findings) -> str:
        several = len(findings) > 1
        out = []
        for f in findings:
            text = f.number or "–"
            if f.caveat and f.verdict == "undecided":
                text += f" ({f.caveat})"
            out.append(f"{f.label}: {text}" if several and f.label else text)
        return "; ".join(out)

    if len(chosen) == 1:
        return numbers(chosen[0][2])
    return " / ".join(
        f"*{label}* ({verdict}): {numbers(findings)}" for label, verdict, findings in chosen
    )


def _chosen(j: Judgement) -> list[tuple[str, str, list[Finding]]]:
    """The readings whose verdicts make the claim's: the one that decides, or every one."""
    return [j.readings[j.judged]] if j.judged is not None else list(j.readings)


def compact(j: Judgement) -> str:
    """A verdict's numbers as the overview gives them: each value and what the rule asks.

    Each part's value with its interval (the runs are the column's) and its test: the
    rule's range (``in [300, 400]``), or for a comparison its margin and how many
    rivals or pairs went each way. The verdict follows from these alone: each part's
    from its value and test, the claim's from its parts' (every part must hold), and,
    where every reading counts, from its readings' (partly where they split).
    """
    chosen = _chosen(j)
    if not chosen:
        return "–"

    def numbers(findings) -> str:
        several = len(findings) > 1
        out = []
        for f in findings:
            text = f.value or f.number or "–"
            if f.test:
                text += f" ({f.test})"
            if f.caveat and f.verdict == "undecided":
                text += f" — {f.caveat.split(':')[0]}"
            out.append(f"{_short(f.label)}: {text}" if several and f.label else text)
        return "; ".join(out)

    if len(chosen) == 1:
        return numbers(chosen[0][2])
    return " / ".join(
        f"*{_short(label)}* ({verdict}): {numbers(findings)}" for label, verdict, findings in chosen
    )


def _short(label: str) -> str:
    """A label as the overview writes it: its words before a colon (the detail has the rest)."""
    return label.split(":")[0]


def order(claims: list[Claim]) -> list[Claim]:
    """The claims in the order the page shows them: on runs, exact facts, the text, the rest.

    The claims judged on learning runs make the overview; those read off an environment
    exactly, those where the study's text disagrees with itself, and those about the
    study's own code that nothing here can check, are shown apart.
    """
    return (
        [c for c in claims if c.measured]
        + exact_claims(claims)
        + [c for c in claims if c.textual]
        + [c for c in claims if not c.checkable]
    )


def exact_claims(claims: list[Claim]) -> list[Claim]:
    """The claims read off the environments exactly: neither on runs, nor the text, nor unseen."""
    return [c for c in claims if not c.measured and not c.textual and c.checkable]


def numbers_of(claims: list[Claim]) -> dict[str, int]:
    """Each claim's number on the page (from 1), in the page's `order`."""
    return {c.id: i for i, c in enumerate(order(claims), 1)}


def overview(
    claims: list[Claim],
    few: dict[str, Judgement],
    many: dict[str, Judgement],
    runs: tuple[int, int],
    *,
    other: dict[str, Judgement] | None = None,
    other_seed: int | None = None,
) -> str:
    """The audit at a glance (MyST Markdown): a row per claim judged on runs.

    The claim's section and words, then at each number of runs (and, with ``other``,
    at the second number of runs from base seed ``other_seed``) its verdict with the
    numbers it rests on (`compact`). The row's number links to the claim's detail.
    """
    r1, r2 = runs
    number = numbers_of(claims)
    measured = [c for c in order(claims) if c.measured]
    heads = ["#", "the study says", f"{r1} runs", f"{r2} runs"]
    if other is not None:
        heads.append(f"{r2} runs, seed {other_seed}")
    rule = "|---:|" + "|".join([":---"] * (len(heads) - 1)) + "|"
    lines = ["| " + " | ".join(heads) + " |", rule]
    for c in measured:
        cells = [f"[{number[c.id]}](#audit-{c.id})", f"**{_cell(c.section)}** · {_cell(c.says)}"]
        for judged, second in ((few, False), (many, True)):
            j = judged[c.id]
            changed = " **changed**" if second and few[c.id].verdict != j.verdict else ""
            cells.append(f"{badge(j.verdict)}{changed} {_cell(compact(j))}")
        if other is not None:
            j = other[c.id]
            flag = " **differs**" if j.verdict != many[c.id].verdict else ""
            cells.append(f"{badge(j.verdict)}{flag} {_cell(compact(j))}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def exact_table(claims: list[Claim], judged: dict[str, Judgement]) -> str:
    """The claims read off the environments, judged once and exactly (MyST Markdown)."""
    number = numbers_of(claims)
    lines = ["| # | the study says | verdict, value (rule) |", "|---:|:---|:---|"]
    for c in exact_claims(claims):
        j = judged[c.id]
        lines.append(
            f"| [{number[c.id]}](#audit-{c.id}) | **{_cell(c.section)}** · {_cell(c.says)} | "
            f"{badge(j.verdict)} {_cell(compact(j))} |"
        )
    return "\n".join(lines)


def _said_table(claims: list[Claim], heading: str, said) -> str:
    """The claims for which ``said(claim)`` is a text, a row each with it (MyST Markdown)."""
    number = numbers_of(claims)
    lines = [f"| # | the study says | {heading} |", "|---:|:---|:---|"]
    for c in order(claims):
        if text := said(c):
            lines.append(
                f"| [{number[c.id]}](#audit-{c.id}) | **{_cell(c.section)}** · {_cell(c.says)} | "
                f"{_cell(text)} |"
            )
    return "\n".join(lines)


def text_table(claims: list[Claim]) -> str:
    """The claims where the study's own text disagrees with itself (MyST Markdown)."""
    return _said_table(claims, "what disagrees, and what is run here", lambda c: c.found)


def unchecked_table(claims: list[Claim]) -> str:
    """The claims about the study's own code, which nothing here can check (MyST Markdown)."""
    return _said_table(claims, "why nothing here can check it", lambda c: c.unmeasurable)


#: What each kind of measure is, as the margins table names it.
_KIND_NAMES = {
    "return": "a return",
    "difference": "a difference of returns",
    "spread": "a spread of returns",
    "episode": "a time, in episodes",
    "steps": "a time, in actions",
    "fraction": "a fraction",
    "divergence": "a share of runs that diverged",
}


def margins_table(folder: Path | str | None = None) -> str:
    """The margins of practical equivalence, by kind, with why, folded (MyST Markdown).

    From the study's claims file (`rl687.study.margins`): one row per kind of measure,
    its margin on each environment (environments with the same margin named together),
    a margin given as a share written as the share of what it scales with.
    """
    from rl687.study.margins import KINDS, margin_reasons, margins

    table = margins(folder)

    def written(value) -> str:
        if not isinstance(value, dict):
            return f"±{value:g}"
        of = {"episodes": "of a run's episodes", "largest": "of the largest compared"}
        return f"±{value['share']:.0%} {of[value['of']]}"

    reasons = margin_reasons(folder)
    lines = ["| kind of measure | margin | why |", "|:---|:---|:---|"]
    for kind in KINDS:
        by: dict[str, list[str]] = {}
        for env_id, row in table.items():
            by.setdefault(written(row[kind]), []).append(names.env_short(env_id))
        margin = (
            next(iter(by))
            if len(by) == 1
            else "; ".join(f"{m} ({', '.join(envs)})" for m, envs in by.items())
        )
        lines.append(f"| {_KIND_NAMES.get(kind, kind)} | {margin} | {_cell(reasons[kind])} |")
    return (
        "(audit-margins)=\n:::{dropdown} The margins of practical equivalence, each with its "
        "reason\n" + "\n".join(lines) + "\n:::"
    )


def seed_flags(
    claims: list[Claim], many: dict[str, Judgement], other: dict[str, Judgement]
) -> list[Claim]:
    """The claims judged on runs whose verdict differs between the two base seeds.

    ``many`` and ``other`` are the judgements on the same number of runs from each base
    seed; a claim judged on facts or on the study's text alone is never flagged.
    """
    return [c for c in claims if c.id in other and many[c.id].verdict != other[c.id].verdict]


def _reading_lines(j: Judgement, findings: bool) -> list[str]:
    """A judgement's readings, each with its verdict, and each part's finding if asked."""
    out = []
    for k, (label, verdict, found) in enumerate(j.readings):
        indent = "  "
        if label:
            judged = " (the reading that decides)" if k == j.judged else ""
            out.append(f"{indent}- reading *{label}*{judged}: {badge(verdict)}")
            indent = "    "
        if findings:
            out.extend(f"{indent}- {badge(f.verdict)} {f.text}" for f in found)
    return out


def details(
    claims: list[Claim],
    few: dict[str, Judgement],
    many: dict[str, Judgement],
    runs: tuple[int, int],
    *,
    other: dict[str, Judgement] | None = None,
    other_seed: int | None = None,
    folder: Path | str | None = None,
) -> str:
    """Claim by claim, each folded: every reading, each part's numbers with intervals.

    Each claim is a dropdown, in the page's `order` and under its number, headed by its
    verdict (at the second number of runs for a claim judged on runs) and opened by a
    link to it (``_static/rl687-audit.js``): the verdict at each number of runs, each
    reading with its verdict and each part's finding, the figure that shows the runs,
    and how the claim is read. With ``other`` (`overview`), a claim judged on runs
    shows that judgement too: each reading's verdict, and every part's numbers where
    its verdict differs from the first base seed's.
    """
    out = []
    number = numbers_of(claims)
    for c in order(claims):
        head = many[c.id].verdict if c.id in many else "inconsistent"
        if c.textual or not c.checkable:
            head = "inconsistent" if c.textual else "not checkable"
        out.append(f"(audit-{c.id})=")
        out.append(
            f":::{{dropdown}} {badge(head)} {number[c.id]}. {_cell(c.section)} · {_cell(c.says)}"
        )
        if c.textual or not c.checkable:
            out.append(f"{badge(head)} {c.found or c.unmeasurable}")
            out.append(":::\n")
            continue
        measured = c.measured
        shown = zip(runs, (few[c.id], many[c.id]), strict=True) if measured else [(0, few[c.id])]
        for runs_, j in shown:
            head = f"{runs_} runs" if measured else "exact, on the environment (no runs)"
            out.append(f"- **{head}:** {badge(j.verdict)}")
            out.extend(_reading_lines(j, findings=True))
        if other is not None and c.id in other:
            j = other[c.id]
            differs = j.verdict != many[c.id].verdict
            note = " — differs from the first base seed's" if differs else ""
            out.append(
                f"- **{runs[1]} runs from base seed {other_seed}:** {badge(j.verdict)}{note}"
            )
            out.extend(_reading_lines(j, findings=differs))
        if c.page and c.figure:
            out.append(f"\n*The runs:* {_figure_link(c.page, c.figure, folder)}.")
        if len(c.readings) > 1:
            out.append(
                f"\n*The reading that decides:* {c.fixed}"
                if c.fixed
                else "\n*Every reading is judged:* the claim is partly true where they split."
            )
        if c.why:
            out.append(f"\n*Read as:* {c.why}")
        out.append(":::\n")
    return "\n".join(out)


#: What a verdict says of a claim, in a sentence of the findings.
_SAYS = {
    "holds": "holds",
    "partly": "holds in part",
    "undecided": "cannot be decided",
    "does not hold": "does not hold",
    "inconsistent": "is inconsistent",
    "not checkable": "cannot be checked here",
}

#: The findings' groups, in order: a verdict and how its group is introduced.
_GROUPS = (
    ("holds", "Hold"),
    ("partly", "Hold in part"),
    ("does not hold", "Do not hold"),
    ("undecided", "Cannot be decided on these runs"),
    ("inconsistent", "The study's text disagrees with itself"),
    ("not checkable", "About the study's own code, which nothing here can check"),
)

#: The file of the findings that the audit writes beside its executed notebook, which
#: the report's first page includes.
FINDINGS_FILE = "audit_findings.md"


def _sentence(c: Claim, j: Judgement, runs: int, number: int) -> str:
    """A finding in one sentence: the claim, its verdict, each number with interval and runs."""
    parts = []
    for label, _, found in _chosen(j):
        several = len(found) > 1
        nums = "; ".join(
            (f"{_short(f.label)}: " if several and f.label else "")
            + (f.value or f.number or "–")
            + (f" ({f.test}; {runs} runs)" if f.test else f" ({runs} runs)")
            for f in found
        )
        parts.append(f"*{_short(label)}*: {nums}" if label and len(_chosen(j)) > 1 else nums)
    link = f"{{ref}}`claim {number} <audit-{c.id}>`"
    return (
        f"{badge(j.verdict)} **{_cell(c.section)}:** “{_cell(c.says)}” "
        f"{_SAYS[j.verdict]} at {runs} runs: {_cell(' / '.join(parts))} ({link})."
    )


def findings(
    claims: list[Claim],
    few: dict[str, Judgement],
    many: dict[str, Judgement],
    runs: tuple[int, int],
    *,
    other: dict[str, Judgement] | None = None,
    other_seed: int | None = None,
) -> str:
    """The key findings and every verdict in short (MyST Markdown), for the first page.

    Made from the judgements alone: the count of each verdict at the second number of
    runs, one sentence per ``key`` claim (`rl687.study.claims.Claim.key`) with every
    number it rests on, its interval and runs, and each verdict's claims with a link to
    each; for a claim that cannot be decided, why.
    """
    r1, r2 = runs
    number = numbers_of(claims)
    measured = [c for c in claims if c.measured]
    exact = exact_claims(claims)
    textual = [c for c in claims if c.textual]
    unseen = [c for c in claims if not c.checkable]
    tally = counts(many)
    changed = [c for c in measured if few[c.id].verdict != many[c.id].verdict]
    flagged = seed_flags(claims, many, other) if other is not None else []
    lines = [
        f"Of the study's {len(claims)} claims, {len(measured)} are judged on learning runs "
        f"(at the study's {r1} runs per setting and at {r2}"
        + (f", and again at {r2} from base seed {other_seed}" if other is not None else "")
        + f"), {len(exact)} exactly against the environments' definitions, and in "
        f"{len(textual)} the study's own text disagrees with itself; {len(unseen)} are about "
        f"the study's own code, which nothing here can check, and are counted apart. "
        f"At {r2} runs: "
        + ", ".join(f"{badge(v)} {n}" for v, n in tally.items() if n and v != "not checkable")
        + f". {len(changed)} verdicts on runs change between {r1} and {r2} runs"
        + (
            f", and {len(flagged)} differ between the two base seeds." if other is not None else "."
        ),
        "",
    ]
    key = [c for c in order(claims) if c.key]
    if key:
        lines += ["**Key findings.**", ""]
        lines += [f"- {_sentence(c, many[c.id], r2, number[c.id])}" for c in key]
        lines.append("")
    lines += [f"**The claims on runs, by their verdict at {r2} runs.**", ""]

    def links(group: list[Claim]) -> str:
        return ", ".join(
            f"{{ref}}`{number[c.id]} <audit-{c.id}>` ({_cell(c.section)})" for c in group
        )

    for verdict, title in _GROUPS:
        group = [c for c in measured if many[c.id].verdict == verdict]
        if not group:
            continue
        lines.append(f"- {badge(verdict)} **{title}** ({len(group)}): {links(group)}.")
        if verdict == "undecided":
            lines[-1] += " Each interval reaches across its rule's threshold:"
            for c in group:
                lines.append(
                    f"  - {{ref}}`claim {number[c.id]} <audit-{c.id}>`: "
                    f"{_cell(compact(many[c.id]))}"
                )
    lines += ["", "**The claims judged without runs.**", ""]
    for verdict, title in _GROUPS:
        group = [c for c in exact if many[c.id].verdict == verdict]
        if group:
            lines.append(
                f"- {badge(verdict)} **{title}**, read off the environments exactly "
                f"({len(group)}): {links(group)}."
            )
    lines.append(
        f"- {badge('inconsistent')} **{dict(_GROUPS)['inconsistent']}** ({len(textual)}): "
        f"{links(textual)}: nothing measured settles these."
    )
    if unseen:
        lines.append(
            f"- {badge('not checkable')} **{dict(_GROUPS)['not checkable']}** ({len(unseen)}): "
            f"{links(unseen)}: the study's program is not published with it."
        )
    return "\n".join(lines)


def check_budget(
    *, runs: Any, more_runs: Any, seed: Any, episodes: Any, other_seed: Any = None
) -> None:
    """Check the audit page's parameters before any run starts.

    Raises
    ------
    ConfigError
        Naming the parameter and what it may be.
    """
    from rl687.running.ranges import INT64_MAX

    def whole(value: Any, low: int) -> bool:
        return isinstance(value, int) and not isinstance(value, bool) and low <= value <= INT64_MAX

    if not whole(runs, 2):
        raise ConfigError(
            f"runs must be an integer >= 2 and <= {INT64_MAX} (an interval needs two runs); "
            f"got {runs!r}"
        )
    if not whole(more_runs, runs):
        raise ConfigError(
            f"more_runs must be an integer >= runs ({runs}) and <= {INT64_MAX}; got {more_runs!r}"
        )
    if not whole(seed, 0):
        raise ConfigError(f"seed must be an integer >= 0 and <= {INT64_MAX}; got {seed!r}")
    if other_seed is not None and (not whole(other_seed, 0) or other_seed == seed):
        raise ConfigError(
            f"other_seed must be None or an integer >= 0 and <= {INT64_MAX} other than seed "
            f"({seed}); got {other_seed!r}"
        )
    if episodes is not None and not whole(episodes, 1):
        raise ConfigError(
            f"episodes must be None or an integer >= 1 and <= {INT64_MAX}; got {episodes!r}"
        )


def audit_configs(params: dict[str, Any], base_seed: int | None = None) -> dict:
    """Every configuration the audit runs, at ``more_runs`` runs, keyed as `fetcher` reads them.

    From base seed ``base_seed`` (default ``params["seed"]``). The claims are read and
    checked against the study's settings and sweeps first (`check_claims`): a claim
    naming a setting or sweep value the study does not run stops here. Each
    configuration is in the range compiled code takes.
    """
    from rl687.running.ranges import check

    folder, episodes = params["study"], params["episodes"]
    settings = study_data.settings(folder)
    if episodes is not None:
        settings = {key: {**s, "episodes": episodes} for key, s in settings.items()}
    sweeps = study_data.sweeps(folder)
    claims = load_claims(folder=folder)
    check_claims(claims, settings, sweeps)
    return {
        (key, tuple(sorted(change.items()))): check(
            config_of(
                key,
                settings,
                change,
                params["more_runs"],
                params["seed"] if base_seed is None else base_seed,
                folder,
            )
        )
        for key, change in needed(claims, sweeps)
    }


def _machine() -> str:
    """The machine a timing was measured on, in words: its processor, cores and system."""
    import os
    import platform

    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            model = next(
                (line.split(":", 1)[1].strip() for line in f if line.startswith("model name")),
                model,
            )
    except OSError:
        pass
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return (
        f"{model}, {cores} core{'s' * (cores != 1)} available, {platform.system()} "
        f"{platform.release()}, Python {platform.python_version()}"
    )


class AuditPage(Page):
    """The audit of a study's claims, judged at two numbers of runs, from the page's parameters.

    Parameters
    ----------
    params : dict
        The page's parameters (`PARAMETERS`): ``runs``, runs per setting of the first
        judgement (None: the study's); ``more_runs``, runs per setting of the second
        judgement (runs 1 to ``runs`` are the same runs); ``seed``, the base seed (run
        r of every setting uses the stream of (seed, r)); ``other_seed``, a second base
        seed from which every claim judged on runs is judged again on ``more_runs`` runs
        (None: not judged again); ``episodes``, episodes per
        run of every setting (None: each setting's own); ``study``, the study's folder
        (`rl687.study.settings`; None: the CMPSCI 687 study).
    engine : dict, optional
        ``cache`` and ``workers`` of `rl687.run` (by default `engine_options`).

    Raises
    ------
    ConfigError
        For a bad parameter, or a claim naming a setting or sweep value the study does
        not run, before any run starts.
    """

    PARAMETERS = ("runs", "more_runs", "seed", "other_seed", "episodes", "study")

    def __init__(self, params: dict[str, Any], engine: dict | None = None):
        from myst_nb import glue

        from rl687.running.compute import compute

        super().__init__(params)
        p = self.params
        folder = self.folder = p["study"]
        runs, more_runs, seed, episodes = p["runs"], p["more_runs"], p["seed"], p["episodes"]
        self.other_seed = other_seed = p["other_seed"]
        settings = study_data.settings(folder)
        if episodes is not None:
            settings = {key: {**s, "episodes": episodes} for key, s in settings.items()}
        self.sweeps = study_data.sweeps(folder)
        self.runs = (runs, more_runs)
        self.claims = load_claims(folder=folder)
        check_claims(self.claims, settings, self.sweeps)  # a missing sweep value stops here
        engine = engine_options() if engine is None else engine
        # every setting once, at more_runs and in one batch; the judgement on `runs` reads
        # the first `runs` of them, which are the runs of the pages before
        wanted = needed(self.claims, self.sweeps)

        def configs_from(base_seed: int) -> dict:
            return {
                (key, tuple(sorted(change.items()))): config_of(
                    key, settings, change, more_runs, base_seed, folder
                )
                for key, change in wanted
            }

        configs = configs_from(seed)
        # the second base seed's runs go through the same computation (and results cache)
        others = configs_from(other_seed) if other_seed is not None else {}
        batch = [*configs.values(), *others.values()]
        computed = compute(batch, **engine)
        results = dict(zip(configs, computed[: len(configs)], strict=True))
        other_results = dict(zip(others, computed[len(configs) :], strict=True))
        #: the judgement of each claim, by number of runs then claim id
        self.judged = {
            r: {
                c.id: judge(
                    c,
                    fetcher(configs, results, r),
                    self.sweeps,
                    r,
                    symbol=names.param_text,
                    folder=folder,
                )
                for c in self.claims
            }
            for r in self.runs
        }
        #: the judgement of each claim judged on runs, on more_runs runs from other_seed
        self.other = (
            {
                c.id: judge(
                    c,
                    fetcher(others, other_results, more_runs),
                    self.sweeps,
                    more_runs,
                    symbol=names.param_text,
                    folder=folder,
                )
                for c in self.claims
                if c.measured
            }
            if other_seed is not None
            else None
        )
        few, many = (self.judged[r] for r in self.runs)
        self.changed = [c for c in self.claims if few[c.id].verdict != many[c.id].verdict]
        #: the claims whose verdict at more_runs runs differs between the two base seeds
        self.unstable = seed_flags(self.claims, many, self.other) if self.other else []
        glue("runs", runs, display=False)
        glue("other_seed", "none" if other_seed is None else other_seed, display=False)
        glue("measured", sum(c.measured for c in self.claims), display=False)
        glue("unstable", len(self.unstable), display=False)
        glue("more_runs", more_runs, display=False)
        glue("claims", len(self.claims), display=False)
        glue("changed", len(self.changed), display=False)

    @classmethod
    def check(cls, params: dict[str, Any]) -> dict[str, Any]:
        """The study's runs, both judgements' budget, every setting and its results' memory.

        `check_budget`, then `audit_configs` and `rl687.running.experiment.check_memory`.
        """
        from rl687.running.experiment import check_memory

        p = dict(params)
        if p["runs"] is None:
            p["runs"] = study_data.runs(p["study"])
        check_budget(
            runs=p["runs"],
            more_runs=p["more_runs"],
            seed=p["seed"],
            episodes=p["episodes"],
            other_seed=p["other_seed"],
        )
        check_memory(cls.planned(p))
        return p

    @classmethod
    def planned(cls, params: dict[str, Any]) -> list:
        """Every setting a claim is judged on, at ``more_runs`` runs, from both base seeds."""
        p = params
        seeds = [p["seed"]] if p["other_seed"] is None else [p["seed"], p["other_seed"]]
        return [c for s in seeds for c in audit_configs(p, s).values()]

    def verdicts(self) -> None:
        """Show how many claims got each verdict at each number of runs, then the overview."""
        from IPython.display import Markdown, display

        tally = {r: counts(self.judged[r]) for r in self.runs}
        display(
            Markdown(
                "\n".join(
                    f"- **{r} runs:** "
                    + ", ".join(
                        f"{badge(v)} {n}" for v, n in tally[r].items() if n and v != "not checkable"
                    )
                    for r in self.runs
                )
            )
        )
        few, many = (self.judged[r] for r in self.runs)
        display(
            Markdown(
                overview(
                    self.claims, few, many, self.runs, other=self.other, other_seed=self.other_seed
                )
            )
        )

    def exact(self) -> None:
        """Show the claims read off the environments, judged exactly, and those of the text."""
        from IPython.display import Markdown, display

        display(Markdown(exact_table(self.claims, self.judged[self.runs[0]])))

    def text(self) -> None:
        """Show the claims where the study's own text disagrees with itself."""
        from IPython.display import Markdown, display

        display(Markdown(text_table(self.claims)))

    def margins(self) -> None:
        """Show the margins of practical equivalence, each with its reason (`margins_table`)."""
        from IPython.display import Markdown, display

        display(Markdown(margins_table(self.folder)))

    def unchecked(self) -> None:
        """Show the claims about the study's own code, which nothing here can check."""
        from IPython.display import Markdown, display

        display(Markdown(unchecked_table(self.claims)))

    def details(self) -> None:
        """Show each claim's readings and parts with their numbers, folded, claim by claim."""
        from IPython.display import Markdown, display

        few, many = (self.judged[r] for r in self.runs)
        display(
            Markdown(
                details(
                    self.claims,
                    few,
                    many,
                    self.runs,
                    other=self.other,
                    other_seed=self.other_seed,
                    folder=self.folder,
                )
            )
        )

    def findings(self) -> str:
        """The findings (`findings`), written beside the executed notebook for the first page.

        The report's first page includes the file, `FINDINGS_FILE`, so that what it says
        the audit found is what this execution computed. Returns the text.
        """
        from rl687.report.plan import generated_dir

        few, many = (self.judged[r] for r in self.runs)
        text = findings(
            self.claims, few, many, self.runs, other=self.other, other_seed=self.other_seed
        )
        folder = generated_dir()
        folder.mkdir(parents=True, exist_ok=True)
        (folder / FINDINGS_FILE).write_text(text + "\n", encoding="utf-8")
        return text

    def timings(self) -> None:
        """Show the values of the timed facts, as this execution measured them.

        They are the machine's and differ between executions; the verdict table gives
        only their side of the rule's threshold, which is what reproduces.
        """
        from IPython.display import Markdown, display

        number = {c.id: i for i, c in enumerate(self.claims, 1)}
        rows = [
            f"- [claim {number[cid]}](#audit-{cid}), {label}: **{value:.3g}**; {how}."
            for cid, label, value, how in timed_facts(self.claims)
        ]
        if rows:
            rows.append(f"\nTimed on {_machine()}.")
        display(Markdown("\n".join(rows) if rows else "No claim is judged on a time."))
