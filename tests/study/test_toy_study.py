"""A second, toy study (tests/study/toy_study/): data files and a notebook, nothing in Python.

It has one page, n-step SARSA on CartPole-v1, and two claims on it. The same library
code that builds and judges the CMPSCI 687 study reads its folder: its settings and
sweeps (`rl687.study.settings`), its paragraphs (the page's "The study." lines), its
claims (`rl687.study.claims`), and the audit judges them (`rl687.study.judging`). Its
notebook is executed by the report's own executor (`rl687.report.execution.execute`).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import nbformat
import pytest

from rl687.errors import ConfigError
from rl687.report import execution, plan
from rl687.study import settings as study
from rl687.study.claims import check_claims, load_claims, paragraph_of

pytestmark = pytest.mark.notebook

TOY = Path(__file__).parent / "toy_study"


def _outputs(nb) -> str:
    texts = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            texts += [data.get("text/markdown", ""), data.get("text/plain", "")]
            texts.append(out.get("text", ""))
    return "\n".join(t if isinstance(t, str) else "".join(t) for t in texts)


def test_the_toy_study_is_read_from_its_folder() -> None:
    assert study.setting_keys(TOY) == {"sarsa_cartpole": ("sarsa", "CartPole-v1")}
    assert study.runs(TOY) == 2
    assert study.sweeps(TOY) == {"sarsa_cartpole": {"alphas": [0.001, 0.01]}}
    claims = load_claims(folder=TOY)
    assert [c.id for c in claims] == ["toy-returns-positive", "toy-alpha-capped"]
    check_claims(claims, study.settings(TOY), study.sweeps(TOY))
    assert paragraph_of(claims[1], TOY).startswith("A tenfold step size")
    # the CMPSCI 687 study is untouched by it
    assert "sarsa_acrobot" in study.setting_keys()


def test_a_toy_claim_naming_a_setting_of_another_study_fails(tmp_path: Path) -> None:
    path = tmp_path / "claims.yml"
    path.write_text(
        "claims:\n  - {id: a, section: s, says: x, parts: [{setting: ac_acrobot,"
        " measure: mean_return, rule: {at_most: 0}}]}\n",
        encoding="utf-8",
    )
    load_claims(path)  # a setting of the CMPSCI 687 study
    with pytest.raises(ConfigError, match=r"unknown setting 'ac_acrobot'; known: sarsa_cartpole"):
        load_claims(path, folder=TOY)


def test_the_toy_study_builds_and_is_judged(tmp_path: Path) -> None:
    root = tmp_path / "toy"
    shutil.copytree(TOY, root)
    toy = plan.Execution("toy", Path("toy.ipynb"), {"study": "."})
    failures = execution.execute([toy], root, workers=1, cache=False, force=True)
    assert failures == []
    text = _outputs(nbformat.read(toy.output(root), as_version=4))
    paragraphs = study.paragraphs("sarsa", TOY)["CartPole-v1"]
    # the page prints the toy study's paragraphs, read from its folder
    for section in ("base", "alpha"):
        assert f"**The study.** {paragraphs[section]}" in text
    assert "Study fig. 2" in text  # its figure numbers
    # both claims are judged at its 2 runs and at 3, and nothing of the CMPSCI 687 study
    assert "| # | the study says | 2 runs | 3 runs |" in text
    assert "[1](#audit-toy-returns-positive)" in text
    assert "[2](#audit-toy-alpha-capped)" in text
    assert "[3](#audit-" not in text
    assert "sarsa-cartpole-order2-350" not in text
    row = next(line for line in text.splitlines() if "#audit-toy-alpha-capped" in line)
    assert row.count("{bdg-success}`holds`") == 2, row  # the return is capped at 500
    assert "α = 0.01: best single return of a run:" in text
