"""rl687.study.judging: the audit's rules and verdicts, on synthetic runs with known answers."""

from __future__ import annotations

import dataclasses

import numpy as np
from checks import judge_sweep_part as _judge
from checks import returns_frame as _frame

from rl687.analysis import intervals
from rl687.study import claims as audit_claims
from rl687.study import judging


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


def test_each_scalar_rule_returns_each_of_its_verdicts() -> None:
    def i(lo, hi):
        return intervals.Interval((lo + hi) / 2, lo, hi, 5, "t")

    cases = {
        "between": ([300, 400], (310, 390), (410, 450), (290, 350)),
        "at_least": (450, (451, 500), (300, 440), (440, 460)),
        "at_most": (0, (-5, -1), (1, 5), (-1, 1)),
        "equals": (2, (2, 2), (3, 3), (1, 3)),
    }
    for name, (value, holds, fails, open_) in cases.items():
        rule = {name: value}
        assert judging.scalar_verdict(i(*holds), rule) == "holds", name
        assert judging.scalar_verdict(i(*fails), rule) == "does not hold", name
        assert judging.scalar_verdict(i(*open_), rule) == "undecided", name


def test_a_float32_bound_is_judged_at_float32_precision() -> None:
    x_bound = np.float32(4.8)  # CartPole's observation_space.high[0]
    exact = intervals.Interval(float(x_bound), float(x_bound), float(x_bound), 0, "exact")
    assert float(x_bound) != 4.8
    assert judging.scalar_verdict(exact, {"equals": 4.8}) == "does not hold"  # as float64
    assert judging.scalar_verdict(exact, {"equals": 4.8}, dtype=np.float32) == "holds"
    assert judging.scalar_verdict(exact, {"equals": 4.81}, dtype=np.float32) == "does not hold"
    part = audit_claims.Part("x", fact="cartpole_x_bound", rule={"equals": 4.8})
    found = judging.judge_part(part, None, {}, 5)
    assert found.verdict == "holds"
    assert "4.8000002" in found.text and "the study's 4.8 is 4.8000002 in float32" in found.text


def test_the_cost_claim_measures_time() -> None:
    part = audit_claims.Part("ratio", fact="acrobot_order3_time_ratio", rule={"at_least": 2})
    found = judging.judge_part(part, None, {}, 5)
    # the page gives a time's side of the threshold, which reproduces; the time apart
    assert found.number in ("at or above 2 (timed, not exact)", "below 2 (timed, not exact)")
    assert found.verdict in ("holds", "does not hold")
    [(cid, label, value, how)] = judging.timed_facts(
        [audit_claims.Claim("cost", "4.2", "order 3 is slow", parts=(part,))]
    )
    assert cid == "cost" and value > 0 and "ms at order 3" in how
    never = audit_claims.Part("ratio", fact="acrobot_order3_time_ratio", rule={"at_least": 1e6})
    failed = judging.judge_part(never, None, {}, 5)
    assert failed.verdict == "does not hold"  # it can fail
    assert failed.number == "below 1e+06 (timed, not exact)"


def test_a_fraction_five_runs_cannot_decide_says_so() -> None:
    data = {(("alpha", 1.0),): np.full((30, 10), np.nan)}
    part = audit_claims.Part(
        "α = 1",
        setting="sarsa_cartpole",
        change={"alpha": 1.0},
        measure="diverged",
        rule={"at_least": 0.5},
    )
    five = _judge(part, {k: v[:5] for k, v in data.items()}, 5)
    assert five.verdict == "undecided"
    assert five.caveat.startswith("5 runs cannot decide a fraction against 0.5: 5 of 5 gives [0.48")
    assert _judge(part, data, 30).caveat == ""
    assert _judge(part, data, 30).verdict == "holds"
    assert judging.undecidable({"at_most": 0.5}, 5) == (
        "5 runs cannot decide a fraction against 0.5: "
        "5 of 5 gives [0.48, 1], 0 of 5 gives [0, 0.52]"
    )
    assert judging.undecidable({"at_least": 0.6}, 5) == (
        "5 runs cannot show a fraction of at least 0.6: 5 of 5 gives [0.48, 1]"
    )
    assert judging.undecidable({"at_most": 0.5}, 30) == ""


def test_compound_claims_split_into_partly() -> None:
    assert judging.combine(["holds", "holds"]) == "holds"
    assert judging.combine(["holds", "does not hold"]) == "partly"
    assert judging.combine(["holds", "undecided"]) == "undecided"
    assert judging.combine(["does not hold", "undecided"]) == "does not hold"
    assert judging.combine(["undecided", "undecided"]) == "undecided"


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


def test_the_reading_a_claims_words_name_decides_and_otherwise_readings_that_split_are_partly() -> (
    None
):
    g = np.full((5, 500), 100.0)
    g[:, 211] = 500.0
    g[:, 360:] = 500.0
    data = {(): g}

    def fetch(setting, change):
        return _frame(data[()])

    claim = next(c for c in audit_claims.load_claims() if c.id == "sarsa-cartpole-order2-350")
    # "order 2 converges … at around 350 episodes": the words name convergence
    assert claim.readings[claim.judged].measure == "converged_episode"
    j = judging.judge(claim, fetch, {}, 5)
    by_label = {label: verdict for label, verdict, _ in j.readings}
    assert by_label["first episode with return 500"] == "does not hold"  # 212
    assert by_label["converged: the 10-episode mean stays at 495 or more from then on"] == "holds"
    assert j.verdict == "holds" and j.judged == 1  # converged at 361, first hit at 212
    # the same sentence with every reading counting: partly, where they split
    open_ = dataclasses.replace(claim, judged=None, fixed="")
    j = judging.judge(open_, fetch, {}, 5)
    assert j.verdict == "partly" and j.judged is None
    # the same runs with every reading agreeing: holds
    g[:, 211] = 100.0
    g[:, 340:] = 500.0
    assert judging.judge(open_, fetch, {}, 5).verdict == "holds"


def test_more_than_half_never_reaching_has_no_median_and_fails_a_band() -> None:
    g = np.full((5, 40), 100.0)
    g[0, 30:] = 500.0
    g[1, 35:] = 500.0
    part = audit_claims.Part(
        "t",
        setting="sarsa_cartpole",
        change={"alpha": 0.01},
        measure="first_reaching",
        args={"target": 500},
        rule={"between": [5, 20]},
    )
    found = _judge(part, {(("alpha", 0.01),): g})
    assert "no median (over half never reached" in found.text
    assert "2 of 5 runs reached it" in found.text and "3 never did" in found.text
    assert found.verdict == "does not hold"  # the median is later than episode 31 > 20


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
    # (its part on what n = 1 learned, against the exact model, is tested on its own)
    on_returns = dataclasses.replace(
        claims["sarsa-gridworld-n1-best"],
        parts=tuple(p for p in claims["sarsa-gridworld-n1-best"].parts if p.measure != "value_gap"),
    )
    j = judging.judge(on_returns, _sweep_fetch(grid), sweeps, 30)
    assert j.verdict == "does not hold"


def test_the_value_a_policy_reached_is_judged_exactly_against_the_optimum() -> None:
    import gymnasium as gym

    import rl687
    from rl687.analysis import dp
    from rl687.learning.episodes import Episodes
    from rl687.study.measuring import measure_setting

    env_id = "rl687/GridWorld687-v0"
    env = gym.make(env_id).unwrapped
    q_star = dp.value_iteration(env.P, env.R, 0.9, env.terminal).q  # (states, actions)
    config = rl687.make_config("sarsa", env_id=env_id, features="onehot", gamma=0.9, runs=3)

    def frame(w):
        run = Episodes(
            np.ones(config.episodes),
            np.ones(config.episodes, int),
            np.zeros(config.episodes, bool),
            {"w": w},
        )
        runs = [run] * config.runs
        from rl687.running.experiment import to_frame

        df = to_frame(config, runs)
        df.attrs["learned"] = lambda: (runs, config)
        return df

    part = audit_claims.Part(
        "gap", setting="sarsa_gridworld", measure="value_gap", rule={"at_most": 0.4}
    )
    # one-hot features, w = q*: the greedy policy is optimal, the gap 0 (to rounding)
    best = measure_setting(frame(q_star.T.copy()), "value_gap", {}, env_id)
    assert abs(best.interval.estimate) < 1e-9
    assert judging.scalar_verdict(best.interval, part.rule) == "holds"
    # all weights 0: every action ties and goes to the first, which never reaches the goal
    none = measure_setting(frame(np.zeros_like(q_star.T)), "value_gap", {}, env_id)
    assert none.interval.estimate > 0.4
    assert judging.scalar_verdict(none.interval, part.rule) == "does not hold"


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


def test_the_outcome_of_a_timing_is_not_called_exact(monkeypatch) -> None:
    from rl687.study.cmpsci687 import facts

    monkeypatch.setitem(
        facts.FACTS, "sarsa_cartpole_order2_step_faster", lambda: (1.0, "timed on this machine")
    )
    facts.fact.cache_clear()
    part = audit_claims.Part("t", fact="sarsa_cartpole_order2_step_faster", rule={"equals": 1})
    found = judging.judge_part(part, None, {}, 5)
    facts.fact.cache_clear()
    assert found.verdict == "holds" and found.number == "1 (timed, not exact)"


def test_learning_at_all_asks_a_tenth_of_the_return_range() -> None:
    claim = next(c for c in audit_claims.load_claims() if c.id == "ac-gridworld-converges")
    learns = next(p for p in claim.parts if p.measure == "improvement")
    assert learns.rule == {"at_least": 2}  # 10% of the GridWorld's range of 20

    def judged(gain: float) -> str:
        g = np.zeros((5, 100))
        g[:, 90:] = gain + np.linspace(-0.01, 0.01, 5)[:, None]
        return judging.judge_part(learns, lambda s, c: _frame(g), {}, 5).verdict

    assert judged(1.0) == "does not hold"  # a gain of 1 is not learning the GridWorld
    assert judged(5.0) == "holds"
