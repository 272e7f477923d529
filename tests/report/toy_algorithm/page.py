"""What the toy algorithm's page shows: its base setting and a step-size sweep."""

from rl687.learning.algorithms import PageSpec, Sweep

PAGE = PageSpec(
    parameters=(
        "env_id",
        "alpha",
        "n",
        "order",
        "epsilon",
        "gamma",
        "episodes",
        "runs",
        "seed",
        "alphas",
        "target",
        "curves",
        "smooth",
        "eval_episodes",
        "figures",
    ),
    sweeps={"alpha": Sweep("alphas", ("alpha",), "step size {alpha}", "step-size sweep")},
    greedy_weights="w",
    greedy_text="The toy's final greedy policy of each run",
)
