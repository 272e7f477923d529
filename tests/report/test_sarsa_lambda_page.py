"""rl687.report.pages.sarsa_lambda: the Sarsa(λ) page's checks, tables, findings and λ = 0 check."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from checks import ROOT  # noqa: E402
from scipy import stats as scipy_stats  # noqa: E402

from rl687.errors import ConfigError  # noqa: E402
from rl687.report.pages import sarsa_lambda as lambda_page  # noqa: E402
from rl687.report.pages.sarsa_lambda import (  # noqa: E402
    PARAMETERS,
    LambdaPage,
    Pair,
    findings,
    num,
    numbers_table,
    same_runs,
    versus,
)
from rl687.report.plan import notebook_parameters  # noqa: E402
from rl687.report.tables import summarize  # noqa: E402

OFF = {"cache": False, "workers": 1}
ALGO = "sarsa-lambda"
PAIR = Pair.of(ALGO)
lambda_name, sarsa_name = PAIR.name, PAIR.against_name


def _params(**given) -> dict:
    """The page's parameters at the defaults of its notebook, changed by ``given``."""
    return {**notebook_parameters(ROOT / "notebooks" / "sarsa_lambda.ipynb"), **given}


def _setting(name: str, first: list[float], last: list[float], diverged_run=None) -> pd.DataFrame:
    """10 episodes per run on CartPole: 1.0 in between, ``first`` and ``last`` at the ends.

    The run ``diverged_run`` diverges on episode 6 (index 5): NaN from there on.
    """
    rows = []
    for run, (a, b) in enumerate(zip(first, last, strict=True)):
        for episode in range(10):
            g = a if episode == 0 else b if episode == 9 else 1.0
            gone = run == diverged_run and episode >= 5
            rows.append(
                {
                    "algo": name,
                    "env_id": "CartPole-v1",
                    "run": run,
                    "episode": episode,
                    "return": np.nan if gone else g,
                    "length": 0 if gone else int(g),
                    "diverged": gone,
                }
            )
    return pd.DataFrame(rows)


# Three runs of each setting, a window of 1 episode (a tenth of 10): the first and
# last returns are the numbers of the table.
FRAME = pd.concat(
    [
        _setting(lambda_name(0.5), [1, 2, 3], [10, 12, 14]),
        _setting(lambda_name(0.9), [1, 2, 3], [11.98, 12.0, 12.02]),
        _setting(lambda_name(1.0), [1, 2, 3], [2, 4, 6], diverged_run=1),
        _setting(sarsa_name(8), [1, 2, 3], [4, 6, 8]),
    ],
    ignore_index=True,
)


def test_the_difference_from_n_step_sarsa_is_welchs_interval() -> None:
    d = versus(PAIR, FRAME)
    assert list(d) == [lambda_name(0.5), lambda_name(0.9), lambda_name(1.0)]
    # λ = 0.5: 12 − 6 = 6; both variances 4, so se² = 4/3 + 4/3 = 8/3 and ν = 4
    v = d[lambda_name(0.5)]
    half = scipy_stats.t.ppf(0.975, 4) * np.sqrt(8 / 3)
    assert v.estimate == pytest.approx(6.0)
    assert (v.low, v.high) == pytest.approx((6 - half, 6 + half))
    assert v.method == "welch" and v.n == 6
    assert d[lambda_name(1.0)] is None  # a run diverged: no mean to compare


def test_the_table_of_one_environment() -> None:
    summary = summarize(FRAME, "algo")
    table = numbers_table(PAIR, summary, versus(PAIR, FRAME))
    assert list(table.columns) == [
        "algorithm",
        "runs",
        "mean return, first 1 ep.",
        "mean return, last 1 ep.",
        "diverged runs",
        "minus n-step SARSA, last ep.",
    ]
    rows = {r["algorithm"]: r for r in table.to_dict("records")}
    # first returns 1, 2, 3: 2 ± t(0.975, 2)·1/√3 = 2 ± 2.48, clipped to CartPole's [0, 500]
    assert rows[lambda_name(0.5)]["mean return, first 1 ep."] == "2.0 [0.0, 4.5]"
    # last returns 10, 12, 14: 12 ± t(0.975, 2)·2/√3 = 12 ± 4.97
    assert rows[lambda_name(0.5)]["mean return, last 1 ep."] == "12.0 [7.0, 17.0]"
    assert rows[lambda_name(0.5)]["minus n-step SARSA, last ep."] == "6.0 [1.5, 10.5]"
    assert rows[lambda_name(0.5)]["runs"] == "3"
    assert rows[lambda_name(1.0)]["mean return, last 1 ep."] == "diverged"
    assert rows[lambda_name(1.0)]["diverged runs"] == "1/3"
    assert rows[lambda_name(1.0)]["minus n-step SARSA, last ep."] == "–"
    assert rows[sarsa_name(8)]["minus n-step SARSA, last ep."] == "–"
    assert rows[sarsa_name(8)]["mean return, last 1 ep."] == "6.0 [1.0, 11.0]"


def test_what_the_runs_say() -> None:
    summary = summarize(FRAME, "algo")
    text = findings(PAIR, "CartPole-v1", summary, versus(PAIR, FRAME))
    # λ = 0.5 and λ = 0.9 tie at 12.0 as shown; both lie above n-step SARSA
    assert text == (
        "- **CartPole-v1**: the highest final mean return of Sarsa(λ), 12.0, is that of "
        "λ = 0.5, λ = 0.9; n-step SARSA (n = 8) ends at 6.0. "
        "Above n-step SARSA beyond the spread between runs: λ = 0.5, λ = 0.9. "
        "Below n-step SARSA beyond the spread between runs: none. "
        "Not compared, a run diverged: λ = 1."
    )
    gone = FRAME[FRAME["algo"] != lambda_name(0.5)].copy()
    gone.loc[gone["algo"] == lambda_name(0.9), "algo"] = lambda_name(1.0)
    text = findings(PAIR, "X", summarize(gone, "algo"), {lambda_name(1.0): None})
    assert text.startswith("- **X**: every λ had a diverged run. Above n-step SARSA")


def test_a_return_is_never_written_minus_zero() -> None:
    assert num(-0.04) == "0.0" and num(-0.05) == "-0.1" and num(2.25) == "2.2"


def _run(returns, lengths, w):
    return SimpleNamespace(
        returns=np.array(returns, float), lengths=np.array(lengths), weights={"w": np.array(w)}
    )


def test_same_runs_compares_returns_lengths_and_weights_exactly() -> None:
    a = [_run([1.0, np.nan], [1, 0], [0.5, 0.25])]
    assert same_runs(a, [_run([1.0, np.nan], [1, 0], [0.5, 0.25])])  # NaN equals NaN
    assert not same_runs(a, [_run([1.0, 2.0], [1, 0], [0.5, 0.25])])
    assert not same_runs(a, [_run([1.0, np.nan], [1, 2], [0.5, 0.25])])
    assert not same_runs(a, [_run([1.0, np.nan], [1, 0], [0.5, 0.25 + 1e-16])])
    assert not same_runs(a, a * 2)


def test_the_page_parameters_are_those_of_the_notebooks_parameters_cell() -> None:
    assert list(notebook_parameters(ROOT / "notebooks" / "sarsa_lambda.ipynb")) == list(PARAMETERS)


def test_lambda_zero_repeats_one_step_sarsa(monkeypatch, capsys) -> None:
    shown = []
    monkeypatch.setattr(lambda_page, "_markdown", shown.append)
    page = LambdaPage(ALGO, _params(lams=[0.0, 0.9], episodes=8, runs=2), engine=OFF)
    assert [c.lam for c in page.sweep["Acrobot-v1"]] == [0.0, 0.9]
    assert page.sarsa["CartPole-v1"].n == 8 and page.runs == 2
    page.lambda_zero_check()
    assert shown == [
        "The 2 runs of λ = 0 against those of n-step SARSA with n = 1 (returns, lengths and "
        "final weights, compared exactly):\n\n"
        "- CartPole-v1: **the same**\n- Acrobot-v1: **the same**\n"
        "- the 687-GridWorld: **the same**"
    ]
    # with no λ = 0, or with the step size scaled, there is nothing to compare
    LambdaPage(
        ALGO, _params(lams=[0.9], envs=["CartPole-v1"], episodes=2, runs=2), OFF
    ).lambda_zero_check()
    page = LambdaPage(
        ALGO, _params(lams=[0.0], envs=["CartPole-v1"], episodes=2, runs=2, alpha_scaling=True), OFF
    )
    page.lambda_zero_check()
    out = capsys.readouterr().out
    assert out.count("No λ = 0 with the unscaled step size in this execution") == 2
    assert len(shown) == 1


@pytest.mark.parametrize(
    "given,message",
    [
        ({"envs": []}, "envs must be a non-empty list of gymnasium ids; got []"),
        ({"envs": "CartPole-v1"}, "envs must be a non-empty list"),
        ({"envs": ["MountainCar-v0"]}, "the study has no setting of sarsa-lambda on"),
        ({"lams": []}, "lams must be a non-empty list of distinct values"),
        ({"lams": [0.5, 0.5]}, "lams must be a non-empty list of distinct values"),
        ({"lams": [0.5, 1.5]}, "lam must be a number in [0, 1]"),
        ({"smooth": 0}, "smooth must be an integer >= 1"),
        ({"smooth": True}, "smooth must be an integer >= 1"),
        ({"alpha": -0.1}, "alpha must be a finite number > 0"),
        ({"episodes": 0}, "episodes must be"),
        ({"runs": 0}, "runs must be"),
        ({"seed": -1}, "seed must be"),
        ({"alpha_scaling": "yes"}, "alpha_scaling must be"),
    ],
)
def test_a_bad_parameter_stops_the_page_before_any_run(monkeypatch, given, message) -> None:
    def no_runs(*args, **kwargs):
        raise AssertionError("a run started before every parameter was checked")

    monkeypatch.setattr(lambda_page, "compute", no_runs)
    with pytest.raises(ConfigError) as err:
        LambdaPage(ALGO, _params(**given), engine=OFF)
    assert message in str(err.value)


def test_a_page_needs_every_parameter() -> None:
    params = _params()
    del params["smooth"]
    with pytest.raises(ConfigError, match="params must be a dict with envs, lams"):
        LambdaPage(ALGO, params, engine=OFF)


@pytest.mark.parametrize(
    "parameters,message",
    [({"lams": [0.5, 1.5]}, "lam must be a number in [0, 1]"), ({"envs": []}, "envs must be")],
)
@pytest.mark.notebook
def test_a_bad_page_parameter_stops_the_page(tmp_path, parameters, message):
    import papermill
    from papermill.exceptions import PapermillExecutionError

    root = ROOT
    with pytest.raises(PapermillExecutionError) as err:
        papermill.execute_notebook(
            str(root / "notebooks" / "sarsa_lambda.ipynb"),
            str(tmp_path / "sarsa_lambda.ipynb"),
            parameters=parameters,
            kernel_name="python3",
            cwd=str(root),
            progress_bar=False,
        )
    assert err.value.ename == "ConfigError"
    assert message in err.value.evalue


def test_the_final_figure_csv_holds_the_points_and_the_line_it_draws(tmp_path) -> None:
    import matplotlib.pyplot as plt

    from rl687.report import interactive

    summary = summarize(FRAME, "algo")
    _, ax = plt.subplots()
    lambda_page.plot_final(PAIR, ax, summary, [0.5, 0.9, 1.0], "CartPole")
    page = SimpleNamespace(
        envs=["CartPole-v1"],
        sweep={"CartPole-v1": [SimpleNamespace(lam=lam) for lam in (0.5, 0.9, 1.0)]},
        summaries={"CartPole-v1": summary},
        pair=PAIR,
    )
    rows = LambdaPage.final_rows(page)
    back = pd.read_csv(interactive.write_csv(rows, tmp_path, "fig-final"))
    assert list(back.columns) == [
        "environment",
        "setting",
        "lam",
        "episodes",
        "mean",
        "lower",
        "upper",
        "runs",
        "diverged",
    ]
    assert set(back["episodes"]) == {"10–10"} and set(back["runs"]) == {3}
    (bars,) = ax.containers
    line, _, (segments,) = bars.lines
    drawn = back[back["lam"].notna() & back["mean"].notna()]
    np.testing.assert_allclose(np.asarray(line.get_xdata(), float), drawn["lam"])
    np.testing.assert_allclose(np.asarray(line.get_ydata(), float), drawn["mean"], rtol=1e-6)
    ends = np.array([s[:, 1] for s in segments.get_segments()])
    np.testing.assert_allclose(ends, drawn[["lower", "upper"]], rtol=1e-6)
    sarsa = back[back["lam"].isna()]
    assert list(sarsa["setting"]) == [sarsa_name(8)]
    level = [ln.get_ydata()[0] for ln in ax.get_lines() if ln.get_label() == sarsa_name(8)]
    assert level == pytest.approx(list(sarsa["mean"]), rel=1e-6) and level[0] == pytest.approx(6.0)
    gone = back[back["mean"].isna()]
    assert list(gone["lam"]) == [1.0] and list(gone["diverged"]) == [1]
    plt.close("all")
