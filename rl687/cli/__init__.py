"""The command line: ``rl687 run``, ``sweep``, ``report``, ``bench``, ``cache``."""
