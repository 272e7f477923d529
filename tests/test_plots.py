"""rl687.plots gathers the statistics, tables and figures from the modules of their jobs."""

from __future__ import annotations

from rl687 import figures, names, plots, stats, tables


def test_plots_names_are_those_of_the_modules_of_each_job() -> None:
    for name in plots.__all__:
        home = next(m for m in (stats, tables, figures, names) if name in m.__all__)
        assert getattr(plots, name) is getattr(home, name), name


def test_no_module_mixes_statistics_tables_and_figures() -> None:
    assert not {"summarize", "format_table", "plot_reward"} & set(stats.__all__)
    assert not {n for n in tables.__all__ if n.startswith("plot_")}
    assert not {"summarize", "curve_stats", "sensitivity"} & set(figures.__all__)
