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
cap), and the comparison page's `comparison_configs` and `comparison_figure`.
An algorithm's page itself is `rl687.report.pages.algorithm.AlgorithmPage`.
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
    "check_page",
    "comparison_configs",
    "comparison_figure",
    "draw_curves",
    "engine_options",
    "figure",
    "figure_label",
    "in_book",
    "page_slug",
    "show",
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


_SHORT_ALGO = {"sarsa": "sarsa", "actor-critic": "ac"}
_SHORT_ENV = {
    "CartPole-v1": "cartpole",
    "Acrobot-v1": "acrobot",
    "rl687/GridWorld687-v0": "gridworld",
}


def in_book() -> bool:
    """Whether this process runs a notebook for the book (``RL687_BOOK`` set and not 0)."""
    return os.environ.get(BOOK_ENV, "").strip() not in ("", "0")


def page_slug(algo: str, env_id: str) -> str:
    """The short name of an algorithm's page on an environment, e.g. ``sarsa-cartpole``."""
    env = _SHORT_ENV.get(env_id) or re.sub(r"[^a-z0-9]+", "-", env_id.lower()).strip("-")
    return f"{_SHORT_ALGO.get(algo, algo)}-{env}"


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

#: The parameters of an algorithm page that the study gives, and where in its page.
_FROM_SETTING = (
    "alpha",
    "n",
    "order",
    "epsilon",
    "epsilon_decay",
    "decay_every",
    "gamma",
    "episodes",
    "alpha_w",
    "alpha_theta",
    "sigma",
)
_FROM_SWEEPS = ("alphas", "ns", "orders", "alpha_pairs")
_FROM_PAGE = ("runs", "target", "curves", "figures", "sensitivity_episodes")


def resolve(algo: str, env_id: str, given: dict, study=None) -> dict:
    """Fill the parameters a page was not given (None) with the study's for ``env_id``.

    So choosing ``env_id`` alone gives that environment's study settings, sweeps and
    figure numbers, and a parameter set explicitly (papermill ``-p``) changes only
    itself.

    Parameters
    ----------
    algo : str
        ``sarsa`` or ``actor-critic``.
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
    from rl687.study import settings

    out = dict(given)
    missing = [k for k, v in out.items() if v is None and k != "target"]
    if not missing:
        return out
    try:
        page = settings.page(algo, env_id, study)
    except ConfigError as err:
        raise ConfigError(f"{err}: {', '.join(missing)}") from None
    for k in missing:
        if k in _FROM_SETTING:
            out[k] = page["setting"][k]
        elif k in _FROM_SWEEPS:
            out[k] = page["sweeps"].get(k, [])
        elif k in _FROM_PAGE:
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
        figure(fig, figure_label(slug, key), caption, alt)


def _require(ok: bool, name: str, allowed: str, value) -> None:
    from rl687.errors import ConfigError

    if not ok:
        raise ConfigError(f"{name} must be {allowed}; got {value!r}")


#: The parameters of each algorithm's page (the names of its ``parameters`` cell).
PAGE_PARAMETERS = {
    "sarsa": (
        "env_id",
        "alpha",
        "n",
        "order",
        "epsilon",
        "epsilon_decay",
        "decay_every",
        "gamma",
        "episodes",
        "runs",
        "seed",
        "alphas",
        "ns",
        "orders",
        "sensitivity_episodes",
        "target",
        "curves",
        "smooth",
        "eval_episodes",
        "figures",
    ),
    "actor-critic": (
        "env_id",
        "alpha_w",
        "alpha_theta",
        "sigma",
        "order",
        "gamma",
        "episodes",
        "runs",
        "seed",
        "alpha_pairs",
        "orders",
        "target",
        "curves",
        "smooth",
        "eval_episodes",
        "figures",
    ),
}


def _base_fields(algo: str) -> tuple[str, ...]:
    """The page's parameters that are fields of ``algo``'s configuration, in the page's order."""
    import dataclasses

    from rl687.learning.algorithms import get

    fields = {f.name for f in dataclasses.fields(get(algo).config) if f.init}
    return tuple(name for name in PAGE_PARAMETERS[algo] if name in fields)


#: The parameters of each algorithm's page that make its base setting's configuration.
BASE_FIELDS = {algo: _base_fields(algo) for algo in PAGE_PARAMETERS}


#: The sections of each algorithm's page, and the sweeps of its parameters.
PAGE_SWEEPS = {
    "sarsa": {"alphas": "alpha", "ns": "n", "orders": "order"},
    "actor-critic": {"alpha_pairs": ("alpha_w", "alpha_theta"), "orders": "order"},
}


def check_page(algo: str, params: dict, study=None) -> dict:
    """Resolve and check every parameter of an algorithm's page before anything runs.

    Parameters left at None take the study's value for ``params["env_id"]``
    (`resolve`); then every setting the page will run (the base, each sweep value,
    the sensitivity runs) is made into a configuration, so that a bad value stops
    here with the library's message naming the parameter.

    Parameters
    ----------
    algo : {"sarsa", "actor-critic"}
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
    from rl687.learning.algorithms import make_config
    from rl687.report.figures import CURVES

    _require(
        isinstance(params.get("env_id"), str), "env_id", "a gymnasium id", params.get("env_id")
    )
    p = resolve(algo, params["env_id"], params, study)
    sweeps = PAGE_SWEEPS[algo]
    base = {k: p[k] for k in BASE_FIELDS[algo]}
    make_config(algo, **base)
    for name, field in sweeps.items():
        values = p[name]
        _require(isinstance(values, list), name, "a list (empty to skip the sweep)", values)
        for value in values:
            if isinstance(field, tuple):
                _require(
                    isinstance(value, list | tuple) and len(value) == 2,
                    name,
                    "a list of [alpha_w, alpha_theta] pairs (empty to skip)",
                    values,
                )
                make_config(algo, **{**base, **dict(zip(field, value, strict=True))})
            else:
                make_config(algo, **{**base, field: value})
    sections = ("base", *(s[:-1] if s != "alpha_pairs" else "alpha" for s in sweeps))
    if algo == "sarsa":
        sections = (*sections, "sensitivity")
        n_sens = p["sensitivity_episodes"]
        _require(
            isinstance(n_sens, int) and not isinstance(n_sens, bool) and n_sens >= 0,
            "sensitivity_episodes",
            "an integer >= 0",
            n_sens,
        )
        if n_sens:
            make_config(algo, **{**base, "episodes": n_sens})
    target = p["target"]
    _require(
        target is None or isinstance(target, int | float) and not isinstance(target, bool),
        "target",
        "a number or None",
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
        value = p[name]
        _require(
            isinstance(value, int) and not isinstance(value, bool) and value >= low,
            name,
            f"an integer >= {low}",
            value,
        )
    figures = p["figures"]
    _require(
        isinstance(figures, dict) and all(str(k).split("_")[0] in sections for k in figures),
        "figures",
        f"a mapping of '<section>_<curve>' keys, section one of {', '.join(sections)}",
        figures,
    )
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

    from rl687.analysis import measures, stats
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
        frac = stats.mean_interval(measures.truncated_fraction(n, cap), bounds=(0.0, 1.0))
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


def comparison_configs(
    *, envs, sarsa, actor_critic, runs, seed, episodes, last, smooth
) -> dict[tuple[str, str], object]:
    """Check the comparison page's parameters and return the configuration of each setting.

    ``sarsa`` and ``actor_critic`` map each environment to a setting; None takes the
    study's (`rl687.study.settings`). ``runs`` None is the study's (5); ``episodes`` None keeps
    each setting's own.

    Returns
    -------
    dict
        ``(env_id, algo) -> configuration``, each validated.

    Raises
    ------
    ConfigError
        Naming the parameter and what it may be.
    """
    from rl687.learning.algorithms import make_config
    from rl687.study import settings as study

    _require(
        isinstance(envs, list) and bool(envs), "envs", "a non-empty list of environment ids", envs
    )
    for name, value in (("last", last), ("smooth", smooth)):
        ok = isinstance(value, int) and not isinstance(value, bool) and value >= 1
        _require(ok, name, "an integer >= 1", value)
    budget = {"runs": study.runs() if runs is None else runs, "seed": seed}
    if episodes is not None:
        budget["episodes"] = episodes
    configs = {}
    for name, table, algo in (
        ("sarsa", sarsa, "sarsa"),
        ("actor_critic", actor_critic, "actor-critic"),
    ):
        if table is None:
            table = {e: study.page(algo, e)["setting"] for e in envs}
        _require(isinstance(table, dict), name, "a mapping of environment ids to settings", table)
        for env_id in envs:
            _require(env_id in table, name, f"a mapping with a setting for {env_id}", sorted(table))
            setting = table[env_id]
            _require(
                isinstance(setting, dict),
                f"{name}[{env_id!r}]",
                "a mapping of hyperparameters",
                setting,
            )
            configs[env_id, algo] = make_config(algo, **{**setting, "env_id": env_id, **budget})
    return configs


def comparison_figure(sarsa, actor_critic, env_id: str, smooth: int) -> None:
    """Show both algorithms' return per episode on one environment, on common axes.

    Parameters
    ----------
    sarsa, actor_critic : DataFrame
        Rows of `rl687.run` of each algorithm's setting on ``env_id``.
    env_id : str
    smooth : int
        Each run's trailing mean over this many episodes.
    """
    import matplotlib.pyplot as plt
    import pandas as pd

    from rl687.report.figures import FIGSIZE, plot_reward
    from rl687.report.names import env_name

    df = pd.concat([sarsa, actor_critic], ignore_index=True)
    runs = int(sarsa["run"].nunique())
    name = env_name(env_id)
    fig, ax = plt.subplots(figsize=FIGSIZE)
    plot_reward(df, hue="algo", ax=ax, smooth=smooth)
    figure(
        fig,
        figure_label("comparison", page_slug("env", env_id)),
        f"**Not in the study.** Return per episode on {name}, n-step SARSA and "
        f"one-step actor-critic each at the study's setting: the mean over {runs} runs, each "
        f"run first averaged over its last {smooth} episodes, with a shaded 95% t-interval "
        "clipped to the returns the environment can give.",
        f"Line chart of the return per episode (y) against the episode (x) on "
        f"{name}, one line for n-step SARSA and one for the actor-critic, each "
        "with a shaded band.",
    )
