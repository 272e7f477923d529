"""The batched engine computes what the single-run reference loops compute, bit for bit."""

import gymnasium
import numpy as np
import pytest
from checks import assert_same_run

import rl687
from rl687.learning.algorithms import run_lanes
from rl687.learning.algorithms.actor_critic.reference import actor_critic_reference
from rl687.learning.algorithms.sarsa.reference import sarsa_reference
from rl687.learning.algorithms.sarsa_lambda.reference import sarsa_lambda_reference
from rl687.running.compute import compute

SETTINGS = {
    ("sarsa", "CartPole-v1"): [
        dict(alpha=0.001, order=2, n=8, epsilon=0.9, epsilon_decay=0.1, decay_every=5),
        dict(alpha=0.01, order=2, n=8, epsilon=0.5, epsilon_decay=0.0, seed=3),
        dict(alpha=0.002, order=2, n=8, epsilon=0.2, alpha_scaling=True, seed=1),
    ],
    ("sarsa", "Acrobot-v1"): [
        dict(alpha=0.01, order=1, n=4, epsilon=0.1),
        dict(alpha=0.005, order=1, n=4, epsilon=0.3, seed=11),
    ],
    ("sarsa", "MountainCar-v0"): [
        dict(alpha=0.05, order=3, n=4, epsilon=0.1),
        dict(alpha=0.02, order=3, n=1, epsilon=0.0, alpha_scaling=True, seed=7),
    ],
    ("sarsa", "rl687/GridWorld687-v0"): [
        dict(alpha=0.05, order=1, n=3, gamma=0.9, epsilon=0.9, epsilon_decay=0.1, decay_every=4),
        dict(alpha=0.1, n=3, gamma=0.9, epsilon=0.3, features="onehot", seed=5),
    ],
    ("actor-critic", "CartPole-v1"): [
        dict(alpha_w=0.01, alpha_theta=0.01, order=1),
        dict(alpha_w=0.05, alpha_theta=0.02, order=1, sigma=0.5, gamma=0.99, seed=2),
        dict(alpha_w=0.01, alpha_theta=0.01, order=1, alpha_scaling=True, seed=4),
    ],
    ("actor-critic", "Acrobot-v1"): [
        dict(alpha_w=0.01, alpha_theta=0.01, order=1),
        dict(alpha_w=0.02, alpha_theta=0.05, order=1, sigma=2.0, seed=9),
    ],
    ("actor-critic", "MountainCar-v0"): [
        dict(alpha_w=0.05, alpha_theta=0.05, order=3),
    ],
    ("actor-critic", "rl687/GridWorld687-v0"): [
        dict(alpha_w=0.05, alpha_theta=0.1, order=1, gamma=0.9),
        dict(alpha_w=0.1, alpha_theta=0.5, gamma=0.9, features="onehot", seed=6),
    ],
    ("sarsa-lambda", "CartPole-v1"): [
        dict(alpha=0.001, order=2, lam=0.9, epsilon=0.9, epsilon_decay=0.1, decay_every=5),
        dict(alpha=0.01, order=2, lam=0.5, epsilon=0.5, seed=3),
        dict(alpha=0.002, order=2, lam=1.0, epsilon=0.2, alpha_scaling=True, seed=1),
    ],
    ("sarsa-lambda", "Acrobot-v1"): [
        dict(alpha=0.01, order=1, lam=0.9, epsilon=0.1),
        dict(alpha=0.005, order=1, lam=0.0, epsilon=0.3, seed=11),
    ],
    ("sarsa-lambda", "MountainCar-v0"): [
        dict(alpha=0.05, order=3, lam=0.9, epsilon=0.0, alpha_scaling=True),
        dict(alpha=0.05, order=3, lam=0.5, epsilon=0.1, seed=2),
    ],
    ("sarsa-lambda", "rl687/GridWorld687-v0"): [
        dict(
            alpha=0.05, order=1, lam=0.8, gamma=0.9, epsilon=0.9, epsilon_decay=0.1, decay_every=4
        ),
        dict(alpha=0.1, lam=0.95, gamma=0.9, epsilon=0.3, features="onehot", seed=5),
    ],
}
REFERENCE = {
    "sarsa": sarsa_reference,
    "actor-critic": actor_critic_reference,
    "sarsa-lambda": sarsa_lambda_reference,
}


def _configs(algo, env_id, episodes):
    return [
        rl687.make_config(algo, env_id=env_id, episodes=episodes, runs=2, **p)
        for p in SETTINGS[(algo, env_id)]
    ]


@pytest.mark.parametrize("algo,env_id", list(SETTINGS))
def test_engine_equals_reference(algo, env_id):
    episodes = 12 if env_id in ("Acrobot-v1", "MountainCar-v0") else 25
    configs = _configs(algo, env_id, episodes)
    # several settings and seeds in one batch where their features have the same shape
    groups = {}
    for c in configs:
        for run in range(c.runs):
            groups.setdefault((c.features, c.order), []).append((c, run))
    for lanes in groups.values():
        batch = run_lanes(lanes)
        for (c, run), got in zip(lanes, batch.results, strict=True):
            want = REFERENCE[algo](c, run)
            assert_same_run(got, want)
            assert np.isfinite(got.returns).all()


@pytest.mark.parametrize("env_id,gamma", [("CartPole-v1", 1.0), ("rl687/GridWorld687-v0", 0.9)])
def test_lanes_with_different_n_share_a_batch(env_id, gamma):
    base = rl687.make_config(
        "sarsa", env_id=env_id, alpha=0.01, order=1, epsilon=0.3, gamma=gamma, episodes=20
    )
    lanes = [(base.replace(n=n), run) for n in (1, 2, 5, 8) for run in (0, 1)]
    for (c, run), got in zip(lanes, run_lanes(lanes).results, strict=True):
        assert_same_run(got, sarsa_reference(c, run))


@pytest.mark.parametrize("env_id,gamma", [("CartPole-v1", 1.0), ("rl687/GridWorld687-v0", 0.9)])
def test_lanes_with_different_lambda_share_a_batch(env_id, gamma):
    base = rl687.make_config(
        "sarsa-lambda", env_id=env_id, alpha=0.01, order=1, epsilon=0.3, gamma=gamma, episodes=20
    )
    lanes = [(base.replace(lam=lam), run) for lam in (0.0, 0.5, 0.9, 1.0) for run in (0, 1)]
    for (c, run), got in zip(lanes, run_lanes(lanes).results, strict=True):
        assert_same_run(got, sarsa_lambda_reference(c, run))


#: Every ε-greedy algorithm, on each kind of environment, with ties broken at random: on the
#: GridWorld's one-hot features every unvisited state ties all four actions; with a Fourier
#: basis the actions tie while their weights are zero.
RANDOM_TIES = [
    ("sarsa", "CartPole-v1", dict(alpha=0.01, order=2, n=4, epsilon=0.1)),
    ("sarsa", "MountainCar-v0", dict(alpha=0.05, order=3, n=1, epsilon=0.0)),
    (
        "sarsa",
        "rl687/GridWorld687-v0",
        dict(alpha=0.1, n=3, gamma=0.9, epsilon=0.1, features="onehot"),
    ),
    ("sarsa-lambda", "CartPole-v1", dict(alpha=0.01, order=2, lam=0.9, epsilon=0.1)),
    ("sarsa-lambda", "MountainCar-v0", dict(alpha=0.05, order=3, lam=0.9, epsilon=0.0)),
    (
        "sarsa-lambda",
        "rl687/GridWorld687-v0",
        dict(alpha=0.1, lam=0.8, gamma=0.9, epsilon=0.1, features="onehot"),
    ),
]


@pytest.mark.parametrize("algo,env_id,params", RANDOM_TIES)
def test_engine_equals_reference_with_random_ties(algo, env_id, params):
    episodes = 6 if env_id == "MountainCar-v0" else 20
    c = rl687.make_config(algo, env_id=env_id, episodes=episodes, ties="random", **params)
    first = c.replace(ties="first")
    lanes = [(c, 0), (first, 0), (c, 1), (c.replace(seed=4), 0)]  # one batch, ties mixed
    batch = run_lanes(lanes)
    for (config, run), got in zip(lanes, batch.results, strict=True):
        assert_same_run(got, REFERENCE[algo](config, run))
    assert not np.array_equal(batch.results[0].weights["w"], batch.results[1].weights["w"])


def test_random_ties_do_not_depend_on_the_number_of_workers():
    configs = [
        rl687.make_config(algo, env_id=env_id, episodes=15, runs=3, ties="random", **params)
        for algo, env_id, params in RANDOM_TIES
        if env_id != "MountainCar-v0"
    ]
    one = compute(configs, workers=1, cache=False)
    two = compute(configs, workers=2, cache=False)
    for runs_1, runs_2 in zip(one, two, strict=True):
        for a, b in zip(runs_1, runs_2, strict=True):
            assert_same_run(a, b)


#: Acrobot learned from its four-number state (θ₁, θ₂, θ̇₁, θ̇₂), by every algorithm.
ACROBOT_STATE = [
    ("sarsa", dict(alpha=0.01, order=3, n=4, epsilon=0.1)),
    ("sarsa-lambda", dict(alpha=0.01, order=3, lam=0.9, epsilon=0.1, ties="random")),
    ("actor-critic", dict(alpha_w=0.01, alpha_theta=0.01, order=3)),
]


@pytest.mark.parametrize("algo,params", ACROBOT_STATE)
def test_engine_equals_reference_on_acrobot_s_state(algo, params):
    c = rl687.make_config(algo, env_id="Acrobot-v1", episodes=6, observation="state", **params)
    lanes = [(c, 0), (c, 1), (c.replace(seed=3), 0)]
    batch = run_lanes(lanes)
    assert type(batch.env).__name__ == "BatchedAcrobotState"
    assert batch.F == 256  # 4⁴ at order 3, where the six-number observation has 4⁶
    for (config, run), got in zip(lanes, batch.results, strict=True):
        assert_same_run(got, REFERENCE[algo](config, run))


def test_acrobot_s_state_through_the_vector_api_is_the_engine_s(monkeypatch):
    from rl687.envs.batched import BatchedAcrobot

    c = rl687.make_config(
        "sarsa", env_id="Acrobot-v1", alpha=0.01, order=2, n=2, episodes=3, observation="state"
    )
    native = run_lanes([(c, 0), (c, 1)]).results
    monkeypatch.setattr(BatchedAcrobot, "views", {})
    batch = run_lanes([(c, 0), (c, 1)])
    assert not batch.native
    for got, want in zip(batch.results, native, strict=True):
        assert_same_run(got, want)


def test_episodes_differ_between_runs():
    c = _configs("sarsa", "CartPole-v1", 10)[0]
    a, b = run_lanes([(c, 0), (c, 1)]).results
    assert not np.array_equal(a.returns, b.returns)


def test_a_lane_does_not_depend_on_its_batch():
    c, d, e = _configs("sarsa", "CartPole-v1", 15)
    alone = run_lanes([(c, 1)]).results[0]
    mixed = run_lanes([(d, 0), (c, 1), (e, 1), (d, 1)]).results[1]
    assert_same_run(alone, mixed)


def test_results_do_not_depend_on_the_number_of_workers():
    configs = _configs("actor-critic", "CartPole-v1", 15) + _configs("sarsa", "CartPole-v1", 15)
    one = compute(configs, workers=1, cache=False)
    two = compute(configs, workers=2, cache=False)
    for runs_1, runs_2 in zip(one, two, strict=True):
        for a, b in zip(runs_1, runs_2, strict=True):
            assert_same_run(a, b)


@pytest.mark.parametrize(
    "algo,alpha",
    [
        ("sarsa", dict(alpha=1.0)),
        ("actor-critic", dict(alpha_w=8.0, alpha_theta=8.0)),
        ("sarsa-lambda", dict(alpha=0.1, lam=0.9)),
    ],
)
def test_a_diverging_step_size_stops_only_its_lane(algo, alpha):
    good = {
        "sarsa": dict(alpha=0.001),
        "actor-critic": dict(alpha_w=0.01, alpha_theta=0.01),
        "sarsa-lambda": dict(alpha=0.001, lam=0.9),
    }
    bad_c = rl687.make_config(algo, env_id="CartPole-v1", order=2, episodes=40, **alpha)
    good_c = rl687.make_config(algo, env_id="CartPole-v1", order=2, episodes=40, **good[algo])
    bad, fine = run_lanes([(bad_c, 0), (good_c, 0)]).results
    assert bad.diverged.any() and bad.diverged[-1]
    first = int(np.argmax(bad.diverged))
    assert np.isnan(bad.returns[first:]).all() and np.isfinite(bad.returns[:first]).all()
    assert not fine.diverged.any() and np.isfinite(fine.returns).all()
    assert_same_run(bad, REFERENCE[algo](bad_c, 0))
    assert_same_run(fine, REFERENCE[algo](good_c, 0))


def test_time_limit_bootstraps():
    # a learner that balances the pole reaches the 500-step limit; the engine must agree there
    c = rl687.make_config(
        "actor-critic", env_id="CartPole-v1", alpha_w=0.01, alpha_theta=0.01, order=1, episodes=40
    )
    got = run_lanes([(c, 0)]).results[0]
    assert (got.lengths == 500).any()
    assert_same_run(got, actor_critic_reference(c, 0))


SHORT_CARTPOLE = "rl687-test/CartPoleShort-v1"
if SHORT_CARTPOLE not in gymnasium.registry:
    gymnasium.register(
        SHORT_CARTPOLE,
        entry_point="gymnasium.envs.classic_control.cartpole:CartPoleEnv",
        max_episode_steps=15,
    )


@pytest.mark.parametrize(
    "algo,params",
    [
        ("sarsa", dict(alpha=0.01, order=2, n=8, epsilon=0.2)),
        ("sarsa", dict(alpha=0.01, order=2, n=1, epsilon=0.2)),
        ("actor-critic", dict(alpha_w=0.01, alpha_theta=0.01, order=2)),
        ("sarsa-lambda", dict(alpha=0.01, order=2, lam=0.9, epsilon=0.2)),
    ],
)
def test_truncated_episodes_bootstrap_identically(algo, params):
    # a 15-step limit: most episodes end by truncation, which must bootstrap (not terminate)
    c = rl687.make_config(algo, env_id=SHORT_CARTPOLE, episodes=30, **params)
    got = run_lanes([(c, 0), (c, 1)]).results
    assert (got[0].lengths == 15).sum() > 5
    for run in (0, 1):
        assert_same_run(got[run], REFERENCE[algo](c, run))
