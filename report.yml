# The executions that make up the report: `rl687 report` runs each notebook with
# papermill into book/_generated/<name>.ipynb, then builds the book.
#
#   name        the output's file stem (the pages _toc.yml lists)
#   notebook    the source notebook, stored without outputs
#   parameters  values for the notebook's `parameters` cell (the rest keep its defaults; an
#               algorithm page's parameters left at None take the study's value for its
#               env_id, from rl687/study/cmpsci687/study.yml, where the study's settings are written once)
#   after       executions to finish first (optional): the comparison reuses their
#               cached runs instead of computing the same ones at the same time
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
  # SARSA pages, read back from the cache.
  - name: sarsa_lambda
    notebook: notebooks/sarsa_lambda.ipynb
    after: [sarsa_cartpole, sarsa_acrobot, sarsa_gridworld]
    reads: *study

  - name: gridworld_dp
    notebook: notebooks/gridworld_dp.ipynb
    parameters:
      gamma: 0.9

  # The audit judges every claim at the study's 5 runs, which it reads back from the
  # pages' results, and again at 30 runs of the same settings, which it computes; every
  # claim on runs a third time, at 30 runs from base seed 1, computed with them.
  - name: audit
    notebook: notebooks/audit.ipynb
    after: [sarsa_cartpole, sarsa_acrobot, sarsa_gridworld, ac_cartpole, ac_acrobot, ac_gridworld]
    parameters:
      more_runs: 30
      other_seed: 1
    reads: *study_and_claims

  - name: comparison
    notebook: notebooks/comparison.ipynb
    after: [sarsa_cartpole, sarsa_acrobot, sarsa_gridworld, ac_cartpole, ac_acrobot, ac_gridworld]
    parameters:
      last: 100
    reads: *study

  # Every setting of the pages above, for the reader to pick and compare: it reads their
  # runs back from the cache, and the audit's 30 of the settings the claims are judged on.
  - name: explorer
    notebook: notebooks/explorer.ipynb
    after: [sarsa_cartpole, sarsa_acrobot, sarsa_gridworld, ac_cartpole, ac_acrobot, ac_gridworld,
            sarsa_lambda, audit]
    parameters:
      more_runs: 30
    reads: *study_and_claims

  # Timings, so it runs last, alone.
  - name: performance
    notebook: notebooks/performance.ipynb
    after: [gridworld_dp, sarsa_cartpole, sarsa_acrobot, sarsa_gridworld, ac_cartpole, ac_acrobot,
            ac_gridworld, sarsa_lambda, comparison, audit, explorer]
    parameters:
      quick: true
    reads: *study
