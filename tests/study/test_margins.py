"""rl687.study.margins: the margins of practical equivalence and the verdict on a pair."""

from __future__ import annotations

import pytest

from rl687.analysis.intervals import Interval
from rl687.errors import ConfigError
from rl687.study import comparing, margins


def test_every_environment_of_the_study_has_a_margin_for_every_kind() -> None:
    table = margins.margins()
    for env_id in ("CartPole-v1", "Acrobot-v1", "rl687/GridWorld687-v0"):
        assert set(table[env_id]) == set(margins.KINDS)
    assert margins.margin_of("CartPole-v1", "return") == 10.0  # 2% of 500
    assert margins.margin_of("rl687/GridWorld687-v0", "return") == pytest.approx(0.4)
    with pytest.raises(ConfigError, match="no margin for return on Pendulum-v1"):
        margins.margin_of("Pendulum-v1", "return")


def test_a_margin_of_time_is_scaled_to_what_it_compares_and_says_why() -> None:
    # in episodes: 2% of a run's episodes; in actions: 2% of the largest time compared
    assert margins.margin_of("CartPole-v1", "episode", episodes=500) == pytest.approx(10)
    assert margins.margin_of("CartPole-v1", "episode", episodes=600) == pytest.approx(12)
    assert margins.margin_of("Acrobot-v1", "episode", episodes=1000) == pytest.approx(20)
    assert margins.margin_of("Acrobot-v1", "steps", largest=-40_000.0) == pytest.approx(800)
    assert margins.margin_of("Acrobot-v1", "steps", largest=float("inf")) == 0.0
    with pytest.raises(ValueError, match="share of episodes"):
        margins.margin_of("CartPole-v1", "episode")
    reasons = margins.margin_reasons()
    assert set(reasons) == set(margins.KINDS) and all(len(r) > 20 for r in reasons.values())


def test_a_bad_share_is_a_clear_error(tmp_path) -> None:
    folder = tmp_path
    (folder / "claims.yml").write_text(
        "margins:\n  CartPole-v1: {episode: {share: 2, of: episodes}}\nclaims: []\n",
        encoding="utf-8",
    )
    with pytest.raises(
        ConfigError, match=r"a share must be \{share: 0..1, of: episodes \| largest\}"
    ):
        margins.margins(folder)


def test_a_pair_returns_each_of_its_verdicts() -> None:
    def i(lo, hi):
        return Interval((lo + hi) / 2, lo, hi, 5, "paired t")

    assert margins.pair_verdict(i(12, 40), 10) == "better"
    assert margins.pair_verdict(i(-40, -12), 10) == "worse"
    assert margins.pair_verdict(i(-9, 9), 10) == "tied"
    assert margins.pair_verdict(i(5, 15), 10) == "undecided"
    assert margins.pair_verdict(i(float("nan"), 1), 10) == "undecided"


def test_best_returns_each_of_its_verdicts() -> None:
    assert comparing.best_verdict(["better", "better"]) == "holds"
    assert comparing.best_verdict(["better", "tied"]) == "partly"
    assert comparing.best_verdict(["tied", "undecided"]) == "undecided"
    assert comparing.best_verdict(["better", "tied", "worse"]) == "does not hold"
