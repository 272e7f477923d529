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
