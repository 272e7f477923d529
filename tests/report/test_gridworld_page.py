"""rl687.report.pages.gridworld: the GridWorld's model, its solution and its value tables."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rl687.envs.gridworld import CELLS  # noqa: E402
from rl687.errors import ConfigError  # noqa: E402
from rl687.report.pages import gridworld as page  # noqa: E402


def test_parameters_are_checked_by_name() -> None:
    page.check_parameters(0.9, 1e-12)
    with pytest.raises(ConfigError, match=r"gamma must be a number in \[0, 1\)"):
        page.check_parameters(1.0, 1e-12)
    for tol in (0, float("inf"), float("nan")):
        with pytest.raises(ConfigError, match="tol must be a finite number > 0"):
            page.check_parameters(0.9, tol)


def test_as_grid_places_each_state_and_names_obstacles_and_goal() -> None:
    grid = page.as_grid(np.arange(len(CELLS), dtype=float), fmt="{:.0f}")
    assert grid.shape == (5, 5)
    assert grid.loc["row 0", "col 0"] == "0" and grid.loc["row 0", "col 4"] == "4"
    assert grid.loc["row 4", "col 4"] == "goal"
    assert (grid == "obstacle").sum().sum() == 2


def test_solve_prints_the_checks_of_value_iteration(capsys) -> None:
    model = page.show_model()
    assert model.P.shape == (len(CELLS), 4, len(CELLS))
    vi = page.solve(model, 0.9, 1e-12)
    out = capsys.readouterr().out
    assert "values agree to within 1e-9: True" in out
    assert "its policy takes an optimal action in every state: True" in out
    assert f"v*(start) = {vi.v[page.START]:.4f}" in out


def test_a_value_figure_links_its_values_as_csv(tmp_path, monkeypatch) -> None:
    import pandas as pd

    from rl687.report.pages import common

    shown = {}
    monkeypatch.setenv("RL687_BOOK", "1")
    monkeypatch.setenv("RL687_GENERATED_DIR", str(tmp_path))
    monkeypatch.setattr(common, "figure", lambda fig, *a: shown.update(fig=fig, args=a))
    monkeypatch.setattr(common, "show", lambda *a, **k: None)
    v = np.linspace(-3, 4, len(CELLS))
    pi = np.arange(len(CELLS)) % 4
    page.show_values(v, pi, label="v*(s)", name="fig-gw", caption="Values.", alt="A grid.")
    name, caption, _ = shown["args"]
    assert name == "fig-gw"
    assert caption == "Values. {download}`Its data as CSV <data/fig-gw.csv>`."
    back = pd.read_csv(tmp_path / "data" / "fig-gw.csv")
    assert list(back.columns) == ["state", "row", "column", "v*(s)", "v*(s) action"]
    image = shown["fig"].axes[0].images[0].get_array()
    np.testing.assert_allclose(back["v*(s)"], image[back["row"], back["column"]], rtol=1e-6)
    np.testing.assert_allclose(back["v*(s)"], v[back["state"]], rtol=1e-6)
