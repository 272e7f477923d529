# The toy study's two claims on CartPole, judged by the audit's machinery; the fields
# are those of rl687/study/cmpsci687/claims.yml.
claims:
  - id: toy-returns-positive
    section: "1 The base setting"
    says: "a CartPole episode never returns less than 0"
    page: sarsa_cartpole
    figure: base_reward
    parts:
      - {setting: sarsa_cartpole, measure: mean_return, rule: {at_least: 0}, label: "the base setting"}
    why: "CartPole pays +1 a step, so every return is the episode's length."

  - id: toy-alpha-capped
    section: "1 The step size, fig. 2"
    says: "with α = 0.01 no episode returns more than the time limit of 500"
    page: sarsa_cartpole
    figure: alpha_reward
    parts:
      - {setting: sarsa_cartpole, change: {alpha: 0.01}, measure: max_return, rule: {at_most: 500}, label: "α = 0.01"}
