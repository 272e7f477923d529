"""A toy fourth algorithm, plugged in from outside the package: n-step SARSA under a new name.

Importing this folder registers it (`rl687.learning.algorithms.register`); its page
is the library's algorithm page, told what to show by ``page.PAGE``. Nothing of
the package knows of it: the test that runs its page adds only this folder and
an execution entry.
"""

from rl687.learning.algorithms import ALGORITHMS, Algorithm, register

NAME = "toy-sarsa"

if NAME not in ALGORITHMS:
    register(
        Algorithm(
            NAME,
            "toy SARSA",
            "toy_algorithm",
            "ToySarsaConfig",
            "toy_reference",
            "run_toy_batch",
            abbreviation="toy",
            page="page",
        )
    )
