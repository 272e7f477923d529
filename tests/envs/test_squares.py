"""Acrobot's squares are pow's numbers, bit for bit, where pow and x·x disagree too."""

from __future__ import annotations

import numpy as np
from numba import njit

from rl687.envs.batched.squares import square_as_pow


@njit
def _compare(xs, two):
    """(squares unlike pow's, squares where pow is not x·x) over ``xs``."""
    wrong = unlike_product = 0
    for i in range(xs.shape[0]):
        x = xs[i]
        want, got = x**two, square_as_pow(x, two)
        same = got == want or (got != got and want != want)
        wrong += not same or np.signbit(got) != np.signbit(want)
        unlike_product += want != x * x
    return wrong, unlike_product


def test_square_as_pow_is_pow_bit_for_bit():
    rng = np.random.default_rng(0)
    xs = np.concatenate(
        [
            rng.standard_normal(2_000_000) * 10,  # Acrobot's velocities and d2 are of this size
            np.exp(rng.uniform(-745, 709, 200_000)) * rng.choice([-1.0, 1.0], 200_000),
            [0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e-160, 1.4e154, 2.0, 0.5, 2**0.5],
        ]
    )
    wrong, unlike_product = _compare(xs, 2.0)
    assert wrong == 0
    assert unlike_product > 100  # pow is not x·x here: the test sees the cases that need pow
