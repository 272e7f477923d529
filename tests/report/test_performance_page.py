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
        ("repeats", 1, "repeats must be an integer >= 2"),
        ("scaling_episodes", 0, "scaling_episodes must be an integer >= 1"),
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
