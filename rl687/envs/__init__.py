"""Environments: the 687-GridWorld as a gymnasium environment."""

from rl687.envs.gridworld import GridWorld687Env

__all__ = ["GridWorld687Env"]
