"""rl687.report.pages.algorithm and the page helpers: what an algorithm's page runs and shows."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from checks import ROOT  # noqa: E402

from rl687.errors import ConfigError  # noqa: E402
from rl687.learning import algorithms as registry  # noqa: E402
from rl687.learning.algorithms import make_config  # noqa: E402
from rl687.learning.features import make_features  # noqa: E402
from rl687.report.pages import common as pages  # noqa: E402
from rl687.report.pages.algorithm import AlgorithmPage, greedy_returns  # noqa: E402
from rl687.report.plan import notebook_parameters  # noqa: E402

NOTEBOOKS = {"sarsa": "sarsa.ipynb", "actor-critic": "actor_critic.ipynb"}
OFF = {"cache": False, "workers": 1}


def _params(algo: str, **given) -> dict:
    """The page's parameters at the defaults of its notebook, changed by ``given``."""
    return {**notebook_parameters(ROOT / "notebooks" / NOTEBOOKS[algo]), **given}


@pytest.mark.parametrize("algo", list(NOTEBOOKS))
def test_page_parameters_are_those_of_the_notebooks_parameters_cell(algo: str) -> None:
    spec = registry.get(algo).page_spec
    names = list(notebook_parameters(ROOT / "notebooks" / NOTEBOOKS[algo]))
    assert names == list(spec.parameters) == list(AlgorithmPage.parameter_names(algo))
    assert set(pages.base_fields(algo)) <= set(spec.parameters)
    assert {s.parameter for s in spec.sweeps.values()} <= set(spec.parameters)


def test_the_page_opens_from_a_notebooks_variables_and_sets_up_the_plots() -> None:
    import matplotlib.pyplot as plt

    plt.rcParams["figure.dpi"] = 72
    namespace = {**_params("sarsa", env_id="Acrobot-v1"), "unrelated": 1}
    page = AlgorithmPage.open(namespace, "sarsa", claims={}, engine=OFF)
    assert "unrelated" not in page.params and page.params["alpha"] == 0.001
    assert plt.rcParams["figure.dpi"] == 100
    with pytest.raises(ConfigError, match="parameters cell lacks seed"):
        AlgorithmPage.open({k: v for k, v in namespace.items() if k != "seed"}, "sarsa", claims={})


def test_a_page_takes_the_studys_settings_and_lists_every_run() -> None:
    page = AlgorithmPage("sarsa", _params("sarsa", env_id="Acrobot-v1"), claims={}, engine=OFF)
    assert page.base["alpha"] == 0.001 and page.base["order"] == 1 and page.base["runs"] == 5
    assert page.title == "n-step SARSA on Acrobot-v1" and page.slug == "sarsa-acrobot"
    p = page.params
    sweeps = len(p["alphas"]) + len(p["ns"]) + len(p["orders"])
    configs = page.configs()
    assert len(configs) == 1 + sweeps + len(p["alphas"]) * len(p["ns"])
    assert configs[-1].episodes == p["sensitivity_episodes"]
    ac = AlgorithmPage("actor-critic", _params("actor-critic"), claims={}, engine=OFF)
    pairs = [(c.alpha_w, c.alpha_theta) for c in ac.configs()[1:5]]
    assert pairs == [tuple(pair) for pair in ac.params["alpha_pairs"]]


def test_a_bad_parameter_stops_the_page_naming_it() -> None:
    with pytest.raises(ConfigError, match="curves must be a non-empty list"):
        AlgorithmPage("sarsa", _params("sarsa", curves=["regret"]), claims={}, engine=OFF)
    with pytest.raises(ConfigError, match="algo must be one of .*sarsa.*; got 'q-learning'"):
        AlgorithmPage("q-learning", {}, claims={}, engine=OFF)
    with pytest.raises(ConfigError, match="sarsa-lambda has no algorithm page"):
        AlgorithmPage("sarsa-lambda", {}, claims={}, engine=OFF)
    page = AlgorithmPage("actor-critic", _params("actor-critic"), claims={}, engine=OFF)
    with pytest.raises(ValueError, match="section must be base or one of alpha, order"):
        page.section("n")


def test_a_section_shows_its_figures_table_and_claim(monkeypatch, capsys) -> None:
    shown, displayed = [], []
    monkeypatch.setattr(pages, "figure", lambda fig, label, caption, alt: shown.append(label))
    monkeypatch.setattr("IPython.display.display", lambda *objs: displayed.extend(objs))
    params = _params(
        "sarsa", env_id="rl687/GridWorld687-v0", episodes=6, runs=2, alphas=[], orders=[]
    )
    claims = {"rl687/GridWorld687-v0": {"base": "The study's words."}}
    page = AlgorithmPage("sarsa", params, claims=claims, engine=OFF)
    page.section("base")
    assert shown == ["fig-sarsa-gridworld-base-reward", "fig-sarsa-gridworld-base-cumulative"]
    table, claim, cap = (d.data for d in displayed)
    assert "<th>diverged runs</th>" in table and "<td>0/2</td>" in table
    assert claim.startswith("**The study.** The study's words.\n\n**This execution.**")
    assert "- **This setting**: mean return over the last 1 episodes" in claim
    assert cap.startswith("**The step cap.**")
    assert page.summaries["base"]["runs"].iloc[0] == 2
    page.section("alpha")
    assert "alphas is empty: no step-size sweep in this execution." in capsys.readouterr().out


def test_greedy_returns_play_the_argmax_action_on_the_same_test_episodes() -> None:
    config = make_config("sarsa", env_id="CartPole-v1", alpha=0.001, order=1, episodes=1)
    env = gym.make("CartPole-v1")
    phi = make_features(config, env.observation_space)
    # weights that always prefer action 1 (push right): the pole falls within a few dozen steps
    w = np.zeros((2, phi.n_features))
    w[1, 0] = 1.0
    returns = greedy_returns("CartPole-v1", phi, w, 3)
    assert returns == greedy_returns("CartPole-v1", phi, w, 3)  # the same seeds each time
    assert len(returns) == 3 and all(5 <= g < 100 for g in returns)
