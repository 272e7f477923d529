"""Action selection and the small update formulas shared by the reference loops and the engine.

Every function works on arrays with any leading (lane) axes, so the single-run
reference loops and the batched engine compute each number with the same
floating-point operations in the same order. Reductions use numpy's pairwise
``sum`` along the last axis, never BLAS, whose summation order depends on the CPU:
that is what makes a result the same bit for bit on any machine.

Randomness comes in as uniforms drawn by the caller from the lane's generator:
ε-greedy takes two per decision, the softmax policy one.
"""

from __future__ import annotations

import numpy as np

#: A TD error larger than this (or not finite) marks the run as diverged.
DIVERGENCE_THRESHOLD = 1e6


def lane_seeds(seed: int, run: int) -> tuple[int, int]:
    """Return the (agent, environment) seeds of run ``run`` under base seed ``seed``.

    Both come from ``SeedSequence(seed, spawn_key=(run,))``, so runs are
    independent streams and a run's numbers do not depend on any other run.
    """
    agent, env = np.random.SeedSequence(seed, spawn_key=(run,)).generate_state(2, np.uint32)
    return int(agent), int(env)


def epsilon_at(episode, epsilon, decay, every, floor):
    """ε in episode ``episode`` (from 0): max(floor, ε₀ − decay · ⌊episode / every⌋)."""
    return np.maximum(floor, epsilon - decay * (episode // every))


def linear_values(w: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Linear values w·φ along the last axis: q̂(s, ·, w) for w of shape (..., |A|, d)."""
    return np.add.reduce(w * phi[..., None, :] if w.ndim > phi.ndim else w * phi, axis=-1)


def epsilon_greedy(q: np.ndarray, u: np.ndarray, epsilon) -> np.ndarray:
    """ε-greedy action from q (..., |A|) and two uniforms u (..., 2).

    With probability ε (u₀ < ε) the action is ⌊u₁·|A|⌋, uniform over actions;
    otherwise argmax_a q(a), ties to the lowest index.
    """
    n_actions = q.shape[-1]
    explore = u[..., 0] < epsilon
    random_action = np.minimum((u[..., 1] * n_actions).astype(np.int64), n_actions - 1)
    return np.where(explore, random_action, np.argmax(q, axis=-1))


def softmax(h: np.ndarray, sigma) -> np.ndarray:
    """π(a|s) = exp(h_a / σ) / Σ_b exp(h_b / σ), computed from h − max h for stability."""
    sigma = np.asarray(sigma)[..., None]
    z = np.exp((h - np.max(h, axis=-1, keepdims=True)) / sigma)
    return z / np.sum(z, axis=-1, keepdims=True)


def sample_categorical(pi: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Invert the CDF: the first a with u < Σ_{b <= a} π(b) (the last action at worst)."""
    cdf = np.cumsum(pi, axis=-1)[..., :-1]
    return np.sum(np.asarray(u)[..., None] >= cdf, axis=-1)


def n_step_return(rewards: np.ndarray, gamma_powers: np.ndarray) -> np.ndarray:
    """G = Σ_{k=0}^{n−1} γ^k R_{τ+1+k} over a window of rewards (zeros past T).

    The terms are added in order, k = 0, 1, …, so a window padded with zeros to
    any width gives the same G, whatever n the other lanes of a batch use.
    """
    return np.cumsum(gamma_powers * rewards, axis=-1)[..., -1]


def actor_step(pi: np.ndarray, action, coef, sigma) -> np.ndarray:
    """The actor's step direction per action, c (e_A − π) / σ, for ∇ ln π = (e_A − π) φᵀ / σ.

    With c = α^θ-free factor I·δ, the actor update of one-step actor-critic is
    θ ← θ + [I δ (e_A − π) / σ] (α^θ ⊙ φ)ᵀ.
    """
    onehot = np.arange(pi.shape[-1]) == np.asarray(action)[..., None]
    return (np.asarray(coef)[..., None] * (onehot - pi)) / np.asarray(sigma)[..., None]
