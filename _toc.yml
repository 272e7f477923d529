# Table of contents (Jupyter Book 1.x, sphinx-external-toc format).
# Pages under book/_generated/ are notebooks executed by `rl687 report`.
format: jb-book
root: book/intro
chapters:
  - file: book/environments
    sections:
      - file: book/_generated/gridworld_dp
  - file: book/fourier
  - file: book/sarsa
    sections:
      - file: book/_generated/sarsa_cartpole
      - file: book/_generated/sarsa_acrobot
      - file: book/_generated/sarsa_gridworld
  - file: book/actor_critic
    sections:
      - file: book/_generated/ac_cartpole
      - file: book/_generated/ac_acrobot
      - file: book/_generated/ac_gridworld
  - file: book/_generated/sarsa_lambda
  - file: book/_generated/comparison
  - file: book/_generated/explorer
  - file: book/_generated/audit
  - file: book/_generated/performance
  - file: book/reproduce
    sections:
      - file: book/_generated/classic
  - file: book/api
  - file: book/references
