# What the toy study reports of each section of its one page.
sarsa:
  CartPole-v1:
    base: >-
      The toy agent learns for twelve episodes, and every return it gets is the length of
      its episode.
    alpha: >-
      A tenfold step size still returns no more than the time limit allows.
