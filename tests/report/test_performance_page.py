"""rl687.report.pages.performance: the page's checks and what it reads of the report's timing."""

from __future__ import annotations

import json

import pytest

from rl687.errors import ConfigError
from rl687.report.pages import performance as page

GOOD = {"quick": True, "lane_counts": [1, 4], "orders": [1], "scaling_episodes": 1, "repeats": 2}


def test_parameters_are_checked_by_name() -> None:
    page.check_parameters(**GOOD)
    for name, value, message in (
        ("quick", 1, "quick must be True or False"),
        ("lane_counts", [], r"lane_counts must be a non-empty list of integers in \[1, 4096\]"),
        ("orders", [5], r"orders must be a non-empty list of integers in \[0, 4\]"),
        ("repeats", 1, r"repeats must be an integer in \[2, 20\]"),
        ("repeats", 21, r"repeats must be an integer in \[2, 20\]"),
        ("scaling_episodes", 0, r"scaling_episodes must be an integer in \[1, 10\]"),
    ):
        with pytest.raises(ConfigError, match=message):
            page.check_parameters(**{**GOOD, name: value})


def test_report_timing_reads_the_record(tmp_path, capsys, monkeypatch) -> None:
    shown = []
    monkeypatch.setattr(page.pages, "show", shown.append)
    page.report_timing(tmp_path / "none.json")
    assert capsys.readouterr().out == "no timing recorded yet: run `rl687 report`\n"
    record = {
        "notebook seconds": {"sarsa_cartpole": 12.5, "audit": 3.0},
        "total seconds": 15.6,
        "environment steps computed": 1234567,
    }
    (tmp_path / "t.json").write_text(json.dumps(record))
    page.report_timing(tmp_path / "t.json")
    assert shown[0]["notebook"].tolist() == ["sarsa_cartpole", "audit"]
    assert "16 s of wall time; 1,234,567 environment steps computed" in capsys.readouterr().out


def test_the_lanes_figure_csv_holds_its_means_and_intervals(tmp_path, monkeypatch) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import numpy as np
    import pandas as pd

    from rl687.report.pages import common

    shown = {}
    monkeypatch.setenv("RL687_BOOK", "1")
    monkeypatch.setenv("RL687_GENERATED_DIR", str(tmp_path))
    monkeypatch.setattr(common, "figure", lambda fig, *a: shown.update(fig=fig, args=a))
    monkeypatch.setattr(common, "show", lambda *a, **k: None)
    calls = iter(range(100))

    def measured(lanes):
        k = next(calls)
        return [
            {
                "lanes": n,
                "reference_us": 10.0 + k,
                "engine_us": 2.0 / n + k,
                "floor_us": 1.0 + k / n,
            }
            for n in lanes
        ]

    monkeypatch.setattr(page, "scaling_with_lanes", measured)
    page.lanes_figure([1, 4], 3)
    label, caption, _ = shown["args"]
    assert caption.endswith("{download}`Its data as CSV <data/fig-performance-lanes.csv>`.")
    back = pd.read_csv(tmp_path / "data" / f"{label}.csv")
    assert list(back.columns) == ["setting", "lanes", "mean", "lower", "upper", "runs"]
    assert set(back["runs"]) == {3}
    reference = back[back["setting"] == "reference loop"]
    assert list(reference["mean"]) == [11.0, 11.0]  # 10 + the repeats' 0, 1, 2
    ax = shown["fig"].axes[0]
    assert len(ax.containers) == 3
    for bars in ax.containers:
        mine = back[back["setting"] == bars.get_label()]
        line, _, (segments,) = bars.lines
        np.testing.assert_allclose(np.asarray(line.get_ydata(), float), mine["mean"], rtol=1e-6)
        ends = np.array([s[:, 1] for s in segments.get_segments()])
        np.testing.assert_allclose(ends, mine[["lower", "upper"]], rtol=1e-6)
