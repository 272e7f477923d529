"""The audit's page (`rl687.report.pages.audit`): its table, details and parameter checks."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rl687.errors import ConfigError
from rl687.report import names
from rl687.report.pages import audit
from rl687.study.claims import Claim, Part
from rl687.study.judging import Finding, Judgement, judge


def _frame(returns: np.ndarray) -> pd.DataFrame:
    runs, episodes = returns.shape
    return pd.DataFrame(
        {
            "run": np.repeat(np.arange(runs), episodes),
            "episode": np.tile(np.arange(episodes), runs),
            "return": returns.ravel(),
            "length": returns.ravel().astype(int),
            "diverged": np.zeros(returns.size, bool),
        }
    )


def test_the_details_link_each_claim_to_its_figure_by_the_studys_number() -> None:
    claim = Claim(
        "c",
        "3.1 CartPole",
        "α = 0.001 | best",
        parts=(Part("p", setting="sarsa_cartpole"),),
        page="sarsa_cartpole",
        figure="alpha_reward",
    )
    few = {"c": Judgement("holds", [], None)}
    many = {"c": Judgement("undecided", [], None)}
    row = audit.overview([claim], few, many, (5, 30)).splitlines()[-1]
    assert "| [1](#audit-c) | **3.1 CartPole** · α = 0.001 \\| best |" in row
    assert "| {bdg-success}`holds` – | {bdg-secondary}`undecided` **changed** – |" in row
    shown = audit.details([claim], few, many, (5, 30))
    assert "(audit-c)=\n:::{dropdown} {bdg-secondary}`undecided` 1. 3.1 CartPole" in shown
    assert "{ref}`n-step SARSA · CartPole, study fig. 4 <fig-sarsa-cartpole-alpha-reward>`" in shown


def test_claims_judged_on_no_runs_are_shown_apart_and_judged_once() -> None:
    runs_claim = Claim("r", "3.1", "on runs", parts=(Part("p", setting="sarsa_cartpole"),))
    fact = Claim("f", "2.2 CartPole", "two actions", parts=(Part("p", fact="cartpole_actions"),))
    text = Claim("t", "4", "δ swapped", found="the pseudocode has it the other way")
    claims = [fact, text, runs_claim]
    j = Judgement(
        "holds",
        [("", "holds", [Finding("holds", "2 actions", "2 (exact)", value="2", test="= 2")])],
        None,
    )
    judged = {"f": j, "r": j, "t": Judgement("inconsistent", [], None)}
    assert [c.id for c in audit.order(claims)] == ["r", "f", "t"]
    assert audit.numbers_of(claims) == {"r": 1, "f": 2, "t": 3}
    glance = audit.overview(claims, judged, judged, (5, 30))
    assert "#audit-r" in glance and "#audit-f" not in glance and "#audit-t" not in glance
    row = audit.exact_table(claims, judged).splitlines()[-1]
    assert (
        row == "| [2](#audit-f) | **2.2 CartPole** · two actions | {bdg-success}`holds` 2 (= 2) |"
    )
    assert audit.text_table(claims).splitlines()[-1] == (
        "| [3](#audit-t) | **4** · δ swapped | the pseudocode has it the other way |"
    )


def test_a_claim_about_the_studys_own_code_is_not_checkable_and_counted_apart() -> None:
    runs_claim = Claim("r", "3.1", "on runs", parts=(Part("p", setting="sarsa_cartpole"),))
    code = Claim("u", "2.1", "it calls Gym", unmeasurable="its program is not published")
    claims = [code, runs_claim]
    unseen = judge(code, fetch=None, sweeps={}, runs=5)
    assert unseen.verdict == "not checkable" and unseen.readings == []
    j = Judgement("holds", [("", "holds", [Finding("holds", "ok", "1, 5 runs", value="1")])], None)
    judged = {"r": j, "u": unseen}
    assert [c.id for c in audit.order(claims)] == ["r", "u"]
    assert "#audit-u" not in audit.overview(claims, judged, judged, (5, 30))
    assert "#audit-u" not in audit.exact_table(claims, judged)
    assert audit.unchecked_table(claims).splitlines()[-1] == (
        "| [2](#audit-u) | **2.1** · it calls Gym | its program is not published |"
    )
    shown = audit.details(claims, judged, judged, (5, 30))
    assert ":::{dropdown} {bdg-dark}`not checkable` 2. 2.1 · it calls Gym" in shown
    assert "{bdg-dark}`not checkable` its program is not published" in shown
    text = audit.findings(claims, judged, judged, (5, 30))
    first = text.splitlines()[0]
    # counted apart: named in the first sentence, not among the verdicts at 30 runs
    assert "1 are about the study's own code" in first
    assert "`not checkable` 1" not in first and "`holds` 1" in first
    assert "**About the study's own code, which nothing here can check** (1)" in text


def test_each_verdict_has_its_numbers_and_what_the_rule_asks() -> None:
    claim = Claim("c", "s", "says", parts=(Part("p", setting="sarsa_cartpole"),))
    five = Finding(
        "undecided",
        "α = 1: fraction of runs diverged: 1.00 [0.48, 1.00] (5 runs)",
        "1.00 [0.48, 1.00], 5 runs",
        "5 runs cannot show a fraction of at least 0.5: 5 of 5 gives [0.48, 1]",
        value="1.00 [0.48, 1.00]",
        test="≥ 0.5",
    )
    thirty = Finding(
        "holds", "α = 1: ...", "1.00 [0.88, 1.00], 30 runs", value="1.00 [0.88, 1.00]", test="≥ 0.5"
    )
    few = {"c": Judgement("undecided", [("", "undecided", [five])], None)}
    many = {"c": Judgement("holds", [("", "holds", [thirty])], None)}
    assert audit.deciding(few["c"]) == (
        "1.00 [0.48, 1.00], 5 runs (5 runs cannot show a fraction of at least 0.5: "
        "5 of 5 gives [0.48, 1])"
    )
    # the overview gives the caveat's words before its colon; the detail has them all
    assert audit.compact(few["c"]) == (
        "1.00 [0.48, 1.00] (≥ 0.5) — 5 runs cannot show a fraction of at least 0.5"
    )
    header, _, row = audit.overview(
        [claim], few, many, (5, 30), other=many, other_seed=1
    ).splitlines()
    assert header == "| # | the study says | 5 runs | 30 runs | 30 runs, seed 1 |"
    assert row.endswith(
        "| {bdg-success}`holds` **changed** 1.00 [0.88, 1.00] (≥ 0.5) "
        "| {bdg-success}`holds` 1.00 [0.88, 1.00] (≥ 0.5) |"
    )


def test_details_give_every_reading_and_finding() -> None:
    claim = Claim("c", "s", "says", parts=(Part("p", setting="sarsa_cartpole"),))
    j = Judgement("partly", [("one way", "holds", [Finding("holds", "it held")])], 0)
    text = audit.details([claim], {"c": j}, {"c": j}, (5, 30))
    assert "(audit-c)=\n:::{dropdown} {bdg-warning}`partly` 1. s · says" in text
    assert "- **30 runs:** {bdg-warning}`partly`" in text
    assert "  - reading *one way* (the reading that decides): {bdg-success}`holds`" in text
    assert "    - {bdg-success}`holds` it held" in text
    assert text.rstrip().endswith(":::")


def test_a_finding_writes_the_reports_symbols() -> None:
    assert names.param_text("alpha_w") == "α_w" and names.param_text("alpha") == "α"
    part = Part(
        "pair",
        setting="ac_cartpole",
        sweep="alpha_pairs",
        measure="mean_return",
        rule={"best": [0.01, 0.01]},
    )
    claim = Claim("c", "s", "x", parts=(part,))
    rng = np.random.default_rng(0)
    data = {0.01: 400.0, 0.001: 100.0}

    def fetch(setting, change):
        return _frame(data[change["alpha_w"]] + rng.normal(0, 1, (5, 10)))

    sweeps = {"ac_cartpole": {"alpha_pairs": [[0.001, 0.001], [0.01, 0.01]]}}
    j = judge(claim, fetch, sweeps, 5, symbol=names.param_text)
    text = j.readings[0][2][0].text
    assert j.verdict == "holds"
    assert "(α_w, α_θ) = (0.01, 0.01) vs (α_w, α_θ) = (0.001, 0.001): advantage +" in text
    assert text.endswith(": better")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"runs": 1, "more_runs": 30, "seed": 0, "episodes": None}, "runs must be"),
        ({"runs": 5, "more_runs": 4, "seed": 0, "episodes": None}, "more_runs must be"),
        ({"runs": 5, "more_runs": 30, "seed": -1, "episodes": None}, "seed must be"),
        ({"runs": 5, "more_runs": 30, "seed": 0, "episodes": 0}, "episodes must be"),
        ({"runs": 5, "more_runs": 30, "seed": 0, "episodes": None, "other_seed": 0}, "other than"),
        ({"runs": 5, "more_runs": 30, "seed": 0, "episodes": None, "other_seed": -2}, "other_seed"),
        (
            {"runs": 5, "more_runs": 30, "seed": 0, "episodes": None, "other_seed": 1.0},
            "other_seed",
        ),
    ],
)
def test_bad_parameters_fail_before_any_run(kwargs: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        audit.check_budget(**kwargs)


def test_a_claim_whose_verdict_differs_between_the_base_seeds_is_flagged() -> None:
    runs_claim = Claim("r", "3.1", "on runs", parts=(Part("p", setting="sarsa_cartpole"),))
    steady = Claim("s", "3.2", "on runs too", parts=(Part("p", setting="sarsa_acrobot"),))
    fact = Claim("f", "2.2", "a fact", parts=(Part("q", fact="cartpole_actions"),))
    claims = [runs_claim, steady, fact]

    def j(verdict: str) -> Judgement:
        return Judgement(verdict, [("", verdict, [Finding(verdict, f"it {verdict}")])], None)

    few = {"r": j("undecided"), "s": j("holds"), "f": j("holds")}
    many = {"r": j("holds"), "s": j("holds"), "f": j("holds")}
    other = {"r": j("does not hold"), "s": j("holds")}  # the fact is not judged on runs
    assert [c.id for c in audit.seed_flags(claims, many, other)] == ["r"]
    assert audit.seed_flags(claims, many, {"r": j("holds"), "s": j("holds")}) == []
    text = audit.overview(claims, few, many, (5, 30), other=other, other_seed=1)
    header, _, *rows = text.splitlines()
    assert header.endswith("| 30 runs | 30 runs, seed 1 |")
    # these findings carry no number: "–" stands where the numbers go
    assert "**changed** – | {bdg-danger}`does not hold` **differs** – |" in rows[0]
    assert rows[1].endswith("{bdg-success}`holds` – | {bdg-success}`holds` – |")
    assert len(rows) == 2  # the fact is not a row of the overview
    assert all(row.count("|") == header.count("|") for row in rows)
    # without a second seed the table has no such column
    assert "seed" not in audit.overview(claims, few, many, (5, 30)).splitlines()[0]
    shown = audit.details(claims, few, many, (5, 30), other=other, other_seed=1)
    assert (
        "- **30 runs from base seed 1:** {bdg-danger}`does not hold` — differs from the first"
        in shown
    )
    assert "it does not hold" in shown  # the differing judgement's numbers are shown
    assert "- **30 runs from base seed 1:** {bdg-success}`holds`\n" in shown


def test_the_deciding_numbers_of_a_claim_read_two_ways_are_both_given() -> None:
    first = (
        "first episode with return 500",
        "does not hold",
        [Finding("does not hold", "", "212 [207, 220], 30 runs")],
    )
    settled = ("converged", "holds", [Finding("holds", "", "378 [368, 387], 30 runs")])
    both = audit.deciding(Judgement("partly", [first, settled], None))
    assert both == (
        "*first episode with return 500* (does not hold): 212 [207, 220], 30 runs / "
        "*converged* (holds): 378 [368, 387], 30 runs"
    )
    # the study's text fixes the second reading: its number alone decides
    assert audit.deciding(Judgement("holds", [first, settled], 1)) == "378 [368, 387], 30 runs"


def test_the_margins_table_gives_every_kind_on_every_environment_with_its_reason() -> None:
    from rl687.study.margins import KINDS, margin_reasons

    lines = audit.margins_table().splitlines()
    assert lines[1].startswith(":::{dropdown} The margins of practical equivalence")
    assert lines[2] == "| kind of measure | margin | why |" and lines[-1] == ":::"
    rows = lines[4:-1]
    assert len(rows) == len(KINDS)
    reasons = margin_reasons()
    for row, kind in zip(rows, KINDS, strict=True):
        assert row.endswith(f"| {reasons[kind]} |"), row
    # environments with the same margin are named together
    assert rows[0].startswith("| a return | ±10 (CartPole, Acrobot); ±0.4 (GridWorld) |")
    assert rows[3].startswith("| a time, in episodes | ±2% of a run's episodes |")
