"""rl687.study.cmpsci687.facts: the facts of the study's definitions, read off the environments."""

from __future__ import annotations

import gymnasium as gym
import pytest

from rl687.study.claims import load_claims
from rl687.study.cmpsci687 import facts
from rl687.study.judging import judge


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("cartpole_actions", 2.0),
        ("cartpole_fixed_force", 1.0),
        ("cartpole_discount_specified", 0.0),
        ("acrobot_discount_specified", 0.0),
        ("gridworld_states", 23.0),
        ("gridworld_p_intended", 0.8),
        ("gridworld_p_veer_right", 0.05),
        ("gridworld_p_veer_left", 0.05),
        ("gridworld_p_stay", 0.1),
        ("gridworld_blocked_stays", 1.0),
        ("gridworld_water_reward", -10.0),
        ("gridworld_goal_reward", 10.0),
        ("gridworld_other_reward", 0.0),
        ("gridworld_start", 1.0),
        ("gridworld_terminal", 23.0),
    ],
)
def test_a_fact_reads_the_environment(name: str, value: float) -> None:
    got, how = facts.FACTS[name]()
    assert got == value and how


def test_the_force_fact_fails_for_a_force_that_depends_on_the_action_or_its_sign(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv

    step = CartPoleEnv.step

    def uneven(self, action):  # action 0 pushes half as hard
        self.force_mag = self.force_mag / 2 if action == 0 else self.force_mag
        return step(self, action)

    monkeypatch.setattr(CartPoleEnv, "step", uneven)
    assert facts.FACTS["cartpole_fixed_force"]()[0] == 0.0


def test_a_gridworld_fact_fails_on_another_model(monkeypatch: pytest.MonkeyPatch) -> None:
    env = gym.make("rl687/GridWorld687-v0").unwrapped
    P, R = env.P.copy(), env.R.copy()
    P[6, 0, :] = P[6, 0, ::-1]  # one state-action's outcomes scrambled
    R[20] = -5.0
    fake = type("Fake", (), {"P": P, "R": R, "terminal": env.terminal})()
    monkeypatch.setattr(facts, "_gridworld", lambda: fake)
    assert str(facts.FACTS["gridworld_p_intended"]()[0]) == "nan"  # no longer one value
    assert facts.FACTS["gridworld_water_reward"]()[0] == -5.0


def test_the_run_time_fact_times_the_engine_and_can_return_either_answer() -> None:
    # orders 1 and 4 differ fourfold in their cost a step; each way round gives 1 and 0
    assert facts._sarsa_cartpole_order_time(1, (4,))()[0] == 1.0
    assert facts._sarsa_cartpole_order_time(4, (1,))()[0] == 0.0


def test_the_claims_of_the_definitions_are_judged_on_the_facts() -> None:
    claims = {c.id: c for c in load_claims()}

    def verdict(claim_id: str) -> str:
        return judge(claims[claim_id], lambda *a: None, {}, 5).verdict

    assert verdict("cartpole-actions") == "holds"
    assert verdict("gridworld-definition") == "holds"
    # gymnasium specifies no discount: "γ = 1 as specified in the MDP" does not hold
    assert verdict("cartpole-discount") == "does not hold"
    assert verdict("acrobot-discount") == "does not hold"
    # v and θ̇ are the study's chosen ranges, not judged; x and θ are the observation space's
    assert {
        f.text.split(":")[0] for f in judge(claims["cartpole-ranges"], None, {}, 5).readings[0][2]
    } == {
        "bound of x in the observation space",
        "bound of θ in the observation space",
    }
    # the textual claim of the 800 episodes is the study against itself
    assert verdict("sarsa-cartpole-episodes-800") == "inconsistent"
