"""The comparison page of the report: each algorithm at the study's setting, side by side.

`ComparisonPage` checks the page's parameters and makes every setting's
configuration (`comparison_configs`) when it is made; `ComparisonPage.figures`
computes every run in one batch and draws one figure per environment
(`comparison_figure`), and `ComparisonPage.table` compares the last episodes
(`rl687.report.tables.compare_last`).
"""

from __future__ import annotations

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

__all__ = ["ComparisonPage", "compared", "comparison_configs", "comparison_figure"]


def compared() -> tuple[tuple[str, str], tuple[str, str]]:
    """The two algorithms the page sets side by side, each after its parameter's name.

    As the study names them (`rl687.study.settings.compared`); the parameter that gives
    an algorithm's settings is its name with ``_`` for ``-`` (``actor_critic``).
    """
    from rl687.study import settings as study

    first, second = study.compared()
    return (first.replace("-", "_"), first), (second.replace("-", "_"), second)


def comparison_configs(
    *, envs, runs, seed, episodes, last, smooth, **settings
) -> dict[tuple[str, str], object]:
    """Check the comparison page's parameters and return the configuration of each setting.

    ``settings`` has a parameter per compared algorithm (`compared`: ``sarsa`` and
    ``actor_critic``), mapping each environment to a setting; None takes the study's
    (`rl687.study.settings`). ``runs`` None is the study's (5); ``episodes`` None keeps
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
    from rl687.running.experiment import make_checked
    from rl687.study import settings as study

    _require(
        isinstance(envs, list) and bool(envs), "envs", "a non-empty list of environment ids", envs
    )
    for name, value in (("last", last), ("smooth", smooth)):
        whole(name, value, 1)
    budget = {"runs": study.runs() if runs is None else runs, "seed": seed}
    if episodes is not None:
        budget["episodes"] = episodes
    configs = {}
    for name, algo in compared():
        table = settings[name]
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
            configs[env_id, algo] = make_checked(algo, **{**setting, "env_id": env_id, **budget})
    return configs


def comparison_figure(first, second, env_id: str, smooth: int) -> None:
    """Show both algorithms' return per episode on one environment, on common axes.

    Parameters
    ----------
    first, second : DataFrame
        Rows of `rl687.run` of each algorithm's setting on ``env_id`` (`compared`'s order).
    env_id : str
    smooth : int
        Each run's trailing mean over this many episodes.
    """
    import matplotlib.pyplot as plt
    import pandas as pd

    from rl687.report import interactive
    from rl687.report.figures import FIGSIZE, curve_series, plot_reward
    from rl687.report.names import algo_subject, algo_title, env_name
    from rl687.report.plan import generated_dir

    (_, a), (_, b) = compared()
    df = pd.concat([first, second], ignore_index=True)
    runs = int(first["run"].nunique())
    name = env_name(env_id)
    fig, ax = plt.subplots(figsize=FIGSIZE)
    plot_reward(df, hue="algo", ax=ax, smooth=smooth)
    label = figure_label("comparison", page_slug("env", env_id))
    link = ""
    if in_book():
        series = curve_series("reward", df, hue="algo", smooth=smooth)  # what plot_reward draws
        rows = interactive.curve_rows(series)
        link = " " + interactive.save_csv(rows, generated_dir(), label)
    figure(
        fig,
        label,
        f"**Not in the study.** Return per episode on {name}, {algo_title(a)} and "
        f"{algo_title(b)} each at the study's setting: the mean over {runs} runs, each "
        f"run first averaged over its last {smooth} episodes, with a shaded 95% t-interval "
        f"clipped to the returns the environment can give.{link}",
        f"Line chart of the return per episode (y) against the episode (x) on "
        f"{name}, one line for {algo_subject(a)} and one for {algo_subject(b)}, each "
        "with a shaded band.",
    )


class ComparisonPage(Page):
    """The comparison page, from its parameters (`PARAMETERS`); see the module docstring.

    Raises
    ------
    ConfigError
        Naming the parameter, for any bad value, before anything runs.
    """

    @classmethod
    def parameter_names(cls, *args: Any) -> tuple[str, ...]:
        """``envs``, a setting per compared algorithm (`compared`), then the budget and table's."""
        algos = tuple(name for name, _ in compared())
        return ("envs", *algos, "episodes", "runs", "seed", "last", "smooth")

    @classmethod
    def check(cls, params: dict[str, Any]) -> dict[str, Any]:
        """Every setting made (`comparison_configs`), and its results' memory (`check_memory`)."""
        from rl687.running.experiment import check_memory

        check_memory(list(comparison_configs(**params).values()))
        return params

    @classmethod
    def planned(cls, params: dict[str, Any]) -> list:
        """Every setting of the page (`comparison_configs`)."""
        return list(comparison_configs(**params).values())

    def __init__(self, params: dict[str, Any], engine: dict | None = None):
        super().__init__(params)
        #: ``(env_id, algo) -> configuration`` of every setting
        self.configs = comparison_configs(**self.params)
        self.runs = next(iter(self.configs.values())).runs
        #: the last episodes the table averages: no more than any setting ran
        self.last = min(self.params["last"], *(c.episodes for c in self.configs.values()))
        self.engine = engine_options() if engine is None else engine
        self._frames: dict | None = None

    @property
    def frames(self) -> dict:
        """The rows of every setting, ``(env_id, algo) -> DataFrame``, computed in one batch."""
        if self._frames is None:
            self._frames = frames_of(self.configs, self.engine)
        return self._frames

    def figures(self) -> None:
        """One figure per environment: both algorithms' return per episode (`comparison_figure`)."""
        (_, a), (_, b) = compared()
        for env_id in self.params["envs"]:
            comparison_figure(
                self.frames[env_id, a], self.frames[env_id, b], env_id, self.params["smooth"]
            )

    def table(self) -> None:
        """Each run's mean return over its last episodes, compared (`tables.compare_last`)."""
        from IPython.display import Markdown, display

        from rl687.report import tables
        from rl687.report.names import env_name
        from rl687.report.pages.common import show

        (_, a), (_, b) = compared()
        envs = self.params["envs"]
        pairs = {env_name(e): (self.frames[e, a], self.frames[e, b]) for e in envs}
        table, verdicts = tables.compare_last(pairs, self.last, algos=(a, b))
        print(
            f"Mean return over each run's last {self.last} episodes, {self.runs} runs per setting:"
        )
        show(table)
        display(Markdown(verdicts))
