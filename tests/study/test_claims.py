"""rl687.study.claims: the claims file loads and names only what the report runs; a bad claim is
a clear error."""

from __future__ import annotations

from pathlib import Path

import pytest

from rl687.errors import ConfigError
from rl687.study import claims as audit_claims
from rl687.study import settings as study


def test_the_claims_file_loads_and_names_only_what_the_report_runs() -> None:
    claims = audit_claims.load_claims()
    assert len(claims) >= 30
    assert len({c.id for c in claims}) == len(claims)
    audit_claims.check_claims(claims, study.settings(), study.sweeps())
    for c in claims:
        assert c.textual or c.parts or not c.checkable, c.id
        if c.page:
            assert c.page in study.setting_keys(), c.id
    assert any(c.readings for c in claims), "some claim must show more than one reading"


def test_a_claim_naming_a_setting_not_in_its_sweep_fails_naming_it(tmp_path: Path) -> None:
    path = tmp_path / "claims.yml"
    path.write_text(
        """
claims:
  - id: best-alpha
    section: "3.1"
    says: "alpha = 0.005 is best"
    parts:
      - {setting: sarsa_cartpole, sweep: alphas, measure: mean_return, rule: {best: 0.005}}
""",
        encoding="utf-8",
    )
    claims = audit_claims.load_claims(path)
    with pytest.raises(ConfigError, match=r"best-alpha.*alpha = 0\.005.*not in the sweep"):
        audit_claims.check_claims(claims, study.settings(), study.sweeps())
    # and a pair is matched whole, never by one coordinate
    path.write_text(
        """
claims:
  - id: pair
    section: "4.3"
    says: "(0.001, 0.001) is best"
    parts:
      - setting: ac_gridworld
        sweep: alpha_pairs
        measure: mean_return
        rule: {best: [0.001, 0.002]}
""",
        encoding="utf-8",
    )
    with pytest.raises(ConfigError, match=r"0\.002"):
        audit_claims.check_claims(audit_claims.load_claims(path), study.settings(), study.sweeps())


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("- {id: a, section: s, says: x}", "give one of parts"),
        ("- {id: a, section: s, says: x, found: y, unmeasurable: z}", "give one of parts"),
        ("- {id: a, section: s, says: x, colour: red, found: y}", "colour"),
        (
            "- {id: a, section: s, says: x, parts: [{setting: sarsa_cartpole, measure: vibes,"
            " rule: {at_most: 1}}]}",
            "measure must be one of",
        ),
        (
            "- {id: a, section: s, says: x, parts: [{setting: sarsa_cartpole,"
            " measure: mean_return, rule: {best: 1}}]}",
            "need a sweep",
        ),
        (
            "- {id: a, section: s, says: x, parts: [{fact: no_such_fact, rule: {equals: 1}}]}",
            "unknown fact",
        ),
    ],
)
def test_bad_claims_are_clear_errors(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "claims.yml"
    path.write_text("claims:\n" + text + "\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=message):
        audit_claims.load_claims(path)


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        # a reading chosen without the study's sentence that fixes it
        ("judged: 1", "judged and fixed go together"),
        ("fixed: 'the study says so'", "judged and fixed go together"),
        ("{judged: 5, fixed: 'the study says so'}", "judged must be the index"),
    ],
)
def test_a_reading_is_chosen_only_with_the_sentence_that_fixes_it(
    tmp_path: Path, entry: str, message: str
) -> None:
    extra = entry.strip("{}").split(", ") if entry.startswith("{") else [entry]
    lines = "\n".join(f"    {e}" for e in extra)
    path = tmp_path / "claims.yml"
    path.write_text(
        f"""
claims:
  - id: two-readings
    section: "3.1"
    says: "order 2 converges at around 350"
    parts:
      - {{setting: sarsa_cartpole, rule: {{between: [300, 400]}}}}
    readings:
      - {{measure: first_reaching, args: {{target: 500}}}}
      - {{measure: settled_episode, args: {{target: 500}}}}
{lines}
""",
        encoding="utf-8",
    )
    with pytest.raises(ConfigError, match=message):
        audit_claims.load_claims(path)


def test_the_audit_judges_fifty_claims_the_studys_definitions_and_settings_among_them() -> None:
    claims = {c.id: c for c in audit_claims.load_claims()}
    assert len(claims) >= 50
    new = [
        "cartpole-actions",
        "cartpole-discount",
        "acrobot-discount",
        "gridworld-definition",
        "sarsa-cartpole-episodes-800",
        "sarsa-cartpole-n8-best",
        "sarsa-acrobot-n8-best",
        "sarsa-cartpole-alpha-low-slow",
        "sarsa-cartpole-order2-fit",
        "sarsa-gridworld-n1-best",
    ]
    assert set(new) <= set(claims)
    # the v and θ̇ ranges are the study's choice: not judged against the environment
    ranges = claims["cartpole-ranges"]
    assert {p.fact for p in ranges.parts} == {"cartpole_x_bound", "cartpole_theta_bound"}
    # the Acrobot state is judged on both readings, none fixed by the study
    assert len(claims["acrobot-state"].readings) == 2 and claims["acrobot-state"].judged is None
