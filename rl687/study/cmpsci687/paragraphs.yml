# The study's "The study." paragraph of each section of an algorithm's page: what the
# study reports, in short, per algorithm, environment and section (base and each sweep:
# alpha, n, order); its figure numbers are those of study.yml. A page's section with no
# paragraph here says that the study reports nothing on it. The claims of claims.yml that
# judge a section name its page (a key of study.yml) and a figure of that section; where a
# paragraph gives a claim's words as they are, it marks them, [words]{#<claim id>}, and the
# claim's `says` quotes them, {paragraphs:<claim id>}: the words are written once, here.

sarsa:
  CartPole-v1:
    base: >-
      With α = 0.001, order 2, n = 8 and ε lowered from 0.9 by 0.1 every 50 episodes, the
      agent reaches the maximum return of 500 after around 350 episodes (figs. 2 and 3; the
      order discussion gives the number).
    alpha: >-
      α = 1 and α = 0.1 never get a return above 0, α = 0.01 never above 300, and α = 0.001
      is best (figs. 4 and 5). Every CartPole episode earns at least about 8, so 'above 0'
      can only mean that nothing is learned. The study's list {0.0001, 0.001, 0.01, 1}
      leaves out the 0.1 its text discusses; it is run here.
    n: >-
      n = 1 never gets a return above 0; [n = 2, 4 and 8 give good results]{#sarsa-cartpole-n-good} (figs. 6 and 7).
    order: >-
      Orders 3 and 4 reach 500 in fewer episodes; orders 1 and 2 take around 300 to 400
      episodes. Order 2 was chosen for its balance of learning speed and computing time. The
      study shows no figure of this sweep.
  Acrobot-v1:
    base: >-
      The final setting is α = 0.001, order 1, n = 8 and a constant ε = 0.1 (the first item
      of the study's list says ε = 0.9). Orders 1 and 2 come close to the near-optimal
      return of −100 within about 200 to 300 episodes (figs. 8 and 9).
    alpha: >-
      α = 1 and α = 0.1 never get above −500, that is, never reach the goal before the time
      limit; α = 0.01 and α = 0.001 both learn, α = 0.001 best (figs. 10 and 11).
    n: >-
      n = 1 and n = 2 get no return above 0 while n = 4 and n = 8 do well (figs. 12 and 13).
      No Acrobot return is ever above 0 (−1 per step), so the first half holds for any
      agent; read it as 'n = 1 and 2 do not learn'.
    order: >-
      Orders 3 and 4 approach −100 in fewer episodes, orders 1 and 2 in about 200 to 300;
      order 1 was chosen to save computing time. No figure.
  rl687/GridWorld687-v0:
    base: >-
      The curves use α = 0.001, n = 8, order 1 and ε lowered from 0.9 by 0.1 every 50
      episodes, for 500 episodes (figs. 14 and 15). Their caption also says 'features_n = 2'
      and a discount of 1, while the text uses 0.9 (as here), and the study's list of final
      hyperparameters says 1000 episodes and n = 1.
    alpha: >-
      α = 0.001 and α = 0.01 were run (figs. 14–17; the text gives the range [0.0001,
      0.01]). With α = 0.01 the cumulative reward 'behaves unexpectedly', with no clear
      learning; α = 0.001 is best.
    n: >-
      n = 1 and n = 2 yield no reward above 0, n = 4 and n = 8 good results; the study shows
      no figure of it.
    order: >-
      Only order 1 was used: a grid of discrete cells was thought to need no more.

actor-critic:
  CartPole-v1:
    base: >-
      With α_w = α_θ = 0.01, order 1, σ = 1 and γ = 1 over 600 episodes, order 1 reaches a
      return of 500 in approximately 300 episodes (figs. 19 and 20).
    alpha: >-
      Both step sizes were tried in {0.001, 0.01, 0.8, 8}. The text calls 0.01 the fastest
      to converge with the fewest oscillations, but the caption of fig. 21 says that α =
      0.001 shows the optimal behaviour, that lower values do not converge, and that higher
      ones behave erratically. Fig. 21 has no learning curve; one is drawn here as well.
    order: >-
      Orders 3 and 5 converge within about 20 to 50 episodes, order 1 in about 300, but each
      episode of a higher order takes longer to compute, so order 1 was kept (figs. 22 and
      23). The caption of fig. 23 adds that learning is fastest with order 1; in a learning
      curve a steeper line means shorter, that is worse, CartPole episodes.
  Acrobot-v1:
    base: >-
      With α_w = α_θ = 0.001, order 1 and 1000 episodes the agent converges, with a slight
      deviation, by episode 1000 (figs. 24 and 25).
    alpha: >-
      Step sizes {0.0001, 0.001, 0.01, 0.1, 8} for both: 0.001 converges fastest with the
      fewest oscillations; larger ones oscillate and do not reach the optimum; 0.0001 gets
      there more slowly (fig. 26).
    order: >-
      Orders 1 and 3 were compared; order 3 ran much longer, its feature vector having (k +
      1)^n = 4^6 terms, which counts the six components of gymnasium's observation although
      the study describes a four-dimensional state. Order 1 was kept. No figure.
  rl687/GridWorld687-v0:
    base: >-
      With α_w = α_θ = 0.001, order 1, γ = 0.9 and 1000 episodes the agent converges with
      very little deviation by episode 1000 (figs. 27 and 28).
    alpha: >-
      The study's lists are garbled: α_w in [.0001, .001, .01, .0] and α_θ in [.001, .01,
      .8, 8], and fig. 29 does not say how they were combined. Here each list is tried
      against the other's base value: α_w ∈ {0.0001, 0.001, 0.01, 0.1} with α_θ = 0.001, and
      α_θ ∈ {0.001, 0.01, 0.8, 8} with α_w = 0.001. The study calls 0.001 best for both.
    order: >-
      Only order 1 was used, there being very few states.
