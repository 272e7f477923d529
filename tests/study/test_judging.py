"""rl687.study.judging: the audit's rules and verdicts, on synthetic runs with known answers."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rl687.analysis import intervals
from rl687.study import claims as audit_claims
from rl687.study import judging


def _frame(returns: np.ndarray) -> pd.DataFrame:
    """The tidy rows of one setting whose runs returned ``returns`` (runs, episodes)."""
    runs, episodes = returns.shape
    return pd.DataFrame(
        {
            "run": np.repeat(np.arange(runs), episodes),
            "episode": np.tile(np.arange(episodes), runs),
            "return": returns.ravel(),
            "length": np.where(np.isnan(returns), 0, np.abs(returns)).ravel().astype(int),
            "diverged": np.isnan(returns).ravel(),
        }
    )


def test_scalar_rules_follow_the_interval() -> None:
    def i(lo, hi):
        return intervals.Interval((lo + hi) / 2, lo, hi, 5, "t")

    assert judging.scalar_verdict(i(320, 380), {"between": [300, 400]}) == "holds"
    assert judging.scalar_verdict(i(180, 240), {"between": [300, 400]}) == "does not hold"
    assert judging.scalar_verdict(i(340, 450), {"between": [300, 400]}) == "undecided"
    assert judging.scalar_verdict(i(460, 500), {"at_least": 450}) == "holds"
    assert judging.scalar_verdict(i(0.48, 1.0), {"at_least": 0.5}) == "undecided"
    assert judging.scalar_verdict(i(0.88, 1.0), {"at_least": 0.5}) == "holds"
    exact = intervals.Interval(1.0, 1.0, 1.0, 0, "exact")
    assert judging.scalar_verdict(exact, {"equals": -1}) == "does not hold"
    assert judging.scalar_verdict(exact, {"equals": 1}) == "holds"


def test_compound_claims_split_into_partly() -> None:
    assert judging.combine(["holds", "holds"]) == "holds"
    assert judging.combine(["holds", "does not hold"]) == "partly"
    assert judging.combine(["holds", "undecided"]) == "undecided"
    assert judging.combine(["does not hold", "undecided"]) == "does not hold"
    assert judging.combine(["undecided", "undecided"]) == "undecided"


def _judge(part: audit_claims.Part, data: dict, runs: int = 5) -> judging.Finding:
    def fetch(setting, change):
        return _frame(data[tuple(sorted(change.items()))])

    return judging.judge_part(
        part, fetch, {"sarsa_cartpole": {"alphas": sorted(a for ((_, a),) in data)}}, runs
    )


def test_best_needs_every_rival_beaten_and_says_tied_when_it_cannot_tell() -> None:
    rng = np.random.default_rng(0)
    clear = {
        (("alpha", 0.001),): 400 + rng.normal(0, 5, (5, 20)),
        (("alpha", 0.01),): 300 + rng.normal(0, 5, (5, 20)),
    }
    part = audit_claims.Part(
        "best",
        setting="sarsa_cartpole",
        sweep="alphas",
        measure="mean_return",
        rule={"best": 0.001},
    )
    assert _judge(part, clear).verdict == "holds"
    tied = {
        (("alpha", 0.001),): 400 + rng.normal(0, 50, (5, 20)),
        (("alpha", 0.01),): 401 + rng.normal(0, 50, (5, 20)),
    }
    assert _judge(part, tied).verdict == "undecided"
    worse = {
        (("alpha", 0.001),): clear[(("alpha", 0.01),)],
        (("alpha", 0.01),): clear[(("alpha", 0.001),)],
    }
    assert _judge(part, worse).verdict == "does not hold"
    equal = {
        (("alpha", 0.001),): np.full((5, 20), -500.0),
        (("alpha", 0.01),): np.full((5, 20), -500.0),
    }
    assert _judge(part, equal).verdict == "does not hold"  # equal is not best
    diverged = {
        (("alpha", 0.001),): np.full((5, 20), 100.0) + rng.normal(0, 1, (5, 20)),
        (("alpha", 0.01),): np.full((5, 20), np.nan),
    }
    assert _judge(part, diverged).verdict == "holds"  # a diverged setting ranks last


def test_the_same_outcome_gets_the_same_verdict() -> None:
    # both step sizes diverge in every run: one rule, one verdict, for each
    data = {(("alpha", a),): np.full((30, 10), np.nan) for a in (0.1, 1.0)}
    verdicts = {
        _judge(
            audit_claims.Part(
                f"alpha {a}",
                setting="sarsa_cartpole",
                change={"alpha": a},
                measure="diverged",
                rule={"at_least": 0.5},
            ),
            data,
            30,
        ).verdict
        for a in (0.1, 1.0)
    }
    assert verdicts == {"holds"}


def test_readings_combine_into_partly_when_they_split() -> None:
    c = judging.combine_readings
    assert c(["holds", "holds"]) == "holds"
    assert c(["does not hold", "does not hold"]) == "does not hold"
    assert c(["holds", "does not hold"]) == "partly"
    assert c(["partly", "does not hold"]) == "partly"
    assert c(["holds", "undecided", "does not hold"]) == "partly"
    # an undecided reading may go either way
    assert c(["does not hold", "undecided"]) == "undecided"
    assert c(["holds", "undecided"]) == "undecided"


def test_a_claim_whose_readings_split_is_partly() -> None:
    g = np.full((5, 500), 100.0)
    g[:, 211] = 500.0
    g[:, 360:] = 500.0
    data = {(): g}

    def fetch(setting, change):
        return _frame(data[()])

    claim = next(c for c in audit_claims.load_claims() if c.id == "sarsa-cartpole-order2-350")
    assert claim.judged is None and not claim.fixed  # the study's text does not fix it
    j = judging.judge(claim, fetch, {}, 5)
    by_label = {label: verdict for label, verdict, _ in j.readings}
    assert by_label["first episode with return 500"] == "does not hold"  # 212
    assert by_label["converged: the 10-episode mean stays at 495 or more from then on"] == "holds"
    assert j.verdict == "partly" and j.judged is None  # converged at 361, first hit at 212
    # the same runs with every reading agreeing: holds
    g[:, 211] = 100.0
    g[:, 340:] = 500.0
    assert judging.judge(claim, fetch, {}, 5).verdict == "holds"


def test_a_reading_the_studys_text_fixes_is_the_one_that_counts() -> None:
    claim = next(c for c in audit_claims.load_claims() if c.id == "ac-cartpole-orders-fast")
    assert claim.judged == 1 and "faster to converge" in claim.fixed
    g = np.full((5, 600), 100.0)
    g[:, 10] = 500.0  # first reaches 500 at episode 11, outside 20-50
    g[:, 30:] = 500.0  # converged from episode 31
    j = judging.judge(claim, lambda setting, change: _frame(g), {}, 5)
    assert [v for _, v, _ in j.readings] == ["does not hold", "holds"]
    assert j.verdict == "holds" and j.judged == 1


def _sweep_fetch(curves: dict) -> callable:
    """A fetch giving, for a change's one value, the runs of ``curves[value]`` (runs, episodes)."""

    def fetch(setting, change):
        ((_, value),) = change.items()
        return _frame(curves[value])

    return fetch


def _rising(
    first: int, episodes: int, low: float, high: float, runs: int = 30, spread: int = 0
) -> np.ndarray:
    """Runs that return ``low`` until episode ``first`` (a few episodes apart), then ``high``.

    Run r then returns ``high - r % spread`` (with ``spread``: runs that end apart).
    """
    g = np.full((runs, episodes), low)
    for r in range(runs):
        g[r, first + r % 5 :] = high - (r % spread if spread else 0)
    return g


def test_the_claims_of_the_best_n_are_judged_on_each_reading() -> None:
    claims = {c.id: c for c in audit_claims.load_claims()}
    sweeps = {"sarsa_cartpole": {"ns": [1, 2, 4, 8]}, "sarsa_acrobot": {"ns": [1, 2, 4, 8]}}
    sweeps["sarsa_gridworld"] = {"ns": [1, 2, 4, 8]}
    # CartPole: n = 8 reaches 500 first, all but n = 1 end at 500: best over the run, tied at
    # the end (every rival ties): the readings split
    cart = {n: _rising(50 * (9 - n), 500, 20.0, 500.0) for n in (2, 4, 8)}
    cart[1] = np.full((30, 500), 20.0)
    j = judging.judge(claims["sarsa-cartpole-n8-best"], _sweep_fetch(cart), sweeps, 30)
    assert [v for _, v, _ in j.readings][0] == "holds"
    assert j.readings[1][1] != "holds" and j.verdict != "holds"
    # Acrobot: n = 8 best on both readings
    acro = {
        n: _rising(100 * (9 - n), 1000, -500.0, -90.0 - 5 * (9 - n), spread=3) for n in (1, 2, 4, 8)
    }
    j = judging.judge(claims["sarsa-acrobot-n8-best"], _sweep_fetch(acro), sweeps, 30)
    assert j.verdict == "holds"
    # GridWorld: n = 1 learns nothing, n = 8 best: "n = 1 optimal" does not hold
    grid = {n: _rising(40 * (9 - n), 500, 0.0, n + 1.0) for n in (1, 2, 4, 8)}
    grid[1] = np.full((30, 500), -1.0)
    j = judging.judge(claims["sarsa-gridworld-n1-best"], _sweep_fetch(grid), sweeps, 30)
    assert j.verdict == "does not hold"


def test_the_claim_of_slow_small_steps_compares_the_times_to_500() -> None:
    claim = next(c for c in audit_claims.load_claims() if c.id == "sarsa-cartpole-alpha-low-slow")
    sweeps = {"sarsa_cartpole": {"alphas": [0.0001, 0.001, 0.01, 0.1, 1.0]}}
    curves = {a: np.full((30, 500), 20.0) for a in (0.01, 0.1, 1.0)}
    curves[0.001] = _rising(300, 500, 20.0, 500.0)
    curves[0.0001] = _rising(420, 500, 20.0, 500.0)
    assert judging.judge(claim, _sweep_fetch(curves), sweeps, 30).verdict == "holds"
    curves[0.0001] = _rising(200, 500, 20.0, 500.0)  # the smaller step is the faster
    assert judging.judge(claim, _sweep_fetch(curves), sweeps, 30).verdict == "does not hold"


def test_the_claim_of_order_2_judges_its_run_time_and_its_convergence() -> None:
    claim = next(c for c in audit_claims.load_claims() if c.id == "sarsa-cartpole-order2-fit")
    assert {p.fact for p in claim.parts} == {"sarsa_cartpole_order2_step_faster", None}
    sweeps = {"sarsa_cartpole": {"orders": [1, 2, 3, 4]}}
    curves = {k: _rising(450 - 50 * k, 500, 20.0, 500.0) for k in (1, 2, 3, 4)}
    j = judging.judge(claim, _sweep_fetch(curves), sweeps, 30)
    timed = j.readings[0][2][0]
    assert timed.verdict == "holds" and "timed on this machine" in timed.text
    assert j.verdict == "holds"  # faster a step than orders 3, 4; converges before order 1
    curves[2] = _rising(480, 500, 20.0, 500.0)  # now order 2 converges after order 1
    assert judging.judge(claim, _sweep_fetch(curves), sweeps, 30).verdict == "partly"
