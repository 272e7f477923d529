"""Batched environments: many independent copies of one environment stepped as arrays.

CartPole-v1, Acrobot-v1, MountainCar-v0 and the 687-GridWorld are re-expressed as compiled
array code whose arithmetic is gymnasium's own, operation for operation
(``tests/envs/test_batched.py`` steps them side by side with gymnasium from the
same states with the same actions), one module each; any other environment with
``Discrete`` actions runs through gymnasium's vector API (`BatchedGymVector`).
Their interface, and the functions the compiled loops step them by, are in
`rl687.envs.batched.base`.

Adding a native environment is a module with its `NativeBatch` subclass (its
``Arrays`` and ``kernels``), and its line in `NATIVE`; from outside
the package, `register`. An observation its declaration offers besides
gymnasium's runs through the vector API unless the native batch has a view of it
(`NativeBatch.views`: Acrobot's state, `BatchedAcrobotState`). What the layers
above ask of an environment besides its dynamics (its names, basis bounds, return
range, other observations) is its declaration, `rl687.envs.specs`.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rl687.envs.batched.acrobot import BatchedAcrobot, BatchedAcrobotState
from rl687.envs.batched.base import (
    BatchedEnv,
    Kernels,
    NativeBatch,
    observe_native,
    reset_native,
    step_native,
)
from rl687.envs.batched.cartpole import BatchedCartPole
from rl687.envs.batched.gridworld import BatchedGridWorld
from rl687.envs.batched.gym_vector import BatchedGymVector
from rl687.envs.batched.mountain_car import BatchedMountainCar
from rl687.envs.observed import Observed

#: The natively batched environments, by the gymnasium entry point of the environment each batches.
NATIVE: dict[str, type[NativeBatch]] = {
    cls.entry_point(): cls
    for cls in (
        BatchedCartPole,
        BatchedAcrobot,
        BatchedMountainCar,
        BatchedGridWorld,
    )
}


def register(cls: type[NativeBatch]) -> type[NativeBatch]:
    """Make ``cls`` the batched version of the environments of its ``env_class``'s entry point.

    Returns ``cls``, so that it can decorate the class.
    """
    if not (isinstance(cls, type) and issubclass(cls, NativeBatch) and "Arrays" in vars(cls)):
        raise TypeError(f"cls must be a NativeBatch subclass with Arrays of its own; got {cls!r}")
    NATIVE[cls.entry_point()] = cls
    return cls


def native_class(env_id: str) -> type[NativeBatch] | None:
    """The batched class for ``env_id`` (None if it runs through the vector API).

    Any id registered with one of the entry points of `NATIVE` and no extra
    arguments qualifies, with its own time limit (CartPole-v0's 200 steps, say).
    """
    spec = gym.spec(env_id)
    return None if spec.kwargs else NATIVE.get(spec.entry_point)


def make_batched(env_id: str, env_seeds: list[int], view=None) -> BatchedEnv:
    """Return the batched version of ``env_id`` with lane i's env stream seeded by env_seeds[i].

    A lane's generator is ``np.random.default_rng(seed)``: the generator that
    gymnasium's ``env.reset(seed=seed)`` gives the env itself. With ``view``, one of
    the observations its declaration offers (`rl687.envs.specs.Observation`), the
    batch observes that: natively if its native batch has a view of that name
    (`NativeBatch.views`), else through gymnasium's vector API and the view's wrapper.

    Examples
    --------
    >>> from rl687.envs.batched import make_batched
    >>> with make_batched("CartPole-v1", [0, 1, 2]) as env:
    ...     env
    ...     env.reset_lanes([0, 1, 2]).shape
    BatchedCartPole('CartPole-v1', n_lanes=3)
    (3, 4)
    >>> env
    BatchedCartPole('CartPole-v1', n_lanes=3, closed)

    Acrobot observed by its state, (θ₁, θ₂, θ̇₁, θ̇₂):

    >>> from rl687.envs import specs
    >>> state = specs.get("Acrobot-v1").observation("state")
    >>> with make_batched("Acrobot-v1", [0, 1], state) as env:
    ...     env, env.reset_lanes([0, 1]).shape, env.single_observation_space.shape
    (BatchedAcrobotState('Acrobot-v1', n_lanes=2), (2, 4), (4,))

    Any other environment runs through gymnasium's vector API:

    >>> fallback = make_batched("CliffWalking-v1", [0, 1])
    >>> fallback
    BatchedGymVector('CliffWalking-v1', n_lanes=2)
    >>> fallback.close()
    """
    cls = native_class(env_id)
    if cls is not None and view is not None:
        cls = cls.views.get(view.name)
    if cls is None:
        return BatchedGymVector(env_id, env_seeds, view)
    steps = gym.spec(env_id).max_episode_steps
    batch = cls([np.random.default_rng(s) for s in env_seeds], steps)
    batch.env_id = env_id
    if view is not None:
        batch.single_observation_space = Observed.space_of(view)
    return batch


__all__ = [
    "NATIVE",
    "BatchedAcrobot",
    "BatchedAcrobotState",
    "BatchedCartPole",
    "BatchedEnv",
    "BatchedGridWorld",
    "BatchedGymVector",
    "BatchedMountainCar",
    "Kernels",
    "NativeBatch",
    "make_batched",
    "native_class",
    "observe_native",
    "register",
    "reset_native",
    "step_native",
]
