"""rl687.report.pages.classic: the authors' setting and one per option, and their effects."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

import rl687
from rl687.report.pages import classic

PARAMS = dict(
    algo="sarsa-lambda", env_id="MountainCar-v0", order=3, alpha=0.01, lam=0.9, epsilon=0.0,
    gamma=1.0, episodes=50, runs=4, seed=0, smooth=5, first=5, last=10,
)  # fmt: skip


def test_the_page_plans_the_authors_setting_and_each_option_as_the_study_has_it() -> None:
    configs = classic.classic_configs(**PARAMS)
    assert list(configs) == ["authors", "without alpha_scaling", "without ties"]
    authors = configs["authors"]
    assert (authors.alpha_scaling, authors.ties) == (True, "random")
    assert configs["without alpha_scaling"] == authors.replace(alpha_scaling=False)
    assert configs["without ties"] == authors.replace(ties="first")
    assert classic.ClassicPage.planned(PARAMS) == list(configs.values())
    assert dataclasses.asdict(authors)["runs"] == 4


@pytest.mark.parametrize(
    "change,message",
    [
        ({"algo": "actor-critic"}, "algo must be one of ['sarsa', 'sarsa-lambda']"),
        ({"first": 0}, "first must be an integer >= 1"),
        ({"last": 0}, "last must be an integer >= 1"),
        ({"smooth": 1.5}, "smooth must be an integer >= 1"),
        ({"runs": 0}, "runs must be an integer >= 1"),
        ({"alpha": -1}, "alpha must be a finite number > 0"),
    ],
)
def test_a_bad_parameter_is_refused_by_name(change, message) -> None:
    with pytest.raises(rl687.ConfigError) as err:
        classic.ClassicPage.check({**PARAMS, **change})
    assert message in str(err.value)


def _frame(level: float, spread: float, runs: int = 6, episodes: int = 30) -> pd.DataFrame:
    rng = np.random.default_rng(int(level) % 97)
    returns = np.clip(level + spread * rng.standard_normal((runs, episodes)), -200, -1)
    return pd.DataFrame(
        {
            "env_id": "MountainCar-v0",
            "run": np.repeat(np.arange(runs), episodes),
            "episode": np.tile(np.arange(episodes), runs),
            "return": returns.ravel(),
            "length": 100,
            "diverged": False,
        }
    )


def test_each_option_is_set_against_the_authors_setting_at_both_ends() -> None:
    frames = {
        "authors": _frame(-120, 2),
        "without alpha_scaling": _frame(-160, 2),  # clearly lower
        "without ties": _frame(-120, 2),  # the same returns
    }
    table, lines = classic.option_effects(frames, first=5, last=10)
    assert list(table["setting"]) == [
        "the authors': alpha_scaling = True, ties = random",
        "alpha_scaling = False",
        "ties = first",
    ]
    assert list(table.columns) == [
        "setting", "first 5 episodes", "authors − it, first 5 episodes",
        "last 10 episodes", "authors − it, last 10 episodes",
    ]  # fmt: skip
    bullets = lines.splitlines()
    assert len(bullets) == 4
    assert bullets[0].startswith("- **alpha_scaling** (each feature's step size")
    assert " raises the mean return of the first 5 episodes by 3" in bullets[0]  # about 40
    assert "no difference beyond the spread between runs" in bullets[2]
    assert table.loc[2, "authors − it, last 10 episodes"].startswith("0.0 [")
