"""The performance page: `rl687.bench`'s measurements, as figures and tables.

`PerformancePage` is the page, a method per part of it, each calling one function
here: `check_parameters`, `workloads_table` (the
fixed workloads), `lanes_figure` (cost per step against lanes stepped together,
from repeated measurements with 95% t-intervals), `features_figure` (against the
number of Fourier features) and `report_timing` (what ``rl687 report`` recorded).
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from rl687.analysis import intervals
from rl687.bench.scaling import scaling_with_features, scaling_with_lanes
from rl687.bench.table import measure
from rl687.bench.timing import default_cores
from rl687.bench.workloads import features_config
from rl687.errors import ConfigError
from rl687.report import interactive
from rl687.report.names import algo_subject
from rl687.report.pages import common as pages
from rl687.report.pages.page import Page
from rl687.report.plan import generated_dir

__all__ = [
    "TIMING_FILE",
    "PerformancePage",
    "check_parameters",
    "features_figure",
    "lanes_figure",
    "machine",
    "report_timing",
    "workloads_table",
]

#: Where ``rl687 report`` records its notebooks' times and environment steps.
TIMING_FILE = Path("book/_generated/report_timing.json")

#: The three costs of each measurement: column, legend and line style.
_COSTS = [
    ("reference_us", "reference loop", "k--"),
    ("engine_us", "batched engine", "o-"),
    ("floor_us", "floor", "s-"),
]


def _integers(name: str, values, low: int, high: int) -> None:
    ok = (
        isinstance(values, list)
        and values
        and all(isinstance(v, int) and not isinstance(v, bool) and low <= v <= high for v in values)
    )
    if not ok:
        raise ConfigError(
            f"{name} must be a non-empty list of integers in [{low}, {high}]; got {values!r}"
        )


#: The most each count may be: a step's cost is measured as well with few, and each
#: costs time (every order's episodes also run on one lane of the reference loop).
LIMITS = {"scaling_episodes": 10, "repeats": 20}


def _count(name: str, value, low: int) -> None:
    ok = isinstance(value, int) and not isinstance(value, bool) and low <= value <= LIMITS[name]
    if not ok:
        raise ConfigError(f"{name} must be an integer in [{low}, {LIMITS[name]}]; got {value!r}")


def check_parameters(*, quick, lane_counts, orders, scaling_episodes, repeats) -> None:
    """Check the page's parameters before anything is measured (counts within `LIMITS`).

    Raises
    ------
    ConfigError
        Naming the parameter and what it may be.
    """
    if not isinstance(quick, bool):
        raise ConfigError(f"quick must be True or False; got {quick!r}")
    _integers("lane_counts", lane_counts, 1, 4096)
    _integers("orders", orders, 0, 4)
    _count("repeats", repeats, 2)  # an interval needs two
    _count("scaling_episodes", scaling_episodes, 1)


def machine() -> str:
    """The versions that the timings depend on, and the cores the engine uses."""
    import numba

    import rl687

    return (
        f"rl687 {rl687.__version__}; numpy {np.__version__}; "
        f"numba {numba.__version__}; {default_cores()} cores"
    )


def workloads_table(quick: bool):
    """The fixed workloads' µs a step and their ratios (`rl687.bench.table.measure`)."""
    rows = pd.DataFrame(measure(quick=quick))
    rows["workload"] = rows["workload"].str.split().str[0]  # "(a)": the text above says what
    table = rows.rename(
        columns={
            "reference_us": "ref. µs",
            "engine_us": "engine µs",
            "floor_us": "floor µs",
            "learning_us": "learning µs",
            "speedup": "ref. / engine",
            "engine_over_floor": "engine / floor",
            "bound": "bound",  # (floor + learning) / floor, as the text above says
            "engine_over_bound": "engine / (floor + learning)",
        }
    )
    micro = [c for c in table.columns if c.endswith("µs")]
    ratios = [c for c in table.columns if c not in micro and c not in ("workload", "steps")]
    return (
        table.style.format("{:.3g}", subset=micro)
        .format("{:.2f}", subset=ratios)
        .set_table_styles([{"selector": "td, th", "props": "padding: 0.1em 0.2em"}])
        .hide(axis="index")
    )


def lanes_figure(lane_counts: list[int], repeats: int) -> None:
    """Cost per step against lanes, each point the mean of ``repeats`` measurements.

    A log-log figure with 95% t-intervals (`rl687.analysis.intervals.mean_interval`, clipped at
    0), then the same numbers as a table.
    """
    trials = pd.concat(
        [
            pd.DataFrame(scaling_with_lanes(tuple(lane_counts))).assign(repeat=k)
            for k in range(repeats)
        ]
    )
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    summary, rows = [], []
    for col, label, style in _COSTS:
        cis = [
            intervals.mean_interval(g[col].to_numpy(), bounds=(0, np.inf))
            for _, g in trials.groupby("lanes")
        ]
        mean = np.array([c.estimate for c in cis])
        err = np.array([[c.estimate - c.low for c in cis], [c.high - c.estimate for c in cis]])
        ax.errorbar(lane_counts, mean, yerr=err, fmt=style, capsize=3, label=label)
        rows.append(
            pd.DataFrame(
                {
                    "setting": label,
                    "lanes": lane_counts,
                    "mean": mean,
                    "lower": [c.low for c in cis],
                    "upper": [c.high for c in cis],
                    "runs": repeats,
                }
            )
        )
        summary.append(
            pd.Series([f"{c.estimate:.2f} [{c.low:.2f}, {c.high:.2f}]" for c in cis], name=label)
        )
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="lanes stepped together",
        ylabel="µs per environment step",
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False)
    fig.tight_layout()
    link = ""
    if pages.in_book():
        data = pd.concat(rows, ignore_index=True)
        link = " " + interactive.save_csv(data, generated_dir(), "fig-performance-lanes")
    pages.figure(
        fig,
        "fig-performance-lanes",
        f"**Not in the study.** Cost of an environment step of SARSA on CartPole-v1 (order 2, "
        f"n = 8) against the number of lanes stepped together: the mean of {repeats} repeated "
        "measurements, with 95% t-intervals, for the plain reference loop, the batched engine "
        f"and the floor (the environment and features alone), in µs per step.{link}",
        "Log-log line chart of microseconds per environment step (y) against lanes stepped "
        "together (x), three lines with error bars: reference loop, batched engine and floor.",
    )
    table = pd.concat(summary, axis=1)
    table.insert(0, "lanes", lane_counts)
    pages.show(table)


def features_figure(orders: list[int], episodes: int):
    """Cost per step against the number of features (actor-critic on Acrobot-v1, by order).

    A log-log figure, one measurement per order; returns the numbers as a styled table
    with engine / floor.
    """
    feats = pd.DataFrame(scaling_with_features(tuple(orders), episodes=episodes))
    studied = features_config(orders[0], episodes)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for col, label, style in _COSTS:
        ax.plot(feats["features"], feats[col], style, label=label)
    ax.set(
        xscale="log", yscale="log", xlabel="features (k + 1)^6", ylabel="µs per environment step"
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False)
    fig.tight_layout()
    link = ""
    if pages.in_book():
        data = pd.concat(
            [
                pd.DataFrame(
                    {
                        "setting": label,
                        "order": orders,
                        "features": feats["features"],
                        "mean": feats[col],
                        "runs": 1,
                    }
                )
                for col, label, _ in _COSTS
            ],
            ignore_index=True,
        )
        link = " " + interactive.save_csv(data, generated_dir(), "fig-performance-features")
    pages.figure(
        fig,
        "fig-performance-features",
        f"**Not in the study.** Cost of an environment step of {algo_subject(studied.algo)} on "
        f"{studied.env_id} "
        f"against the number of features, for Fourier orders {', '.join(map(str, orders))}: "
        f"reference loop, batched engine and floor, one measurement each, in µs per step.{link}",
        "Log-log line chart of microseconds per environment step (y) against the number of "
        "features (x), three lines: reference loop, batched engine and floor.",
    )
    ratio = {"engine / floor": feats.engine_us / feats.floor_us}
    return feats.assign(**ratio).style.format(precision=2).hide(axis="index")


def report_timing(path: Path = TIMING_FILE) -> None:
    """Show how long each notebook of the last ``rl687 report`` took, and the steps computed."""
    if not path.exists():
        print("no timing recorded yet: run `rl687 report`")
        return
    timing = json.loads(path.read_text())
    seconds = pd.DataFrame(
        {
            "notebook": list(timing["notebook seconds"]),
            "seconds": list(timing["notebook seconds"].values()),
        }
    )
    pages.show(seconds)
    print(
        f"All notebooks: {timing['total seconds']:.0f} s of wall time; "
        f"{timing['environment steps computed']:,} environment steps computed "
        "(the rest were read from the results cache)."
    )


class PerformancePage(Page):
    """The performance page, a method per part of it, from its parameters (`PARAMETERS`).

    Raises
    ------
    ConfigError
        Naming the parameter (`check_parameters`), before anything is measured.
    """

    PARAMETERS = ("quick", "lane_counts", "orders", "scaling_episodes", "repeats")

    @classmethod
    def check(cls, params: dict) -> dict:
        """Every parameter in range (`check_parameters`)."""
        check_parameters(**params)
        return params

    def machine(self) -> str:
        """The versions that the timings depend on, and the cores the engine uses (`machine`)."""
        return machine()

    def workloads_table(self):
        """The fixed workloads' table (`workloads_table`), shown as the cell's result."""
        return workloads_table(self.params["quick"])

    def lanes_figure(self) -> None:
        """Cost per step against lanes (`lanes_figure`)."""
        lanes_figure(self.params["lane_counts"], self.params["repeats"])

    def features_figure(self):
        """Cost per step against features (`features_figure`), its table as the cell's result."""
        return features_figure(self.params["orders"], self.params["scaling_episodes"])

    def report_timing(self, path: Path = TIMING_FILE) -> None:
        """What ``rl687 report`` recorded (`report_timing`)."""
        report_timing(path)
