"""Environments: the 687-GridWorld, registered with gymnasium as ``rl687/GridWorld687-v0``.

Registration is here, beside the environment, as gymnasium registers its own in
``gymnasium/envs/__init__.py``; importing this package (or anything that runs
an environment) makes the id known to ``gymnasium.make``. ``import rl687`` has
this package imported as soon as gymnasium is (`rl687`), so that

>>> import rl687, gymnasium
>>> env = gymnasium.make("rl687/GridWorld687-v0")
>>> env.spec.max_episode_steps
500
"""

from gymnasium.envs.registration import register, registry

GRIDWORLD_ID = "rl687/GridWorld687-v0"

if GRIDWORLD_ID not in registry:
    register(
        id=GRIDWORLD_ID,
        entry_point="rl687.envs.gridworld:GridWorld687Env",
        max_episode_steps=500,
    )

from rl687.envs.gridworld import GridWorld687Env  # noqa: E402

__all__ = ["GRIDWORLD_ID", "GridWorld687Env"]
