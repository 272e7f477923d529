"""Episodic semi-gradient Sarsa(λ), one run, after Sutton & Barto (2018, §12.7, p. 305).

With q̂(s, a, w) = w_a·φ(s) and an accumulating trace z (the shape of w, zero at
the start of each episode), each step from S, A, having observed R and S′ and
chosen A′ ε-greedily in S′, is

    z ← γλ z + ∇q̂(S, A, w)                       (φ(S) added to the block of A)
    δ ← R + γ q̂(S′, A′, w) − q̂(S, A, w)           (q̂(S′, ·, w) = 0 if S′ is terminal)
    w ← w + α δ z.

This is the book's semi-gradient TD(λ) of §12.2 with action values, which its box
of §12.7 writes for binary features. An episode cut by the time limit is not
terminal: its last step bootstraps from q̂(S′, A′, w), A′ chosen as at any other
step. With ``alpha_scaling``, α is a vector of per-feature step sizes α / ‖c_i‖.

λ = 0 is one-step SARSA, and this loop then computes what
`rl687.learning.algorithms.sarsa.reference.sarsa_reference` computes with n = 1, bit for
bit: z ← 0 · z + ∇q̂ leaves φ(S) in the block of A and ±0 elsewhere, so the
update adds (α δ) φ(S) to w_A by the very operations of n-step SARSA's
`semi_gradient_update` and adds ±0 (no change) to the other blocks; δ is summed
in the same order, (R + γ q̂(S′, A′, w)) − q̂(S, A, w) (`td_error`; n-step
SARSA's G_{t:t+1} = 0 + R + γ q̂(S′, A′, w) is the same number), with the same
weights; and the agent's generator gives the same two uniforms per decision, A′
drawn at a cut episode's end too.
"""

from __future__ import annotations

import numpy as np

from rl687.learning.algorithms.sarsa_lambda.config import SarsaLambdaConfig
from rl687.learning.algorithms.sarsa_lambda.traces import accumulate_trace, traced_update
from rl687.learning.episodes import Episodes, setup
from rl687.numerics.formulas import (
    diverged,
    dot,
    epsilon_at,
    epsilon_greedy,
    linear_values,
    td_error,
)
from rl687.numerics.rng import lane_seeds


def sarsa_lambda_reference(config: SarsaLambdaConfig, run: int = 0, env=None) -> Episodes:
    """Run Sarsa(λ) for ``config.episodes`` episodes against the gymnasium env.

    ``env``, if given, is the environment to run in instead of ``gym.make(config.env_id)``.
    """
    env, features, alpha = setup(config, config.alpha, env)
    agent_seed, env_seed = lane_seeds(config.seed, run)
    rng = np.random.default_rng(agent_seed)
    gamma, decay = config.gamma, config.gamma * config.lam
    w = np.zeros((env.action_space.n, features.n_features))
    z = np.zeros_like(w)
    out = Episodes.empty(config.episodes)

    random_ties = config.ties == "random"

    def policy(q: np.ndarray, epsilon: float) -> int:
        return int(epsilon_greedy(q, rng.random(2), epsilon, random_ties))

    for episode in range(config.episodes):
        epsilon = epsilon_at(
            episode, config.epsilon, config.epsilon_decay, config.decay_every, config.epsilon_min
        )
        obs, _ = env.reset(seed=env_seed if episode == 0 else None)
        phi = features(obs)
        A = policy(linear_values(w, phi), epsilon)
        z[:] = 0.0
        G0, t = 0.0, 0
        while True:
            obs, R, terminated, truncated, _ = env.step(A)
            phi_next = features(obs)
            G0 += R
            t += 1
            # With λ = 0 the next lines are one-step SARSA's update, operation for operation:
            # z is φ(S) in block A and ±0 elsewhere, so w_A gets (α δ) φ(S) (see above).
            accumulate_trace(z, decay, A, phi)
            q_next = 0.0
            if not terminated:
                q = linear_values(w, phi_next)
                A_next = policy(q, epsilon)
                q_next = q[A_next]
            delta = td_error(float(R), gamma, q_next, dot(w[A], phi))
            if diverged(delta):
                out.mark_diverged(episode)
                out.weights = {"w": w}
                return out
            traced_update(w, delta, alpha, z)
            if terminated or truncated:
                break
            phi, A = phi_next, A_next
        out.returns[episode], out.lengths[episode] = G0, t
    out.weights = {"w": w}
    return out
