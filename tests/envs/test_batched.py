"""The batched environments step exactly as gymnasium's own, lane for lane."""

import gymnasium as gym
import numpy as np
import pytest
from checks import assert_same_run

import rl687
from rl687.envs.batched import BatchedGymVector, NativeBatch, make_batched
from rl687.learning.algorithms import run_lanes
from rl687.learning.algorithms.sarsa.reference import sarsa_reference

ENVS = ["CartPole-v1", "Acrobot-v1", "MountainCar-v0", "rl687/GridWorld687-v0"]


def _run_side_by_side(env_id, n_lanes=4, episodes=6, policy_seed=99):
    """Step gymnasium envs and the batched env with the same actions; compare everything."""
    seeds = [1000 + i for i in range(n_lanes)]
    batched = make_batched(env_id, seeds)
    envs = [gym.make(env_id) for _ in seeds]
    actions_rng = np.random.default_rng(policy_seed)
    obs_b = batched.reset_lanes(range(n_lanes)).copy()
    obs_g = [env.reset(seed=s)[0] for env, s in zip(envs, seeds, strict=True)]
    done_episodes = np.zeros(n_lanes, dtype=int)
    steps = 0
    while done_episodes.min() < episodes:
        for i in range(n_lanes):
            np.testing.assert_array_equal(obs_b[i], obs_g[i])
        # a biased random policy so that episodes last long enough to matter
        actions = actions_rng.integers(batched.n_actions, size=n_lanes)
        obs_b, r_b, term_b, trunc_b = batched.step(actions)
        obs_b = obs_b.copy()
        ended = []
        for i, env in enumerate(envs):
            o, r, term, trunc, _ = env.step(int(actions[i]))
            obs_g[i] = o
            assert r == r_b[i]
            assert term == term_b[i] and trunc == trunc_b[i]
            if term or trunc:
                ended.append(i)
                done_episodes[i] += 1
        if ended:
            obs_b = batched.reset_lanes(ended).copy()
            for i in ended:
                obs_g[i] = envs[i].reset()[0]
        steps += 1
    return steps


@pytest.mark.parametrize("env_id", ENVS)
def test_batched_env_equals_gymnasium(env_id):
    steps = _run_side_by_side(env_id)
    assert steps > 50


def test_acrobot_long_episodes_reach_time_limit_identically():
    # always the same torque: the acrobot swings but rarely reaches the goal
    seeds = [7, 8]
    batched = make_batched("Acrobot-v1", seeds)
    envs = [gym.make("Acrobot-v1") for _ in seeds]
    batched.reset_lanes([0, 1])
    for env, s in zip(envs, seeds, strict=True):
        env.reset(seed=s)
    for t in range(500):
        a = np.array([2 if (t // 10) % 2 else 0, 1])
        obs, r, term, trunc = batched.step(a)
        for i, env in enumerate(envs):
            o, rr, te, tr, _ = env.step(int(a[i]))
            np.testing.assert_array_equal(o, obs[i])
            np.testing.assert_array_equal(env.unwrapped.state, batched.state[i, :4])
            assert (rr, te, tr) == (r[i], term[i], trunc[i])
        if term.any():
            break


def _mountain_car_side_by_side(n_lanes, episodes, policy):
    """Step MountainCar-v0 batched and gymnasium's, lane by lane, under ``policy(obs, rng)``.

    Returns the episodes run, those that terminated (the car at the goal) and the steps
    that left the car at the left wall with v = 0: the two cases a random policy seldom reaches.
    """
    seeds = [2000 + i for i in range(n_lanes)]
    batched = make_batched("MountainCar-v0", seeds)
    envs = [gym.make("MountainCar-v0") for _ in seeds]
    rng = np.random.default_rng(7)
    obs_b = batched.reset_lanes(range(n_lanes)).copy()
    obs_g = np.array([env.reset(seed=s)[0] for env, s in zip(envs, seeds, strict=True)])
    finished = np.zeros(n_lanes, dtype=int)
    goals = walls = 0
    while finished.min() < episodes:
        np.testing.assert_array_equal(obs_b, obs_g)
        actions = policy(obs_g, rng)
        obs_b, r_b, term_b, trunc_b = batched.step(actions)
        obs_b = obs_b.copy()
        steps = [env.step(int(a)) for env, a in zip(envs, actions, strict=True)]
        obs_g = np.array([o for o, *_ in steps])
        state = np.array([env.unwrapped.state for env in envs], dtype=float)
        np.testing.assert_array_equal(state, batched.state)
        r, term, trunc = (np.array([s[k] for s in steps]) for k in (1, 2, 3))
        np.testing.assert_array_equal(r, r_b)
        np.testing.assert_array_equal(term, term_b)
        np.testing.assert_array_equal(trunc, trunc_b)
        walls += int(np.count_nonzero((obs_g[:, 0] == np.float32(-1.2)) & (obs_g[:, 1] == 0)))
        ended = np.flatnonzero(term | trunc)
        finished[ended] += 1
        goals += int(np.count_nonzero(term))
        if len(ended):
            obs_b = batched.reset_lanes(ended).copy()
            for i in ended:
                obs_g[i] = envs[i].reset()[0]
    return int(finished.sum()), goals, walls


def test_mountain_car_equals_gymnasium_over_a_thousand_episodes_of_random_actions():
    def uniform(obs, rng):
        return rng.integers(3, size=len(obs))

    episodes, _, _ = _mountain_car_side_by_side(n_lanes=50, episodes=20, policy=uniform)
    assert episodes >= 1000


def test_mountain_car_equals_gymnasium_at_the_goal_and_at_the_left_wall():
    # push the way the car moves, at random one time in four: it swings up to the goal,
    # and with its first push to the left some lanes hit the wall
    def pump(obs, rng):
        pushed = np.where(obs[:, 1] < 0, 0, 2)
        return np.where(rng.random(len(obs)) < 0.25, rng.integers(3, size=len(obs)), pushed)

    _, goals, walls = _mountain_car_side_by_side(n_lanes=20, episodes=10, policy=pump)
    assert goals > 100 and walls > 0


def test_acrobot_observed_by_its_state_equals_gymnasium_seen_through_the_wrapper():
    from rl687.envs import specs
    from rl687.envs.observed import Observed

    state = specs.get("Acrobot-v1").observation("state")
    seeds = [11, 12, 13]
    batched = make_batched("Acrobot-v1", seeds, state)
    assert type(batched).__name__ == "BatchedAcrobotState"
    envs = [Observed(gym.make("Acrobot-v1"), state) for _ in seeds]
    rng = np.random.default_rng(5)
    obs_b = batched.reset_lanes(range(3)).copy()
    obs_g = np.array([env.reset(seed=s)[0] for env, s in zip(envs, seeds, strict=True)])
    ends = 0
    for _ in range(1500):
        np.testing.assert_array_equal(obs_b, obs_g)
        # the state read off the observation is gymnasium's own, to float32's precision
        true = np.array([env.unwrapped.state for env in envs])
        np.testing.assert_allclose(obs_g[:, :2], true[:, :2], rtol=0, atol=1e-6)
        np.testing.assert_array_equal(obs_g[:, 2:], true[:, 2:].astype(np.float32))
        assert (np.abs(obs_g[:, :2]) <= np.pi).all()
        actions = rng.integers(3, size=3)
        obs_b, r_b, term_b, trunc_b = batched.step(actions)
        obs_b = obs_b.copy()
        steps = [env.step(int(a)) for env, a in zip(envs, actions, strict=True)]
        obs_g = np.array([o for o, *_ in steps])
        for i, (_, r, term, trunc, _) in enumerate(steps):
            assert (r, term, trunc) == (r_b[i], term_b[i], trunc_b[i])
        ended = [i for i, (_, _, term, trunc, _) in enumerate(steps) if term or trunc]
        if ended:
            ends += len(ended)
            obs_b = batched.reset_lanes(ended).copy()
            for i in ended:
                obs_g[i] = envs[i].reset()[0]
    assert ends >= 3


def test_an_observation_without_a_native_view_runs_through_the_vector_api(monkeypatch):
    from rl687.envs import specs
    from rl687.envs.batched import BatchedAcrobot

    state = specs.get("Acrobot-v1").observation("state")
    native = make_batched("Acrobot-v1", [3, 4], state)
    monkeypatch.setattr(BatchedAcrobot, "views", {})
    with make_batched("Acrobot-v1", [3, 4], state) as fallback:
        assert isinstance(fallback, BatchedGymVector)
        np.testing.assert_array_equal(fallback.reset_lanes([0, 1]), native.reset_lanes([0, 1]))
        for t in range(50):
            a = np.array([t % 3, 2])
            np.testing.assert_array_equal(fallback.step(a)[0], native.step(a)[0])


def test_any_discrete_gym_env_runs_through_the_vector_api():
    batched = make_batched(CARTPOLE_WITH_KWARGS, [3, 4, 5])
    assert isinstance(batched, BatchedGymVector)
    obs = batched.reset_lanes([0, 1, 2])
    ref = gym.make(CARTPOLE_WITH_KWARGS)
    np.testing.assert_array_equal(obs[1], ref.reset(seed=4)[0])
    for t in range(20):  # pushed left and right in turn: the pole stays up
        a = np.full(3, t % 2)
        obs, r, term, trunc = batched.step(a)
        o, rr, *_ = ref.step(t % 2)
        np.testing.assert_array_equal(obs[1], o)
        assert r[1] == rr


#: CartPole with an argument: not native, so it runs through the vector API.
CARTPOLE_WITH_KWARGS = "rl687-test/CartPoleKwargs-v1"
if CARTPOLE_WITH_KWARGS not in gym.registry:
    gym.register(
        CARTPOLE_WITH_KWARGS,
        entry_point="gymnasium.envs.classic_control.cartpole:CartPoleEnv",
        max_episode_steps=500,
        kwargs={"sutton_barto_reward": False},
    )


@pytest.mark.parametrize(
    "env_id,cls",
    [
        ("CartPole-v1", "BatchedCartPole"),
        ("Acrobot-v1", "BatchedAcrobot"),
        ("rl687/GridWorld687-v0", "BatchedGridWorld"),
        ("MountainCar-v0", "BatchedMountainCar"),
        (CARTPOLE_WITH_KWARGS, "BatchedGymVector"),
    ],
)
def test_a_batch_shows_its_id_and_lanes_and_closes(env_id, cls):
    batched = make_batched(env_id, [3, 4, 5])
    assert repr(batched) == f"{cls}({env_id!r}, n_lanes=3)"
    batched.reset_lanes([0, 1, 2])
    batched.close()
    assert batched.closed
    assert repr(batched) == f"{cls}({env_id!r}, n_lanes=3, closed)"
    batched.close()  # a second close does nothing
    assert batched.closed


def test_closing_the_vector_fallback_closes_its_vector_env_and_every_copy():
    with make_batched(CARTPOLE_WITH_KWARGS, [3, 4]) as batched:
        closed = []
        for i, copy in enumerate(batched.vec.envs):
            copy.close = lambda i=i, close=copy.close: (closed.append(i), close())
        assert not batched.vec.closed
    assert batched.vec.closed and batched.closed
    assert closed == [0, 1]


def test_closing_a_native_batch_closes_the_env_it_keeps_for_its_spaces(monkeypatch):
    batched = make_batched("CartPole-v1", [0, 1])
    closed = []
    monkeypatch.setattr(batched.single_env, "close", lambda: closed.append(True))
    batched.close()
    batched.close()
    assert closed == [True]


def test_a_native_batch_made_from_its_class_has_no_id_and_shows_its_lanes_after_compacting():
    batched = make_batched("Acrobot-v1", [0, 1, 2, 3])
    assert isinstance(batched, NativeBatch)
    batched.compact(np.array([1, 3]))
    assert repr(batched) == "BatchedAcrobot('Acrobot-v1', n_lanes=2)"
    bare = type(batched)([np.random.default_rng(0)])
    assert repr(bare) == "BatchedAcrobot(n_lanes=1)"


def test_a_batch_on_the_vector_fallback_closes_it_when_it_ends_and_keeps_its_numbers():
    c = rl687.make_config(
        "sarsa", env_id=CARTPOLE_WITH_KWARGS, alpha=0.01, order=1, n=2, epsilon=0.3, episodes=4
    )
    batch = run_lanes([(c, 0), (c, 1)])
    assert isinstance(batch.env, BatchedGymVector)
    assert batch.env.closed and batch.env.vec.closed
    for run in (0, 1):
        assert_same_run(batch.results[run], sarsa_reference(c, run))


def test_a_mountain_car_run_steps_the_native_batch():
    c = rl687.make_config("sarsa", env_id="MountainCar-v0", order=3, episodes=2)
    batch = run_lanes([(c, 0)])
    assert batch.native and type(batch.env).__name__ == "BatchedMountainCar"
    assert_same_run(batch.results[0], sarsa_reference(c, 0))


def test_a_native_batch_is_closed_when_it_ends():
    c = rl687.make_config("sarsa", env_id="rl687/GridWorld687-v0", features="onehot", episodes=2)
    batch = run_lanes([(c, 0)])
    assert batch.native and batch.env.closed
