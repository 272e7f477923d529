"""The arithmetic on the weights of a step of one-step actor-critic, alone: the learning bound.

`rl687.bench.bound` sets the engine against the least any implementation of the same
arithmetic can cost: the environment and features (its floor), plus this, the critic's
and the actor's updates of every step (§13.5, p. 332) on arrays of the lanes' shape,
with no environment, no features and no bookkeeping.
"""

from __future__ import annotations

import numpy as np

from rl687.numerics.formulas import add_scaled_dots, dot
from rl687.numerics.jit import borrowed, compiled


@compiled
def learning_run(w, theta, phi, phi_next, sizes, after, repeats):
    """The arithmetic of ``repeats`` steps of one-step actor-critic in every lane, alone.

    Per lane and step: v̂(S′, w) = w·φ(S′) for δ, then the update of w and of
    every θ_a with the values at S′ the next step needs (v̂(S′, w) and the
    preferences θ_a·φ(S′)), in the engine's one pass (`add_scaled_dots`).
    """
    w, theta, phi, phi_next, sizes, after = borrowed((w, theta, phi, phi_next, sizes, after))
    total = 0.0
    for _ in range(repeats):
        for i in range(w.shape[0]):
            total += dot(w[i], phi_next[i])
            add_scaled_dots(w[i], theta[i], sizes, phi[i], phi_next[i], after)
            total += after[0]
    return total


def learning_args(config, L: int, F: int, n_actions: int, rng: np.random.Generator) -> tuple:
    """`learning_run`'s arrays for ``L`` lanes of ``F`` features: random, with tiny step sizes."""
    phi, phi_next = rng.random((L, F)), rng.random((L, F))
    sizes, after = np.full(1 + n_actions, 1e-12), np.empty(1 + n_actions)
    return (rng.random((L, F)), rng.random((L, n_actions, F)), phi, phi_next, sizes, after)
