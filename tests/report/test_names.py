"""rl687.report.names: how a setting, a value and an interval are written."""

from __future__ import annotations

import numpy as np

from rl687.report import names


def test_setting_name_writes_symbols_and_short_values() -> None:
    assert names.setting_name(["alpha", "n"], [0.001, 8]) == "α = 0.001, n = 8"
    assert names.setting_name(["alpha_w", "alpha_theta"], [1e-4, 8.0]) == "α_w = 0.0001, α_θ = 8"
    assert names.setting_name(["algo", "env_id"], ["sarsa", "Acrobot-v1"]) == (
        "n-step SARSA, Acrobot-v1"
    )
    assert names.setting_name(["lanes"], [4]) == "lanes = 4"  # an unknown name as it is


def test_values_intervals_and_environments() -> None:
    assert names.format_value(np.float64(0.5)) == "0.5" and names.format_value(3) == "3"
    assert names.param_text("sigma") == "σ" and names.param_text("tol") == "tol"
    assert names.mean_ci_text(1.25, 1.0, 1.5, 1) == "1.2 [1.0, 1.5]"
    assert names.mean_ci_text(2.0, np.nan, np.nan, 0) == "2"
    assert names.env_name("rl687/GridWorld687-v0") == "the 687-GridWorld"
    assert names.env_name("CartPole-v1") == "CartPole-v1"


def test_an_algorithms_names_come_from_its_registry_entry() -> None:
    from rl687.learning.algorithms import ALGORITHMS

    ac = ALGORITHMS["actor-critic"]
    assert names.algo_title("actor-critic") == ac.title == "one-step actor-critic"
    assert names.algo_label("actor-critic") == "actor-critic"
    assert names.algo_abbreviation("actor-critic") == "AC"
    assert names.algo_subject("actor-critic") == "the actor-critic"
    # a field left empty takes the one before it: Sarsa(λ) is written one way everywhere
    lam = ALGORITHMS["sarsa-lambda"]
    assert lam.label == lam.abbreviation == lam.subject == lam.title == "Sarsa(λ)"
    assert lam.slug == "sarsa-lambda"
    assert names.algo_label("Sarsa(λ), λ = 0.9") == "Sarsa(λ), λ = 0.9"  # not an algorithm


def test_symbols_and_short_environment_names() -> None:
    assert names.symbols("step size {alpha}") == "step size α"
    assert names.symbols("sweep of {n}") == "sweep of n"
    assert names.setting_name(["lam"], [0.95]) == "λ = 0.95"
    assert names.env_short("rl687/GridWorld687-v0") == "GridWorld"
    assert names.env_short("MountainCar-v0") == "MountainCar"
    assert names.env_slug("Acrobot-v1") == "acrobot"
    assert names.env_slug("MountainCar-v0") == "mountaincar"
    assert names.env_slug("MountainCarContinuous-v0") == "mountaincarcontinuous-v0"
