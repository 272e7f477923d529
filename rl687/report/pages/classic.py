"""The classic setting's page: the Fourier basis's authors' choices, each set against the study's.

Konidaris, Osentoski & Thomas (2011) learn MountainCar with Sarsa(λ) over an
order-3 Fourier basis, each feature's step size α / ‖c‖ (``alpha_scaling``), and
greedy ties broken at random, as Sutton & Barto (2018, §2.4) break them
(``ties``). The study's runs take the step size α for every feature and ties to
the lowest action. `ClassicPage` runs the authors' setting and, for each of the
two options, the same setting with that option as the study has it
(`classic_configs`); `ClassicPage.curves` draws the three, and
`ClassicPage.table` sets each against the authors' over the first and the last
episodes, with Welch's interval of the difference (`option_effects`).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from rl687.report.pages.common import (
    _require,
    engine_options,
    figure,
    figure_label,
    frames_of,
    in_book,
    page_slug,
    whole,
)
from rl687.report.pages.page import Page

__all__ = ["OPTIONS", "ClassicPage", "classic_configs", "option_effects"]

#: The authors' setting of the two options, and the study's: (field, authors', study's, what).
OPTIONS = (
    ("alpha_scaling", True, False, "each feature's step size α / ‖c‖, not α for every feature"),
    ("ties", "random", "first", "greedy ties broken at random, not to the lowest action"),
)


def _ties_algorithms() -> list[str]:
    """The algorithms whose configurations have both options (the ε-greedy ones)."""
    from rl687.learning.algorithms import algorithms

    names = []
    for name, entry in algorithms().items():
        fields = {f.name for f in dataclasses.fields(entry.config)}
        if {field for field, *_ in OPTIONS} <= fields:
            names.append(name)
    return names


def classic_configs(
    *, algo, env_id, order, alpha, lam, epsilon, gamma, episodes, runs, seed, smooth, first, last
) -> dict[str, object]:
    """Check the page's parameters; the configuration of each setting, by its name.

    ``authors``: the options as Konidaris et al. set them (`OPTIONS`); then, for each
    option, ``without <field>``: the same setting with that option as the study has it.

    Raises
    ------
    ConfigError
        Naming the parameter and what it may be.
    """
    from rl687.running.experiment import make_checked

    choices = _ties_algorithms()
    _require(algo in choices, "algo", f"one of {choices}", algo)
    for name, value in (("smooth", smooth), ("first", first), ("last", last)):
        whole(name, value, 1)
    setting = dict(
        env_id=env_id, order=order, alpha=alpha, lam=lam, epsilon=epsilon, gamma=gamma,
        episodes=episodes, runs=runs, seed=seed,
    )  # fmt: skip
    authors = {field: value for field, value, _, _ in OPTIONS}
    configs = {"authors": make_checked(algo, **setting, **authors)}
    for field, _, study_value, _ in OPTIONS:
        configs[f"without {field}"] = make_checked(
            algo, **setting, **{**authors, field: study_value}
        )
    return configs


def option_effects(frames: dict, first: int, last: int):
    """Each option's effect: the authors' setting against the one without it, at both ends.

    For the first ``first`` and the last ``last`` episodes, each run's mean return; the
    mean over runs of each setting with its 95% t-interval, clipped to the returns the
    environment can give, and the difference authors − without with Welch's 95%
    interval (`rl687.analysis.intervals`).

    Returns
    -------
    (DataFrame, str)
        The table (strings, a row per setting), and a Markdown bullet per option and end
        saying whether the difference exceeds the spread between runs.
    """
    import numpy as np
    import pandas as pd

    from rl687.analysis.intervals import difference_interval, mean_interval
    from rl687.analysis.measures import final_mean, initial_mean, matrices
    from rl687.envs import specs

    def cell(i) -> str:
        return f"{i.estimate:.1f} [{i.low:.1f}, {i.high:.1f}]"

    bounds = specs.get(frames["authors"]["env_id"].iloc[0]).return_range()
    ends = (
        (f"first {first} episodes", initial_mean, first),
        (f"last {last} episodes", final_mean, last),
    )
    authors = matrices(frames["authors"])[0]
    head = {"setting": "the authors': " + ", ".join(f"{f} = {v}" for f, v, _, _ in OPTIONS)}
    for end, measure, k in ends:
        head[end] = cell(mean_interval(measure(authors, k), bounds=bounds))
        head[f"authors − it, {end}"] = ""
    rows, lines = [head], []
    for field, _, study_value, what in OPTIONS:
        other = matrices(frames[f"without {field}"])[0]
        row = {"setting": f"{field} = {study_value}"}
        for end, measure, k in ends:
            x, y = measure(authors, k), measure(other, k)
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and min(len(x), len(y)) > 1):
                row[end] = row[f"authors − it, {end}"] = "–"
                lines.append(
                    f"- **{field}**, {end}: not compared, a run diverged or fewer than two runs."
                )
                continue
            d = difference_interval(x, y)
            row[end] = cell(mean_interval(y, bounds=bounds))
            row[f"authors − it, {end}"] = cell(d)
            if d.low > 0 or d.high < 0:
                said = "raises" if d.estimate > 0 else "lowers"
                lo, hi = sorted((abs(d.low), abs(d.high)))
                lines.append(
                    f"- **{field}** ({what}) {said} the mean return of the {end} by "
                    f"{abs(d.estimate):.1f} (95% interval {lo:.1f} to {hi:.1f})."
                )
            else:
                lines.append(
                    f"- **{field}** ({what}): over the {end}, no difference beyond the spread "
                    f"between runs (the interval {d.low:.1f} to {d.high:.1f} contains 0)."
                )
        rows.append(row)
    return pd.DataFrame(rows), "\n".join(lines)


class ClassicPage(Page):
    """The classic setting's page, from its parameters (`PARAMETERS`); see the module docstring.

    Raises
    ------
    ConfigError
        Naming the parameter, for any bad value, before anything runs.
    """

    PARAMETERS = (
        "algo", "env_id", "order", "alpha", "lam", "epsilon", "gamma", "episodes", "runs",
        "seed", "smooth", "first", "last",
    )  # fmt: skip

    @classmethod
    def check(cls, params: dict[str, Any]) -> dict[str, Any]:
        """Every setting made (`classic_configs`), and its results' memory (`check_memory`)."""
        from rl687.running.experiment import check_memory

        check_memory(list(classic_configs(**params).values()))
        return params

    @classmethod
    def planned(cls, params: dict[str, Any]) -> list:
        """Every setting of the page (`classic_configs`)."""
        return list(classic_configs(**params).values())

    def __init__(self, params: dict[str, Any], engine: dict | None = None):
        super().__init__(params)
        #: the configuration of each setting, by its name
        self.configs = classic_configs(**self.params)
        self.engine = engine_options() if engine is None else engine
        self._frames: dict | None = None

    @property
    def frames(self) -> dict:
        """The rows of every setting, by its name, computed in one batch."""
        if self._frames is None:
            self._frames = frames_of(self.configs, self.engine)
        return self._frames

    def setting(self) -> None:
        """The setting the three share, in a sentence, and how many runs each has."""
        from IPython.display import Markdown, display

        from rl687.report.names import algo_title, env_name, param_text

        p = self.params
        shared = ", ".join(
            f"{param_text(k)} = {p[k]}" for k in ("order", "alpha", "lam", "epsilon", "gamma")
        )
        display(
            Markdown(
                f"{algo_title(p['algo'])} on {env_name(p['env_id'])}, {shared}: "
                f"{p['episodes']} episodes, {p['runs']} runs from base seed {p['seed']} for "
                f"each of the three settings."
            )
        )

    def curves(self) -> None:
        """The return per episode of the three settings on one figure."""
        import matplotlib.pyplot as plt
        import pandas as pd

        from rl687.report import interactive
        from rl687.report.figures import FIGSIZE, curve_series, plot_reward
        from rl687.report.names import algo_title, env_name
        from rl687.report.plan import generated_dir

        p = self.params
        hue = [field for field, *_ in OPTIONS]
        df = pd.concat(self.frames.values(), ignore_index=True)
        fig, ax = plt.subplots(figsize=FIGSIZE)
        plot_reward(df, hue=hue, ax=ax, smooth=p["smooth"])
        label = figure_label(page_slug("classic", p["env_id"]), "reward")
        link = ""
        if in_book():
            rows = interactive.curve_rows(curve_series("reward", df, hue=hue, smooth=p["smooth"]))
            link = " " + interactive.save_csv(rows, generated_dir(), label)
        name = env_name(p["env_id"])
        figure(
            fig,
            label,
            f"**Not in the study.** Return per episode on {name}, {algo_title(p['algo'])} in "
            f"the authors' setting and with each option as the study has it: the mean over "
            f"{p['runs']} runs, each run first averaged over its last {p['smooth']} episodes, "
            f"with a shaded 95% t-interval clipped to the returns the environment can "
            f"give.{link}",
            f"Line chart of the return per episode (y) against the episode (x) on {name}, "
            "one line for each of three settings, each with a shaded band.",
        )

    def table(self) -> None:
        """Each option's effect at both ends of the runs (`option_effects`)."""
        from IPython.display import Markdown, display

        from rl687.report.pages.common import show

        # no more episodes than a run has (``--set episodes=4``, a quick look)
        first, last = (min(self.params[k], self.params["episodes"]) for k in ("first", "last"))
        table, lines = option_effects(self.frames, first, last)
        show(table)
        display(Markdown(lines))
