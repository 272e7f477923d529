"""rl687.numerics.simd: the vector loops give the bits of the one-at-a-time sums, in their order.

The expected numbers are computed here with numpy's float64, one product and one
addition at a time, in the order the docstrings state.
"""

import numpy as np
import pytest

from rl687.numerics.jit import compiled
from rl687.numerics.simd import MAX_ROWS, MIN_ROWS, add_scaled_sums8, combine8, partial_sums8


@compiled
def _partial_sums8(a, b, n8):
    return partial_sums8(a, b, n8)


@compiled
def _combined(a, b, n8):
    return combine8(partial_sums8(a, b, n8))


@compiled
def _add_scaled_sums8(x, Y, steps, phi, psi, n8, out):
    add_scaled_sums8(x, Y, steps, phi, psi, n8, out)


def _in_order(a, b, n8) -> list[np.float64]:
    """Partial sum j: the products of the elements i ≡ j (mod 8) of the first n8, in order."""
    sums = [np.float64(0.0)] * 8
    for i in range(n8):
        sums[i % 8] = sums[i % 8] + a[i] * b[i]
    return sums


def _combine(s) -> np.float64:
    return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]))


def _inputs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Values of many magnitudes and both signs, so that the order of the additions shows."""
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.integers(-8, 9, size=(2, n))
    return rng.normal(size=n) * scale[0], rng.normal(size=n) * scale[1]


@pytest.mark.parametrize("n,n8", [(8, 8), (16, 16), (21, 16), (81, 80), (4096, 4096)])
def test_partial_sums_are_the_ordered_sums_bit_for_bit(n, n8):
    a, b = _inputs(n, n)
    expected = _in_order(a, b, n8)
    got = _partial_sums8(a, b, n8)
    assert [float(x) for x in got] == [float(x) for x in expected]
    assert _combined(a, b, n8) == _combine(expected)
    # a strided view takes the plain loop, and gives the same bits
    wide_a, wide_b = np.repeat(a, 2), np.repeat(b, 2)
    assert _partial_sums8(wide_a[::2], wide_b[::2], n8) == got


def test_the_sums_differ_when_the_order_does():
    """The check above can tell orders apart: the plain sum of these is not their partial sums."""
    a, b = _inputs(4096, 1)
    assert float(np.sum(a * b)) != float(_combine(_partial_sums8(a, b, 4096)))


@pytest.mark.parametrize("rows", range(MIN_ROWS, MAX_ROWS + 1))
def test_add_scaled_sums_update_each_vector_then_sum_its_products(rows):
    n, n8 = 45, 40
    rng = np.random.default_rng(rows)
    x, Y = rng.normal(size=n), rng.normal(size=(rows, n))
    phi, psi = _inputs(n, 10 + rows)
    steps = rng.uniform(0.001, 0.1, size=1 + rows)
    out = np.full(1 + rows, np.nan)
    new_x, new_Y = x.copy(), Y.copy()
    _add_scaled_sums8(new_x, new_Y, steps, phi, psi, n8, out)
    # x ← x + steps[0] φ and Y_k ← Y_k + steps[1 + k] φ over the first n8 elements
    np.testing.assert_array_equal(new_x[:n8], x[:n8] + steps[0] * phi[:n8])
    np.testing.assert_array_equal(new_Y[:, :n8], Y[:, :n8] + steps[1:, None] * phi[:n8])
    np.testing.assert_array_equal(new_x[n8:], x[n8:])  # the rest is the caller's
    np.testing.assert_array_equal(new_Y[:, n8:], Y[:, n8:])
    # then the combined partial sums of each updated vector times ψ
    assert out[0] == _combine(_in_order(new_x, psi, n8))
    for k in range(rows):
        assert out[1 + k] == _combine(_in_order(new_Y[k], psi, n8)), k


def test_add_scaled_sums_leave_other_row_counts_alone():
    n8, rows = 16, MAX_ROWS + 1
    x, Y = np.ones(n8), np.ones((rows, n8))
    out = np.full(1 + rows, -1.0)
    _add_scaled_sums8(x, Y, np.ones(1 + rows), np.ones(n8), np.ones(n8), n8, out)
    assert (x == 1).all() and (Y == 1).all() and (out == -1).all()
