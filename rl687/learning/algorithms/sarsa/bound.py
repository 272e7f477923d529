"""The arithmetic on the weights of a step of n-step SARSA, alone: the benchmark's learning bound.

`rl687.bench.bound` sets the engine against the least any implementation of the same
arithmetic can cost: the environment and features (its floor), plus this, the dot
products and update of every step (§10.2, p. 247) on arrays of the lanes' shape, with
no environment, no features and no bookkeeping.
"""

from __future__ import annotations

import numpy as np

from rl687.numerics.formulas import add_scaled, dot, q_values
from rl687.numerics.jit import borrowed, compiled


@compiled
def learning_run(w, phi, phi_next, gamma_powers, rewards, q, alpha, repeats):
    """The arithmetic of ``repeats`` steps of n-step SARSA in every lane, alone.

    Per lane and step: q̂(S′, ·, w) for every action (|A| dots), the n-step return
    G = Σ_k γ^k R_k + γ^n q̂, and w_A ← w_A + α [G − w_A·φ(S)] φ(S): one more
    dot and one update of F features. ``rewards`` are the n rewards of G.
    """
    w, phi, phi_next, gamma_powers, rewards, q, alpha = borrowed(
        (w, phi, phi_next, gamma_powers, rewards, q, alpha)
    )
    n = rewards.shape[0]
    total = 0.0
    for _ in range(repeats):
        for i in range(w.shape[0]):
            q_values(w[i], phi_next[i], q)
            G = 0.0
            for k in range(n):
                G += gamma_powers[k] * rewards[k]
            G = G + gamma_powers[n] * q[0]
            delta = G - dot(w[i, 0], phi[i])
            add_scaled(w[i, 0], delta, alpha, phi[i])
            total += delta
    return total


def learning_args(config, L: int, F: int, n_actions: int, rng: np.random.Generator) -> tuple:
    """`learning_run`'s arrays for ``L`` lanes of ``F`` features: random, with tiny step sizes."""
    phi, phi_next = rng.random((L, F)), rng.random((L, F))
    gamma_powers = config.gamma ** np.arange(config.n + 1)
    rewards, q, alpha = rng.random(config.n), np.empty(n_actions), np.array([1e-12])
    return (rng.random((L, n_actions, F)), phi, phi_next, gamma_powers, rewards, q, alpha)
