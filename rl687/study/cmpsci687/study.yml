# The study's settings: for each algorithm on each environment, the setting it settled
# on, the sweeps it ran around it, and the number of each of its figures. The report's
# pages, the comparison and the audit all read them from here; a notebook's parameter
# left at None takes its value from here for the page's env_id.
#
#   key       the setting's short name, as the claims and the report's page names give it
#   setting   the hyperparameters of the base setting (the fields of rl687.learning.config)
#   runs      independent runs per setting (the study's 5)
#   sweeps    values tried around the base setting, one hyperparameter at a time:
#             alphas, ns, orders (SARSA); alpha_pairs ([α_w, α_θ]), orders (actor-critic);
#             lams (Sarsa(λ), not the study's)
#   target    a return worth reaching, for the tables (null: none)
#   curves    the curves the study drew of each section
#   figures   the study's figure number of each plot, <section>_<curve>

# The two algorithms the comparison page sets side by side, in its order.
compared: [sarsa, actor-critic]

sarsa:
  CartPole-v1:
    key: sarsa_cartpole
    setting: {alpha: 0.001, n: 8, order: 2, epsilon: 0.9, epsilon_decay: 0.1, decay_every: 50, gamma: 1.0, episodes: 500}
    sweeps:
      # the text names 0.1 as well as the four values of its list
      alphas: [0.0001, 0.001, 0.01, 0.1, 1.0]
      ns: [1, 2, 4, 8]
      # described, never plotted
      orders: [1, 2, 3, 4]
    sensitivity_episodes: 100
    target: 500
    curves: [reward, learning]
    figures: {base_reward: 2, base_learning: 3, alpha_reward: 4, alpha_learning: 5, n_reward: 6, n_learning: 7}
  Acrobot-v1:
    key: sarsa_acrobot
    # ε = 0.1 as in the study's final list and figures (its first item says 0.9)
    setting: {alpha: 0.001, n: 8, order: 1, epsilon: 0.1, epsilon_decay: 0.0, decay_every: 50, gamma: 1.0, episodes: 1000}
    sweeps:
      alphas: [0.0001, 0.001, 0.01, 0.1, 1.0]
      ns: [1, 2, 4, 8]
      orders: [1, 2, 3, 4]
    sensitivity_episodes: 100
    # "near optimal (-100)", in the study's words
    target: -100
    curves: [reward, learning]
    figures: {base_reward: 8, base_learning: 9, alpha_reward: 10, alpha_learning: 11, n_reward: 12, n_learning: 13}
  rl687/GridWorld687-v0:
    key: sarsa_gridworld
    setting: {alpha: 0.001, n: 8, order: 1, epsilon: 0.9, epsilon_decay: 0.1, decay_every: 50, gamma: 0.9, episodes: 500}
    sweeps:
      # figs. 14-15 are α = 0.001 (the base setting), figs. 16-17 α = 0.01
      alphas: [0.001, 0.01]
      # described (n = 1, 2 "no reward above 0"), never plotted
      ns: [1, 2, 4, 8]
      orders: []
    sensitivity_episodes: 100
    target: null
    curves: [reward, cumulative]
    figures: {base_reward: 14, base_cumulative: 15, alpha_reward: 14 and 16, alpha_cumulative: 15 and 17}

actor-critic:
  CartPole-v1:
    key: ac_cartpole
    setting: {alpha_w: 0.01, alpha_theta: 0.01, sigma: 1.0, order: 1, gamma: 1.0, episodes: 600}
    sweeps:
      alpha_pairs: [[0.001, 0.001], [0.01, 0.01], [0.8, 0.8], [8.0, 8.0]]
      orders: [1, 3, 5, 10]
    target: 500
    curves: [reward, learning]
    figures: {base_reward: 19, base_learning: 20, alpha_reward: 21, order_reward: 22, order_learning: 23}
  Acrobot-v1:
    key: ac_acrobot
    setting: {alpha_w: 0.001, alpha_theta: 0.001, sigma: 1.0, order: 1, gamma: 1.0, episodes: 1000}
    sweeps:
      alpha_pairs: [[0.0001, 0.0001], [0.001, 0.001], [0.01, 0.01], [0.1, 0.1], [8.0, 8.0]]
      # described, never plotted
      orders: [1, 3]
    target: -100
    curves: [reward, learning]
    figures: {base_reward: 24, base_learning: 25, alpha_reward: 26}
  rl687/GridWorld687-v0:
    key: ac_gridworld
    setting: {alpha_w: 0.001, alpha_theta: 0.001, sigma: 1.0, order: 1, gamma: 0.9, episodes: 1000}
    sweeps:
      # The study's two lists are garbled ({.0001, .001, .01, .0} for α_w, {.001, .01, .8, 8}
      # for α_θ); each is run against the other's base value 0.001, one at a time.
      alpha_pairs: [[0.0001, 0.001], [0.001, 0.001], [0.01, 0.001], [0.1, 0.001], [0.001, 0.01], [0.001, 0.8], [0.001, 8.0]]
      orders: []
    target: null
    curves: [reward, cumulative]
    figures: {base_reward: 27, base_cumulative: 28, alpha_reward: 29}

# Not the study's: Sarsa(λ) with accumulating traces (Sutton & Barto §12.7), which the study
# did not run, at n-step SARSA's setting of each environment above with n replaced by λ
# (tests/learning/test_sarsa_lambda.py keeps the two the same). Its page sweeps λ over `lams`.
sarsa-lambda:
  CartPole-v1:
    key: sarsa_lambda_cartpole
    setting: {alpha: 0.001, lam: 0.9, order: 2, epsilon: 0.9, epsilon_decay: 0.1, decay_every: 50, gamma: 1.0, episodes: 500}
    sweeps:
      lams: [0.0, 0.5, 0.8, 0.9, 0.95, 1.0]
    target: 500
  Acrobot-v1:
    key: sarsa_lambda_acrobot
    setting: {alpha: 0.001, lam: 0.9, order: 1, epsilon: 0.1, epsilon_decay: 0.0, decay_every: 50, gamma: 1.0, episodes: 1000}
    sweeps:
      lams: [0.0, 0.5, 0.8, 0.9, 0.95, 1.0]
    target: -100
  rl687/GridWorld687-v0:
    key: sarsa_lambda_gridworld
    setting: {alpha: 0.001, lam: 0.9, order: 1, epsilon: 0.9, epsilon_decay: 0.1, decay_every: 50, gamma: 0.9, episodes: 500}
    sweeps:
      lams: [0.0, 0.5, 0.8, 0.9, 0.95, 1.0]
    target: null
