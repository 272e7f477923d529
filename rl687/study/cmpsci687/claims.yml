# Every claim of the study that the audit judges, with how it is judged.
#
# A claim is judged on `parts`: learning runs of the study's settings, or facts of the
# environments themselves, measured exactly. A claim with `found` instead is one where
# the study's own text, pseudocode or captions disagree with each other: nothing
# measured can settle it, and its verdict is "inconsistent". A claim with `unmeasurable`
# instead is one about the study's own code or machine, which is not published with it:
# nothing run here can check it, its verdict is "not checkable", and it is counted apart
# (a claim about how long something takes is timed here instead, and says on what).
#
# Fields of a claim:
#   id        unique, lower case with hyphens
#   section   the study's section (and figure, where the claim is a caption's)
#   says      the study's words, quoted short or paraphrased faithfully (the page's paragraph
#             of the section, in paragraphs.yml, gives the study's report of it in full)
#   page      the report page whose runs the claim uses: a setting's key in study.yml
#   figure    the curve of that page that shows them: <section>_<curve>, e.g. alpha_reward;
#             the page's paragraph of <section> is the one the claim is a sentence of
#   parts     what must be true for the claim to hold; each part is judged on its own and
#             the claim holds when every part holds, is partly true when some hold and some
#             do not, does not hold when one fails and none holds, and is undecided otherwise
#   readings  where the sentence can be read more than one way: each reading gives the
#             measure (and its arguments) for every part that does not name its own; every
#             reading is judged, and the claim is partly true when they split
#   fixed     where one reading decides, why: the claim's own words that name it, quoted, or
#             the reading the audit gives every claim of its kind of quantity (below); with
#   judged    the index (from 0) of the reading that decides, whose verdict is the claim's;
#             the other readings are shown beside it and do not make the verdict "partly"
#   why       why the claim is read (and judged) this way
#   unmeasurable  instead of parts: why nothing here can check the claim
#   key       true for a claim the report's first page opens with, among its key findings
#
# A claim that a setting converges, or is the best, on an environment with an exact model
# (the GridWorld) also checks what it reached against the optimum: value_gap, the exact
# v*(s₀) − v_π(s₀) of the policy the runs learned, at most the environment's margin for a
# return (0.4 on the GridWorld, a tenth of v*(s₀) = 4.02).
#
# One reading per kind of quantity, used by every claim of that kind unless it says why not:
#   speed of learning   the episode from which the 10-episode mean stays at the target, less
#                       a tolerance (5 below CartPole's maximum 500; 50 below Acrobot's −100,
#                       which is no exact optimum) — converged_episode; reaching it once
#                       (first_reaching) is shown beside it
#   final performance   the mean return of the last 10% of episodes — final_mean; the mean
#                       over all episodes (mean_return, the area under the curve) beside it
#   learning at all     the last 10% of episodes beat the first 10% by at least 10% of the
#                       return range (50 on CartPole and Acrobot, 2 on the GridWorld)
#   stability           the spread of the return within a run's last 10% of episodes
#   sensitivity         the rules best / less / greater over a sweep, on the same readings
#
# Fields of a part:
#   fact      a name of rl687.study.cmpsci687.facts.FACTS: a number read off an environment, exactly;
#             or
#   setting   a key of the audit's `settings` (the study's setting of one algorithm on one
#             environment), changed by `change`
#   sweep     a sweep of the setting, as study.yml names it (alphas, ns, orders, alpha_pairs),
#             filtered by `where`; needed by the rules best / less / greater
#   measure   a name of rl687.study.measuring.MEASURES, with `args`; `k: null` means 10% of the episodes
#   rule      one of
#               {equals: x}            the (exact) value is x
#               {between: [lo, hi]}    the interval lies inside [lo, hi]
#               {at_least: x}          the interval lies at or above x
#               {at_most: x}           the interval lies at or below x
#               {best: value}          the value's setting beats every other one of the sweep
#                                      by more than the margin (partly: it ties the best
#                                      within the margin; does not hold: a rival beats it
#                                      by more than the margin)
#               {less: [values], than: [values]}, {greater: ...}
#                                      each setting of the first list is below (above) each
#                                      one of the second by more than the margin
#             A rule holds when the interval supports it, does not hold when the interval
#             contradicts it, and is undecided when the interval allows both. A time to a
#             target is judged on its Kaplan–Meier median (a run that never reaches it is
#             censored, never averaged); a comparison of times on the difference of the
#             medians, a comparison of other measures on the paired per-run differences.
#   label     how the part is written in the table
#
# margins: for each environment, the margin of practical equivalence of each kind of
# measure (rl687.study.measuring.Measure.kind): two settings whose difference lies within
# ± the margin are tied. A number is in the measure's units; {share: s, of: episodes} is
# s times the episodes of a run of the settings compared, {share: s, of: largest} s times
# the largest of the values compared. margin_reasons says why each is what it is.

margins:
  CartPole-v1: {return: 10, difference: 10, spread: 10, episode: {share: 0.02, of: episodes}, steps: {share: 0.02, of: largest}, fraction: 0.05, divergence: 0.05}
  Acrobot-v1: {return: 10, difference: 10, spread: 10, episode: {share: 0.02, of: episodes}, steps: {share: 0.02, of: largest}, fraction: 0.05, divergence: 0.05}
  rl687/GridWorld687-v0: {return: 0.4, difference: 0.4, spread: 0.4, episode: {share: 0.02, of: episodes}, steps: {share: 0.02, of: largest}, fraction: 0.05, divergence: 0.05}

# Why each margin is what it is, by kind of measure; the audit page prints them.
margin_reasons:
  return: >-
    2% of the range an episode's return takes: 10 of CartPole's 0 to 500 and of
    Acrobot's −500 to 0, 0.4 of the GridWorld's −10 (the water) to +10 (the goal)
  difference: "as a return: a difference of two returns is in the same units"
  spread: "as a return: a spread of returns is in the same units"
  episode: >-
    2% of the episodes a run has (10 of 500, 12 of 600, 20 of 1000): a time in
    episodes is judged against the length of the runs it is measured on
  steps: >-
    2% of the largest of the times compared: a time in actions spans orders of
    magnitude between settings, so a fixed number would be too tight for one and too
    loose for another
  fraction: "5 points of a share, which runs from 0 to 1"
  divergence: "5 points of the share of runs that diverged, which runs from 0 to 1"

claims:
  # -- the environments ------------------------------------------------------------------

  - id: acrobot-state
    section: "2.1 Acrobot"
    says: "the state is s = (θ₁, θ₂, θ̇₁, θ̇₂)"
    parts:
      - {label: "numbers in the state"}
    readings:
      - {label: "the observation, which the agent sees and the features are built on", fact: acrobot_observation_size, rule: {equals: 4}}
      - {label: "the simulator's internal state", fact: acrobot_internal_state_size, rule: {equals: 4}}
    why: >-
      Gymnasium's Acrobot-v1 keeps exactly (θ₁, θ₂, θ̇₁, θ̇₂) inside, but returns six numbers
      (cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂), on which the features are built and which
      §4.2 itself counts ((k + 1)^6 features for order 3): both readings are judged.

  - id: acrobot-actions
    section: "2.1 Acrobot"
    says: "the actions are a ∈ {0, 1, 2}, a torque on the actuated joint"
    parts:
      - {fact: acrobot_actions, rule: {equals: 3}, label: "actions"}

  - id: acrobot-rewards
    section: "2.1 Acrobot"
    says: "R_t = −1 on every step except the one into the terminal state, which pays 0"
    parts:
      - {fact: acrobot_step_reward, rule: {equals: -1}, label: "reward of a step that does not end the episode"}
      - {fact: acrobot_terminal_reward, rule: {equals: 0}, label: "reward of the step into the goal"}

  - id: acrobot-termination
    section: "2.1 Acrobot"
    says: "an episode ends when −cos θ₁ − cos(θ₁ + θ₂) > 1, or when it is longer than 500 steps"
    parts:
      - {fact: acrobot_goal_rule, rule: {equals: 1}, label: "ends exactly when −cos θ₁ − cos(θ₁ + θ₂) > 1"}
      - {fact: acrobot_time_limit, rule: {equals: 500}, label: "time limit (steps)"}

  - id: cartpole-rewards
    section: "2.2 CartPole"
    says: "R_t = −1 on every step except the one into the terminal state, which pays 0"
    parts:
      - {fact: cartpole_step_reward, rule: {equals: -1}, label: "reward of a step that does not end the episode"}
      - {fact: cartpole_terminal_reward, rule: {equals: 0}, label: "reward of the step that ends it"}

  - id: cartpole-termination
    section: "2.2 CartPole"
    says: "an episode ends when the pole is more than 12° from upright, the cart more than 2.4 from the centre, or after 500 steps"
    parts:
      - {fact: cartpole_angle_limit, rule: {equals: 12}, label: "pole angle limit (degrees)"}
      - {fact: cartpole_position_limit, rule: {equals: 2.4}, label: "cart position limit"}
      - {fact: cartpole_time_limit, rule: {equals: 500}, label: "time limit (steps)"}

  - id: cartpole-ranges
    section: "2.2 CartPole"
    says: "x ∈ [−4.8, 4.8] and θ ∈ [−0.418, 0.418]"
    parts:
      - {fact: cartpole_x_bound, rule: {equals: 4.8}, label: "bound of x in the observation space"}
      - {fact: cartpole_theta_bound, rule: {between: [0.418, 0.419]}, label: "bound of θ in the observation space"}
    why: >-
      The observation space bounds x and θ. The study's v ∈ [−4, 4] and θ̇ ∈ [−2.5, 2.5]
      are ranges it says it chose ("the ranges which was interpolated"), for gymnasium
      bounds neither: a choice, not a claim about the environment, so they are not judged
      (the features here scale v and θ̇ by the same ranges).

  - id: acrobot-order3-cost
    section: "4.2 Acrobot"
    says: "order 3 takes a lot longer to run than order 1: it has 4^6 features"
    parts:
      - {fact: acrobot_order3_time_ratio, rule: {at_least: 2}, label: "time of a step's features and action values, order 3 over order 1"}
    why: >-
      The sentence is about run time, so the audit times it: the work of a learning
      step (the Fourier features of an observation and the three actions' values), at
      order 3 and at order 1, on the same observations. "A lot longer" is read as at
      least twice as long.

  # -- the study's own code, which is not published with it ------------------------------

  - id: dynamics-gym
    section: "2.1 Acrobot, 2.2 CartPole"
    says: "the next state is determined using the Gym library"
    unmeasurable: >-
      What the study's program called cannot be seen. This report steps gymnasium's own
      CartPole-v1 and Acrobot-v1, its engine checked step for step against them.

  - id: sarsa-lists
    section: "3 n-step SARSA"
    says: "every state, action and reward encountered was stored in separate lists"
    unmeasurable: >-
      How the program stored an episode cannot be seen, and changes no number: n-step
      SARSA reads the last n + 1 steps wherever they are kept (here, a ring).

  - id: fourier-networks
    section: "4 One-step actor-critic"
    says: "the actor and critic networks are implemented using a Fourier series feature representation"
    unmeasurable: >-
      What the program's actor and critic were made of cannot be seen. Here both are
      linear in the Fourier cosine basis, as the study's pseudocode and text describe.

  # -- the study's text against itself --------------------------------------------------

  - id: actor-critic-delta
    section: "4 actor-critic"
    says: "δ = R + v̂(S, w) − γ v̂(S′, w)"
    found: >-
      The study's own pseudocode (its fig. 18, from Sutton & Barto §13.5) has
      δ = R + γ v̂(S′, w) − v̂(S, w); the printed formula swaps the two values.
      The pseudocode's form is the one implemented and run here.

  - id: acrobot-order3-features
    section: "4.2 Acrobot"
    says: "order 3 has (k + 1)^n = 4^6 features"
    found: >-
      True of the six numbers Acrobot-v1 observes, not of the four-number state
      that §2.1 describes.

  - id: sarsa-acrobot-epsilon
    section: "3.2 Acrobot"
    says: "ε = 0.9 (item 1), ε = 0.1 (item 7 and the figures)"
    found: "The figures' ε = 0.1 is used here."

  - id: sarsa-gridworld-settings
    section: "3.3 GridWorld"
    says: "the best setting is n = 1 and 1000 episodes; the curves use n = 8, 500 episodes and a discount of 1, the text 0.9"
    found: "The curves' n = 8 and 500 episodes are used here, with the MDP's γ = 0.9."

  - id: ac-gridworld-alpha-list
    section: "4.3 GridWorld"
    says: "α^w tried in [.0001, .001, .01, .0]"
    found: >-
      A step size of 0 learns nothing; the list is read as {0.0001, 0.001, 0.01, 0.1},
      each with α^θ = 0.001, and α^θ ∈ {0.001, 0.01, 0.8, 8} each with α^w = 0.001.

  - id: sarsa-cartpole-alpha-list
    section: "3.1 CartPole"
    says: "α tried in [0.0001, 0.001, 0.01, 1], and α = 0.1 reported on"
    found: "All five values are run here."

  - id: ac-cartpole-best-alpha-text-vs-caption
    section: "4.1 CartPole, fig. 21"
    says: "α = .01 converges fastest (text); α = .001 shows optimal behaviour (caption of fig. 21)"
    found: >-
      The text and the caption name different best step sizes; each is judged on the
      runs in its own row below.

  # -- n-step SARSA on CartPole ------------------------------------------------------------

  - id: sarsa-cartpole-order2-350
    section: "3.1 CartPole"
    says: "order 2 converges, reaching the optimal 500, at around 350 episodes"
    page: sarsa_cartpole
    figure: base_reward
    parts:
      - {setting: sarsa_cartpole, rule: {between: [300, 400]}, label: "order 2 (the base setting)"}
    readings:
      - {label: "first episode with return 500", measure: first_reaching, args: {target: 500}}
      - {label: "converged: the 10-episode mean stays at 495 or more from then on", measure: converged_episode, args: {target: 500, window: 10, tolerance: 5}}
      - {label: "settled: every later episode returns 500", measure: settled_episode, args: {target: 500}}
    fixed: >-
      the claim's words: "order 2 converges … at around 350 episodes": the time from which
      the curve stays at 500 (converged); reaching 500 once and every later episode at 500
      are shown beside it
    judged: 1
    key: true
    why: >-
      The study calls it "faster convergence (reaching optimal reward of 500) at around 350
      episodes": reaching 500 once, the curve levelling off at 500, and staying there are
      each a reading; "around" is read as within 50 episodes.

  - id: sarsa-cartpole-n1
    section: "3.1 CartPole"
    says: "n = 1 does not get a reward of more than 0"
    page: sarsa_cartpole
    figure: n_reward
    parts:
      - {setting: sarsa_cartpole, change: {n: 1}, label: "n = 1"}
    readings:
      - {label: "literally: no episode returns more than 0", measure: max_return, rule: {at_most: 0}}
      - {label: "n = 1 does not learn: the last 10% of episodes are no better than the first 10%", measure: improvement, args: {k: null}, rule: {at_most: 0}}
    why: >-
      Every CartPole step pays +1, so no episode returns 0 or less: the literal reading
      fails for any agent. The figure's point may be that n = 1 learns nothing; both are judged.

  - id: sarsa-cartpole-n-good
    section: "3.1 CartPole"
    says: "{paragraphs:sarsa-cartpole-n-good}"
    page: sarsa_cartpole
    figure: n_reward
    parts:
      - {setting: sarsa_cartpole, change: {n: 2}, label: "n = 2"}
      - {setting: sarsa_cartpole, change: {n: 4}, label: "n = 4"}
      - {setting: sarsa_cartpole, change: {n: 8}, label: "n = 8"}
    measure: final_mean
    args: {k: null}
    rule: {at_least: 450}
    why: "Good is read as a mean return over the last 10% of episodes within 10% of the best possible 500."

  - id: sarsa-cartpole-alpha-large
    section: "3.1 CartPole"
    says: "α = 1 and α = 0.1 do not get a reward of more than 0"
    page: sarsa_cartpole
    figure: alpha_reward
    key: true
    parts:
      - {setting: sarsa_cartpole, change: {alpha: 1.0}, label: "α = 1"}
      - {setting: sarsa_cartpole, change: {alpha: 0.1}, label: "α = 0.1"}
    measure: diverged
    rule: {at_least: 0.5}
    why: >-
      CartPole pays +1 a step, so "no reward" can only mean that the runs yield nothing:
      read as "most runs diverge" (the weights blow up and no episode completes).

  - id: sarsa-cartpole-alpha-001-300
    section: "3.1 CartPole"
    says: "with α = 0.01 the return never gets above 300"
    page: sarsa_cartpole
    figure: alpha_reward
    parts:
      - {setting: sarsa_cartpole, change: {alpha: 0.01}, label: "α = 0.01"}
    readings:
      - {label: "no single episode above 300", measure: max_return, rule: {at_most: 300}}
      - {label: "the 10-episode mean never above 300", measure: max_smoothed_return, args: {window: 10}, rule: {at_most: 300}}
    why: "The study's reward figures show curves, which may be single episodes or means: both are judged."

  - id: sarsa-cartpole-alpha-best
    section: "3.1 CartPole"
    says: "α = 0.001 gives the best results"
    page: sarsa_cartpole
    figure: alpha_reward
    parts:
      - {setting: sarsa_cartpole, sweep: alphas, rule: {best: 0.001}, label: "α sweep"}
    readings:
      - {label: "the highest mean return over all episodes (area under the reward curve)", measure: mean_return}
      - {label: "the highest mean return over the last 10% of episodes", measure: final_mean, args: {k: null}}
    fixed: "final performance is read as the mean return of the last 10% of episodes, for every claim; the mean over all episodes is shown beside it"
    judged: 1
    key: true
    why: "Best results over a whole run (the area under the reward curve) or at its end: both are judged. A diverged run ranks below every run that did not."

  - id: sarsa-cartpole-orders
    section: "3.1 CartPole"
    says: "orders 3 and 4 reach the optimal 500 in fewer episodes; orders 1 and 2 in around 300 to 400"
    page: sarsa_cartpole
    figure: order_reward
    parts:
      - {setting: sarsa_cartpole, sweep: orders, rule: {less: [3, 4], than: [1, 2]}, label: "orders 3, 4 before 1, 2"}
      - {setting: sarsa_cartpole, change: {order: 1}, rule: {between: [300, 400]}, label: "order 1 in 300–400"}
      - {setting: sarsa_cartpole, change: {order: 2}, rule: {between: [300, 400]}, label: "order 2 in 300–400"}
    readings:
      - {label: "first episode with return 500", measure: first_reaching, args: {target: 500}}
      - {label: "converged at 500 (10-episode mean ≥ 495 from then on)", measure: converged_episode, args: {target: 500, window: 10, tolerance: 5}}
    fixed: >-
      speed of learning is read as convergence for every claim, and the study calls these
      same curves' times convergence in the next sentence ("order = 2 … faster convergence")
    judged: 1
    key: true
    why: "The study says \"reaches\" here and calls it convergence in the next sentence: reaching 500 once is shown beside it."

  # -- n-step SARSA on Acrobot -------------------------------------------------------------

  - id: sarsa-acrobot-n
    section: "3.2 Acrobot"
    says: "n = 1 and 2 get no reward of more than 0; n = 4 and 8 give good results"
    page: sarsa_acrobot
    figure: n_reward
    key: true
    parts:
      - {setting: sarsa_acrobot, change: {n: 1}, measure: improvement, args: {k: null}, rule: {at_most: 0}, label: "n = 1 does not learn"}
      - {setting: sarsa_acrobot, change: {n: 2}, measure: improvement, args: {k: null}, rule: {at_most: 0}, label: "n = 2 does not learn"}
      - {setting: sarsa_acrobot, change: {n: 4}, measure: final_mean, args: {k: null}, rule: {at_least: -150}, label: "n = 4 good"}
      - {setting: sarsa_acrobot, change: {n: 8}, measure: final_mean, args: {k: null}, rule: {at_least: -150}, label: "n = 8 good"}
    why: >-
      No Acrobot return is ever above 0 (−1 a step), so "no reward above 0" is read as
      "does not learn". Good is read as within 10% of the return range (50) of the
      study's near-optimal −100.

  - id: sarsa-acrobot-alpha-large
    section: "3.2 Acrobot"
    says: "α = 1 and α = 0.1 do not get a reward of more than −500"
    page: sarsa_acrobot
    figure: alpha_reward
    parts:
      - {setting: sarsa_acrobot, change: {alpha: 1.0}, label: "α = 1"}
      - {setting: sarsa_acrobot, change: {alpha: 0.1}, label: "α = 0.1"}
    measure: goal_fraction
    rule: {at_most: 0}
    why: "A return above −500 means reaching the goal before the time limit; episodes after a divergence do not reach it."

  - id: sarsa-acrobot-alpha
    section: "3.2 Acrobot"
    says: "α = 0.01 and 0.001 both give good curves, α = 0.001 the best"
    page: sarsa_acrobot
    figure: alpha_reward
    parts:
      - {setting: sarsa_acrobot, change: {alpha: 0.01}, measure: final_mean, args: {k: null}, rule: {at_least: -150}, label: "α = 0.01 good"}
      - {setting: sarsa_acrobot, change: {alpha: 0.001}, measure: final_mean, args: {k: null}, rule: {at_least: -150}, label: "α = 0.001 good"}
      - {setting: sarsa_acrobot, sweep: alphas, measure: mean_return, rule: {best: 0.001}, label: "α = 0.001 best"}
    why: 'Good is read as for n (a final mean within 50 of −100). "The best" is said of the curves, so it is read on the whole curve, the mean return over all episodes, rather than on final performance alone.'

  - id: sarsa-acrobot-orders
    section: "3.2 Acrobot"
    says: "orders 3 and 4 come near the optimum (−100) in fewer episodes; orders 1 and 2 in around 200 to 300"
    page: sarsa_acrobot
    figure: order_reward
    parts:
      - {setting: sarsa_acrobot, sweep: orders, rule: {less: [3, 4], than: [1, 2]}, label: "orders 3, 4 before 1, 2"}
      - {setting: sarsa_acrobot, change: {order: 1}, rule: {between: [200, 300]}, label: "order 1 in 200–300"}
      - {setting: sarsa_acrobot, change: {order: 2}, rule: {between: [200, 300]}, label: "order 2 in 200–300"}
    readings:
      - {label: "first episode with return −100 or better", measure: first_reaching, args: {target: -100}}
      - {label: "converged near −100 (10-episode mean ≥ −150 from then on)", measure: converged_episode, args: {target: -100, window: 10, tolerance: 50}}

  # -- n-step SARSA on the GridWorld -------------------------------------------------------

  - id: sarsa-gridworld-n
    section: "3.3 GridWorld"
    says: "n = 1 and 2 yield no reward greater than 0; n = 4 and 8 good results"
    page: sarsa_gridworld
    figure: base_reward
    key: true
    parts:
      - {setting: sarsa_gridworld, change: {n: 1}, measure: final_mean, args: {k: null}, rule: {at_most: 0}, label: "n = 1 at most 0"}
      - {setting: sarsa_gridworld, change: {n: 2}, measure: final_mean, args: {k: null}, rule: {at_most: 0}, label: "n = 2 at most 0"}
      - {setting: sarsa_gridworld, change: {n: 4}, measure: final_mean, args: {k: null}, rule: {at_least: 9}, label: "n = 4 good"}
      - {setting: sarsa_gridworld, change: {n: 8}, measure: final_mean, args: {k: null}, rule: {at_least: 9}, label: "n = 8 good"}
    why: >-
      On the GridWorld a return above 0 means the goal was reached more than the water;
      good is read as within 1 (10%) of the goal's +10.

  - id: sarsa-gridworld-alpha
    section: "3.3 GridWorld, figs. 14–17"
    says: "with α = 0.01 there is no clear learning; α = 0.001 gives the best results"
    page: sarsa_gridworld
    figure: alpha_cumulative
    parts:
      - {setting: sarsa_gridworld, change: {alpha: 0.01}, measure: improvement, args: {k: null}, rule: {at_most: 0}, label: "α = 0.01 does not learn"}
      - {setting: sarsa_gridworld, sweep: alphas, measure: mean_return, rule: {best: 0.001}, label: "α = 0.001 best"}
      - {setting: sarsa_gridworld, measure: value_gap, rule: {at_most: 0.4}, label: "the best reaches the optimum: its greedy policy within 0.4 of v* at the start"}

  # -- one-step actor-critic on CartPole ----------------------------------------------------
    why: 'The figure is of the cumulative reward, whose end is the mean return over all episodes times their number: "best" is read on it, rather than on final performance alone. The best setting''s greedy policy is also checked against the exact optimum of the GridWorld''s model.'

  - id: ac-cartpole-order1-300
    section: "4.1 CartPole"
    says: "order 1 converges, reaching 500 in approximately 300 episodes"
    page: ac_cartpole
    figure: base_reward
    parts:
      - {setting: ac_cartpole, rule: {between: [250, 350]}, label: "order 1 (the base setting)"}
    readings:
      - {label: "first episode with return 500", measure: first_reaching, args: {target: 500}}
      - {label: "converged at 500 (10-episode mean ≥ 495 from then on)", measure: converged_episode, args: {target: 500, window: 10, tolerance: 5}}
    fixed: "the claim's words: \"order 1 converges, reaching 500\": the time from which the curve stays at 500"
    judged: 1
    key: true
    why: "\"Resulted in convergence, reaching a value of 500\": reaching 500 once is shown beside it."

  - id: ac-cartpole-orders-fast
    section: "4.1 CartPole"
    says: "orders 3 and 5 converge much faster, at about 20 to 50 episodes"
    page: ac_cartpole
    figure: order_reward
    key: true
    parts:
      - {setting: ac_cartpole, change: {order: 3}, rule: {between: [20, 50]}, label: "order 3"}
      - {setting: ac_cartpole, change: {order: 5}, rule: {between: [20, 50]}, label: "order 5"}
    readings:
      - {label: "first episode with return 500", measure: first_reaching, args: {target: 500}}
      - {label: "converged at 500 (10-episode mean ≥ 495 from then on)", measure: converged_episode, args: {target: 500, window: 10, tolerance: 5}}
    fixed: "the study's words: \"Values of 3 and 5 were much faster to converge at about 20 50 episodes\""
    judged: 1

  - id: ac-cartpole-order-caption-22
    section: "4.1 CartPole, fig. 22"
    says: "for larger orders the reward shoots up quickly"
    page: ac_cartpole
    figure: order_reward
    parts:
      - {setting: ac_cartpole, sweep: orders, measure: first_reaching, args: {target: 500}, rule: {less: [3, 5, 10], than: [1]}, label: "orders 3, 5, 10 reach 500 before order 1"}

  - id: ac-cartpole-order-caption-23
    section: "4.1 CartPole, fig. 23"
    says: "with order 1 learning is the fastest; for higher orders it takes longer"
    page: ac_cartpole
    figure: order_learning
    parts:
      - {setting: ac_cartpole, sweep: orders, measure: steps_to_reach, args: {target: 500}, rule: {less: [1], than: [3, 5, 10]}, label: "order 1 reaches 500 in fewer actions"}
    why: >-
      Fig. 23 is a learning curve (episodes against actions taken), so "fastest" is read
      on its axis: the actions taken until the first episode of return 500.

  - id: ac-cartpole-order10
    section: "4.1 CartPole"
    says: "higher orders, up to 10, capture the state's complexities, at a longer run time"
    page: ac_cartpole
    figure: order_reward
    parts:
      - {setting: ac_cartpole, change: {order: 10}, measure: diverged, rule: {at_most: 0.5}, label: "order 10 learns without diverging"}
    why: "At the study's α = 0.01 the question is first whether order 10 (14,641 features) learns at all."

  - id: ac-cartpole-alpha-text
    section: "4.1 CartPole"
    says: "α^w = α^θ = 0.01 gives the fastest convergence, with the least deviation at the end"
    page: ac_cartpole
    figure: alpha_reward
    parts:
      - {setting: ac_cartpole, sweep: alpha_pairs, measure: converged_episode, args: {target: 500, window: 10, tolerance: 5}, rule: {best: [0.01, 0.01]}, label: "fastest to converge"}
      - {setting: ac_cartpole, sweep: alpha_pairs, measure: final_spread, args: {k: null}, rule: {best: [0.01, 0.01]}, label: "least spread over the last 10%"}

  - id: ac-cartpole-alpha-caption
    section: "4.1 CartPole, fig. 21"
    says: "for α = 0.001 the curve shows optimal behaviour; for larger α the behaviour is not definite"
    page: ac_cartpole
    figure: alpha_reward
    parts:
      - {setting: ac_cartpole, sweep: alpha_pairs, measure: mean_return, rule: {best: [0.001, 0.001]}, label: "α = 0.001 best"}

  # -- one-step actor-critic on Acrobot -----------------------------------------------------
    why: 'The caption speaks of the whole curve ("the curve shows optimal behaviour"), so the mean return over all episodes is read, rather than final performance alone.'

  - id: ac-acrobot-order1
    section: "4.2 Acrobot"
    says: "order 1 converges, with slight deviation, by 1000 episodes"
    page: ac_acrobot
    figure: base_reward
    parts:
      - {setting: ac_acrobot, measure: improvement, args: {k: null}, rule: {at_least: 50}, label: "learns: the last 10% of episodes beat the first 10% by at least 50"}
      - {setting: ac_acrobot, measure: goal_fraction, rule: {at_least: 0.5}, label: "most episodes reach the goal"}
    why: >-
      Learning at all is read, for every claim, as the last 10% of episodes beating the first
      10% by at least 10% of the return range (50 of Acrobot's 500): an agent that improves
      by a single step of the 500 has not converged.

  - id: ac-acrobot-alpha
    section: "4.2 Acrobot"
    says: "α^w = α^θ = 0.001 gives the fastest convergence, with the least deviation at the end"
    page: ac_acrobot
    figure: alpha_reward
    parts:
      - {setting: ac_acrobot, sweep: alpha_pairs, measure: mean_return, rule: {best: [0.001, 0.001]}, label: "highest mean return"}
    why: 'Fastest convergence and least deviation together are read on the whole curve, the mean return over all episodes, which rewards both, rather than on final performance alone. What the setting converges to is checked against the exact optimum of the GridWorld''s model.'

  - id: ac-acrobot-alpha-caption
    section: "4.2 Acrobot, fig. 26"
    says: "with a very small α it takes longer to reach the optimum than with α = 0.001"
    page: ac_acrobot
    figure: alpha_reward
    parts:
      - {setting: ac_acrobot, sweep: alpha_pairs, measure: first_reaching, args: {target: -100}, rule: {greater: [[0.0001, 0.0001]], than: [[0.001, 0.001]]}, label: "α = 0.0001 later than 0.001"}

  # -- one-step actor-critic on the GridWorld -----------------------------------------------

  - id: ac-gridworld-converges
    section: "4.3 GridWorld"
    says: "α^w = α^θ = 0.001 converges with very little deviation by 1000 episodes"
    page: ac_gridworld
    figure: base_reward
    key: true
    parts:
      - {setting: ac_gridworld, measure: improvement, args: {k: null}, rule: {at_least: 2}, label: "learns: the last 10% of episodes beat the first 10% by at least 2"}
      - {setting: ac_gridworld, measure: final_spread, args: {k: null}, rule: {at_most: 1}, label: "little deviation (spread ≤ 1) over the last 10%"}
      - {setting: ac_gridworld, measure: truncated_fraction, args: {cap: 500}, rule: {at_most: 0.01}, label: "no episode cut by the step cap"}
      - {setting: ac_gridworld, measure: value_gap, rule: {at_most: 0.4}, label: "converges to the optimum: its softmax policy within 0.4 of v* at the start"}
    why: >-
      "Converges with very little deviation" asks that the return learn and then stay
      put: the last 10% of episodes beat the first 10% by at least 2 (10% of the return
      range, from −10 to +10, as for every claim that an agent learns), within a run the
      spread of the last 100 returns is at most 1 (a tenth of the goal's reward),
      hardly an episode wanders until the step cap, and what it converges to is the
      optimum: the GridWorld's exact model gives v*(s₀) = 4.02 at γ = 0.9 and the value
      v_π(s₀) of the learned softmax policy, which must come within 0.4 of it (the
      GridWorld's margin for a return, 2% of its range).

  - id: ac-gridworld-alpha-w
    section: "4.3 GridWorld"
    says: "α^w = 0.001 gives the fastest convergence with the least deviation"
    page: ac_gridworld
    figure: alpha_reward
    parts:
      - {setting: ac_gridworld, sweep: alpha_pairs, where: {alpha_theta: 0.001}, measure: mean_return, rule: {best: [0.001, 0.001]}, label: "best α^w (α^θ = 0.001)"}
      - {setting: ac_gridworld, measure: value_gap, rule: {at_most: 0.4}, label: "converges to the optimum: its softmax policy within 0.4 of v* at the start"}
    why: 'Fastest convergence and least deviation together are read on the whole curve, the mean return over all episodes, which rewards both, rather than on final performance alone. What the setting converges to is checked against the exact optimum of the GridWorld''s model.'

  - id: ac-gridworld-alpha-theta
    section: "4.3 GridWorld"
    says: "α^θ = 0.001 gives the fastest convergence with the least oscillation"
    page: ac_gridworld
    figure: alpha_reward
    parts:
      - {setting: ac_gridworld, sweep: alpha_pairs, where: {alpha_w: 0.001}, measure: mean_return, rule: {best: [0.001, 0.001]}, label: "best α^θ (α^w = 0.001)"}
      - {setting: ac_gridworld, measure: value_gap, rule: {at_most: 0.4}, label: "converges to the optimum: its softmax policy within 0.4 of v* at the start"}

  # -- the study's definitions and final settings, judged --------------------------------
    why: 'Fastest convergence and least oscillation together are read on the whole curve, the mean return over all episodes, which rewards both, rather than on final performance alone. What the setting converges to is checked against the exact optimum of the GridWorld''s model.'

  - id: cartpole-actions
    section: "2.2 CartPole"
    says: "the actions are a ∈ {0, 1}, the direction of a fixed force applied to the cart"
    parts:
      - {fact: cartpole_actions, rule: {equals: 2}, label: "actions, numbered from 0"}
      - {fact: cartpole_fixed_force, rule: {equals: 1}, label: "each action pushes with the same force, 0 to the left and 1 to the right"}

  - id: cartpole-discount
    section: "3.1 CartPole, item 6; 4.1, item 2"
    says: "γ = 1 as specified in the OpenGym CartPole MDP"
    parts:
      - {fact: cartpole_discount_specified, rule: {equals: 1}, label: "gymnasium's CartPole-v1 specifies a discount"}
    why: >-
      The study calls the discount λ. Gymnasium's CartPole defines states, actions, rewards
      and an end, and no discount: γ = 1 is the study's own choice (and the setting run
      here), not something the MDP specifies.

  - id: acrobot-discount
    section: "3.2 Acrobot, item 6; 4.2, item 2"
    says: "γ = 1 as specified in the OpenGym Acrobot MDP"
    parts:
      - {fact: acrobot_discount_specified, rule: {equals: 1}, label: "gymnasium's Acrobot-v1 specifies a discount"}
    why: "As for CartPole: gymnasium's Acrobot defines no discount; γ = 1 is the study's choice."

  - id: gridworld-definition
    section: "2.3 687-GridWorld"
    says: "23 states, start in state 1, end in state 23; moves as attempted with 0.8, veer right 0.05, veer left 0.05, stay 0.1, and stay when blocked; water (state 21) −10 on every entry, goal +10, else 0"
    parts:
      - {fact: gridworld_states, rule: {equals: 23}, label: "states"}
      - {fact: gridworld_start, rule: {equals: 1}, label: "start state"}
      - {fact: gridworld_terminal, rule: {equals: 23}, label: "terminal state"}
      - {fact: gridworld_p_intended, rule: {equals: 0.8}, label: "probability of moving as attempted"}
      - {fact: gridworld_p_veer_right, rule: {equals: 0.05}, label: "probability of veering right (+90°)"}
      - {fact: gridworld_p_veer_left, rule: {equals: 0.05}, label: "probability of veering left (−90°)"}
      - {fact: gridworld_p_stay, rule: {equals: 0.1}, label: "probability of breaking down and staying"}
      - {fact: gridworld_blocked_stays, rule: {equals: 1}, label: "a move off the grid or into an obstacle stays"}
      - {fact: gridworld_water_reward, rule: {equals: -10}, label: "reward of entering the water"}
      - {fact: gridworld_goal_reward, rule: {equals: 10}, label: "reward of entering the goal"}
      - {fact: gridworld_other_reward, rule: {equals: 0}, label: "reward of entering any other state (largest |R|)"}
    why: "Judged against the environment's exact model, its P and R, which its dynamic programming and its sampling both use."

  - id: sarsa-cartpole-episodes-800
    section: "3.1 CartPole, item 7"
    says: "optimal hyperparameters: … episodes = 800; the graphs are based on episodes = 500"
    found: >-
      The list of optimal hyperparameters gives 800 episodes, and every graph of the
      section (figs. 2–7) is of 500: no run of 800 episodes is shown. The graphs' 500
      episodes are run here.

  - id: sarsa-cartpole-n8-best
    section: "3.1 CartPole, item 7"
    says: "optimal hyperparameters: n-steps = 8"
    page: sarsa_cartpole
    figure: n_reward
    parts:
      - {setting: sarsa_cartpole, sweep: ns, rule: {best: 8}, label: "n sweep"}
    readings:
      - {label: "the highest mean return over all episodes (area under the reward curve)", measure: mean_return}
      - {label: "the highest mean return over the last 10% of episodes", measure: final_mean, args: {k: null}}
    fixed: "final performance is read as the mean return of the last 10% of episodes, for every claim; the mean over all episodes is shown beside it"
    judged: 1
    why: >-
      The study tried n ∈ {1, 2, 4, 8} and lists n = 8 as optimal: read as n = 8 giving
      better returns than every other n, over a whole run or at its end.

  - id: sarsa-acrobot-n8-best
    section: "3.2 Acrobot, items 2 and 7"
    says: "n-steps [= 8] giving the most optimal rewards; optimal hyperparameters: n-steps = 8"
    page: sarsa_acrobot
    figure: n_reward
    parts:
      - {setting: sarsa_acrobot, sweep: ns, rule: {best: 8}, label: "n sweep"}
    readings:
      - {label: "the highest mean return over all episodes (area under the reward curve)", measure: mean_return}
      - {label: "the highest mean return over the last 10% of episodes", measure: final_mean, args: {k: null}}
    fixed: "final performance is read as the mean return of the last 10% of episodes, for every claim; the mean over all episodes is shown beside it"
    judged: 1
    why: "Item 2 drops the value of n; item 7 lists n = 8, which is read as the one meant."

  - id: sarsa-cartpole-alpha-low-slow
    section: "3.1 CartPole, item 3"
    says: "lower values [of α] prevent these jitters but significantly increase convergence time"
    page: sarsa_cartpole
    figure: alpha_reward
    parts:
      - {setting: sarsa_cartpole, sweep: alphas, rule: {greater: [0.0001], than: [0.001]}, label: "α = 0.0001 later than α = 0.001"}
    readings:
      - {label: "first episode with return 500", measure: first_reaching, args: {target: 500}}
      - {label: "converged at 500 (10-episode mean ≥ 495 from then on)", measure: converged_episode, args: {target: 500, window: 10, tolerance: 5}}
    fixed: "speed of learning is read as convergence, the episode from which the 10-episode mean stays at 495 or more, for every claim; the study's words say convergence"
    judged: 1
    why: >-
      The same sentence says higher values may not learn at all, so the claim is judged
      where it speaks: the value below the chosen α = 0.001 against it. Significantly is
      read as a difference whose interval excludes 0.

  - id: sarsa-cartpole-order2-fit
    section: "3.1 CartPole, item 5"
    says: "choosing order = 2 as it best optimal fit in terms of faster run time and faster convergence"
    page: sarsa_cartpole
    figure: order_reward
    parts:
      - {fact: sarsa_cartpole_order2_step_faster, rule: {equals: 1}, label: "run time: a step of order 2 is faster than one of orders 3 and 4"}
      - {setting: sarsa_cartpole, sweep: orders, rule: {less: [2], than: [1]}, label: "convergence: order 2 before order 1"}
    readings:
      - {label: "first episode with return 500", measure: first_reaching, args: {target: 500}}
      - {label: "converged at 500 (10-episode mean ≥ 495 from then on)", measure: converged_episode, args: {target: 500, window: 10, tolerance: 5}}
    fixed: "speed of learning is read as convergence, the episode from which the 10-episode mean stays at 495 or more, for every claim; the study's words say convergence"
    judged: 1
    why: >-
      Orders 3 and 4 reach 500 in fewer episodes (the sentence before) and order 1 has the
      fewest features, so order 2 is the best fit if it runs faster than orders 3 and 4
      (timed) and converges sooner than order 1.

  - id: sarsa-gridworld-n1-best
    section: "3.3 GridWorld, item 8"
    says: "optimal hyperparameters: … n-steps = 1"
    page: sarsa_gridworld
    figure: n_reward
    parts:
      - {setting: sarsa_gridworld, sweep: ns, rule: {best: 1}, label: "n sweep"}
      - {setting: sarsa_gridworld, change: {n: 1}, measure: value_gap, rule: {at_most: 0.4}, label: "n = 1 reaches the optimum: its greedy policy within 0.4 of v* at the start"}
    readings:
      - {label: "the highest mean return over all episodes (area under the reward curve)", measure: mean_return}
      - {label: "the highest mean return over the last 10% of episodes", measure: final_mean, args: {k: null}}
    fixed: "final performance is read as the mean return of the last 10% of episodes, for every claim; the mean over all episodes is shown beside it"
    judged: 1
    why: "The list of optimal hyperparameters names n = 1, while item 2 calls n = 4 and 8 good and n = 1 no reward above 0. That n = 1 is optimal is also checked against the exact optimum: its greedy policy's value at the start against v*."
