r"""The explorer page: every setting the report ran, for the reader to pick and compare.

The report's pages plot the settings the study plotted, one panel each; its runs
hold more: every value of every sweep (α, n and the Fourier order of n-step SARSA;
the pairs (α_w, α_θ) and the order of the actor-critic; λ of Sarsa(λ)) on every
environment, and the audit's 30 runs of the settings it judges. `ExplorerPage`
gathers them from the results cache at build time (`explorer_settings` lists the
settings the pages run; `with_more_runs` gives those the audit judges its runs) and
puts every run's return per episode in the page (`explorer_data`). The site's script
(``_static/rl687-plot.js``) then draws, for the setting the reader picks, what the
static figures draw: each run's mean over its last w episodes, their mean over the
m runs and its 95% Student-t interval,

.. math:: \bar x \pm t_{0.975,\,m-1} \, s / \sqrt m ,

clipped to the returns the environment can give, cut at the first episode on which
a run diverged and marked there with an ✗ (`rl687.report.figures.curve_series`).
The t quantiles come with the data, from `rl687.analysis.intervals.t_quantile`.
The window w is the reader's to change; several settings share the axes.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterable

import numpy as np

from rl687.analysis.intervals import t_quantile
from rl687.envs import specs
from rl687.learning import algorithms as registry
from rl687.learning.algorithms import make_config
from rl687.report.figures import divergence_note
from rl687.report.interactive import data_script, number
from rl687.report.names import algo_title, env_name, param_text, setting_name
from rl687.report.pages import common as pages
from rl687.report.pages.page import Page
from rl687.running.compute import compute
from rl687.running.experiment import to_frame
from rl687.study import settings as study
from rl687.study.claims import SWEEPS

__all__ = [
    "ExplorerPage",
    "SMOOTHING",
    "explorer_data",
    "explorer_html",
    "explorer_settings",
    "audited",
    "swept_fields",
    "with_more_runs",
]

#: The windows of the trailing mean the reader can choose (1: the raw returns).
SMOOTHING = (1, 5, 10, 20, 50, 100)


@functools.cache
def swept_fields(algo: str) -> tuple[str, ...]:
    """The parameters the report sweeps of ``algo``, in its page's order (α, n, order...).

    An algorithm with an algorithm page sweeps its page's sweeps; one without (Sarsa(λ),
    whose page sets a sweep of it against another algorithm) the study's sweeps of it.
    """
    entry = registry.get(algo)
    if entry.page is None:
        names = [name for a, e in study.pages() if a == algo for name in _study_sweeps(a, e)]
        fields = [f for name in names for f in SWEEPS[name]]
    else:
        fields = [f for sweep in entry.page_spec.sweeps.values() for f in sweep.fields]
    return tuple(dict.fromkeys(fields))


def _study_sweeps(algo: str, env_id: str) -> dict[str, list]:
    return {k: v for k, v in (study.page(algo, env_id).get("sweeps") or {}).items() if v}


def _page_configs(algo: str, env_id: str, runs, seed: int) -> list:
    """The base setting and every sweep value of ``algo``'s page on ``env_id``."""
    entry = registry.get(algo)
    given = {name: None for name in entry.page_spec.parameters}
    given.update(env_id=env_id, runs=runs, seed=seed, smooth=1, eval_episodes=0)
    p = pages.check_page(algo, given)
    base = {k: p[k] for k in pages.base_fields(algo)}
    out = [make_config(algo, **base)]
    for sweep in entry.page_spec.sweeps.values():
        out += [
            make_config(algo, **{**base, **pages.sweep_value(sweep, v)}) for v in p[sweep.parameter]
        ]
    return out


def _study_configs(algo: str, env_id: str, runs, seed: int) -> list:
    """The study's sweeps of ``algo`` on ``env_id``, each its setting's value first.

    The settings of an algorithm without an algorithm page (the λ sweep of the Sarsa(λ)
    page, `LambdaPage`), as its page runs them.
    """
    mine = study.page(algo, env_id)
    budget = {"runs": mine["runs"] if runs is None else runs, "seed": seed}
    out = []
    for name, values in _study_sweeps(algo, env_id).items():
        (field,) = SWEEPS[name]
        base = mine["setting"][field]  # first, as the other pages' base settings are
        for value in [base] + [v for v in values if v != base]:
            out.append(
                make_config(algo, env_id=env_id, **{**mine["setting"], **budget, field: value})
            )
    return out


def explorer_settings(runs: int | None = None, seed: int = 0) -> list[tuple[str, object]]:
    """Every (algorithm, configuration) the report's pages run, each once, in the study's order.

    Parameters
    ----------
    runs : int, optional
        Runs per setting, as the pages are given them (None: the study's).
    seed : int
        The pages' base seed.
    """
    out, seen = [], set()
    for algo, env_id in study.pages():
        configs = (
            _study_configs(algo, env_id, runs, seed)
            if registry.get(algo).page is None
            else _page_configs(algo, env_id, runs, seed)
        )
        for config in configs:
            if config not in seen:
                seen.add(config)
                out.append((algo, config))
    return out


def audited(more_runs: int, seed: int = 0) -> set:
    """The configurations the audit runs at ``more_runs`` runs: every setting a claim is judged on.

    As the audit page makes them (`rl687.study.claims.needed`, `rl687.study.judging.config_of`),
    so that their runs are read back from the cache, not computed again.
    """
    from rl687.study.claims import load_claims, needed
    from rl687.study.judging import config_of

    settings, sweeps = study.settings(), study.sweeps()
    return {
        config_of(key, settings, change, more_runs, seed)
        for key, change in needed(load_claims(), sweeps)
    }


def with_more_runs(chosen: list[tuple[str, object]], more_runs: int, seed: int = 0) -> list:
    """``chosen`` with each setting the audit runs at ``more_runs`` runs given those runs."""
    more = audited(more_runs, seed)
    out = []
    for algo, config in chosen:
        bigger = dataclasses.replace(config, runs=more_runs)
        out.append((algo, bigger if bigger in more else config))
    return out


def _returns(values: np.ndarray) -> list:
    """A run's returns as the page holds them: whole numbers as such, others by `number`."""
    if np.all(values == np.round(values)) and np.all(np.abs(values) < 2**53):
        return values.astype(np.int64).tolist()
    return [number(v) for v in values]


def _runs_of(runs: list) -> tuple[list[list], list]:
    """Each run's returns until it diverged, and the episode it diverged on (1-based, or None).

    Parameters
    ----------
    runs : list of rl687.learning.episodes.Episodes
        The runs of one setting.
    """
    returns, diverged = [], []
    for run in runs:
        bad = np.asarray(run.diverged, dtype=bool)
        stop = int(np.argmax(bad)) if bad.any() else len(bad)
        returns.append(_returns(np.asarray(run.returns[:stop], dtype=float)))
        diverged.append(stop + 1 if bad.any() else None)
    return returns, diverged


def explorer_data(chosen: Iterable[tuple[str, object]], results: Iterable[list]) -> dict:
    """What the explorer's script needs: the settings, every run's returns, the t quantiles.

    Parameters
    ----------
    chosen : iterable of (str, config)
        The algorithm and configuration of each setting.
    results : iterable of list of Episodes
        The runs of each setting, as `rl687.running.compute.compute` gives them.

    Returns
    -------
    dict
        JSON-ready: ``envs`` (name and the returns it can give, by id), ``algos``
        (title and swept parameters, with their symbols), ``settings`` (each with
        ``env``, ``algo``, ``values`` of its swept parameters, ``name``, ``runs``,
        ``episodes``, ``returns`` per run, ``diverged`` per run and the legend's
        ``note``), ``t`` (the quantile for each number of degrees of freedom, from
        1) and ``smoothing`` (the windows offered).
    """
    envs, algos, out = {}, {}, []
    most = 1
    for (algo, config), runs in zip(chosen, results, strict=True):
        fields = swept_fields(algo)
        env_id = config.env_id
        if env_id not in envs:
            low, high = specs.get(env_id).return_range()
            envs[env_id] = {"name": env_name(env_id), "bounds": [number(low), number(high)]}
        if algo not in algos:
            algos[algo] = {
                "title": algo_title(algo),
                "params": [{"field": f, "symbol": param_text(f)} for f in fields],
            }
        returns, diverged = _runs_of(runs)
        # the legend's words, as the figures write them, for a setting in which a run diverged
        note = divergence_note(to_frame(config, runs)) if any(diverged) else ""
        values = [getattr(config, f) for f in fields]
        most = max(most, len(runs))
        out.append(
            {
                "env": env_id,
                "algo": algo,
                "values": dict(zip(fields, values, strict=True)),
                "name": setting_name(list(fields), tuple(values)),
                "runs": len(runs),
                "episodes": config.episodes,
                "returns": returns,
                "diverged": diverged,
                "note": note.strip(),
            }
        )
    return {
        "envs": envs,
        "algos": algos,
        "settings": out,
        "t": [None, *(t_quantile(d) for d in range(1, most))],
        "smoothing": list(SMOOTHING),
    }


def explorer_html(data: dict, smooth: int) -> str:
    """The explorer's place in the page: its data, and what a reader without JavaScript reads.

    The data is `rl687.report.interactive.packed`: every run's returns are whole
    numbers, which compress about six times.
    """
    return (
        f'<div id="rl687-explorer" class="rl687-explorer" data-smooth="{smooth}">'
        '<p class="rl687-noscript">The explorer draws with the site\'s own script, which '
        "this browser has not run; the figures of the algorithm pages, and their CSV files, "
        "hold the same runs.</p></div>" + data_script(data, id="rl687-explorer-data")
    )


class ExplorerPage(Page):
    """The explorer: every setting of the report's pages, from the results cache.

    Parameters
    ----------
    params : dict
        ``runs`` and ``seed``, as the algorithm pages are given them (``runs`` None:
        the study's), ``smooth``, the window the explorer starts with (offered beside
        `SMOOTHING`), and ``more_runs``, the audit's runs per setting: a setting the
        audit judges shows that many (None: the pages' runs alone).
    engine : dict, optional
        ``cache`` and ``workers`` of `rl687.run`; by default from the environment.

    Raises
    ------
    ConfigError
        Naming the parameter, for a bad value, before anything runs.
    """

    PARAMETERS = ("runs", "seed", "smooth", "more_runs")

    @classmethod
    def settings_of(cls, params: dict) -> list[tuple[str, object]]:
        """Every (algorithm, configuration) the page holds (`explorer_settings`, more runs)."""
        chosen = explorer_settings(params["runs"], params["seed"])
        if params["more_runs"]:
            chosen = with_more_runs(chosen, params["more_runs"], params["seed"])
        return chosen

    @classmethod
    def planned(cls, params: dict) -> list:
        """The configuration of every setting the page holds (`settings_of`)."""
        return [c for _, c in cls.settings_of(params)]

    def __init__(self, params: dict, engine: dict | None = None):
        super().__init__(params)
        p = self.params
        self.engine = pages.engine_options() if engine is None else engine
        chosen = self.settings_of(p)
        #: every (algorithm, configuration) the page holds, and its runs
        self.chosen = chosen
        self.results = compute([c for _, c in chosen], **self.engine)
        self.data = explorer_data(chosen, self.results)
        # the window the page starts with is among those offered
        self.data["smoothing"] = sorted({*SMOOTHING, p["smooth"]})

    @classmethod
    def check(cls, params: dict) -> dict:
        """``runs`` None or >= 1, ``seed`` >= 0, ``smooth`` >= 1, ``more_runs`` None or >= runs.

        The same values the algorithm pages and the audit accept, so that an override
        the report's checks let through (``--set smooth=3``) runs here too; none past
        int64, what compiled code takes.
        """
        from rl687.errors import ConfigError
        from rl687.running.ranges import INT64_MAX

        runs, seed, smooth, more = (params[k] for k in cls.PARAMETERS)
        for name, value, low in (("runs", runs, 1), ("seed", seed, 0), ("smooth", smooth, 1)):
            if name == "runs" and value is None:
                continue
            if not (_whole(value) and low <= value <= INT64_MAX):
                none = "None or " if name == "runs" else ""
                raise ConfigError(
                    f"{name} must be {none}an integer >= {low} and <= {INT64_MAX}; got {value!r}"
                )
        least = study.runs() if runs is None else runs
        if more is not None and not (_whole(more) and least <= more <= INT64_MAX):
            raise ConfigError(
                f"more_runs must be None or an integer >= runs and <= {INT64_MAX}; got {more!r}"
            )
        return dict(params)

    def summary(self) -> None:
        """A table of what the page holds: per algorithm and environment, settings and runs."""
        import pandas as pd

        rows: dict[tuple[str, str], dict] = {}
        for s in self.data["settings"]:
            row = rows.setdefault(
                (s["algo"], s["env"]),
                {
                    "algorithm": self.data["algos"][s["algo"]]["title"],
                    "environment": self.data["envs"][s["env"]]["name"],
                    "settings": 0,
                    "runs per setting": set(),
                    "episodes per run": s["episodes"],
                },
            )
            row["settings"] += 1
            row["runs per setting"].add(s["runs"])
        table = pd.DataFrame(rows.values())
        table["runs per setting"] = [
            " or ".join(map(str, sorted(r))) for r in table["runs per setting"]
        ]
        pages.show(table.astype(str))

    def show(self) -> None:
        """The explorer itself: its controls and figure, drawn by the site's script."""
        from IPython.display import HTML, display

        display(HTML(explorer_html(self.data, self.params["smooth"])))


def _whole(x) -> bool:
    return isinstance(x, int | np.integer) and not isinstance(x, bool)
