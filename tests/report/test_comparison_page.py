"""rl687.report.pages.comparison: the figure of both algorithms on one environment, and its CSV."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rl687.report.pages import comparison  # noqa: E402


def _frame(algo: str, level: float) -> pd.DataFrame:
    rng = np.random.default_rng(len(algo))
    returns = level + rng.integers(0, 30, size=(3, 12)).astype(float)
    return pd.DataFrame(
        {
            "algo": algo,
            "env_id": "CartPole-v1",
            "run": np.repeat(np.arange(3), 12),
            "episode": np.tile(np.arange(12), 3),
            "return": returns.ravel(),
            "length": 10,
            "diverged": False,
        }
    )


def test_the_figure_links_the_curves_it_draws_as_csv(tmp_path, monkeypatch) -> None:
    shown = {}
    monkeypatch.setenv("RL687_BOOK", "1")
    monkeypatch.setenv("RL687_GENERATED_DIR", str(tmp_path))
    monkeypatch.setattr(comparison, "figure", lambda fig, *a: shown.update(fig=fig, args=a))
    comparison.comparison_figure(_frame("sarsa", 100), _frame("actor-critic", 20), "CartPole-v1", 3)
    label, caption, _ = shown["args"]
    assert label == "fig-comparison-env-cartpole"
    assert caption.endswith(f"{{download}}`Its data as CSV <data/{label}.csv>`.")
    back = pd.read_csv(tmp_path / "data" / f"{label}.csv")
    assert list(back.columns) == ["setting", "episode", "mean", "lower", "upper", "runs"]
    assert set(back["runs"]) == {3} and len(back) == 2 * 12
    ax = shown["fig"].axes[0]
    lines = [line for line in ax.get_lines() if line.get_linestyle() == "-"]
    assert len(lines) == 2
    for line, (_, mine) in zip(lines, back.groupby("setting", sort=False), strict=True):
        np.testing.assert_array_equal(line.get_xdata(), mine["episode"])
        np.testing.assert_allclose(line.get_ydata(), mine["mean"], rtol=1e-6)
