"""rl687.study.comparing: the rules over a sweep's settings (best, less, greater), within margins.

On synthetic runs with known answers, through `rl687.study.judging.judge_part`.
"""

from __future__ import annotations

import numpy as np
from checks import judge_sweep_part as _judge

from rl687.study import claims as audit_claims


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
    assert _judge(part, equal).verdict == "partly"  # equal: tied for best, within the margin
    diverged = {
        (("alpha", 0.001),): np.full((5, 20), 100.0) + rng.normal(0, 1, (5, 20)),
        (("alpha", 0.01),): np.full((5, 20), np.nan),
    }
    assert _judge(part, diverged).verdict == "holds"  # a diverged setting ranks last


def test_a_tie_within_the_margin_is_partly_best() -> None:
    # SARSA on CartPole: alpha = 0.0001 and 0.001 end alike and differ by about 4.6 in mean
    # return, well inside the margin of 10 (2% of 500); the runs share seeds, so they pair
    rng = np.random.default_rng(2)
    seed_effect = rng.normal(0, 40, (5, 1))
    data = {
        (("alpha", 0.0001),): 266.0 + seed_effect + rng.normal(0, 1, (5, 50)),
        (("alpha", 0.001),): 270.6 + seed_effect + rng.normal(0, 1, (5, 50)),
    }
    part = audit_claims.Part(
        "best",
        setting="sarsa_cartpole",
        sweep="alphas",
        measure="mean_return",
        rule={"best": 0.001},
    )
    found = _judge(part, data)
    assert found.verdict == "partly"
    assert "margin ±10): tied" in found.text and "paired over 5 runs" in found.text
    assert "margin ±10, 5 runs" in found.number


def _order_part(rule: dict, measure: str = "mean_return") -> audit_claims.Part:
    return audit_claims.Part(
        "order", setting="sarsa_cartpole", sweep="alphas", measure=measure, rule=rule
    )


def test_each_order_rule_returns_each_of_its_verdicts() -> None:
    rng = np.random.default_rng(4)

    def setting(mean: float, sd: float = 1.0) -> np.ndarray:
        return mean + rng.normal(0, sd, (5, 20))

    greater = _order_part({"greater": [0.01], "than": [0.001]})
    less = _order_part({"less": [0.01], "than": [0.001]})
    apart = {(("alpha", 0.01),): setting(400), (("alpha", 0.001),): setting(300)}
    assert _judge(greater, apart).verdict == "holds"
    assert _judge(less, apart).verdict == "does not hold"
    tied = {(("alpha", 0.01),): setting(301), (("alpha", 0.001),): setting(300)}
    assert _judge(greater, tied).verdict == "does not hold"  # a tie is not "above"
    noisy = {(("alpha", 0.01),): setting(320, 80), (("alpha", 0.001),): setting(300, 80)}
    assert _judge(greater, noisy).verdict == "undecided"
    three = {
        (("alpha", 0.01),): setting(400),
        (("alpha", 0.001),): setting(300),
        (("alpha", 0.1),): setting(500),
    }
    split = _order_part({"greater": [0.01], "than": [0.001, 0.1]})
    assert _judge(split, three).verdict == "partly"


def test_times_are_compared_as_censored_and_a_diverged_setting_is_not_fastest() -> None:
    # order 3 reaches 500 around episode 10; order 1 diverges in its first episode
    quick = np.full((5, 40), 100.0)
    for run in range(5):
        quick[run, 9 + run :] = 500.0
    diverged = np.full((5, 40), np.nan)
    data = {(("alpha", 0.01),): quick, (("alpha", 0.001),): diverged}
    for measure in ("first_reaching", "steps_to_reach"):
        less = _order_part({"less": [0.001], "than": [0.01]}, measure)
        part = audit_claims.Part(**{**less.__dict__, "args": {"target": 500}})
        found = _judge(part, data)
        assert found.verdict == "does not hold", measure
        assert "0 of 5 reached it" in found.text and "5 of 5 reached it" in found.text
        assert "5 of 5 never reached (alpha = 0.001)" in found.number
        reverse = audit_claims.Part(**{**part.__dict__, "rule": {"less": [0.01], "than": [0.001]}})
        assert _judge(reverse, data).verdict == "holds", measure
    one = audit_claims.Part(
        "t",
        setting="sarsa_cartpole",
        change={"alpha": 0.01},
        measure="first_reaching",
        args={"target": 500},
        rule={"between": [5, 20]},
    )
    found = _judge(one, data)
    assert found.verdict == "holds" and found.number.startswith("median 12 [")
    assert found.number.endswith(", 5 runs, 0 of 5 never reached")


def test_two_settings_that_never_reach_cannot_be_ordered() -> None:
    never = np.full((5, 40), 100.0)
    data = {(("alpha", 0.01),): never, (("alpha", 0.001),): never + 1}
    part = audit_claims.Part(
        "later",
        setting="sarsa_cartpole",
        sweep="alphas",
        measure="first_reaching",
        args={"target": 500},
        rule={"greater": [0.01], "than": [0.001]},
    )
    found = _judge(part, data)
    assert found.verdict == "undecided"
    assert "neither has a median time" in found.text and "neither has a median" in found.number


def test_settings_whose_intervals_lie_apart_differ_even_within_the_margin() -> None:
    rng = np.random.default_rng(7)

    def setting(mean: float, sd: float) -> np.ndarray:
        return mean + rng.normal(0, sd, (30, 20))

    # 10 apart with a margin of 10: the difference's interval straddles the margin, but
    # each setting's own interval is narrow and they lie apart: a difference
    greater = _order_part({"greater": [0.01], "than": [0.001]})
    base = setting(300, 3)
    jitter = rng.normal(0, 3, base.shape)
    jitter -= jitter.mean()  # the mean difference is 10 exactly: its interval straddles it
    close = {(("alpha", 0.01),): base + 10 + jitter, (("alpha", 0.001),): base}
    found = _judge(greater, close, runs=30)
    lo, hi = (float(x) for x in found.value.split("[")[1].rstrip("]").replace("+", "").split(", "))
    assert lo < 10 < hi  # by the margin alone: undecided
    assert found.verdict == "holds", found.text
    assert _judge(_order_part({"best": 0.01}), close, runs=30).verdict == "holds"
    assert _judge(_order_part({"best": 0.001}), close, runs=30).verdict == "does not hold"
    # a difference known to lie within the margin is a tie, however narrow
    tied = {(("alpha", 0.01),): setting(306, 1), (("alpha", 0.001),): setting(300, 1)}
    assert _judge(greater, tied, runs=30).verdict == "does not hold"
    # the same difference from runs too noisy to set the settings apart: undecided
    noisy = {(("alpha", 0.01),): setting(310, 60), (("alpha", 0.001),): setting(300, 60)}
    assert _judge(greater, noisy, runs=30).verdict == "undecided"


def test_the_verdict_of_a_comparison_follows_from_the_counts_its_row_shows() -> None:
    from rl687.study.comparing import best_verdict, combine

    rng = np.random.default_rng(11)
    rivals = {"beaten": "better", "tied": "tied", "undecided": "undecided", "ahead": "worse"}
    pairs = {"hold": "holds", "fail": "does not hold", "undecided": "undecided"}
    for trial in range(40):
        means = rng.choice([300.0, 302.0, 330.0, 400.0], size=3)
        sds = rng.choice([1.0, 40.0], size=3)
        data = {
            (("alpha", a),): m + rng.normal(0, s, (5, 20))
            for a, m, s in zip((0.001, 0.01, 0.1), means, sds, strict=True)
        }
        for rule in ({"best": 0.01}, {"greater": [0.01], "than": [0.001, 0.1]}):
            found = _judge(_order_part(rule), data)
            counted = found.test.split("; ", 1)[1]
            what, _, rest = counted.partition(": ")
            rest = rest.split(" of ")[0]
            words = dict(reversed(item.split(" ", 1)) for item in rest.split(", "))
            if what == "rivals":
                again = best_verdict([rivals[w] for w, k in words.items() for _ in range(int(k))])
            else:
                again = combine([pairs[w] for w, k in words.items() for _ in range(int(k))])
            assert again == found.verdict, (trial, rule, found.test, found.verdict)
