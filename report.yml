# The executions that make up the report: `rl687 report` runs each notebook with
# papermill into book/_generated/<name>.ipynb, then builds the book.
#
#   name        the output's file stem (the pages _toc.yml lists)
#   notebook    the source notebook, stored without outputs
#   parameters  values for the notebook's `parameters` cell (the rest keep its defaults)
#   after       executions to finish first (optional): the comparison reuses their
#               cached runs instead of computing the same ones at the same time
#
# `rl687 report --set KEY=VALUE` overrides KEY in every execution whose notebook has
# it, e.g. `--set runs=10` or `--set episodes=50` for a quick look.

# The settings the study chose, shared (YAML anchors) by the algorithm pages and the
# comparison, so that both ask for exactly the same runs.
settings:
  sarsa_cartpole: &sarsa_cartpole
    alpha: 0.001
    n: 8
    order: 2
    epsilon: 0.9
    epsilon_decay: 0.1
    decay_every: 50
    gamma: 1.0
    episodes: 500
  sarsa_acrobot: &sarsa_acrobot
    alpha: 0.001
    n: 8
    order: 1
    epsilon: 0.1
    epsilon_decay: 0.0
    decay_every: 50
    gamma: 1.0
    episodes: 1000
  sarsa_gridworld: &sarsa_gridworld
    alpha: 0.001
    n: 8
    order: 1
    epsilon: 0.9
    epsilon_decay: 0.1
    decay_every: 50
    gamma: 0.9
    episodes: 500
  ac_cartpole: &ac_cartpole
    alpha_w: 0.01
    alpha_theta: 0.01
    sigma: 1.0
    order: 1
    gamma: 1.0
    episodes: 600
  ac_acrobot: &ac_acrobot
    alpha_w: 0.001
    alpha_theta: 0.001
    sigma: 1.0
    order: 1
    gamma: 1.0
    episodes: 1000
  ac_gridworld: &ac_gridworld
    alpha_w: 0.001
    alpha_theta: 0.001
    sigma: 1.0
    order: 1
    gamma: 0.9
    episodes: 1000

executions:
  # Started in this order as cores come free (an `after:` entry waits for those it
  # names), so the longest executions come first and the short ones fill in.
  - name: ac_acrobot
    notebook: notebooks/actor_critic.ipynb
    parameters:
      env_id: Acrobot-v1
      <<: *ac_acrobot
      runs: 5
      seed: 0
      alpha_pairs: [[0.0001, 0.0001], [0.001, 0.001], [0.01, 0.01], [0.1, 0.1], [8.0, 8.0]]
      # Described, never plotted.
      orders: [1, 3]
      target: -100
      curves: [reward, learning]
      figures:
        base_reward: 24
        base_learning: 25
        alpha_reward: 26

  - name: sarsa_acrobot
    notebook: notebooks/sarsa.ipynb
    parameters:
      env_id: Acrobot-v1
      <<: *sarsa_acrobot
      runs: 5
      seed: 0
      alphas: [0.0001, 0.001, 0.01, 0.1, 1.0]
      ns: [1, 2, 4, 8]
      orders: [1, 2, 3, 4]
      sensitivity_episodes: 100
      # "Near optimal (-100)", in the study's words.
      target: -100
      curves: [reward, learning]
      figures:
        base_reward: 8
        base_learning: 9
        alpha_reward: 10
        alpha_learning: 11
        n_reward: 12
        n_learning: 13

  - name: sarsa_cartpole
    notebook: notebooks/sarsa.ipynb
    parameters:
      env_id: CartPole-v1
      <<: *sarsa_cartpole
      runs: 5
      seed: 0
      # The text names 0.1 as well as the four values of its list.
      alphas: [0.0001, 0.001, 0.01, 0.1, 1.0]
      ns: [1, 2, 4, 8]
      # Described, never plotted.
      orders: [1, 2, 3, 4]
      sensitivity_episodes: 100
      target: 500
      curves: [reward, learning]
      figures:
        base_reward: 2
        base_learning: 3
        alpha_reward: 4
        alpha_learning: 5
        n_reward: 6
        n_learning: 7

  - name: ac_gridworld
    notebook: notebooks/actor_critic.ipynb
    parameters:
      env_id: rl687/GridWorld687-v0
      <<: *ac_gridworld
      runs: 5
      seed: 0
      # The study's lists are garbled; alpha_w and alpha_theta paired element by element.
      alpha_pairs: [[0.0001, 0.001], [0.001, 0.01], [0.01, 0.8], [0.1, 8.0]]
      orders: []
      target: null
      curves: [reward, cumulative]
      figures:
        base_reward: 27
        base_cumulative: 28
        alpha_reward: 29

  - name: ac_cartpole
    notebook: notebooks/actor_critic.ipynb
    parameters:
      env_id: CartPole-v1
      <<: *ac_cartpole
      runs: 5
      seed: 0
      alpha_pairs: [[0.001, 0.001], [0.01, 0.01], [0.8, 0.8], [8.0, 8.0]]
      orders: [1, 3, 5, 10]
      target: 500
      curves: [reward, learning]
      figures:
        base_reward: 19
        base_learning: 20
        alpha_reward: 21
        order_reward: 22
        order_learning: 23

  - name: sarsa_gridworld
    notebook: notebooks/sarsa.ipynb
    parameters:
      env_id: rl687/GridWorld687-v0
      <<: *sarsa_gridworld
      runs: 5
      seed: 0
      # Figs. 14-15 are alpha = 0.001 (the base setting), figs. 16-17 alpha = 0.01.
      alphas: [0.001, 0.01]
      # Described (n = 1, 2 "no reward above 0"), never plotted.
      ns: [1, 2, 4, 8]
      orders: []
      sensitivity_episodes: 100
      target: null
      curves: [reward, cumulative]
      figures:
        base_reward: 14
        base_cumulative: 15
        alpha_reward: 14 and 16
        alpha_cumulative: 15 and 17

  - name: gridworld_dp
    notebook: notebooks/gridworld_dp.ipynb
    parameters:
      gamma: 0.9

  - name: comparison
    notebook: notebooks/comparison.ipynb
    after: [sarsa_cartpole, sarsa_acrobot, sarsa_gridworld, ac_cartpole, ac_acrobot, ac_gridworld]
    parameters:
      envs: [CartPole-v1, Acrobot-v1, rl687/GridWorld687-v0]
      sarsa:
        CartPole-v1: *sarsa_cartpole
        Acrobot-v1: *sarsa_acrobot
        rl687/GridWorld687-v0: *sarsa_gridworld
      actor_critic:
        CartPole-v1: *ac_cartpole
        Acrobot-v1: *ac_acrobot
        rl687/GridWorld687-v0: *ac_gridworld
      runs: 5
      seed: 0
      last: 100

  - name: audit
    notebook: notebooks/audit.ipynb
    after: [sarsa_cartpole, sarsa_acrobot, sarsa_gridworld, ac_cartpole, ac_acrobot, ac_gridworld]
    parameters:
      settings:
        sarsa_cartpole: *sarsa_cartpole
        sarsa_acrobot: *sarsa_acrobot
        sarsa_gridworld: *sarsa_gridworld
        ac_cartpole: *ac_cartpole
        ac_acrobot: *ac_acrobot
        ac_gridworld: *ac_gridworld
      runs: 5
      seed: 0

  # Timings, so it runs last, alone.
  - name: performance
    notebook: notebooks/performance.ipynb
    after: [gridworld_dp, sarsa_cartpole, sarsa_acrobot, sarsa_gridworld, ac_cartpole, ac_acrobot,
            ac_gridworld, comparison, audit]
    parameters:
      quick: true
