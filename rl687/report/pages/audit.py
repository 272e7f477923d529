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

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rl687.errors import ConfigError
from rl687.report import names
from rl687.report.pages.common import engine_options, figure_label
from rl687.report.pages.page import Page
from rl687.study import settings as study_data
from rl687.study.claims import Claim, check_claims, load_claims, needed
from rl687.study.judging import Judgement, config_of, counts, fetcher, judge, timed_facts

__all__ = [
    "BADGES",
    "AuditPage",
    "Column",
    "audit_configs",
    "badge",
    "check_budget",
    "columns",
    "deciding",
    "details",
    "seed_flags",
    "table",
]

#: How each verdict is shown (a sphinx-design badge).
BADGES = {
    "holds": "bdg-success",
    "partly": "bdg-warning",
    "undecided": "bdg-secondary",
    "does not hold": "bdg-danger",
    "inconsistent": "bdg-info",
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


@dataclass(frozen=True)
class Column:
    """A column of the verdict table: its header, its alignment and its cell of a claim.

    ``cell(i, claim)`` gets the claim's row number (from 1) and the claim.
    """

    header: str
    cell: Callable[[int, Claim], str]
    align: str = ":---"


def columns(
    few: dict[str, Judgement],
    many: dict[str, Judgement],
    runs: tuple[int, int],
    folder: Path | str | None = None,
) -> list[Column]:
    """The verdict table's columns: the claim, each verdict with its deciding number.

    The claim's cell gives its section, its words in short and the figure that shows
    its runs. A claim judged on no runs (a fact, or the study's text) has the same
    judgement at both numbers of runs: its second cell says so instead of repeating
    the numbers.
    """
    r1, r2 = runs

    def verdict(judged: dict[str, Judgement], second: bool) -> Callable[[int, Claim], str]:
        def cell(i: int, c: Claim) -> str:
            j = judged[c.id]
            if second and not c.measured:
                return f"{badge(j.verdict)} as at {r1} runs (judged on no runs)"
            changed = " **changed**" if second and few[c.id].verdict != j.verdict else ""
            number = deciding(j)
            return f"{badge(j.verdict)}{changed}" + (f" {_cell(number)}" if number else "")

        return cell

    def claim(i: int, c: Claim) -> str:
        shown = f" (runs: {_figure_link(c.page, c.figure, folder)})" if c.page and c.figure else ""
        return f"**{_cell(c.section)}** · {_cell(c.says)}{shown}"

    return [
        Column("#", lambda i, c: f"[{i}](#audit-{c.id})", "---:"),
        Column("the study says", claim),
        Column(f"at {r1} runs: verdict, deciding number", verdict(few, False)),
        Column(f"at {r2} runs: verdict, deciding number", verdict(many, True)),
    ]


def seed_flags(
    claims: list[Claim], many: dict[str, Judgement], other: dict[str, Judgement]
) -> list[Claim]:
    """The claims judged on runs whose verdict differs between the two base seeds.

    ``many`` and ``other`` are the judgements on the same number of runs from each base
    seed; a claim judged on facts or on the study's text alone is never flagged.
    """
    return [c for c in claims if c.id in other and many[c.id].verdict != other[c.id].verdict]


def table(
    claims: list[Claim],
    few: dict[str, Judgement],
    many: dict[str, Judgement],
    runs: tuple[int, int],
    folder: Path | str | None = None,
    extra: Sequence[Column] = (),
    *,
    other: dict[str, Judgement] | None = None,
    other_seed: int | None = None,
) -> str:
    """The verdict table (MyST Markdown): a row per claim, both verdicts, a link to its runs.

    Each verdict has beside it the number that decides it (`deciding`); ``extra``
    columns are added after the verdicts, before the link. With ``other`` (the
    judgements at the second number of runs from base seed ``other_seed``), a column
    more flags each claim judged on runs whose verdict from that seed differs from the
    first's (``differs:`` and that verdict; else ``same``); a claim not judged on runs
    has none there.
    """
    cols = columns(few, many, runs, folder)
    if other is not None:
        flagged = {c.id for c in seed_flags(claims, many, other)}

        def seed_cell(i: int, c: Claim) -> str:
            # a flag, in words that wrap, so that the table keeps its width
            if c.id not in other:
                return "–"
            return f"**differs:** {other[c.id].verdict}" if c.id in flagged else "same"

        extra = [*extra, Column(f"seed {other_seed}, {runs[1]} runs", seed_cell)]
    cols = [*cols, *extra]
    lines = [
        "| " + " | ".join(c.header for c in cols) + " |",
        "|" + "|".join(c.align for c in cols) + "|",
    ]
    for i, claim in enumerate(claims, 1):
        lines.append("| " + " | ".join(c.cell(i, claim) for c in cols) + " |")
    return "\n".join(lines)


def _reading_lines(j: Judgement, findings: bool) -> list[str]:
    """A judgement's readings, each with its verdict, and each part's finding if asked."""
    out = []
    for k, (label, verdict, found) in enumerate(j.readings):
        indent = "  "
        if label:
            judged = " (the study's text fixes this reading)" if k == j.judged else ""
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
) -> str:
    """Claim by claim: each reading, each part's numbers with intervals, at both run counts.

    With ``other`` (`table`), a claim judged on runs shows that judgement too: each
    reading's verdict, and every part's numbers where its verdict differs from the
    first base seed's.
    """
    out = []
    for i, c in enumerate(claims, 1):
        out.append(f"(audit-{c.id})=")
        out.append(f"**{i}. {_cell(c.section)}:** *{_cell(c.says)}*\n")
        if c.textual:
            out.append(f"{badge('inconsistent')} {c.found}\n")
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
        if len(c.readings) > 1:
            out.append(
                f"\n*The reading the study's text fixes:* \u201c{c.fixed}\u201d"
                if c.fixed
                else "\n*Every reading is judged:* the claim is partly true where they split."
            )
        if c.why:
            out.append(f"\n*Read as:* {c.why}")
        out.append("")
    return "\n".join(out)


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
        """Show how many claims got each verdict at each number of runs, then the table."""
        from IPython.display import Markdown, display

        tally = {r: counts(self.judged[r]) for r in self.runs}
        display(
            Markdown(
                "\n".join(
                    f"- **{r} runs:** "
                    + ", ".join(f"{badge(v)} {n}" for v, n in tally[r].items() if n)
                    for r in self.runs
                )
            )
        )
        few, many = (self.judged[r] for r in self.runs)
        display(
            Markdown(
                table(
                    self.claims,
                    few,
                    many,
                    self.runs,
                    self.folder,
                    other=self.other,
                    other_seed=self.other_seed,
                )
            )
        )

    def details(self) -> None:
        """Show each claim's readings and parts with their numbers, at both numbers of runs."""
        from IPython.display import Markdown, display

        few, many = (self.judged[r] for r in self.runs)
        display(
            Markdown(
                details(
                    self.claims, few, many, self.runs, other=self.other, other_seed=self.other_seed
                )
            )
        )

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
        display(Markdown("\n".join(rows) if rows else "No claim is judged on a time."))
