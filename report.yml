# The executions that make up the report: `rl687 report` runs each notebook with
# papermill into book/_generated/<name>.ipynb, then builds the book.
#
#   name        the output's file stem (the pages _toc.yml lists)
#   notebook    the source notebook, stored without outputs
#   parameters  values for the notebook's `parameters` cell (the rest keep its defaults; an
#               algorithm page's parameters left at None take the study's value for its
#               env_id, from rl687/study/cmpsci687/study.yml, where the study's settings are written once)
#   after       executions to finish first (optional): only where a page needs another's
#               output; runs are shared without it, as `rl687 report` computes every run
#               the pages read in one batch before any notebook (rl687/report/runs.py)
#   reads       the data files the notebook reads (optional): an edit to one makes
#               the page stale, as an edit to its notebook, its parameters or the code
#               it imports does (rl687/report/freshness.py); nothing else does
#
# `rl687 report --set KEY=VALUE` overrides KEY in every execution whose notebook has
# it, e.g. `--set runs=10` or `--set episodes=50` for a quick look.

settings:
  # the study's settings, sweeps and figure numbers; its paragraphs, which the algorithm
  # pages print; and its claims, which the audit judges (quoting the paragraphs' words)
  study: &study [rl687/study/cmpsci687/study.yml]
  study_and_paragraphs: &study_and_paragraphs
    [rl687/study/cmpsci687/study.yml, rl687/study/cmpsci687/paragraphs.yml]
  study_and_claims: &study_and_claims
    - rl687/study/cmpsci687/study.yml
    - rl687/study/cmpsci687/claims.yml
    - rl687/study/cmpsci687/paragraphs.yml

executions:
  # Started in this order as cores come free (an `after:` entry waits for those it
  # names), so the longest executions come first and the short ones fill in.
  - name: ac_acrobot
    notebook: notebooks/actor_critic.ipynb
    parameters: {env_id: Acrobot-v1}
    reads: *study_and_paragraphs

  - name: sarsa_acrobot
    notebook: notebooks/sarsa.ipynb
    parameters: {env_id: Acrobot-v1}
    reads: *study_and_paragraphs

  - name: sarsa_cartpole
    notebook: notebooks/sarsa.ipynb
    parameters: {env_id: CartPole-v1}
    reads: *study_and_paragraphs

  - name: ac_gridworld
    notebook: notebooks/actor_critic.ipynb
    parameters: {env_id: rl687/GridWorld687-v0}
    reads: *study_and_paragraphs

  - name: ac_cartpole
    notebook: notebooks/actor_critic.ipynb
    parameters: {env_id: CartPole-v1}
    reads: *study_and_paragraphs

  - name: sarsa_gridworld
    notebook: notebooks/sarsa.ipynb
    parameters: {env_id: rl687/GridWorld687-v0}
    reads: *study_and_paragraphs

  # Sarsa(λ) against n-step SARSA; the n-step SARSA runs it shows are those of the
  # SARSA pages.
  - name: sarsa_lambda
    notebook: notebooks/sarsa_lambda.ipynb
    reads: *study

  # The Fourier basis's authors' setting on MountainCar, beside the study's choices.
  - name: classic
    notebook: notebooks/classic.ipynb

  - name: gridworld_dp
    notebook: notebooks/gridworld_dp.ipynb
    parameters:
      gamma: 0.9

  # The audit judges every claim at the study's 5 runs, those of the pages, and again at
  # 30 runs of the same settings; every claim on runs a third time, at 30 runs from base
  # seed 1.
  - name: audit
    notebook: notebooks/audit.ipynb
    parameters:
      more_runs: 30
      other_seed: 1
    reads: *study_and_claims

  - name: comparison
    notebook: notebooks/comparison.ipynb
    parameters:
      last: 100
    reads: *study

  # Every setting of the pages above, for the reader to pick and compare, and the audit's
  # 30 runs of the settings the claims are judged on.
  - name: explorer
    notebook: notebooks/explorer.ipynb
    parameters:
      more_runs: 30
    reads: *study_and_claims

  # Timings, so it runs last, alone.
  - name: performance
    notebook: notebooks/performance.ipynb
    after: [gridworld_dp, sarsa_cartpole, sarsa_acrobot, sarsa_gridworld, ac_cartpole, ac_acrobot,
            ac_gridworld, sarsa_lambda, classic, comparison, audit, explorer]
    parameters:
      quick: true
    reads: *study
