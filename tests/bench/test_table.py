"""rl687.bench.table: ``rl687 bench`` prints a line per workload and writes what it printed, and
what ``--report`` adds, as JSON."""

from __future__ import annotations

import json

from rl687.bench import table
from rl687.cli.commands import main as cli
from rl687.report.cost import report_table

ROW = {
    "workload": "(a) a workload",
    "steps": 1000,
    "reference_us": 30.0,
    "engine_us": 1.0,
    "floor_us": 0.5,
    "learning_us": 0.25,
    "speedup": 30.0,
    "engine_over_floor": 2.0,
    "bound": 1.5,
    "engine_over_bound": 4 / 3,
}
MOUNTAIN = {**ROW, "workload": "(f) MountainCar", "engine_us": 1.25}
MANY = {
    **{k: v for k, v in ROW.items() if k not in ("reference_us", "speedup")},
    "workload": "(e) many lanes",
    "bytes_per_step": 360_448,
    "bandwidth_gb_s": 36.0,
    "memory_bound_us": 0.01,
    "learning_over_memory": 25.0,
}


def test_the_table_prints_each_workload_and_writes_it_with_what_more_adds(
    tmp_path, capsys, monkeypatch
):
    monkeypatch.setattr(table, "measure", lambda quick: [ROW])
    monkeypatch.setattr(table, "many_lanes", lambda: MANY)
    monkeypatch.setattr(table, "mountain_car_workload", lambda quick: quick)
    monkeypatch.setattr(table, "measure_one", lambda quick: MOUNTAIN)
    asked = []

    def more(cores: int) -> dict:
        asked.append(cores)
        print("(d) its table")
        return {"report": [{"seconds": 1.0}]}

    assert table.main(quick=True, json_path=str(tmp_path / "b.json"), more=more) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].endswith("(quick workloads); µs per environment step")
    assert out[1].split() == [
        "workload", "steps", "reference", "engine", "floor", "learning",
        "ref/eng", "eng/floor", "bound", "eng/bound",
    ]  # fmt: skip
    assert out[2].split()[-9:] == [
        "1000", "30.0", "1.000", "0.500", "0.250", "30.0x", "2.00x", "1.50x", "1.33x",
    ]  # fmt: skip
    # (f), then its engine's µs a step against (a)'s
    assert out[3].startswith("(f) MountainCar") and out[3].split()[-7] == "1.250"
    assert out[4] == (
        "    (f) against (a), the same lanes and as many features: MountainCar's engine "
        "1.250 µs a step, CartPole's 1.000: 1.25x"
    )
    # (e): no reference loop at this many lanes
    assert out[5].split()[-8:] == [
        "1000", "-", "1.000", "0.500", "0.250", "2.00x", "1.50x", "1.33x",
    ]  # fmt: skip
    assert out[6].startswith("    (e)'s learning against memory: 0.01 µs to move 360 kB")
    assert out[7:] == ["(d) its table"]
    assert asked == [table.default_cores()]
    written = json.loads((tmp_path / "b.json").read_text())
    assert written["workloads"] == [ROW] and written["many_lanes"] == MANY
    assert written["mountain_car"] == MOUNTAIN
    assert written["report"] == [{"seconds": 1.0}] and "cold" not in written


def test_rl687_bench_adds_the_reports_cost_with_report_alone(monkeypatch):
    passed = []
    monkeypatch.setattr(table, "main", lambda **kwargs: passed.append(kwargs) or 0)
    assert cli(["bench", "--quick"]) == 0
    assert cli(["bench", "--report", "--cold", "--json", "x.json"]) == 0
    assert passed == [
        dict(quick=True, json_path=None, cold=False, more=None),
        dict(quick=False, json_path="x.json", cold=True, more=report_table),
    ]
