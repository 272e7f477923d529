"""The study's folder (`rl687.study.settings`): settings, keys and paragraphs read from data."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from checks import ROOT

from rl687.errors import ConfigError
from rl687.study import settings as study
from rl687.study.claims import claims_file, load_claims, paragraph_of, paragraphs


def test_the_setting_keys_are_the_studys_data() -> None:
    keys = study.setting_keys()
    assert keys["sarsa_cartpole"] == ("sarsa", "CartPole-v1")
    assert keys["ac_gridworld"] == ("actor-critic", "rl687/GridWorld687-v0")
    assert sorted(keys.values()) == sorted(study.pages())
    assert study.setting_key("sarsa-lambda", "Acrobot-v1") == "sarsa_lambda_acrobot"


def test_a_study_without_keys_or_with_a_key_twice_fails(tmp_path: Path) -> None:
    data = yaml.safe_load((study.STUDY_DIR / "study.yml").read_text(encoding="utf-8"))
    data["sarsa"]["Acrobot-v1"]["key"] = "sarsa_cartpole"
    (tmp_path / "study.yml").write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(ConfigError, match="sarsa_cartpole.*twice"):
        study.setting_keys(tmp_path)
    missing = tmp_path / "missing"
    missing.mkdir()
    with pytest.raises(ConfigError, match="no file"):
        study.settings(missing)


def test_every_judged_claim_is_a_sentence_of_a_pages_paragraph() -> None:
    for claim in load_claims():
        if claim.page:
            assert paragraph_of(claim), claim.id


def test_a_claim_quotes_the_words_a_paragraph_marks_instead_of_writing_them_again(
    tmp_path: Path,
) -> None:
    claim = next(c for c in load_claims() if c.id == "sarsa-cartpole-n-good")
    raw = study.paragraphs("sarsa")["CartPole-v1"]["n"]
    assert f"[{claim.says}]{{#sarsa-cartpole-n-good}}" in raw
    assert "{paragraphs:sarsa-cartpole-n-good}" in claims_file().read_text(encoding="utf-8")
    assert claim.says not in claims_file().read_text(encoding="utf-8")
    printed = paragraphs("sarsa")["CartPole-v1"]["n"]
    assert printed == raw.replace("[" + claim.says + "]{#sarsa-cartpole-n-good}", claim.says)
    assert "{#" not in printed and paragraph_of(claim) == printed
    for name in ("study.yml", "claims.yml"):
        (tmp_path / name).write_text((study.STUDY_DIR / name).read_text(encoding="utf-8"))
    (tmp_path / "paragraphs.yml").write_text(
        "sarsa: {CartPole-v1: {n: 'n = 1 never gets a return above 0'}}", encoding="utf-8"
    )
    with pytest.raises(ConfigError, match="sarsa-cartpole-n-good.*no paragraph marks"):
        load_claims(folder=tmp_path)


def test_the_paragraphs_cover_each_section_of_the_algorithm_pages() -> None:
    for algo, sections in (("sarsa", {"base", "alpha", "n", "order"}), ("actor-critic", None)):
        paragraphs = study.paragraphs(algo)
        assert set(paragraphs) == {e for a, e in study.pages() if a == algo}
        for env_id, by_section in paragraphs.items():
            assert by_section and all(isinstance(t, str) and t for t in by_section.values())
            if sections:
                assert set(by_section) == sections, env_id
    assert study.paragraphs("sarsa-lambda") == {}  # not the study's: it reports nothing


@pytest.mark.parametrize("name", ["sarsa.ipynb", "actor_critic.ipynb"])
def test_the_algorithm_notebooks_write_no_study_text(name: str) -> None:
    source = "".join(
        "".join(c["source"]) for c in json.loads((ROOT / "notebooks" / name).read_text())["cells"]
    )
    assert "STUDY" not in source and "claims=" not in source
    for paragraph in study.paragraphs(name.removesuffix(".ipynb").replace("_", "-")).values():
        for text in paragraph.values():
            assert text[:40] not in source


def test_an_unknown_page_is_a_config_error_naming_it() -> None:
    assert ("sarsa", "CartPole-v1") in study.pages()
    assert study.page("sarsa", "CartPole-v1")["runs"] == 5
    with pytest.raises(ConfigError, match=r"algo must be one of .*sarsa.*; got 'q-learning'"):
        study.page("q-learning", "CartPole-v1")
    with pytest.raises(ConfigError, match=r"no setting of sarsa on 'MountainCar-v0'; it ran "):
        study.page("sarsa", "MountainCar-v0")
