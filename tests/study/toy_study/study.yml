# A toy study, to show that the library reads any study folder: n-step SARSA on
# CartPole-v1 for a few episodes, a base setting and one step-size sweep. The fields
# are those of rl687/study/cmpsci687/study.yml.
sarsa:
  CartPole-v1:
    key: sarsa_cartpole
    setting: {alpha: 0.001, n: 4, order: 1, epsilon: 0.5, epsilon_decay: 0.1, decay_every: 5, gamma: 1.0, episodes: 12}
    runs: 2
    sweeps:
      alphas: [0.001, 0.01]
      ns: []
      orders: []
    sensitivity_episodes: 0
    target: null
    curves: [reward]
    figures: {base_reward: 1, alpha_reward: 2}
