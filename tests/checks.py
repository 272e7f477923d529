"""What the tests share: where the repository is, and the check that two runs are the same.

The tests mirror the package (``tests/<folder>/test_<module>.py``); this module and
``conftest.py`` sit at the top of ``tests/``, which pytest puts on ``sys.path``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: The repository's root, wherever the test that asks is.
ROOT = Path(__file__).resolve().parents[1]


def assert_same_run(a, b) -> None:
    """``a`` and ``b`` (`rl687.learning.episodes.Episodes`) have the same returns, lengths,
    divergences and learned parameters, bit for bit."""
    np.testing.assert_array_equal(a.returns, b.returns)
    np.testing.assert_array_equal(a.lengths, b.lengths)
    np.testing.assert_array_equal(a.diverged, b.diverged)
    assert a.weights.keys() == b.weights.keys()
    for k in a.weights:
        np.testing.assert_array_equal(a.weights[k], b.weights[k])
