"""The data behind a figure, for the reader: its CSV file and its interactive version.

A curve figure of the report (`rl687.report.figures.curve_series`) is, per setting
and episode, the mean over runs with its 95% t-interval. `curve_rows` writes those
numbers as a table with the columns ``setting, episode, mean, lower, upper, runs``
(`CSV_COLUMNS`); `write_csv` saves it beside the executed notebooks, where the
figure's caption links it. The other figures' numbers get the columns that fit them,
as near to those as they can be: a parameter study's points (`sensitivity_rows`), the
final return of each setting (`last_rows`), the GridWorld's values and actions per
state (`grid_rows`). `chart_html` gives a curve figure's numbers to the site's own
script (``_static/rl687-plot.js``), which draws the figure again in the page: hovering
names the setting and shows the episode's mean and interval, a legend entry hides or
shows its curve. The script is served from the site's ``_static``: nothing is fetched
from outside the site, and the page works from ``file://``. The printed report and a
reader without JavaScript see the PNG figure, which the script only hides on screen.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = [
    "CSV_COLUMNS",
    "DATA_DIR",
    "chart_html",
    "chart_spec",
    "csv_link",
    "curve_rows",
    "data_script",
    "grid_rows",
    "last_rows",
    "number",
    "packed",
    "save_csv",
    "script_json",
    "sensitivity_rows",
    "unpacked",
    "write_csv",
]

#: The columns of a figure's CSV file.
CSV_COLUMNS = ("setting", "episode", "mean", "lower", "upper", "runs")

#: Where the CSV files go, beside the executed notebooks that link them.
DATA_DIR = "data"

#: Significant digits kept of a plotted number: far below what a figure shows.
DIGITS = 7


def number(x: float) -> float | int | None:
    """A plotted number as it is sent to the page: None if not finite, ``DIGITS`` digits.

    Whole numbers are written without a fraction, so that a return of CartPole is ``23``.
    """
    x = float(x)
    if not math.isfinite(x):
        return None
    if x == int(x) and abs(x) < 2**53:
        return int(x)
    return float(f"{x:.{DIGITS}g}")


def curve_rows(series: Sequence) -> pd.DataFrame:
    """The numbers of a figure's curves, one row per setting and episode (`CSV_COLUMNS`).

    Parameters
    ----------
    series : sequence of rl687.report.figures.Series
        The curves, as `rl687.report.figures.curve_series` gives them.

    Returns
    -------
    DataFrame
        ``setting`` (its name in the legend), ``episode`` (from 1), ``mean``,
        ``lower``, ``upper`` (the 95% interval, as plotted) and ``runs``.
    """
    parts = [
        pd.DataFrame(
            {
                "setting": s.name,
                "episode": np.asarray(s.episode, dtype=int),
                "mean": s.mean,
                "lower": s.low,
                "upper": s.high,
                "runs": s.runs,
            }
        )
        for s in series
    ]
    if not parts:
        return pd.DataFrame(columns=list(CSV_COLUMNS))
    return pd.concat(parts, ignore_index=True)[list(CSV_COLUMNS)]


def write_csv(rows: pd.DataFrame, folder: Path, label: str) -> Path:
    """Write a figure's `curve_rows` to ``folder/data/<label>.csv``; return its path."""
    path = Path(folder) / DATA_DIR / f"{label}.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    rows.to_csv(path, index=False, float_format=f"%.{DIGITS}g", lineterminator="\n")
    return path


def csv_link(label: str) -> str:
    """The MyST of a caption's link to the figure's CSV file (a Sphinx download)."""
    return f"{{download}}`Its data as CSV <{DATA_DIR}/{label}.csv>`"


def save_csv(rows: pd.DataFrame, folder: Path, label: str) -> str:
    """Write a figure's rows to ``folder/data/<label>.csv`` (`write_csv`); return its link.

    The link (`csv_link`) ends the figure's caption, with its full stop.
    """
    write_csv(rows, folder, label)
    return csv_link(label) + "."


def sensitivity_rows(points: pd.DataFrame, param: str, first_n: int) -> pd.DataFrame:
    """The numbers of a parameter-sensitivity figure, one row per point it draws.

    Parameters
    ----------
    points : DataFrame
        `rl687.report.figures.sensitivity_points`: what
        `rl687.report.figures.plot_sensitivity` draws, with each line's ``setting``.
    param : str
        The swept hyperparameter on the x axis.
    first_n : int
        The episodes each run's return is averaged over, from the first.

    Returns
    -------
    DataFrame
        ``setting`` (its line in the legend), ``param``, ``episodes`` (``1–N``),
        ``mean``, ``lower``, ``upper`` (the 95% interval of the error bar; empty where a
        run diverged), ``runs`` and ``diverged`` (runs that diverged within them).
    """
    return pd.DataFrame(
        {
            "setting": points["setting"].to_numpy(),
            param: points[param].to_numpy(),
            "episodes": f"1–{first_n}",
            "mean": points["mean"].to_numpy(),
            "lower": points["low"].to_numpy(),
            "upper": points["high"].to_numpy(),
            "runs": points["runs"].to_numpy(),
            "diverged": points["diverged"].to_numpy(),
        }
    )


def last_rows(summary: pd.DataFrame, environment: str) -> pd.DataFrame:
    """The final mean return of each setting of a summary, as a figure against λ draws it.

    Parameters
    ----------
    summary : DataFrame
        `rl687.report.tables.summarize` by ``algo``: ``last_mean``, ``last_low``,
        ``last_high`` over each run's last ``window`` of its ``episodes``.
    environment : str
        Its name, for the ``environment`` column.

    Returns
    -------
    DataFrame
        ``environment``, ``setting``, ``episodes`` (``first–last``), ``mean``,
        ``lower``, ``upper`` (empty where a run diverged), ``runs`` and ``diverged``.
    """
    episodes, window = summary["episodes"].astype(int), summary["window"].astype(int)
    return pd.DataFrame(
        {
            "environment": environment,
            "setting": summary["algo"].to_numpy(),
            "episodes": [f"{e - w + 1}–{e}" for e, w in zip(episodes, window, strict=True)],
            "mean": summary["last_mean"].to_numpy(),
            "lower": summary["last_low"].to_numpy(),
            "upper": summary["last_high"].to_numpy(),
            "runs": summary["runs"].to_numpy(),
            "diverged": summary["diverged"].to_numpy(),
        }
    )


def grid_rows(panels: Mapping[str, tuple]) -> pd.DataFrame:
    """The numbers of a GridWorld figure: per state its cell and each panel's value and action.

    Parameters
    ----------
    panels : mapping of str to (ndarray, ndarray or None)
        Per panel of `rl687.report.figures.plot_gridworld_values`, a name (e.g. ``v*``)
        and the values ``v`` and actions ``pi`` it draws (``pi`` None: no arrows).

    Returns
    -------
    DataFrame
        One row per state the figure labels with its value (every state but the goal,
        whose value is 0 by definition and not drawn): ``state`` (its index), ``row``,
        ``column``, then per panel ``<name>`` (the value) and ``<name> action``
        (``AU``, ``AD``, ``AL``, ``AR``) if it has arrows.
    """
    from rl687.envs.gridworld import ACTION_NAMES, CELLS, GOAL_CELL

    states = [i for i, cell in enumerate(CELLS) if cell != GOAL_CELL]
    out = pd.DataFrame(
        {
            "state": states,
            "row": [CELLS[i][0] for i in states],
            "column": [CELLS[i][1] for i in states],
        }
    )
    for name, (v, pi) in panels.items():
        out[name] = np.asarray(v, dtype=float)[states]
        if pi is not None:
            out[f"{name} action"] = [ACTION_NAMES[int(a)] for a in np.asarray(pi)[states]]
    return out


def chart_spec(
    series: Sequence, *, xlabel: str, ylabel: str, title: str, swap: bool = False
) -> dict:
    """What the page's script draws of a figure: its axes' labels and each setting's curve.

    Parameters
    ----------
    series : sequence of rl687.report.figures.Series
        The curves, as the static figure plots them.
    xlabel, ylabel : str
        The axes' labels, as the static figure writes them.
    title : str
        What the figure shows, for the chart's accessible name.
    swap : bool
        Draw the mean on the x axis and the episode on the y axis (the learning curve).

    Returns
    -------
    dict
        JSON-ready: ``xlabel``, ``ylabel``, ``title``, ``swap`` and ``series``, each
        with ``name``, ``note`` (its divergence, as the legend says), ``runs``,
        ``start`` (its first episode), ``mean``, ``low``, ``high`` and ``first``
        (the episode its first run diverged on, or None).
    """
    return {
        "title": title,
        "xlabel": xlabel,
        "ylabel": ylabel,
        "swap": swap,
        "series": [
            {
                "name": s.name,
                "note": s.note.strip(),
                "runs": s.runs,
                "start": int(s.episode[0]) if len(s.episode) else 1,
                "mean": [number(v) for v in s.mean],
                "low": [number(v) for v in s.low],
                "high": [number(v) for v in s.high],
                "first": s.first,
            }
            for s in series
        ],
    }


def script_json(data: object) -> str:
    """JSON that can stand inside a ``<script>`` element (no ``</`` can close it)."""
    text = json.dumps(data, ensure_ascii=False, separators=(",", ":"), allow_nan=False)
    return text.replace("</", "<\\/")


def packed(data: object) -> str:
    """``data`` as JSON compressed with gzip, in base64: what the page's script inflates.

    Without a time stamp in the gzip header, so that the page is the same on every
    execution. The browser inflates it itself (``DecompressionStream``): nothing is
    fetched. A figure's numbers compress about twice, the explorer's whole-number
    returns about six times.
    """
    raw = script_json(data).encode()
    return base64.b64encode(gzip.compress(raw, compresslevel=9, mtime=0)).decode()


def unpacked(text: str) -> object:
    """The data of `packed` text."""
    return json.loads(gzip.decompress(base64.b64decode(text)))


def data_script(data: object, **attributes: str) -> str:
    """A ``<script>`` element holding `packed` ``data``, with the given attributes."""
    attrs = "".join(f' {k.replace("_", "-")}="{html.escape(v)}"' for k, v in attributes.items())
    return f'<script type="text/plain" data-encoding="gzip+base64"{attrs}>{packed(data)}</script>'


def chart_html(spec: dict, figure_id: str) -> str:
    """The HTML that puts the interactive version of figure ``figure_id`` in the page.

    The script finds the figure by its label and draws the chart in it, above its
    caption; without the script the element shows nothing, and the PNG stays.
    """
    return (
        f'<div class="rl687-chart-data" data-figure="{html.escape(figure_id)}" hidden>'
        f"{data_script(spec)}</div>"
    )
