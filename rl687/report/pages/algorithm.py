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
made (`rl687.report.pages.common.check_page`), before anything runs.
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
from rl687.envs import GRIDWORLD_ID
from rl687.envs.gridworld import START
from rl687.errors import ConfigError
from rl687.learning.algorithms import make_config
from rl687.learning.features import make_features
from rl687.numerics.formulas import softmax
from rl687.report.figures import FIGSIZE, plot_gridworld_values, plot_sensitivity
from rl687.report.names import env_name
from rl687.report.pages import common as pages
from rl687.report.pages.common import show
from rl687.report.tables import describe, format_table, sensitivity_grid, summarize
from rl687.running.compute import compute
from rl687.running.experiment import learned, run, sweep, to_frame
from rl687.study.claims import paragraphs

__all__ = ["SECTIONS", "AlgorithmPage", "greedy_returns"]

#: The full name of each algorithm, as a page's figures give it.
TITLES = {"sarsa": "n-step SARSA", "actor-critic": "one-step actor-critic"}

#: Said where no claim of the study is given for a section.
NO_CLAIM = "The study reports nothing on this setting."


class Section(NamedTuple):
    """A sweep of an algorithm's page: its parameter, hyperparameters and how it is named."""

    parameter: str  #: the page's parameter of the values, e.g. ``alphas``
    hue: str | list[str]  #: the columns that tell its settings apart
    what: str  #: what tells its curves apart, for the captions
    none: str  #: what is left out when its values are empty


#: The sweeps of each algorithm's page, by section.
SECTIONS = {
    "sarsa": {
        "alpha": Section("alphas", "alpha", "by step size α", "no step-size sweep"),
        "n": Section("ns", "n", "by n", "no sweep of n"),
        "order": Section("orders", "order", "by Fourier order", "no sweep of the Fourier order"),
    },
    "actor-critic": {
        "alpha": Section(
            "alpha_pairs", ["alpha_w", "alpha_theta"], "by step sizes", "no step-size sweep"
        ),
        "order": Section("orders", "order", "by Fourier order", "no sweep of the Fourier order"),
    },
}

#: The weights whose dot product with φ(s) orders the actions of the greedy policy:
#: q̂(s, ·, w) for SARSA, the preferences h(s, ·, θ) for the actor-critic.
GREEDY_WEIGHTS = {"sarsa": "w", "actor-critic": "theta"}

#: How each page introduces the test episodes of its final policies.
_GREEDY_TEXT = {
    "sarsa": "The final greedy policy of each run",
    "actor-critic": "The greedy version of each run's final policy",
}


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


def _sarsa_check(result, m: _Model) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray]:
    """A SARSA run's estimate max_a q̂(s, a) and greedy policy against v* and π*."""
    env, solution, live = m.env, m.solution, m.live
    q_hat = np.sum(m.phi[:, None, :] * result.weights["w"][None, :, :], axis=-1)
    v_hat, greedy = q_hat.max(axis=1), q_hat.argmax(axis=1)
    good = m.optimal[np.arange(len(greedy)), greedy]
    v_greedy = dp.policy_evaluation(env.P, env.R, m.gamma, env.terminal, np.where(live, greedy, -1))
    cells = {
        "max q̂ vs v*: mean |error|": f"{np.abs(v_hat - solution.v)[live].mean():.3f}",
        "greedy action optimal": f"{good[live].sum()}/{live.sum()} states",
        "max q̂ at start": f"{v_hat[START]:.3f}",
        "greedy policy's value at start": f"{v_greedy[START]:.3f}",
        "v* at start": f"{solution.v[START]:.3f}",
    }
    return cells, v_hat, greedy, good


def _actor_critic_check(result, m: _Model, sigma: float):
    """An actor-critic run's critic v̂ against v_π of its softmax policy, and v*, π*."""
    env, solution, live = m.env, m.solution, m.live
    theta, w = result.weights["theta"], result.weights["w"]
    h = np.sum(m.phi[:, None, :] * theta[None, :, :], axis=-1)  # preferences
    pi = softmax(h, sigma)
    v_hat = np.sum(m.phi * w, axis=-1)
    v_pi = dp.policy_evaluation(env.P, env.R, m.gamma, env.terminal, pi)
    greedy = h.argmax(axis=1)
    good = m.optimal[np.arange(len(greedy)), greedy]
    cells = {
        "v̂ vs v_π: mean |error|": f"{np.abs(v_hat - v_pi)[live].mean():.3f}",
        "v_π vs v*: mean gap": f"{(solution.v - v_pi)[live].mean():.3f}",
        "preferred action optimal": f"{good[live].sum()}/{live.sum()} states",
        "v_π at start": f"{v_pi[START]:.3f}",
        "v* at start": f"{solution.v[START]:.3f}",
    }
    return cells, v_hat, greedy, good


#: How each page draws and describes its learned GridWorld values: the right panel's
#: colour bar and title, and the parts of the caption and alt text that differ.
_GRID_TEXT = {
    "sarsa": {
        "label": "max over a of q̂(s, a)",
        "title": "run {r}: max over a of q̂, greedy policy\n(red: not an optimal action)",
        "caption": "the largest action value max_a q̂(s, a) in each cell and the greedy action",
        "alt": "the learned values and greedy policy",
    },
    "actor-critic": {
        "label": "critic v̂(s)",
        "title": "run {r}: critic v̂, preferred actions\n(red: not an optimal action)",
        "caption": "the critic's v̂(s) in each cell and the actor's preferred action",
        "alt": "the critic's values and the actor's preferred actions",
    },
}


class AlgorithmPage:
    """The page of one algorithm on one environment, from the page's parameters.

    Parameters
    ----------
    algo : {"sarsa", "actor-critic"}
    params : dict
        The page's parameters (`rl687.report.pages.common.PAGE_PARAMETERS`); None takes the
        study's value for ``params["env_id"]``.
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

        if algo not in SECTIONS:
            raise ConfigError(f"algo must be one of {', '.join(SECTIONS)}; got {algo!r}")
        self.algo = algo
        #: every parameter, the study's filled in for those left at None
        self.params = pages.check_page(algo, params, study=study)
        p = self.params
        self.env_id = p["env_id"]
        #: the keyword arguments of the base setting's configuration
        self.base = {k: p[k] for k in pages.BASE_FIELDS[algo]}
        self.claims = paragraphs(algo, study) if claims is None else claims
        self.engine = pages.engine_options() if engine is None else engine
        self.env_name = env_name(self.env_id)
        self.slug = pages.page_slug(algo, self.env_id)
        self.title = f"{TITLES[algo]} on {self.env_name}"
        #: the rows and the `summarize` table of each section run so far
        self.frames: dict[str, pd.DataFrame] = {}
        self.summaries: dict[str, pd.DataFrame] = {}
        if self.engine["cache"]:
            compute(self.configs(), **self.engine)
        glue("env_name", self.env_name, display=False)
        glue("runs", p["runs"], display=False)

    # -- the runs -----------------------------------------------------------------------------

    def _pair_configs(self) -> list:
        return [
            make_config(self.algo, **{**self.base, "alpha_w": aw, "alpha_theta": at})
            for aw, at in self.params["alpha_pairs"]
        ]

    def configs(self) -> list:
        """Every configuration the page runs: the base, each sweep's, the sensitivity's."""
        p, base = self.params, self.base
        out = [make_config(self.algo, **base)]
        if self.algo == "actor-critic":
            out += self._pair_configs()
            out += [make_config(self.algo, **{**base, "order": v}) for v in p["orders"]]
            return out
        for section in SECTIONS["sarsa"].values():
            field = section.hue
            out += [make_config(self.algo, **{**base, field: v}) for v in p[section.parameter]]
        if p["sensitivity_episodes"]:
            out += [
                make_config(
                    self.algo, **{**base, "alpha": a, "n": m, "episodes": p["sensitivity_episodes"]}
                )
                for a in p["alphas"]
                for m in p["ns"]
            ]
        return out

    def _frame(self, section: str) -> pd.DataFrame:
        if section == "base":
            return run(self.algo, **self.base, **self.engine)
        if self.algo == "actor-critic" and section == "alpha":
            configs = self._pair_configs()
            results = compute(configs, **self.engine)
            return pd.concat(
                [to_frame(c, r) for c, r in zip(configs, results, strict=True)],
                ignore_index=True,
            )
        s = SECTIONS[self.algo][section]
        return sweep(self.algo, **{**self.base, s.hue: self.params[s.parameter]}, **self.engine)

    # -- the sections -------------------------------------------------------------------------

    def section(self, section: str) -> None:
        """Show a section: its figures, its table, and the study's claim beside the result.

        Parameters
        ----------
        section : str
            ``base``, or a sweep of `SECTIONS` (``alpha``, ``n``, ``order``); a sweep
            whose values are empty prints that it is skipped.
        """
        sweeps = SECTIONS[self.algo]
        if section != "base" and section not in sweeps:
            raise ValueError(f"section must be base or one of {', '.join(sweeps)}; got {section!r}")
        if section == "base":
            hue, what = None, "base setting"
        else:
            s = sweeps[section]
            if not self.params[s.parameter]:
                print(f"{s.parameter} is empty: {s.none} in this execution.")
                return
            hue, what = s.hue, s.what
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
        if df is not None and self.env_id == GRIDWORLD_ID:
            _markdown(pages.cap_note(df, by))

    def sensitivity(self) -> None:
        """Sutton & Barto's parameter study: mean return over the first N episodes, α × n.

        One line per n against α on a log axis, with 95% intervals, then the same
        numbers as a table. A run is the same whatever its length, so the first N
        episodes of the step-size sweep (at the base n) must repeat them exactly;
        the page says whether they do.
        """
        p = self.params
        alphas, ns, n = p["alphas"], p["ns"], p["n"]
        if not (p.get("sensitivity_episodes") and alphas and ns):
            print(
                "No sensitivity study in this execution (sensitivity_episodes, alphas or ns empty)."
            )
            return
        N = min(p["sensitivity_episodes"], p["episodes"])  # never more than the other runs
        df = sweep(
            self.algo, **{**self.base, "alpha": alphas, "n": ns, "episodes": N}, **self.engine
        )
        fig, ax = plt.subplots(figsize=FIGSIZE)
        plot_sensitivity(df, "alpha", N, by="n", ax=ax)
        pages.figure(
            fig,
            pages.figure_label(self.slug, "sensitivity"),
            f"**{pages.study_figure(p['figures'], 'sensitivity')}.** Parameter sensitivity of "
            f"{self.title}: the mean return over the first {N} episodes of "
            f"each run, for each step size α (log scale) and each n, averaged over {p['runs']} "
            "runs with a 95% t-interval; a setting whose runs diverged is marked, not averaged.",
            f"Line chart of the mean return over the first {N} episodes (y) against the step "
            f"size α on a log scale (x) for {self.title}, one line per n "
            f"({', '.join(map(str, ns))}), with error bars.",
        )
        show(sensitivity_grid(df, "alpha", N, by="n"))
        if n in ns:
            swept = self.frames.get("alpha")
            if swept is None:
                swept = self._frame("alpha")
            key = ["alpha", "run", "episode"]
            a = swept[swept["episode"] < N].sort_values(key)["return"].to_numpy()
            b = df[df["n"] == n].sort_values(key)["return"].to_numpy()
            print(
                f"The {N}-episode runs with n = {n} repeat the first {N} episodes of the "
                "step-size sweep exactly: "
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
        if self.env_id == GRIDWORLD_ID and p["gamma"] < 1:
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
        rows, shown = [], None
        for r, result in enumerate(results):
            if self.algo == "sarsa":
                first = "max q̂ vs v*: mean |error|"
            else:
                first = "v̂ vs v_π: mean |error|"
            if result.diverged.any():
                rows.append({"run": r + 1, first: "diverged"})
                continue
            if self.algo == "sarsa":
                cells, v_hat, greedy, good = _sarsa_check(result, model)
            else:
                cells, v_hat, greedy, good = _actor_critic_check(
                    result, model, self.params["sigma"]
                )
            rows.append({"run": r + 1, **cells})
            if shown is None:
                shown = (r, v_hat, greedy, good | env.terminal)
        show(pd.DataFrame(rows).fillna("–"))
        if shown is None:
            return
        r, v_hat, greedy, good = shown
        text = _GRID_TEXT[self.algo]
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
            label=text["label"],
            title=text["title"].format(r=r + 1),
        )
        pages.figure(
            fig,
            pages.figure_label(self.slug, "learned_values"),
            f"**Not in the study.** Left: the optimal values v* and an optimal policy π* of "
            f"the GridWorld at γ = {gamma:g} (value iteration). Right: what run {r + 1} of the "
            f"base setting learned, {text['caption']}, red where that action is not optimal.",
            "Two 5 by 5 grid heatmaps of state values with an arrow per cell: on the left the "
            f"optimal values and policy, on the right {text['alt']}; obstacles grey, the goal "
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
            weights = result.weights[GREEDY_WEIGHTS[self.algo]]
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
            f"{_GREEDY_TEXT[self.algo]}, on {episodes} test episodes "
            f"(seeds 10000 to {10_000 + episodes - 1}):"
        )
        show(pd.DataFrame(rows).fillna("–"))
