"""The Sarsa(λ) page of the report: a λ sweep against n-step SARSA on each environment.

Sarsa(λ) with accumulating traces (Sutton & Barto, 2018, §12.7) runs at the
setting the study chose for n-step SARSA on each environment (§10.2), with n
replaced by λ, for each λ of a sweep; n-step SARSA at the study's own setting is
the comparison point. Which two algorithms those are is declared, not written
here: the notebook opens the page with its algorithm (``LambdaPage.open(globals(),
"sarsa-lambda")``), whose registry entry names the one it is set against
(`rl687.learning.algorithms.Algorithm.against`); `Pair` holds both. The page
notebook holds its parameters and its prose; `LambdaPage` does the rest, a method
per part of the page:

- `LambdaPage.curves`: the return per episode of every λ and of n-step SARSA, one
  captioned figure per environment (`rl687.report.pages.common.draw_curves`);
- `LambdaPage.final_figure`: the final mean return against λ, n-step SARSA's as a
  line and band (`plot_final`);
- `LambdaPage.tables`: per environment, the numbers of `rl687.report.tables.summarize`
  with the difference from n-step SARSA (`numbers_table`);
- `LambdaPage.lambda_zero_check`: λ = 0 repeats one-step SARSA exactly;
- `LambdaPage.findings`: what the runs say, per environment (`findings`).

Every parameter is checked and every configuration made when the page is made
(`check_parameters`, then `rl687.make_config`), before any run starts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import NamedTuple

import matplotlib.pyplot as plt
import matplotlib.transforms as mtransforms
import numpy as np
import pandas as pd

from rl687.analysis.intervals import Interval, difference_interval
from rl687.analysis.measures import final_mean, matrices
from rl687.learning import algorithms as registry
from rl687.learning.config import check
from rl687.report import interactive
from rl687.report.names import algo_label, algo_title, env_name, param_text, setting_name
from rl687.report.pages import common as pages
from rl687.report.pages.page import Page
from rl687.report.plan import generated_dir
from rl687.report.tables import format_table, summarize
from rl687.running.compute import compute
from rl687.running.experiment import to_frame
from rl687.study import settings as study

__all__ = [
    "LambdaPage",
    "Pair",
    "check_parameters",
    "findings",
    "num",
    "numbers_table",
    "plot_final",
    "same_runs",
    "setting_text",
    "versus",
]


class Pair(NamedTuple):
    """The page's algorithm (Sarsa(λ)) and the one it is set against (n-step SARSA).

    A run's setting is named in the column ``algo`` by its algorithm's label and its
    λ (`name`), or the other's label and its n (`against_name`).
    """

    algo: str
    against: str

    @classmethod
    def of(cls, algo: str) -> Pair:
        """``algo`` and the algorithm its registry entry declares it is set against."""
        entry = registry.get(algo)
        check(
            entry.against is not None,
            "algo",
            "an algorithm whose registry entry names the one its page sets it against",
            algo,
        )
        return cls(algo, entry.against)

    @property
    def prefix(self) -> str:
        """How the names of the page's algorithm's settings begin: its label and a comma."""
        return f"{algo_label(self.algo)}, "

    @property
    def against_prefix(self) -> str:
        """How the name of the other algorithm's setting begins: its label and a comma."""
        return f"{algo_label(self.against)}, "

    @property
    def title(self) -> str:
        """The page's algorithm's title, ``Sarsa(λ)``."""
        return algo_title(self.algo)

    @property
    def against_title(self) -> str:
        """The other algorithm's title, ``n-step SARSA``."""
        return algo_title(self.against)

    def name(self, lam: float) -> str:
        """The name of a setting of the sweep, e.g. ``Sarsa(λ), λ = 0.9``."""
        return self.prefix + setting_name(["lam"], [lam])

    def against_name(self, n: int) -> str:
        """The name of the other algorithm's setting, e.g. ``n-step SARSA, n = 8``."""
        return self.against_prefix + setting_name(["n"], [n])


#: The page's parameters (the names of its ``parameters`` cell).
PARAMETERS = ("envs", "lams", "alpha", "alpha_scaling", "episodes", "runs", "seed", "smooth")


def num(x: float) -> str:
    """A return with one decimal, never ``-0.0``."""
    text = f"{x:.1f}"
    return "0.0" if text == "-0.0" else text


def setting_text(pair: Pair, c, alpha_scaling: bool = False) -> str:
    """The shared setting of an environment's runs, in words, from n-step SARSA's config."""
    schedule = (
        f"{setting_name(['epsilon'], [c.epsilon])} lowered by {c.epsilon_decay:g} every "
        f"{c.decay_every} episodes"
        if c.epsilon_decay
        else setting_name(["epsilon"], [c.epsilon])
    )
    scaled = f" (scaled by 1/‖c‖ for {pair.title})" if alpha_scaling else ""
    return (
        f"{setting_name(['alpha'], [c.alpha])}{scaled}, order {c.order}, {schedule}, "
        f"{setting_name(['gamma'], [c.gamma])}, "
        f"{c.episodes} episodes"
    )


def check_parameters(envs, lams, smooth) -> None:
    """Check the page's own parameters; the rest are checked by `rl687.make_config`.

    Raises
    ------
    ConfigError
        Naming the parameter and what it may be.
    """
    check(isinstance(envs, list) and bool(envs), "envs", "a non-empty list of gymnasium ids", envs)
    check(
        lams is None or isinstance(lams, list) and bool(lams) and len(set(lams)) == len(lams),
        "lams",
        "a non-empty list of distinct values",
        lams,
    )
    pages.whole("smooth", smooth, 1)


def lambda_configs(pair: Pair, params: dict) -> tuple[dict[str, list], dict[str, object]]:
    """Per environment: the Sarsa(λ) configurations of the λ sweep, and n-step SARSA's.

    A parameter left at None takes the study's value for each environment; every
    configuration is in the range compiled code takes
    (`rl687.running.experiment.make_checked`).
    """
    from rl687.running.experiment import make_checked

    p = params
    given = {k: p[k] for k in ("alpha", "episodes", "runs") if p[k] is not None}
    sweep: dict[str, list] = {}
    sarsa: dict[str, object] = {}
    for env_id in p["envs"]:
        mine, theirs = study.page(pair.algo, env_id), study.page(pair.against, env_id)
        budget = {"runs": mine["runs"], "seed": p["seed"], **given}
        sarsa[env_id] = make_checked(pair.against, env_id=env_id, **{**theirs["setting"], **budget})
        lams = mine["sweeps"]["lams"] if p["lams"] is None else p["lams"]
        sweep[env_id] = [
            make_checked(
                pair.algo,
                env_id=env_id,
                **{**mine["setting"], **budget, "lam": lam, "alpha_scaling": p["alpha_scaling"]},
            )
            for lam in lams
        ]
    return sweep, sarsa


def _final_means(df: pd.DataFrame) -> np.ndarray:
    """Each run's mean return over the last tenth of its episodes (NaN if it diverged)."""
    returns, _ = matrices(df)
    return final_mean(returns, max(1, returns.shape[1] // 10))


def versus(pair: Pair, df: pd.DataFrame) -> dict[str, Interval | None]:
    r"""Per Sarsa(λ) setting: its final mean return minus n-step SARSA's.

    Each run's final mean return is its mean over the last tenth of its episodes
    (`rl687.analysis.measures.final_mean`); the difference of the means over runs comes with
    a 95% Welch interval (`rl687.analysis.intervals.difference_interval`), which does not assume
    equal variances.

    Parameters
    ----------
    df : DataFrame
        The rows of one environment, the settings named in the column ``algo``
        (`Pair.name`, `Pair.against_name`).

    Returns
    -------
    dict
        By setting name, the `Interval` of the difference; None where a run of
        either setting diverged.
    """
    y = _final_means(df[df["algo"].str.startswith(pair.against_prefix)])
    out: dict[str, Interval | None] = {}
    for name, sub in df[df["algo"].str.startswith(pair.prefix)].groupby("algo"):
        x = _final_means(sub)
        ok = np.all(np.isfinite(x)) and np.all(np.isfinite(y))
        out[name] = difference_interval(x, y) if ok else None
    return out


def numbers_table(
    pair: Pair, summary: pd.DataFrame, versus: Mapping[str, Interval | None]
) -> pd.DataFrame:
    """The page's table of one environment, strings only.

    Parameters
    ----------
    summary : DataFrame
        `rl687.report.tables.summarize` of the environment's rows by ``algo``.
    versus : mapping
        `versus` of the same rows.

    Returns
    -------
    DataFrame
        Per setting: its name, its runs, the mean return over the first and the
        last tenth of episodes with 95% intervals, the diverged runs, and the final
        mean return minus n-step SARSA's with its Welch interval (``–`` where there
        is none).
    """
    table = format_table(summary)
    table.insert(1, "runs", summary["runs"].astype(str))
    keep = ("algorithm", "runs", "diverged runs")
    table = table[[c for c in table.columns if c in keep or c.startswith("mean return")]]
    d = [versus.get(name, "") for name in summary["algo"]]
    table[f"minus {pair.against_title}, last ep."] = [
        "–" if not v else f"{num(v.estimate)} [{num(v.low)}, {num(v.high)}]" for v in d
    ]
    return table


def findings(
    pair: Pair, name: str, summary: pd.DataFrame, versus: Mapping[str, Interval | None]
) -> str:
    """What the runs on one environment say, as one Markdown list item.

    The λ with the highest final mean return as shown (all of them where they tie
    at one decimal) and n-step SARSA's; then the values of λ whose interval of the
    difference from n-step SARSA lies above 0, those below, and those not compared
    because a run diverged.

    Parameters
    ----------
    name : str
        The environment as the text names it (`rl687.report.names.env_name`).
    summary : DataFrame
        `rl687.report.tables.summarize` of the environment's rows by ``algo``.
    versus : mapping
        `versus` of the same rows.
    """
    mine = summary[summary["algo"].str.startswith(pair.prefix)]
    ref = summary[summary["algo"].str.startswith(pair.against_prefix)].iloc[0]
    ranked = mine[np.isfinite(mine["last_mean"])]
    text = f"- **{name}**: "
    if ranked.empty:
        text += f"every {param_text('lam')} had a diverged run. "
    else:
        shown = ranked["last_mean"].round(1)
        top = ranked[shown == shown.max()]["algo"].str.removeprefix(pair.prefix)
        n = ref["algo"].removeprefix(pair.against_prefix)
        text += f"the highest final mean return of {pair.title}, {num(shown.max())}, is that of "
        text += f"{', '.join(top)}; {pair.against_title} ({n}) ends at {num(ref['last_mean'])}. "
    for word, pick in (("Above", lambda v: v.low > 0), ("Below", lambda v: v.high < 0)):
        names = [
            k.removeprefix(pair.prefix) for k, v in versus.items() if v is not None and pick(v)
        ]
        text += (
            f"{word} {pair.against_title} beyond the spread between runs: "
            f"{', '.join(names) or 'none'}. "
        )
    bad = [k.removeprefix(pair.prefix) for k, v in versus.items() if v is None]
    if bad:
        text += f"Not compared, a run diverged: {', '.join(bad)}."
    return text.strip()


def plot_final(pair: Pair, ax, summary: pd.DataFrame, lams: Sequence[float], title: str) -> None:
    """Mean return over the last episodes against λ, with n-step SARSA's as a line and band.

    A λ in which a run diverged has no mean and is marked ✗ near the bottom of the axes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    summary : DataFrame
        `rl687.report.tables.summarize` of one environment's rows by ``algo``.
    lams : sequence of float
        The λ of the sweep, as named in ``algo`` (`Pair.name`).
    title : str
    """
    lam_of = {pair.name(lam): lam for lam in lams}
    mine = summary[summary["algo"].isin(lam_of)].assign(lam=lambda t: t["algo"].map(lam_of))
    ok, bad = mine[np.isfinite(mine["last_mean"])], mine[~np.isfinite(mine["last_mean"])]
    err = [ok["last_mean"] - ok["last_low"], ok["last_high"] - ok["last_mean"]]
    ax.errorbar(
        ok["lam"],
        ok["last_mean"],
        yerr=err,
        marker="o",
        capsize=3,
        label=algo_label(pair.algo),
    )
    blend = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
    ax.plot(
        bad["lam"],
        np.full(len(bad), 0.05),
        "x",
        color="C3",
        ms=9,
        mew=2,
        transform=blend,
        label="a run diverged" if len(bad) else None,
    )
    ref = summary[~summary["algo"].str.startswith(pair.prefix)].iloc[0]
    if np.isfinite(ref["last_mean"]):
        ax.axhline(ref["last_mean"], color="C1", label=ref["algo"])
        ax.axhspan(ref["last_low"], ref["last_high"], color="C1", alpha=0.2, lw=0)
    ax.set(title=title, xlabel=param_text("lam"), ylabel=f"mean return,\nlast {ref['window']} ep.")
    ax.legend(fontsize=8, loc="best")


def same_runs(a, b) -> bool:
    """Whether two lists of runs have exactly the same returns, lengths and final weights w."""
    return len(a) == len(b) and all(
        np.array_equal(x.returns, y.returns, equal_nan=True)
        and np.array_equal(x.lengths, y.lengths)
        and np.array_equal(x.weights["w"], y.weights["w"])
        for x, y in zip(a, b, strict=True)
    )


def _markdown(text: str) -> None:
    from IPython.display import Markdown, display

    display(Markdown(text))


class LambdaPage(Page):
    """The Sarsa(λ) page, from the page's parameters; every run is computed when it is made.

    Parameters
    ----------
    algo : str
        The page's algorithm, whose registry entry names the one it is set against (`Pair`).
    params : dict
        The page's parameters (`PARAMETERS`): ``envs``, ``lams`` (None: the study's
        sweep per environment), ``alpha``, ``episodes``, ``runs`` (None: the study's
        value per environment), ``alpha_scaling``, ``seed``, ``smooth``.
    engine : dict, optional
        ``cache`` and ``workers`` of `rl687.run`; by default from the environment
        (`rl687.report.pages.common.engine_options`).

    Raises
    ------
    ConfigError
        Naming the parameter, for any bad value, before any run starts.
    """

    PARAMETERS = PARAMETERS

    def __init__(self, algo: str, params: dict, engine: dict | None = None):
        from myst_nb import glue

        missing = [k for k in PARAMETERS if k not in params]
        check(not missing, "params", f"a dict with {', '.join(PARAMETERS)}", sorted(params))
        super().__init__(params, algo)
        #: the page's algorithm and the one it is set against
        self.pair = Pair.of(algo)
        p = self.params
        self.envs = list(p["envs"])
        #: per environment: the Sarsa(λ) configurations, and n-step SARSA's
        self.sweep, self.sarsa = lambda_configs(self.pair, p)
        self.runs = self.sarsa[self.envs[0]].runs
        self.engine = pages.engine_options() if engine is None else engine
        configs = [c for e in self.envs for c in (*self.sweep[e], self.sarsa[e])]
        self.results = dict(zip(configs, compute(configs, **self.engine), strict=True))
        #: per environment: every run's rows, their `summarize` table, `versus_sarsa`
        self.frames = {e: self.frame(e) for e in self.envs}
        self.summaries = {e: summarize(self.frames[e], "algo") for e in self.envs}
        self.versus = {e: versus(self.pair, self.frames[e]) for e in self.envs}
        glue("runs", self.runs, display=False)

    @classmethod
    def check(cls, params: dict, algo: str) -> dict:
        """The page's own parameters, every setting made, and its results' memory.

        `check_parameters`, then `lambda_configs` and `rl687.running.experiment.check_memory`.
        """
        from rl687.running.experiment import check_memory

        check_parameters(params["envs"], params["lams"], params["smooth"])
        sweep, sarsa = lambda_configs(Pair.of(algo), params)
        check_memory([c for e in params["envs"] for c in (*sweep[e], sarsa[e])])
        return dict(params)

    @classmethod
    def planned(cls, params: dict, algo: str) -> list:
        """The runs the page reads, per environment: its sweep and the other's setting.

        `lambda_configs`; and the one-step runs `lambda_zero_check` sets λ = 0 against.
        """
        sweep, against = lambda_configs(Pair.of(algo), params)
        envs = list(params["envs"])
        out = [c for e in envs for c in (*sweep[e], against[e])]
        if not params["alpha_scaling"] and all(any(c.lam == 0 for c in sweep[e]) for e in envs):
            out += [against[e].replace(n=1) for e in envs]
        return out

    def frame(self, env_id: str) -> pd.DataFrame:
        """Every run on ``env_id``, the settings told apart by name in the column ``algo``."""
        parts = [
            to_frame(c, self.results[c]).assign(algo=self.pair.name(c.lam))
            for c in self.sweep[env_id]
        ]
        c = self.sarsa[env_id]
        parts.append(to_frame(c, self.results[c]).assign(algo=self.pair.against_name(c.n)))
        return pd.concat(parts, ignore_index=True)

    def setting_text(self, env_id: str) -> str:
        """The shared setting of the runs on ``env_id``, in words."""
        return setting_text(self.pair, self.sarsa[env_id], self.params["alpha_scaling"])

    # -- the parts of the page ----------------------------------------------------------------

    def curves(self) -> None:
        """The return per episode: one figure per environment, every λ and n-step SARSA."""
        for env_id in self.envs:
            pages.draw_curves(
                self.frames[env_id],
                "algo",
                curves=["reward"],
                slug=registry.get(self.pair.algo).slug,
                section=pages.page_slug("env", env_id),
                figures={},
                title=f"{self.pair.title} and {self.pair.against_title} on {env_name(env_id)}",
                what=f"by {param_text('lam')} ({self.setting_text(env_id)})",
                smooth=self.params["smooth"],
            )

    def final_figure(self) -> None:
        """The final mean return against λ, one panel per environment (`plot_final`)."""
        envs = self.envs
        fig, axes = plt.subplots(len(envs), 1, figsize=(6.4, 0.4 + 2.6 * len(envs)), squeeze=False)
        for ax, env_id in zip(axes[:, 0], envs, strict=True):
            lams = [c.lam for c in self.sweep[env_id]]
            plot_final(self.pair, ax, self.summaries[env_id], lams, env_name(env_id))
        fig.tight_layout()
        label = pages.figure_label(registry.get(self.pair.algo).slug, "final")
        link = ""
        if pages.in_book():
            link = " " + interactive.save_csv(self.final_rows(), generated_dir(), label)
        pages.figure(
            fig,
            label,
            f"**Not in the study.** Mean return over the last tenth of the episodes against "
            f"{param_text('lam')}, "
            f"{self.pair.title} with accumulating traces at the study's "
            f"{self.pair.against_title} setting of each "
            f"environment: the mean over {self.runs} runs with a 95% t-interval; the horizontal "
            f"line and band are {self.pair.against_title} at the study's setting, with its 95% "
            "interval. ✗: a "
            f"run of that {param_text('lam')} diverged.{link}",
            f"One panel per environment, one above the other ({', '.join(map(env_name, envs))}): "
            "points with error bars of the final mean return (y) against "
            f"{param_text('lam')} (x), a horizontal line with a shaded band for "
            f"{self.pair.against_title}.",
        )

    def final_rows(self) -> pd.DataFrame:
        """The numbers `final_figure` draws: each setting's final mean, with its λ if it has one."""
        parts = []
        for env_id in self.envs:
            lam_of = {self.pair.name(c.lam): c.lam for c in self.sweep[env_id]}
            rows = interactive.last_rows(self.summaries[env_id], env_name(env_id))
            rows.insert(2, "lam", rows["setting"].map(lam_of))
            parts.append(rows)
        return pd.concat(parts, ignore_index=True)

    def tables(self) -> None:
        """Per environment, its setting in words and its `numbers_table`."""
        for env_id in self.envs:
            table = numbers_table(self.pair, self.summaries[env_id], self.versus[env_id])
            _markdown(
                f"**{env_name(env_id)}** ({self.setting_text(env_id)})\n\n"
                + table.to_markdown(index=False)
            )

    def lambda_zero_check(self) -> None:
        """Whether the λ = 0 runs repeat those of n-step SARSA with n = 1, number for number.

        With λ = 0 the trace is the gradient of the current step alone, z = ∇q̂(S, A, w),
        and the update is one-step SARSA's (Sutton & Barto §12.7, §10.1). Compared
        exactly: returns, lengths and final weights. Skipped, saying so, when the
        execution has no λ = 0 or scales the step size (n-step SARSA does not).
        """
        lam0 = {e: next((c for c in self.sweep[e] if c.lam == 0), None) for e in self.envs}
        if self.params["alpha_scaling"] or any(c is None for c in lam0.values()):
            print(
                f"No {setting_name(['lam'], [0])} with the unscaled step size in this execution: "
                "nothing to check."
            )
            return
        one_step = [self.sarsa[e].replace(n=1) for e in self.envs]
        sarsa_runs = dict(zip(self.envs, compute(one_step, **self.engine), strict=True))
        checks = []
        for env_id in self.envs:
            same = same_runs(self.results[lam0[env_id]], sarsa_runs[env_id])
            checks.append(f"- {env_name(env_id)}: **{'the same' if same else 'NOT the same'}**")
        _markdown(
            f"The {self.runs} runs of {setting_name(['lam'], [0])} against those of "
            f"{self.pair.against_title} with "
            f"{setting_name(['n'], [1])} (returns, "
            "lengths and final weights, compared exactly):\n\n" + "\n".join(checks)
        )

    def findings(self) -> None:
        """What the runs say, one list item per environment (`findings`)."""
        lines = [
            findings(self.pair, env_name(e), self.summaries[e], self.versus[e]) for e in self.envs
        ]
        _markdown("\n".join(lines))
