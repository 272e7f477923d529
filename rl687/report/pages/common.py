"""Helpers of the report's pages: numbered, captioned figures and the names they go by.

A result figure of the book is a real figure: a number, a caption that names the
study's figure and says what is plotted over how many runs, alt text that
describes it, and a label that other pages reference (``{numref}`` in MyST).
`figure` makes one from a matplotlib figure.

When the notebook runs for the book (``rl687 report`` sets ``RL687_BOOK=1``), the
image is glued (`myst_nb.glue`) and a ``glue:figure`` directive in a Markdown
output places it with its caption and label; myst-nb renders Markdown outputs as
MyST (``nb_render_markdown_format: myst`` in ``_config.yml``). Run anywhere else
(papermill, Jupyter) the figure is shown as usual, with its caption below it.

The rest serves the pages: `show` (a table as HTML), `resolve` and `check_page`
(an algorithm page's parameters, the study's filled in and every one checked),
`draw_curves` (a captioned figure per curve), `cap_note` (the GridWorld's step
cap). An algorithm's page itself is `rl687.report.pages.algorithm.AlgorithmPage`,
and every page follows the protocol of `rl687.report.pages.page.Page`.
"""

from __future__ import annotations

import os
import re
from typing import Any

from rl687.errors import ConfigError

__all__ = [
    "BOOK_ENV",
    "NO_CACHE_ENV",
    "WORKERS_ENV",
    "base_fields",
    "check_page",
    "draw_curves",
    "engine_options",
    "figure",
    "figure_label",
    "in_book",
    "page_slug",
    "show",
    "sweep_value",
    "whole",
]

#: The environment variable that says a notebook runs for the book.
BOOK_ENV = "RL687_BOOK"

#: Environment variables read by `engine_options`.
NO_CACHE_ENV = "RL687_NO_CACHE"
WORKERS_ENV = "RL687_WORKERS"


def engine_options() -> dict[str, Any]:
    """Return the ``cache`` and ``workers`` arguments of `rl687.run` for a report notebook.

    ``cache`` is False when ``RL687_NO_CACHE`` is set to anything but ``""`` or
    ``0``; ``workers`` is ``RL687_WORKERS`` if set (None, all cores, otherwise).
    Neither changes a result, only how it is computed.

    Returns
    -------
    dict
        ``{"cache": bool, "workers": int | None}``.

    Raises
    ------
    ConfigError
        If ``RL687_WORKERS`` is not a positive integer.
    """
    no_cache = os.environ.get(NO_CACHE_ENV, "").strip() not in ("", "0")
    text = os.environ.get(WORKERS_ENV, "").strip()
    workers = None
    if text:
        if not text.isdigit() or int(text) < 1:
            raise ConfigError(f"{WORKERS_ENV} must be an integer >= 1; got {text!r}")
        workers = int(text)
    return {"cache": not no_cache, "workers": workers}


def frames_of(configs: dict, engine: dict) -> dict:
    """The rows of the runs of each configuration of ``configs``, by its key, in one batch.

    ``engine`` is ``cache`` and ``workers`` of `rl687.running.compute.compute`; each
    configuration's runs become its frame (`rl687.running.experiment.to_frame`).
    """
    from rl687.running.compute import compute
    from rl687.running.experiment import to_frame

    keys = list(configs)
    results = compute([configs[k] for k in keys], **engine)
    return {k: to_frame(configs[k], r) for k, r in zip(keys, results, strict=True)}


def in_book() -> bool:
    """Whether this process runs a notebook for the book (``RL687_BOOK`` set and not 0)."""
    return os.environ.get(BOOK_ENV, "").strip() not in ("", "0")


def page_slug(algo: str, env_id: str) -> str:
    """The short name of an algorithm's page on an environment, e.g. ``sarsa-cartpole``.

    The algorithm's part is its registry entry's ``slug`` (``ac`` for the
    actor-critic), any other name as it is; the environment's is
    `rl687.report.names.env_slug`.
    """
    from rl687.learning.algorithms import algorithms
    from rl687.report.names import env_slug

    entry = algorithms().get(algo)
    return f"{entry.slug if entry else algo}-{env_slug(env_id)}"


def figure_label(slug: str, key: str) -> str:
    """The label of a page's figure, e.g. ``fig-sarsa-cartpole-alpha-reward``.

    Parameters
    ----------
    slug : str
        The page, as `page_slug` names it (underscores are read as hyphens).
    key : str
        The figure on the page, ``<section>_<curve>`` (e.g. ``alpha_reward``).
    """
    return re.sub(r"[^a-z0-9]+", "-", f"fig-{slug}-{key}".lower()).strip("-")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def figure(fig, label: str, caption: str, alt: str) -> None:
    """Show a matplotlib figure as a numbered figure with a caption, alt text and a label.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Closed after it is shown.
    label : str
        Its label (`figure_label`), unique in the book.
    caption : str
        MyST Markdown, one paragraph.
    alt : str
        What the figure shows, for a reader who cannot see it.
    """
    import matplotlib.pyplot as plt
    from IPython.display import Markdown, display

    caption, alt = _one_line(caption), _one_line(alt)
    if not in_book():
        display(fig)
        plt.close(fig)
        display(Markdown(f"*{caption}*"))
        return
    from myst_nb import glue

    key = label.replace("-", "_")
    glue(key, fig, display=False)
    plt.close(fig)
    display(Markdown(f"```{{glue:figure}} {key}\n:name: {label}\n:alt: {alt}\n\n{caption}\n```"))


def show(table, index: bool = False) -> None:
    """Display a table of strings as HTML (so that its text is the same on every execution)."""
    from IPython.display import HTML, display

    display(HTML(table.to_html(index=index, border=0)))


# -- an algorithm's page ---------------------------------------------------------------------


def resolve(algo: str, env_id: str, given: dict, study=None) -> dict:
    """Fill the parameters a page was not given (None) with the study's for ``env_id``.

    So choosing ``env_id`` alone gives that environment's study settings, sweeps and
    figure numbers, and a parameter set explicitly (papermill ``-p``) changes only
    itself.

    Parameters
    ----------
    algo : str
        An algorithm with a page (`rl687.learning.algorithms.Algorithm.page`).
    env_id : str
    given : dict
        The page's parameters; None means "the study's".
    study : path, optional
        The study's folder (`rl687.study.settings`; None: the CMPSCI 687 study).

    Returns
    -------
    dict
        ``given`` with every None the study has a value for filled in.

    Raises
    ------
    ConfigError
        For an environment the study did not run, naming the parameters left to give.
    """
    from rl687.errors import ConfigError
    from rl687.learning.algorithms import get
    from rl687.study import settings

    out = dict(given)
    missing = [k for k, v in out.items() if v is None and k != "target"]
    if not missing:
        return out
    try:
        page = settings.page(algo, env_id, study)
    except ConfigError as err:
        raise ConfigError(f"{err}: {', '.join(missing)}") from None
    sweeps = {s.parameter for s in get(algo).page_spec.sweeps.values()}
    for k in missing:
        if k in page["setting"]:
            out[k] = page["setting"][k]
        elif k in sweeps:
            out[k] = page["sweeps"].get(k, [])
        elif k in page:
            out[k] = page[k]
    if "target" in out and out["target"] is None:
        out["target"] = page.get("target")
    return out


def study_figure(figures: dict, key: str) -> str:
    """Name the study's figure of a plot (``Study fig. 4``), or say that it has none."""
    number = figures.get(key)
    if number is None:
        return "Not in the study"
    return f"Study fig. {number}" if isinstance(number, int) else f"Study figs. {number}"


#: What each curve plots, for captions and alt text.
_CURVE_TEXT = {
    "reward": ("Return per episode", "the return of each episode (y) against the episode (x)"),
    "learning": (
        "Learning curve, episodes completed against actions taken",
        "episodes completed (y) against the actions taken so far (x)",
    ),
    "cumulative": (
        "Cumulative return",
        "the running sum of the returns (y) against the episode (x)",
    ),
}


def draw_curves(
    df,
    hue,
    *,
    curves: list[str],
    slug: str,
    section: str,
    figures: dict,
    title: str,
    what: str,
    smooth: int,
) -> None:
    """Show one captioned figure per curve of ``curves`` for the runs in ``df``.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep`.
    hue : str or list of str or None
        Columns that tell its settings apart.
    curves : list of str
        Kinds of `rl687.report.figures.plot_curve`.
    slug : str
        The page (`page_slug`), for the labels ``fig-<slug>-<section>-<curve>``.
    section : str
        The page's section (``base``, ``alpha``, ...).
    figures : dict
        The study's figure numbers, by ``<section>_<curve>``.
    title : str
        The algorithm and environment, e.g. ``n-step SARSA on CartPole-v1``.
    what : str
        What tells the curves apart, e.g. ``by step size α``.
    smooth : int
        Trailing mean of the reward curve.
    """
    import matplotlib.pyplot as plt

    from rl687.report.figures import FIGSIZE, plot_curve
    from rl687.report.names import setting_name

    runs = int(df["run"].nunique())
    keys = [hue] if isinstance(hue, str) else list(hue or [])
    names = (
        [setting_name(keys, v if isinstance(v, tuple) else (v,)) for v, _ in df.groupby(keys)]
        if keys
        else []
    )
    lines = f"one line per setting ({'; '.join(names)})" if names else "one line"
    for kind in curves:
        key = f"{section}_{kind}"
        fig, ax = plt.subplots(figsize=FIGSIZE)
        plot_curve(kind, df, hue=hue, ax=ax, smooth=smooth)
        head, axes = _CURVE_TEXT[kind]
        smoothing = (
            f", each run first averaged over its last {smooth} episodes"
            if kind == "reward" and smooth > 1
            else ""
        )
        clipped = ", clipped to the returns the environment can give" if kind == "reward" else ""
        diverged = int(df.groupby([*keys, "run"])["diverged"].any().sum()) if len(df) else 0
        marks = (
            " A ✗ marks the episode on which a setting's first run diverged; its curve stops there."
            if diverged
            else ""
        )
        caption = (
            f"**{study_figure(figures, key)}.** {head} of {title}, {what}: the mean over "
            f"{runs} independent runs{smoothing}, with a shaded 95% t-interval{clipped}.{marks}"
        )
        alt = f"Line chart of {axes} for {title}, {what}; {lines}, each with a shaded band."
        label = figure_label(slug, key)
        chart = None
        if in_book():
            link, chart = figure_data(kind, df, hue, smooth, label, f"{head} of {title}")
            caption += " " + link
        figure(fig, label, caption, alt)
        if chart is not None:
            _display_html(chart)


#: The axes' labels of each curve, as its static figure writes them.
_AXES = {
    "reward": ("episode", "return"),
    "cumulative": ("episode", "cumulative return"),
    "learning": ("actions taken", "episodes completed"),
}


def _display_html(text: str) -> None:
    from IPython.display import HTML, display

    display(HTML(text))


def figure_data(kind: str, df, hue, smooth: int, label: str, title: str) -> tuple[str, str]:
    """Write a curve figure's numbers as CSV and make its interactive version.

    The CSV file (`rl687.report.interactive.write_csv`) goes beside the executed
    notebooks. Returns the caption's link to it, and the HTML of the interactive
    version (`rl687.report.interactive.chart_html`): the same numbers, which the
    site's script draws in the figure.
    """
    from rl687.report import interactive
    from rl687.report.figures import curve_series
    from rl687.report.plan import generated_dir

    series = curve_series(kind, df, hue=hue, smooth=smooth)
    interactive.write_csv(interactive.curve_rows(series), generated_dir(), label)
    xlabel, ylabel = _AXES[kind]
    if kind == "reward" and smooth > 1:
        ylabel = f"return, mean of the last {smooth} episodes"
    spec = interactive.chart_spec(
        series, xlabel=xlabel, ylabel=ylabel, title=title, swap=kind == "learning"
    )
    return interactive.csv_link(label) + ".", interactive.chart_html(spec, label)


def _require(ok: bool, name: str, allowed: str, value) -> None:
    from rl687.errors import ConfigError

    if not ok:
        raise ConfigError(f"{name} must be {allowed}; got {value!r}")


def base_fields(algo: str) -> tuple[str, ...]:
    """The page's parameters that are fields of ``algo``'s configuration, in the page's order.

    They make the base setting's configuration.
    """
    import dataclasses

    from rl687.learning.algorithms import get

    entry = get(algo)
    fields = {f.name for f in dataclasses.fields(entry.config) if f.init}
    return tuple(name for name in entry.page_spec.parameters if name in fields)


def sweep_value(sweep, value) -> dict:
    """The configuration fields one value of a sweep sets: ``{alpha: v}``, or a pair's two."""
    if len(sweep.fields) == 1:
        return {sweep.fields[0]: value}
    return dict(zip(sweep.fields, value, strict=True))


def whole(name: str, value, low: int) -> None:
    """Refuse ``value`` unless it is an integer from ``low`` to int64's largest, naming ``name``."""
    from rl687.running.ranges import INT64_MAX

    _require(
        isinstance(value, int) and not isinstance(value, bool) and low <= value <= INT64_MAX,
        name,
        f"an integer >= {low} and <= {INT64_MAX}",
        value,
    )


def check_page(algo: str, params: dict, study=None) -> dict:
    """Resolve and check every parameter of an algorithm's page before anything runs.

    Parameters left at None take the study's value for ``params["env_id"]``
    (`resolve`); then every setting the page will run (the base, each sweep value,
    the sensitivity runs) is made into a configuration, in the range compiled code
    takes (`rl687.running.experiment.make_checked`), so that a bad value stops here
    with the library's message naming the parameter; and their results together must
    fit in memory (`rl687.running.experiment.check_memory`).

    Parameters
    ----------
    algo : str
        An algorithm with a page (`rl687.learning.algorithms.Algorithm.page`).
    params : dict
        The page's parameters (those of its ``parameters`` cell).
    study : path, optional
        The study's folder whose values fill those left at None (None: CMPSCI 687's).

    Returns
    -------
    dict
        The parameters with the study's values filled in.

    Raises
    ------
    ConfigError
        Naming the parameter and what it may be.
    """
    import math

    from rl687.learning.algorithms import get
    from rl687.report.figures import CURVES
    from rl687.running.experiment import check_memory, make_checked

    _require(
        isinstance(params.get("env_id"), str), "env_id", "a gymnasium id", params.get("env_id")
    )
    spec = get(algo).page_spec
    p = resolve(algo, params["env_id"], params, study)
    base = {k: p[k] for k in base_fields(algo)}
    configs = [make_checked(algo, **base)]
    for sweep in spec.sweeps.values():
        name, values = sweep.parameter, p[sweep.parameter]
        _require(isinstance(values, list), name, "a list (empty to skip the sweep)", values)
        for value in values:
            if len(sweep.fields) > 1:
                _require(
                    isinstance(value, list | tuple) and len(value) == len(sweep.fields),
                    name,
                    f"a list of [{', '.join(sweep.fields)}] pairs (empty to skip)",
                    values,
                )
            configs.append(make_checked(algo, **{**base, **sweep_value(sweep, value)}))
    sections = spec.sections
    if spec.sensitivity:
        n_sens = p["sensitivity_episodes"]
        whole("sensitivity_episodes", n_sens, 0)
        if n_sens:
            x, by = (spec.sweeps[k] for k in spec.sensitivity)
            configs.append(make_checked(algo, **{**base, "episodes": n_sens}))
            configs += [
                make_checked(algo, **{**base, x.fields[0]: a, by.fields[0]: m, "episodes": n_sens})
                for a in p[x.parameter]
                for m in p[by.parameter]
            ]
    target = p["target"]
    _require(
        target is None
        or isinstance(target, int | float)
        and not isinstance(target, bool)
        and math.isfinite(target),
        "target",
        "a finite number or None",
        target,
    )
    curves = p["curves"]
    _require(
        isinstance(curves, list) and bool(curves) and set(curves) <= set(CURVES),
        "curves",
        f"a non-empty list of {', '.join(CURVES)}",
        curves,
    )
    for name, low in (("smooth", 1), ("eval_episodes", 0)):
        whole(name, p[name], low)
    figures = p["figures"]
    _require(
        isinstance(figures, dict) and all(str(k).split("_")[0] in sections for k in figures),
        "figures",
        f"a mapping of '<section>_<curve>' keys, section one of {', '.join(sections)}",
        figures,
    )
    check_memory(configs)
    return p


def cap_note(df, by=None) -> str:
    """Say how many episodes the GridWorld's step cap cut, and what it did to their returns.

    The study's GridWorld has no time limit; here an episode is cut after the
    registered ``max_episode_steps`` (500), so that a policy that never finds the
    goal cannot run forever. A cut episode's return is that of its first 500 steps.

    Parameters
    ----------
    df : DataFrame
        Rows of `rl687.run` / `rl687.sweep` on the GridWorld.
    by : str or list of str, optional
        Columns that tell its settings apart.

    Returns
    -------
    str
        Markdown: a sentence per setting, with the fraction of episodes cut (mean
        over runs with its 95% interval) and the mean return of cut and of finished
        episodes.
    """
    import gymnasium as gym
    import numpy as np

    from rl687.analysis import intervals, measures
    from rl687.report.names import setting_name

    env_id = df["env_id"].iloc[0]
    cap = int(gym.spec(env_id).max_episode_steps)
    keys = [by] if isinstance(by, str) else list(by or [])
    groups = df.groupby(keys) if keys else [((), df)]
    lines = []
    for values, sub in groups:
        values = values if isinstance(values, tuple) else (values,)
        name = setting_name(keys, values) if keys else "This setting"
        g, n = measures.matrices(sub)
        frac = intervals.mean_interval(measures.truncated_fraction(n, cap), bounds=(0.0, 1.0))
        cut = (n >= cap) & np.isfinite(g)
        done = (n > 0) & (n < cap) & np.isfinite(g)
        total = int(cut.sum())
        text = (
            f"- **{name}**: {total} of {int((cut | done).sum())} episodes cut at {cap} steps "
            f"(per run {100 * frac.estimate:.1f}% [{100 * frac.low:.1f}, {100 * frac.high:.1f}]%, "
            f"{frac.n} runs)"
        )
        if total:
            text += (
                f"; a cut episode returned {g[cut].mean():.1f} on average, a finished one "
                f"{g[done].mean():.1f}"
                if done.any()
                else "; no episode finished"
            )
        lines.append(text + ".")
    head = (
        f"**The step cap.** The study's GridWorld has no time limit; here an episode ends "
        f"after {cap} steps if the goal was not reached, and its return is that of those "
        f"{cap} steps (it would have gone on, and paid more water or the goal, without the cap)."
    )
    return head + "\n\n" + "\n".join(lines)
