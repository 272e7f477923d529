"""The CMPSCI 687 study: its data files, and the facts of its environments its claims read.

The settings, paragraphs and claims are YAML beside this file (`rl687.study.settings`
reads them); `facts` holds the numbers its claims about CartPole, Acrobot and the
GridWorld are judged on, each read off the environment exactly.
"""
