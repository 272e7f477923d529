"""rl687.report.interactive: a figure's numbers as CSV and as the page's script reads them."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from rl687.report import figures, interactive  # noqa: E402


def _frame() -> pd.DataFrame:
    """Two settings of three runs; the second's run 1 diverges at episode 4 (0-based)."""
    rng = np.random.default_rng(0)
    parts = []
    for alpha in (0.1, 1.0):
        returns = rng.integers(0, 50, size=(3, 8)).astype(float)
        if alpha == 1.0:
            returns[1, 4:] = np.nan
        parts.append(
            pd.DataFrame(
                {
                    "env_id": "CartPole-v1",
                    "alpha": alpha,
                    "run": np.repeat(np.arange(3), 8),
                    "episode": np.tile(np.arange(8), 3),
                    "return": returns.ravel(),
                    "length": 10,
                    "diverged": np.isnan(returns.ravel()),
                }
            )
        )
    return pd.concat(parts, ignore_index=True)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_the_series_are_the_lines_the_figure_draws():
    df = _frame()
    series = figures.curve_series("reward", df, "alpha", smooth=3)
    ax = figures.plot_reward(df, hue="alpha", smooth=3)
    lines = [line for line in ax.get_lines() if line.get_linestyle() == "-"]
    assert len(lines) == len(series) == 2
    for line, s in zip(lines, series, strict=True):
        np.testing.assert_array_equal(line.get_xdata(), s.episode)
        np.testing.assert_array_equal(line.get_ydata(), s.mean)
    # the diverged setting stops before the episode its run diverged on, 1-based
    assert series[1].first == 5 and list(series[1].episode) == [1, 2, 3, 4]
    assert series[0].first is None and len(series[0].episode) == 8
    assert series[1].note == " (diverged in 1/3 runs by episode 5)"


def test_the_learning_series_cannot_reach_below_one_action_an_episode():
    series = figures.curve_series("learning", _frame(), "alpha")
    for s in series:
        assert np.all(s.low >= s.episode)


def test_csv_rows_have_the_columns_and_numbers_of_the_curves(tmp_path):
    series = figures.curve_series("reward", _frame(), "alpha", smooth=1)
    rows = interactive.curve_rows(series)
    assert tuple(rows.columns) == interactive.CSV_COLUMNS
    assert len(rows) == 8 + 4
    path = interactive.write_csv(rows, tmp_path, "fig-x")
    assert path == tmp_path / "data" / "fig-x.csv"
    back = pd.read_csv(path)
    assert list(back["setting"].unique()) == ["α = 0.1", "α = 1"]
    np.testing.assert_allclose(back["mean"], rows["mean"], rtol=1e-6)
    np.testing.assert_allclose(back["upper"], rows["upper"], rtol=1e-6)
    assert set(back["runs"]) == {3}


def test_numbers_are_whole_when_whole_and_none_when_not_finite():
    assert interactive.number(23.0) == 23 and isinstance(interactive.number(23.0), int)
    assert interactive.number(np.nan) is None
    assert interactive.number(np.inf) is None
    assert interactive.number(1 / 3) == pytest.approx(1 / 3, rel=1e-6)


def test_the_chart_spec_holds_each_series_and_its_divergence():
    series = figures.curve_series("reward", _frame(), "alpha", smooth=1)
    spec = interactive.chart_spec(series, xlabel="episode", ylabel="return", title="t")
    assert [s["name"] for s in spec["series"]] == ["α = 0.1", "α = 1"]
    assert spec["series"][1]["first"] == 5 and len(spec["series"][1]["mean"]) == 4
    assert spec["series"][1]["note"].startswith("(diverged in 1/3 runs")
    assert spec["series"][0]["start"] == 1 and spec["series"][0]["runs"] == 3


def test_chart_html_holds_the_spec_packed_and_the_same_every_time():
    spec = {"title": "</script><b>", "series": [{"mean": [1, 2.5, None]}]}
    text = interactive.chart_html(spec, "fig-a")
    assert text == interactive.chart_html(spec, "fig-a")
    assert text.count("</script>") == 1 and 'data-figure="fig-a"' in text
    inner = text.split('data-encoding="gzip+base64">')[1].split("</script>")[0]
    assert interactive.unpacked(inner) == spec


def test_script_json_cannot_close_its_script_element():
    assert "</" not in interactive.script_json({"a": "</script>"})


def test_the_caption_link_is_a_download_of_the_csv():
    assert interactive.csv_link("fig-a") == "{download}`Its data as CSV <data/fig-a.csv>`"


def _sensitivity_frame() -> pd.DataFrame:
    """Three step sizes by two n, two runs of six episodes; at n = 4, α = 1 a run diverges."""
    rng = np.random.default_rng(1)
    parts = []
    for n in (1, 4):
        for alpha in (0.01, 0.1, 1.0):
            returns = rng.integers(0, 60, size=(2, 6)).astype(float)
            if n == 4 and alpha == 1.0:
                returns[0, 2:] = np.nan
            parts.append(
                pd.DataFrame(
                    {
                        "env_id": "CartPole-v1",
                        "n": n,
                        "alpha": alpha,
                        "run": np.repeat(np.arange(2), 6),
                        "episode": np.tile(np.arange(6), 2),
                        "return": returns.ravel(),
                        "diverged": np.isnan(returns.ravel()),
                    }
                )
            )
    return pd.concat(parts, ignore_index=True)


def test_the_sensitivity_csv_holds_the_points_and_error_bars_the_figure_draws(tmp_path):
    df = _sensitivity_frame()
    ax = figures.plot_sensitivity(df, "alpha", 4, by="n")
    rows = interactive.sensitivity_rows(
        figures.sensitivity_points(df, "alpha", 4, by="n"), "alpha", 4
    )
    back = pd.read_csv(interactive.write_csv(rows, tmp_path, "fig-s"))
    assert list(back.columns) == [
        "setting",
        "alpha",
        "episodes",
        "mean",
        "lower",
        "upper",
        "runs",
        "diverged",
    ]
    assert set(back["episodes"]) == {"1–4"} and set(back["runs"]) == {2}
    assert len(ax.containers) == 2
    for bars in ax.containers:
        name = bars.get_label()
        mine = back[(back["setting"] == name) & (back["diverged"] == 0)]
        line, _, (segments,) = bars.lines
        # the lines are spread sideways by a constant factor: the ratios of α are kept
        x = np.asarray(line.get_xdata(), dtype=float)
        np.testing.assert_allclose(x / x[0], mine["alpha"] / mine["alpha"].iloc[0])
        np.testing.assert_allclose(
            np.asarray(line.get_ydata(), dtype=float), mine["mean"], rtol=1e-6
        )
        ends = np.array([s[:, 1] for s in segments.get_segments()])
        np.testing.assert_allclose(ends[:, 0], mine["lower"], rtol=1e-6)
        np.testing.assert_allclose(ends[:, 1], mine["upper"], rtol=1e-6)
    assert sorted(back["setting"].unique()) == ["n = 1", "n = 4"]
    gone = back[back["diverged"] > 0]
    assert list(zip(gone["setting"], gone["alpha"], strict=True)) == [("n = 4", 1.0)]
    assert gone["mean"].isna().all()  # marked in the figure, not averaged


def test_the_grid_csv_holds_each_drawn_cell_its_value_and_its_arrow(tmp_path):
    from rl687.envs.gridworld import ACTION_NAMES, CELLS, GOAL_CELL, MOVES

    rng = np.random.default_rng(2)
    v, pi = rng.normal(size=len(CELLS)), rng.integers(0, 4, size=len(CELLS))
    ax = figures.plot_gridworld_values(v, pi)
    rows = interactive.grid_rows({"v": (v, pi), "w": (2 * v, None)})
    back = pd.read_csv(interactive.write_csv(rows, tmp_path, "fig-g"))
    assert list(back.columns) == ["state", "row", "column", "v", "v action", "w"]
    assert len(back) == len(CELLS) - 1 and GOAL_CELL not in zip(
        back["row"], back["column"], strict=True
    )
    image = ax.images[0].get_array()
    np.testing.assert_allclose(back["v"], image[back["row"], back["column"]], rtol=1e-6)
    np.testing.assert_allclose(back["w"], 2 * back["v"], rtol=1e-6)
    # each cell's label in the figure is its value in the CSV, to two decimals
    labels = {t.get_position(): t.get_text() for t in ax.texts if not hasattr(t, "xyann")}
    for r in back.itertuples():
        assert labels[r.column, r.row - 0.27] == f"{r.v:.2f}"
    # each arrow points the way of its action
    arrows = [a for a in ax.texts if hasattr(a, "xyann")]
    assert len(arrows) == len(back)
    for arrow, action in zip(arrows, back["v action"], strict=True):
        (x1, y1), (x0, y0) = arrow.xy, arrow.xyann
        dr, dc = MOVES[ACTION_NAMES.index(action)]
        assert (np.sign(y1 - y0), np.sign(x1 - x0)) == (dr, dc)
