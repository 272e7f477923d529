"""The check the equivalence tests share: two runs are the same, bit for bit."""

from __future__ import annotations

import numpy as np


def assert_same_run(a, b) -> None:
    """``a`` and ``b`` (`rl687.learning.episodes.Episodes`) have the same returns, lengths,
    divergences and learned parameters, bit for bit."""
    np.testing.assert_array_equal(a.returns, b.returns)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    np.testing.assert_array_equal(a.diverged, b.diverged)
    assert a.weights.keys() == b.weights.keys()
    for k in a.weights:
        np.testing.assert_array_equal(a.weights[k], b.weights[k])
