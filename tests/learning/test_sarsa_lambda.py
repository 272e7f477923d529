"""Sarsa(λ): its configuration, λ = 0 as one-step SARSA, and steps worked out by hand."""

import gymnasium
import numpy as np
import pytest

import rl687
from rl687.learning.algorithms import run_lanes
from rl687.learning.algorithms.sarsa.reference import sarsa_reference
from rl687.learning.algorithms.sarsa_lambda.reference import sarsa_lambda_reference
from rl687.study import settings as study


class Chain(gymnasium.Env):
    """States 0 → 1 → 2 whatever the action, 2 terminal; R = 1 into state 1, 2 into state 2."""

    observation_space = gymnasium.spaces.Discrete(3)
    action_space = gymnasium.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = 0
        return self.s, {}

    def step(self, action):
        self.s += 1
        return self.s, float(self.s), self.s == 2, False, {}


class Loop(gymnasium.Env):
    """One state that never ends, R = 1 each step; registered with a time limit of 2 steps."""

    observation_space = gymnasium.spaces.Discrete(1)
    action_space = gymnasium.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 0, {}

    def step(self, action):
        return 0, 1.0, False, False, {}


CHAIN, LOOP = "rl687-test/Chain-v0", "rl687-test/Loop-v0"
for name, cls, limit in ((CHAIN, Chain, None), (LOOP, Loop, 2)):
    if name not in gymnasium.registry:
        gymnasium.register(name, entry_point=cls, max_episode_steps=limit)

# α = γ = λ = 1/2, so that every number below is exact in binary
HALVES = dict(alpha=0.5, gamma=0.5, lam=0.5, epsilon=0.0, features="onehot")


def _assert_same(a, b):
    np.testing.assert_array_equal(a.returns, b.returns)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    np.testing.assert_array_equal(a.diverged, b.diverged)
    np.testing.assert_array_equal(a.weights["w"], b.weights["w"])


def test_two_steps_by_hand():
    # Episode 1, from w = 0 (greedy ties go to action 0, so A = 0 throughout):
    #   S = 0: z_0 = (1, 0, 0);                    δ = 1 + ½·0 − 0 = 1;  w_0 = (½, 0, 0)
    #   S = 1: z_0 = ¼ (1, 0, 0) + (0, 1, 0);      δ = 2 − 0 = 2 (S′ terminal);
    #          w_0 = (½, 0, 0) + ½·2·(¼, 1, 0) = (¾, 1, 0)
    c = rl687.make_config("sarsa-lambda", env_id=CHAIN, episodes=1, **HALVES)
    one = sarsa_lambda_reference(c)
    np.testing.assert_array_equal(one.weights["w"], [[0.75, 1.0, 0.0], [0.0, 0.0, 0.0]])
    assert one.returns.tolist() == [3.0] and one.lengths.tolist() == [2]
    # Episode 2 starts from z = 0 again:
    #   S = 0: z_0 = (1, 0, 0);  δ = 1 + ½·1 − ¾ = ¾;  w_0 = (¾ + ⅜, 1, 0) = (9/8, 1, 0)
    #   S = 1: z_0 = (¼, 1, 0);  δ = 2 − 1 = 1;        w_0 = (9/8 + ⅛, 1 + ½, 0) = (5/4, 3/2, 0)
    # (a trace carried over from episode 1 would give w_0 = (1.28125, 1.5625, 0) instead)
    two = sarsa_lambda_reference(c.replace(episodes=2))
    np.testing.assert_array_equal(two.weights["w"], [[1.25, 1.5, 0.0], [0.0, 0.0, 0.0]])
    _assert_same(run_lanes([(c.replace(episodes=2), 0)]).results[0], two)


def test_the_time_limit_bootstraps():
    # One state, R = 1, cut after 2 steps (not terminal), from w = 0:
    #   step 1: z = 1;          δ = 1 + ½·0 − 0 = 1;    w = ½
    #   step 2: z = ¼ + 1 = 5/4; δ = 1 + ½·½ − ½ = ¾;   w = ½ + ½·¾·5/4 = 31/32
    # (no bootstrap at the cut would give δ = ½ and w = 13/16)
    c = rl687.make_config("sarsa-lambda", env_id=LOOP, episodes=1, **HALVES)
    got = sarsa_lambda_reference(c)
    np.testing.assert_array_equal(got.weights["w"], [[31 / 32], [0.0]])
    assert got.lengths.tolist() == [2]
    _assert_same(run_lanes([(c, 0)]).results[0], got)


LAMBDA_ZERO = [
    ("CartPole-v1", dict(alpha=0.01, order=2, epsilon=0.5, epsilon_decay=0.1, decay_every=5)),
    ("CartPole-v1", dict(alpha=0.002, order=2, epsilon=0.2, alpha_scaling=True, seed=3)),
    ("Acrobot-v1", dict(alpha=0.01, order=1, epsilon=0.1)),
    ("rl687/GridWorld687-v0", dict(alpha=0.05, order=1, gamma=0.9, epsilon=0.3)),
    ("rl687/GridWorld687-v0", dict(alpha=0.1, gamma=0.9, epsilon=0.3, features="onehot")),
    ("CartPole-v1", dict(alpha=1.0, order=2, epsilon=0.2)),  # diverges
]


@pytest.mark.parametrize("env_id,params", LAMBDA_ZERO)
def test_lambda_zero_is_one_step_sarsa(env_id, params):
    episodes = 10 if env_id == "Acrobot-v1" else 20
    sarsa = rl687.make_config("sarsa", env_id=env_id, n=1, episodes=episodes, **params)
    lam0 = rl687.make_config("sarsa-lambda", env_id=env_id, lam=0.0, episodes=episodes, **params)
    for run in (0, 1):
        want = sarsa_reference(sarsa, run)
        _assert_same(sarsa_lambda_reference(lam0, run), want)
    assert want.diverged.any() == (params["alpha"] == 1.0)
    # and so do the two engines
    for got, want in zip(
        run_lanes([(lam0, 0), (lam0, 1)]).results,
        run_lanes([(sarsa, 0), (sarsa, 1)]).results,
        strict=True,
    ):
        _assert_same(got, want)


def test_lambda_changes_the_result():
    c = rl687.make_config("sarsa-lambda", env_id="CartPole-v1", alpha=0.01, order=1, episodes=20)
    a, b = (sarsa_lambda_reference(c.replace(lam=lam)) for lam in (0.0, 0.9))
    assert not np.array_equal(a.weights["w"], b.weights["w"])


@pytest.mark.parametrize(
    "params,message",
    [
        (dict(lam=1.5), "lam must be a number in \\[0, 1\\]"),
        (dict(lam=-0.1), "lam must be a number in \\[0, 1\\]"),
        (dict(lam="0.5"), "lam must be a number in \\[0, 1\\]"),
        (dict(alpha=0.0), "alpha must be a finite number > 0"),
        (dict(epsilon=2.0), "epsilon must be a number in \\[0, 1\\]"),
        (dict(decay_every=0), "decay_every must be an integer >= 1"),
        (dict(ties="lowest"), "ties must be one of \\('first', 'random'\\); got 'lowest'"),
        (dict(n=4), "unknown parameter\\(s\\) for sarsa-lambda: n"),
    ],
)
def test_bad_parameters_are_refused_by_name(params, message):
    with pytest.raises(rl687.ConfigError, match=message):
        rl687.make_config("sarsa-lambda", env_id="CartPole-v1", **params)


def test_run_from_python():
    params = dict(alpha=0.01, lam=0.8, order=1, episodes=5)
    df = rl687.run("sarsa-lambda", "CartPole-v1", runs=2, cache=False, workers=1, **params)
    assert len(df) == 10 and set(df["algo"]) == {"sarsa-lambda"}
    assert set(df["lam"]) == {0.8} and "n" not in df.columns
    want = sarsa_lambda_reference(rl687.make_config("sarsa-lambda", **params), 1)
    np.testing.assert_array_equal(df[df["run"] == 1]["return"].to_numpy(), want.returns)


@pytest.mark.parametrize("env_id", ["CartPole-v1", "Acrobot-v1", "rl687/GridWorld687-v0"])
def test_the_study_file_runs_sarsa_lambda_at_sarsas_setting(env_id):
    # the Sarsa(λ) page compares λ with n at the same α, order, ε schedule, γ and episodes
    mine = study.page("sarsa-lambda", env_id)
    sarsa = study.page("sarsa", env_id)
    drop = {"lam": None, "n": None}
    assert {k: v for k, v in mine["setting"].items() if k not in drop} == {
        k: v for k, v in sarsa["setting"].items() if k not in drop
    }
    assert mine["target"] == sarsa["target"] and mine["runs"] == sarsa["runs"]
    rl687.make_config("sarsa-lambda", env_id=env_id, **mine["setting"])
    assert all(0 <= lam <= 1 for lam in mine["sweeps"]["lams"])
