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
