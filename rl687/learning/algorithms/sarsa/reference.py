"""Episodic semi-gradient n-step SARSA, one run, as Sutton & Barto (2018, §10.2, p. 247) give it.

With q̂(s, a, w) = w_a·φ(s), ∇q̂(S_τ, A_τ, w) is φ(S_τ) in the block of A_τ, and
the update at time τ = t − n + 1 is

    G ← Σ_{i=τ+1}^{min(τ+n, T)} γ^{i−τ−1} R_i  (+ γ^n q̂(S_{τ+n}, A_{τ+n}, w) if τ + n < T)
    w_{A_τ} ← w_{A_τ} + α [G − q̂(S_τ, A_τ, w)] φ(S_τ).

An episode cut by the time limit is not terminal: the return of the last τ's is
completed with γ^{T−τ} q̂(S_T, A_T, w), A_T chosen ε-greedily in S_T.
"""

from __future__ import annotations

import math

import numpy as np

from rl687.learning.algorithms.sarsa.config import SarsaConfig
from rl687.learning.episodes import Episodes, setup
from rl687.numerics.formulas import (
    diverged,
    dot,
    epsilon_at,
    epsilon_greedy_action,
    n_step_return,
    q_values,
    semi_gradient_update,
)
from rl687.numerics.rng import lane_seeds


def sarsa_reference(config: SarsaConfig, run: int = 0, env=None) -> Episodes:
    """Run n-step SARSA for ``config.episodes`` episodes against the gymnasium env.

    ``env``, if given, is the environment to run in instead of ``gym.make(config.env_id)``.
    """
    env, features, alpha = setup(config, config.alpha, env)
    agent_seed, env_seed = lane_seeds(config.seed, run)
    rng = np.random.default_rng(agent_seed)
    n, gamma = config.n, config.gamma
    gamma_powers = gamma ** np.arange(n + 1, dtype=float)
    w = np.zeros((env.action_space.n, features.n_features))
    out = Episodes.empty(config.episodes)

    q = np.empty(env.action_space.n)
    random_ties = config.ties == "random"

    def policy(phi: np.ndarray, epsilon: float) -> int:
        u = rng.random(2)
        return int(epsilon_greedy_action(q_values(w, phi, q), u[0], u[1], epsilon, random_ties))

    # all store and access operations can take their index mod n + 1
    S, A, R = [None] * (n + 1), [0] * (n + 1), np.zeros(n + 1)
    for episode in range(config.episodes):
        epsilon = epsilon_at(
            episode, config.epsilon, config.epsilon_decay, config.decay_every, config.epsilon_min
        )
        obs, _ = env.reset(seed=env_seed if episode == 0 else None)
        S[0] = features(obs)
        A[0] = policy(S[0], epsilon)
        T, terminated, G0 = math.inf, False, 0.0
        t = 0
        while True:
            if t < T:
                obs, reward, terminated, truncated, _ = env.step(A[t % (n + 1)])
                R[(t + 1) % (n + 1)] = float(reward)
                S[(t + 1) % (n + 1)] = features(obs)
                G0 += reward
                if terminated or truncated:
                    T = t + 1
                if not terminated:
                    A[(t + 1) % (n + 1)] = policy(S[(t + 1) % (n + 1)], epsilon)
            tau = t - n + 1
            if tau >= 0:
                end = min(tau + n, T)
                bootstrap = not (end == T and terminated)
                b = end % (n + 1)
                q_end = dot(w[A[b]], S[b]) if bootstrap else 0.0
                G = n_step_return(R, tau % (n + 1), end - tau, gamma_powers, bootstrap, q_end)
                phi, a = S[tau % (n + 1)], A[tau % (n + 1)]
                delta = G - dot(w[a], phi)
                if diverged(delta):
                    out.mark_diverged(episode)
                    out.weights = {"w": w}
                    return out
                semi_gradient_update(w[a], delta, alpha, phi)
            if tau == T - 1:
                break
            t += 1
        out.returns[episode], out.lengths[episode] = G0, T
    out.weights = {"w": w}
    return out
