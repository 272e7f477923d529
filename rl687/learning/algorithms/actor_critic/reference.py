"""One-step actor-critic (episodic), one run, as Sutton & Barto (2018, §13.5, p. 332) give it.

Critic v̂(s, w) = w·φ(s); actor π(a|s, θ) ∝ exp(θ_a·φ(s) / σ), whose eligibility
vector is ∇ ln π(A|S, θ) = (e_A − ``π(·|S)``) φ(S)ᵀ / σ. Each step:

    δ ← R + γ v̂(S', w) − v̂(S, w)          (v̂(S', w) = 0 if S' is terminal)
    w ← w + α^w δ ∇v̂(S, w)
    θ ← θ + α^θ I δ ∇ ln π(A|S, θ)
    I ← γ I.

A state reached by the time limit is not terminal, so v̂(S', w) is kept there.
"""

from __future__ import annotations

import numpy as np

from rl687.learning.algorithms.actor_critic.config import ActorCriticConfig
from rl687.learning.episodes import Episodes, setup
from rl687.learning.features import step_sizes
from rl687.numerics.formulas import (
    actor_step,
    actor_update,
    diverged,
    dot,
    q_values,
    semi_gradient_update,
    softmax_action,
    td_error,
)
from rl687.numerics.rng import lane_seeds


def actor_critic_reference(config: ActorCriticConfig, run: int = 0, env=None) -> Episodes:
    """Run one-step actor-critic for ``config.episodes`` episodes against the gymnasium env.

    ``env``, if given, is the environment to run in instead of ``gym.make(config.env_id)``.
    """
    env, features, alpha_w = setup(config, config.alpha_w, env)
    alpha_theta = step_sizes(features, config.alpha_theta, config.alpha_scaling)
    agent_seed, env_seed = lane_seeds(config.seed, run)
    rng = np.random.default_rng(agent_seed)
    gamma, sigma = config.gamma, config.sigma
    w = np.zeros(features.n_features)
    theta = np.zeros((env.action_space.n, features.n_features))
    out = Episodes.empty(config.episodes)
    h, pi, steps = (np.empty(env.action_space.n) for _ in range(3))

    for episode in range(config.episodes):
        obs, _ = env.reset(seed=env_seed if episode == 0 else None)
        phi = features(obs)
        I, G0, t = 1.0, 0.0, 0
        while True:
            A = int(softmax_action(q_values(theta, phi, h), sigma, rng.random(), pi))
            obs, R, terminated, truncated, _ = env.step(A)
            phi_next = features(obs)
            v_next = 0.0 if terminated else dot(w, phi_next)
            delta = td_error(R, gamma, v_next, dot(w, phi))
            if diverged(delta):
                out.mark_diverged(episode)
                out.weights = {"w": w, "theta": theta}
                return out
            semi_gradient_update(w, delta, alpha_w, phi)
            actor_update(theta, actor_step(pi, A, I * delta, sigma, steps), alpha_theta, phi)
            I = gamma * I
            phi = phi_next
            G0 += R
            t += 1
            if terminated or truncated:
                break
        out.returns[episode], out.lengths[episode] = G0, t
    out.weights = {"w": w, "theta": theta}
    return out
