"""An algorithm's page of the report: its base setting, its sweeps, and what it learned.

The page notebook holds its parameters and its prose; what the study says of each
section is read from the study's folder (`rl687.study.claims.paragraphs`), and
`AlgorithmPage` does the rest, a method per section:

- `AlgorithmPage.section`: the base setting or one sweep: a captioned figure per
  curve, the table of `rl687.report.tables.summarize`, then the study's claim beside
  what this execution found (`rl687.report.tables.describe`), and on the GridWorld how
  many episodes its step cap cut (`rl687.report.pages.common.cap_note`);
- `AlgorithmPage.sensitivity`: Sutton & Barto's parameter study, the mean return
  over the first episodes for every step size and n (n-step SARSA);
- `AlgorithmPage.learned_policy`: what the base setting's runs end with: on the
  GridWorld, checked against the exact model (`rl687.analysis.dp`); elsewhere, the final
  greedy policy played for a few test episodes.

Every parameter is checked and the study's values filled in when the page is
made (`rl687.report.pages.common.check_page`), before anything runs. What differs
between two algorithms' pages (their parameters, sweeps, greedy weights, their
check on the GridWorld) is their registry entry's `rl687.learning.algorithms.PageSpec`:
no code here names an algorithm.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import NamedTuple

import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from rl687.analysis import dp
from rl687.envs import specs
from rl687.learning import algorithms as registry
from rl687.learning.algorithms import make_config
from rl687.learning.features import make_features
from rl687.report import interactive
from rl687.report.figures import (
    FIGSIZE,
    plot_gridworld_values,
    plot_sensitivity,
    sensitivity_points,
)
from rl687.report.names import algo_title, env_name, setting_name, symbols
from rl687.report.pages import common as pages
from rl687.report.pages.common import show
from rl687.report.pages.page import Page
from rl687.report.plan import generated_dir
from rl687.report.tables import describe, format_table, sensitivity_grid, summarize
from rl687.running.compute import compute
from rl687.running.experiment import learned, run, sweep, to_frame
from rl687.study.claims import paragraphs

__all__ = ["AlgorithmPage", "greedy_returns"]

#: Said where no claim of the study is given for a section.
NO_CLAIM = "The study reports nothing on this setting."


def _markdown(text: str) -> None:
    from IPython.display import Markdown, display

    display(Markdown(text))


def greedy_returns(env_id: str, phi, weights: np.ndarray, episodes: int) -> list[float]:
    r"""The returns of the greedy policy of linear weights on ``episodes`` test episodes.

    The action is :math:`\arg\max_a \mathbf w_a^\top \phi(s)` (ties to the lowest),
    for ``w`` the action values' weights (q̂, SARSA) or the actor's preferences
    (θ, whose softmax the greedy policy drops). Episode k starts from the reset of
    seed ``10000 + k``, so every run is tested on the same episodes.

    Parameters
    ----------
    env_id : str
        A gymnasium id.
    phi : callable
        The features φ(s) of an observation, shape ``(features,)``.
    weights : ndarray(float, ndim=2)
        Shape ``(actions, features)``.
    episodes : int
        Test episodes.

    Returns
    -------
    list of float
        The undiscounted return of each test episode.
    """
    env = gym.make(env_id)
    returns = []
    for k in range(episodes):
        obs, _ = env.reset(seed=10_000 + k)  # the same test episodes for every run
        total, done = 0.0, False
        while not done:
            action = int(np.argmax(np.sum(weights * phi(obs), axis=-1)))
            obs, reward, terminated, truncated, _ = env.step(action)
            total, done = total + float(reward), terminated or truncated
        returns.append(total)
    env.close()
    return returns


class _Model(NamedTuple):
    """The GridWorld's exact model at γ, its solution and its features."""

    env: object
    gamma: float
    solution: object
    optimal: np.ndarray
    phi: np.ndarray
    live: np.ndarray


def page_configs(algo: str, params: dict) -> list:
    """Every configuration the page of ``algo`` runs: the base, each sweep's, the sensitivity's.

    ``params`` are the page's, checked and with the study's values filled in
    (`AlgorithmPage.check`).
    """
    spec = registry.get(algo).page_spec
    base = {k: params[k] for k in pages.base_fields(algo)}
    out = [make_config(algo, **base)]
    for s in spec.sweeps.values():
        out += [
            make_config(algo, **{**base, **pages.sweep_value(s, v)}) for v in params[s.parameter]
        ]
    if spec.sensitivity and params["sensitivity_episodes"]:
        x, by = (spec.sweeps[k] for k in spec.sensitivity)
        out += [
            make_config(
                algo,
                **{
                    **base,
                    x.fields[0]: a,
                    by.fields[0]: m,
                    "episodes": params["sensitivity_episodes"],
                },
            )
            for a in params[x.parameter]
            for m in params[by.parameter]
        ]
    return out


class AlgorithmPage(Page):
    """The page of one algorithm on one environment, from the page's parameters.

    Parameters
    ----------
    algo : str
        A registered algorithm with a page (`rl687.learning.algorithms.Algorithm.page`).
    params : dict
        The page's parameters (its `rl687.learning.algorithms.PageSpec.parameters`); None
        takes the study's value for ``params["env_id"]``.
    claims : mapping, optional
        What the study says, by environment id and then section (``base``,
        ``alpha``, ...); a section it does not give is said to report nothing. By
        default the study's paragraphs (`rl687.study.claims.paragraphs`).
    engine : dict, optional
        ``cache`` and ``workers`` of `rl687.run`; by default from the environment
        (`rl687.report.pages.common.engine_options`).
    study : path, optional
        The study's folder, whose values fill the parameters left at None and whose
        paragraphs are the claims (None: the CMPSCI 687 study).

    Raises
    ------
    ConfigError
        Naming the parameter, for any bad value, before anything runs.

    Notes
    -----
    With the results cache on, every run of the page is computed at once when the
    page is made, so that lanes of all sweeps share batches (lanes of any n and
    episode count step together); the sections then read them back.
    """

    def __init__(
        self,
        algo: str,
        params: dict,
        claims: Mapping | None = None,
        engine: dict | None = None,
        study: Path | str | None = None,
    ):
        from myst_nb import glue

        self.algo = algo
        #: what the page shows of its algorithm: its sweeps, greedy weights, checks
        self.spec = registry.get(algo).page_spec
        #: the folder of the study whose values fill the parameters left at None
        self.study = study
        #: every parameter, the study's filled in for those left at None
        super().__init__(params, algo, study)
        p = self.params
        self.env_id = p["env_id"]
        #: the keyword arguments of the base setting's configuration
        self.base = {k: p[k] for k in pages.base_fields(algo)}
        self.claims = paragraphs(algo, study) if claims is None else claims
        self.engine = pages.engine_options() if engine is None else engine
        self.env_name = env_name(self.env_id)
        self.slug = pages.page_slug(algo, self.env_id)
        self.title = f"{algo_title(algo)} on {self.env_name}"
        #: the rows and the `summarize` table of each section run so far
        self.frames: dict[str, pd.DataFrame] = {}
        self.summaries: dict[str, pd.DataFrame] = {}
        if self.engine["cache"]:
            compute(self.configs(), **self.engine)
        glue("env_name", self.env_name, display=False)
        glue("runs", p["runs"], display=False)

    @classmethod
    def parameter_names(cls, algo: str, study: Path | str | None = None) -> tuple[str, ...]:
        """The names of the parameters cell of ``algo``'s page, from its registry entry."""
        return registry.get(algo).page_spec.parameters

    @classmethod
    def check(cls, params: dict, algo: str, study: Path | str | None = None) -> dict:
        """The study's values filled in and every setting made (`pages.common.check_page`)."""
        return pages.check_page(algo, params, study=study)

    # -- the runs -----------------------------------------------------------------------------

    def _sweep_configs(self, section: str) -> list:
        """The configuration of each value of a sweep, in the order its parameter lists them."""
        s = self.spec.sweeps[section]
        return [
            make_config(self.algo, **{**self.base, **pages.sweep_value(s, v)})
            for v in self.params[s.parameter]
        ]

    def configs(self) -> list:
        """Every configuration the page runs: the base, each sweep's, the sensitivity's."""
        return page_configs(self.algo, self.params)

    @classmethod
    def planned(cls, params: dict, algo: str, study: Path | str | None = None) -> list:
        """`configs` of the page of ``algo`` with the checked ``params``."""
        return page_configs(algo, params)

    def _frame(self, section: str) -> pd.DataFrame:
        if section == "base":
            return run(self.algo, **self.base, **self.engine)
        s = self.spec.sweeps[section]
        if len(s.fields) > 1:  # pairs of values, run as listed
            configs = self._sweep_configs(section)
            results = compute(configs, **self.engine)
            return pd.concat(
                [to_frame(c, r) for c, r in zip(configs, results, strict=True)],
                ignore_index=True,
            )
        return sweep(
            self.algo, **{**self.base, s.fields[0]: self.params[s.parameter]}, **self.engine
        )

    # -- the sections -------------------------------------------------------------------------

    def section(self, section: str) -> None:
        """Show a section: its figures, its table, and the study's claim beside the result.

        Parameters
        ----------
        section : str
            ``base``, or a sweep of the page (`rl687.learning.algorithms.PageSpec.sweeps`); a sweep
            whose values are empty prints that it is skipped.
        """
        sweeps = self.spec.sweeps
        if section != "base" and section not in sweeps:
            raise ValueError(f"section must be base or one of {', '.join(sweeps)}; got {section!r}")
        if section == "base":
            hue, what = None, "base setting"
        else:
            s = sweeps[section]
            if not self.params[s.parameter]:
                print(f"{s.parameter} is empty: no {symbols(s.name)} in this execution.")
                return
            hue = s.fields[0] if len(s.fields) == 1 else list(s.fields)
            what = f"by {symbols(s.noun)}"
        df = self._frame(section)
        self.draw(df, hue, section, what)
        target = self.params["target"]
        summary = summarize(df, hue, target=target)
        self.frames[section], self.summaries[section] = df, summary
        show(format_table(summary, target=target))
        self.compare(section, summary, hue, df=df)

    def draw(self, df: pd.DataFrame, hue, section: str, what: str) -> None:
        """One captioned figure per curve of ``curves``, labelled fig-<page>-<section>-<curve>."""
        p = self.params
        pages.draw_curves(
            df,
            hue,
            curves=p["curves"],
            slug=self.slug,
            section=section,
            figures=p["figures"],
            title=self.title,
            what=what,
            smooth=p["smooth"],
        )

    def compare(self, section: str, summary: pd.DataFrame, by=None, df=None) -> None:
        """What the study says about a section, then what this execution found.

        On the GridWorld, also how many episodes the step cap cut (the study has none).
        """
        claim = self.claims.get(self.env_id, {}).get(section, NO_CLAIM)
        found = describe(summary, by, self.params["target"])
        _markdown(f"**The study.** {claim}\n\n**This execution.**\n\n{found}")
        if df is not None and specs.get(self.env_id).own_time_limit:
            _markdown(pages.cap_note(df, by))

    def sensitivity(self) -> None:
        """Sutton & Barto's parameter study: mean return over the first N episodes, α × n.

        One line per value of the second sweep (n) against the first's (α) on a log
        axis, with 95% intervals, then the same numbers as a table. A run is the same
        whatever its length, so the first N episodes of the first sweep (at the base
        n) must repeat them exactly; the page says whether they do.
        """
        p = self.params
        if not self.spec.sensitivity:
            raise ValueError(f"the page of {self.algo} has no parameter study")
        x, by = (self.spec.sweeps[k] for k in self.spec.sensitivity)
        xf, byf = x.fields[0], by.fields[0]
        xs, bys, n = p[x.parameter], p[by.parameter], p[byf]
        if not (p.get("sensitivity_episodes") and xs and bys):
            print(
                f"No sensitivity study in this execution (sensitivity_episodes, {x.parameter} or "
                f"{by.parameter} empty)."
            )
            return
        N = min(p["sensitivity_episodes"], p["episodes"])  # never more than the other runs
        df = sweep(self.algo, **{**self.base, xf: xs, byf: bys, "episodes": N}, **self.engine)
        fig, ax = plt.subplots(figsize=FIGSIZE)
        plot_sensitivity(df, xf, N, by=byf, ax=ax)
        x_noun, by_noun = symbols(x.noun), symbols(by.noun)
        label = pages.figure_label(self.slug, "sensitivity")
        link = ""
        if pages.in_book():
            points = sensitivity_points(df, xf, N, by=byf)  # what plot_sensitivity draws
            rows = interactive.sensitivity_rows(points, xf, N)
            link = " " + interactive.save_csv(rows, generated_dir(), label)
        pages.figure(
            fig,
            label,
            f"**{pages.study_figure(p['figures'], 'sensitivity')}.** Parameter sensitivity of "
            f"{self.title}: the mean return over the first {N} episodes of "
            f"each run, for each {x_noun} (log scale) and each {by_noun}, averaged over "
            f"{p['runs']} runs with a 95% t-interval; a setting whose runs diverged is marked, "
            f"not averaged.{link}",
            f"Line chart of the mean return over the first {N} episodes (y) against the "
            f"{x_noun} on a log scale (x) for {self.title}, one line per {by_noun} "
            f"({', '.join(map(str, bys))}), with error bars.",
        )
        show(sensitivity_grid(df, xf, N, by=byf))
        if n in bys:
            section = self.spec.sensitivity[0]
            swept = self.frames.get(section)
            if swept is None:
                swept = self._frame(section)
            key = [xf, "run", "episode"]
            a = swept[swept["episode"] < N].sort_values(key)["return"].to_numpy()
            b = df[df[byf] == n].sort_values(key)["return"].to_numpy()
            print(
                f"The {N}-episode runs with {setting_name([byf], [n])} repeat the first {N} "
                f"episodes of the {symbols(x.name)} exactly: "
                f"{bool(np.array_equal(a, b, equal_nan=True))}"
            )

    # -- what the runs learned ------------------------------------------------------------------

    def learned_policy(self) -> None:
        """What the base setting's runs end with, checked exactly where a model exists.

        On the GridWorld (γ < 1) each run's estimate and policy are set against the
        optimal values and policy of value iteration, in a table and in a figure of
        the first run that did not diverge. Elsewhere each run's greedy policy is
        played for ``eval_episodes`` test episodes (`greedy_returns`).
        """
        p = self.params
        results = learned(self.algo, **self.base, **self.engine)
        config = make_config(self.algo, **self.base)
        if specs.get(self.env_id).model and p["gamma"] < 1 and self.spec.gridworld:
            self._gridworld_check(results, config)
        elif p["eval_episodes"]:
            self._greedy_table(results, config)
        else:
            print("eval_episodes is 0: the final policies are not tested in this execution.")

    def _gridworld_check(self, results, config) -> None:
        gamma = self.params["gamma"]
        env = gym.make(self.env_id).unwrapped
        solution = dp.value_iteration(env.P, env.R, gamma, env.terminal)
        model = _Model(
            env=env,
            gamma=gamma,
            solution=solution,
            optimal=dp.optimal_actions(solution.q, terminal=env.terminal),
            phi=make_features(config, env.observation_space).table,  # (states, features)
            live=~env.terminal,
        )
        grid = self.spec.gridworld
        rows, shown = [], None
        for r, result in enumerate(results):
            if result.diverged.any():
                rows.append({"run": r + 1, grid.first: "diverged"})
                continue
            cells, v_hat, greedy, good = grid.check(result, model, config)
            rows.append({"run": r + 1, **cells})
            if shown is None:
                shown = (r, v_hat, greedy, good | env.terminal)
        show(pd.DataFrame(rows).fillna("–"))
        if shown is None:
            return
        r, v_hat, greedy, good = shown
        fig, axes = plt.subplots(1, 2, figsize=(11.5, 5.0))
        plot_gridworld_values(
            solution.v,
            solution.pi,
            ax=axes[0],
            title="v* and π* (not in the study)",
            label="optimal value v*(s)",
        )
        plot_gridworld_values(
            v_hat,
            greedy,
            ax=axes[1],
            correct=good,
            label=grid.label,
            title=grid.title.format(r=r + 1),
        )
        label = pages.figure_label(self.slug, "learned_values")
        link = ""
        if pages.in_book():
            # "learned": what the right panel draws, its colour bar says which value
            rows = interactive.grid_rows(
                {"v*": (solution.v, solution.pi), "learned": (v_hat, greedy)}
            )
            rows["learned action is optimal"] = good[rows["state"].to_numpy()]
            link = " " + interactive.save_csv(rows, generated_dir(), label)
        pages.figure(
            fig,
            label,
            f"**Not in the study.** Left: the optimal values v* and an optimal policy π* of "
            f"the GridWorld at {setting_name(['gamma'], [gamma])} (value iteration). Right: what "
            f"run {r + 1} of the "
            f"base setting learned, {grid.caption}, red where that action is not optimal.{link}",
            "Two 5 by 5 grid heatmaps of state values with an arrow per cell: on the left the "
            f"optimal values and policy, on the right {grid.alt}; obstacles grey, the goal "
            "white, each cell labelled with its value.",
        )

    def _greedy_table(self, results, config) -> None:
        episodes = self.params["eval_episodes"]
        summary = self.summaries.get("base")
        if summary is None:
            summary = summarize(run(self.algo, **self.base, **self.engine))
        window = int(summary["window"].iloc[0])
        env = gym.make(self.env_id)
        phi = make_features(config, env.observation_space)
        env.close()
        rows = []
        for r, result in enumerate(results):
            if result.diverged.any():
                rows.append({"run": r + 1, "greedy policy: mean return": "diverged"})
                continue
            weights = result.weights[self.spec.greedy_weights]
            returns = greedy_returns(self.env_id, phi, weights, episodes)
            last = result.returns[-window:]
            rows.append(
                {
                    "run": r + 1,
                    "greedy policy: mean return": f"{np.mean(returns):.1f}",
                    "greedy policy: min – max": f"{min(returns):.0f} – {max(returns):.0f}",
                    f"learning: mean of the last {window} episodes": f"{np.mean(last):.1f}",
                }
            )
        print(
            f"{self.spec.greedy_text}, on {episodes} test episodes "
            f"(seeds 10000 to {10_000 + episodes - 1}):"
        )
        show(pd.DataFrame(rows).fillna("–"))
