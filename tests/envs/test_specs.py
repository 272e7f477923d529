import math

import gymnasium as gym
import numpy as np
import pytest

import rl687  # noqa: F401  (registers the GridWorld)
from rl687.envs import specs
from rl687.errors import ConfigError
from rl687.learning.features import default_bounds


def test_the_return_range_follows_from_a_step_s_rewards_and_the_time_limit() -> None:
    assert specs.get("CartPole-v1").return_range() == (0.0, 500.0)
    assert specs.get("Acrobot-v1").return_range() == (-500.0, 0.0)
    assert specs.get("rl687/GridWorld687-v0").return_range() == (-5000.0, 10.0)
    assert specs.get("MountainCar-v0").return_range() == (-200.0, -1.0)
    assert specs.get("MountainCarContinuous-v0").return_range() == (-math.inf, math.inf)


def test_an_undeclared_id_of_a_declared_entry_point_takes_its_declaration() -> None:
    v0 = specs.get("CartPole-v0")  # CartPole under a time limit of 200
    assert v0.id == "CartPole-v0" and v0.short == "CartPole" and v0.slug == "cartpole-v0"
    assert v0.bounds == specs.get("CartPole-v1").bounds
    assert v0.return_range() == (0.0, 200.0)
    assert "CartPole-v0" not in specs.ENVIRONMENTS


def test_an_undeclared_environment_is_named_by_its_id_and_bounded_by_its_space() -> None:
    spec = specs.get("MountainCarContinuous-v0")
    assert (spec.name, spec.short, spec.slug, spec.bounds) == (
        "MountainCarContinuous-v0",
        "MountainCarContinuous",
        "mountaincarcontinuous-v0",
        None,
    )
    space = gym.make("MountainCarContinuous-v0").observation_space
    assert default_bounds("MountainCarContinuous-v0", space) == tuple(
        zip(space.low.tolist(), space.high.tolist(), strict=True)
    )


def test_a_declaration_is_registered_once(monkeypatch) -> None:
    monkeypatch.setattr(specs, "ENVIRONMENTS", dict(specs.ENVIRONMENTS))
    mine = specs.register(specs.Environment("CliffWalking-v1", name="the cliff"))
    assert specs.get("CliffWalking-v1") is mine and mine.short == "CliffWalking"
    with pytest.raises(ConfigError, match="declared already"):
        specs.register(specs.Environment("CliffWalking-v1"))
    with pytest.raises(TypeError, match="must be an Environment"):
        specs.register("CliffWalking-v1")


def test_mountain_car_is_declared_with_its_box_as_its_basis_bounds() -> None:
    spec = specs.get("MountainCar-v0")
    assert (spec.name, spec.short, spec.slug, spec.bounds) == (
        "MountainCar-v0",
        "MountainCar",
        "mountaincar",
        None,
    )
    space = gym.make("MountainCar-v0").observation_space
    bounds = default_bounds("MountainCar-v0", space)  # its float32 Box, read as float64
    assert bounds == tuple(zip(space.low.tolist(), space.high.tolist(), strict=True))
    np.testing.assert_array_equal(np.float32(bounds), np.float32([[-1.2, 0.6], [-0.07, 0.07]]))
    assert spec.time_limit == 200


def test_the_declared_bounds_are_the_basis_bounds() -> None:
    space = gym.make("CartPole-v1").observation_space
    assert default_bounds("CartPole-v1", space) == specs.get("CartPole-v1").bounds
    assert specs.get("CartPole-v1").angles == (2,)


def test_acrobot_offers_its_state_and_every_environment_gymnasium_s_observation() -> None:
    import math

    acrobot = specs.get("Acrobot-v1")
    assert acrobot.observation_names() == ("observation", "state")
    state = acrobot.observation("state")
    assert state.bounds == (
        (-math.pi, math.pi),
        (-math.pi, math.pi),
        (-4 * math.pi, 4 * math.pi),
        (-9 * math.pi, 9 * math.pi),
    )
    assert specs.get("CartPole-v1").observation_names() == ("observation",)
    assert specs.get("CartPole-v1").observation(specs.OBSERVATION) is None
    with pytest.raises(ConfigError, match=r"observation must be one of \('observation',\) for"):
        specs.get("CartPole-v1").observation("state")
    # the state is a function of the observation: an id of Acrobot's entry point offers it too
    gym.register("rl687-test/AcrobotShort-v1", entry_point=gym.spec("Acrobot-v1").entry_point,
                 max_episode_steps=50)  # fmt: skip
    try:
        assert specs.get("rl687-test/AcrobotShort-v1").observation("state") == state
    finally:
        del gym.registry["rl687-test/AcrobotShort-v1"]
