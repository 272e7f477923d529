"""rl687.report.figures: what each figure draws, read back from its axes."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from rl687.envs.gridworld import CELLS  # noqa: E402
from rl687.report import figures  # noqa: E402


def _frame(returns: np.ndarray, env_id: str = "CartPole-v1", **columns) -> pd.DataFrame:
    runs, episodes = returns.shape
    return pd.DataFrame(
        {
            "env_id": env_id,
            **columns,
            "run": np.repeat(np.arange(runs), episodes),
            "episode": np.tile(np.arange(episodes), runs),
            "return": returns.ravel(),
            "length": np.full(runs * episodes, 10),
            "diverged": np.isnan(returns.ravel()),
        }
    )


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _sweep() -> pd.DataFrame:
    good = np.tile(np.linspace(10.0, 100.0, 20), (3, 1)) + np.arange(3)[:, None]
    bad = good.copy()
    bad[1, 12:] = np.nan  # a run of alpha = 1 diverges on episode 13
    return pd.concat([_frame(good, alpha=0.01), _frame(bad, alpha=1.0)], ignore_index=True)


def test_reward_curve_one_line_per_setting_with_legend_and_divergence_mark() -> None:
    ax = figures.plot_reward(_sweep(), hue="alpha", smooth=1)
    assert ax.get_xlabel() == "episode" and ax.get_ylabel() == "return"
    legend = ax.get_legend()
    assert legend.get_title().get_text() == "mean of 3 runs, 95% interval"
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels == ["α = 0.01", "α = 1 (diverged in 1/3 runs by episode 13)"]
    curves = [line for line in ax.get_lines() if line.get_linestyle() != "None"]
    assert len(curves) == 2
    # the diverged setting's curve stops before episode 13, and an x marks it there
    assert curves[0].get_xdata().tolist() == list(range(1, 21))
    assert curves[1].get_xdata().tolist() == list(range(1, 13))
    marks = [line for line in ax.get_lines() if line.get_marker() == "x"]
    assert len(marks) == 1 and marks[0].get_xdata()[0] == 13
    assert len(ax.collections) == 2  # a shaded interval per setting


def test_reward_interval_is_clipped_to_the_returns_the_environment_can_give() -> None:
    g = np.full((3, 5), 500.0)
    g[0] = 300.0
    ax = figures.plot_reward(_frame(g))
    (band,) = ax.collections
    top = max(p.vertices[:, 1].max() for p in band.get_paths())
    assert top == 500.0  # CartPole cannot return more than 500


def test_smoothed_reward_says_so_on_its_axis() -> None:
    ax = figures.plot_curve("reward", _sweep(), hue="alpha", smooth=5)
    assert ax.get_ylabel() == "return, mean of the last 5 episodes"


def test_learning_curve_plots_actions_taken_against_episodes() -> None:
    ax = figures.plot_learning_curve(_frame(np.ones((2, 4))))
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("actions taken", "episodes completed")
    (line,) = ax.get_lines()
    assert line.get_xdata().tolist() == [10.0, 20.0, 30.0, 40.0]  # 10 steps an episode
    assert line.get_ydata().tolist() == [1, 2, 3, 4]


def test_cumulative_reward_is_the_running_sum() -> None:
    ax = figures.plot_cumulative_reward(_frame(np.full((2, 3), 2.0)))
    assert ax.get_ylabel() == "cumulative return"
    assert ax.get_lines()[0].get_ydata().tolist() == [2.0, 4.0, 6.0]


def test_plot_curve_rejects_an_unknown_kind() -> None:
    with pytest.raises(ValueError, match="kind must be one of reward, learning, cumulative"):
        figures.plot_curve("regret", _sweep())


def test_sensitivity_plot_has_a_log_axis_a_line_per_n_and_marks_divergence() -> None:
    rows = []
    for n in (1, 4):
        for alpha in (0.01, 0.1, 1.0):
            g = np.full((2, 6), 50.0 * n) + np.array([[0.0], [2.0]])
            if alpha == 1.0 and n == 4:
                g[0, 2:] = np.nan
            rows.append(_frame(g, n=n, alpha=alpha))
    ax = figures.plot_sensitivity(pd.concat(rows, ignore_index=True), "alpha", 4, by="n")
    assert ax.get_xscale() == "log"
    assert ax.get_xlabel() == "α (log scale)" and ax.get_ylabel() == "mean return, first 4 episodes"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sorted(labels) == ["a run diverged", "n = 1", "n = 4"]
    assert len(ax.containers) == 2  # one errorbar line per n


def test_gridworld_values_draws_every_cell_and_checks_shapes() -> None:
    v = np.linspace(-1.0, 1.0, len(CELLS))
    pi = np.zeros(len(CELLS), dtype=int)
    ax = figures.plot_gridworld_values(v, pi, title="v", label="value")
    texts = [t.get_text() for t in ax.texts]
    assert "goal" in texts and "water" in texts and texts.count("obstacle") == 2
    assert len(ax.images) == 1
    assert ax.images[0].colorbar.ax.get_ylabel() == "value"
    with pytest.raises(ValueError, match=r"v must have shape \(23,\)"):
        figures.plot_gridworld_values(np.zeros(5))
    with pytest.raises(ValueError, match=r"pi must have shape \(23,\)"):
        figures.plot_gridworld_values(v, np.zeros(3, dtype=int))


def _legend_and_label(ax):
    fig = ax.figure
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    title = ax.get_legend().get_title()
    return title.get_window_extent(renderer), ax.xaxis.label.get_window_extent(renderer)


@pytest.mark.parametrize("settings", [2, 7])
def test_a_curve_legend_never_covers_the_x_axis_label(settings: int) -> None:
    # seven settings with a long divergence-like label: the legend is tall and one column
    # wide, the axes short, and its title used to be drawn over "episode"
    returns = np.tile(np.linspace(-500.0, -100.0, 30), (3, 1))
    names = [
        f"Sarsa(λ), λ = {s / 10:g}" + " (diverged)" * (s == settings - 1) * 6
        for s in range(settings)
    ]
    df = pd.concat([_frame(returns, algo=name) for name in names], ignore_index=True)
    _, ax = plt.subplots(figsize=figures.FIGSIZE)
    figures.plot_reward(df, hue="algo", ax=ax)
    legend, label = _legend_and_label(ax)
    assert legend.y1 <= label.y0
    # a legend that clears the label where it hangs is not moved
    anchor = ax.get_legend().get_bbox_to_anchor().transformed(ax.transAxes.inverted())
    if settings == 2:
        assert anchor.y0 == pytest.approx(-0.16)
    else:
        assert anchor.y0 < -0.16
