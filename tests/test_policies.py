"""The shared formulas: each computes what its docstring says, in the order it says."""

import math

import numpy as np
import pytest

from rl687.experiment import split_batches
from rl687.formulas import (
    add_scaled,
    add_scaled_dots,
    discounted_sum,
    dot,
    epsilon_greedy_action,
    linear_values,
    q_values,
    sample_action,
    softmax,
)
from rl687.jit import borrowed, compiled


def _dot_in_order(a, b):
    """Eight interleaved partial sums, combined pairwise, then the tail: in plain Python."""
    n8 = len(a) - len(a) % 8
    s = [0.0] * 8
    for i in range(0, n8, 8):
        for j in range(8):
            s[j] += float(a[i + j]) * float(b[i + j])
    total = ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]))
    for i in range(n8, len(a)):
        total += float(a[i]) * float(b[i])
    return total


@pytest.mark.parametrize("n", [1, 7, 8, 9, 81, 4096, 4101])
def test_dot_is_summed_in_its_documented_order(n):
    rng = np.random.default_rng(n)
    a, b = rng.normal(size=n) * 1e3, rng.normal(size=n)
    assert dot(a, b) == _dot_in_order(a, b)  # exactly, not approximately
    assert dot(a, b) == pytest.approx(math.fsum(a * b), rel=1e-9, abs=1e-9)


def test_dot_of_strided_arrays_is_summed_in_the_same_order():
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(2, 2 * 100))
    assert dot(a[::2], b[::2]) == _dot_in_order(a[::2], b[::2])  # the plain-loop path


@pytest.mark.parametrize("rows", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("n", [3, 8, 13, 81, 4096])
def test_add_scaled_dots_equals_each_update_then_its_dot(rows, n):
    rng = np.random.default_rng(10 * rows + n)
    x, phi, psi = rng.normal(size=(3, n))
    Y, steps = rng.normal(size=(rows, n)), rng.normal(size=1 + rows)
    x1, Y1, out = x.copy(), Y.copy(), np.empty(1 + rows)
    add_scaled_dots(x1, Y1, steps, phi, psi, out)
    one = np.ones(1)
    x2, Y2 = add_scaled(x.copy(), steps[0], one, phi), Y.copy()
    for k in range(rows):
        add_scaled(Y2[k], steps[1 + k], one, phi)
    np.testing.assert_array_equal(x1, x2)
    np.testing.assert_array_equal(Y1, Y2)
    expected = [dot(x2, psi)] + [dot(Y2[k], psi) for k in range(rows)]
    assert out.tolist() == expected  # the same bits: same operations, same order


def test_dot_and_add_scaled_dots_refuse_mismatched_lengths():
    with pytest.raises(ValueError, match="same length"):
        dot(np.ones(9), np.ones(8))
    with pytest.raises(ValueError, match="one length"):
        add_scaled_dots(
            np.ones(8), np.ones((2, 9)), np.ones(3), np.ones(8), np.ones(8), np.empty(3)
        )


@compiled
def _fill_rows_borrowed(x):
    y = borrowed(x)
    for i in range(y.shape[0]):
        row = y[i]
        row[:] = i
    return y.shape[0]


def test_a_borrowed_array_is_the_same_memory():
    x = np.zeros((4, 3))
    assert _fill_rows_borrowed(x) == 4
    np.testing.assert_array_equal(x, np.repeat(np.arange(4.0), 3).reshape(4, 3))


def test_linear_values_are_dots_per_action():
    rng = np.random.default_rng(0)
    w, phi = rng.normal(size=(3, 2, 50)), rng.normal(size=(3, 50))
    q = linear_values(w, phi)
    assert q.shape == (3, 2)
    for i in range(3):
        for a in range(2):
            assert q[i, a] == dot(w[i, a], phi[i])


@pytest.mark.parametrize("n", [1, 4, 7, 8, 81])
def test_q_values_are_the_dots_of_each_action(n):
    rng = np.random.default_rng(n)
    w, phi = rng.normal(size=(4, n)), rng.normal(size=n)
    q = q_values(w, phi, np.empty(4))
    assert q.tolist() == [dot(w[a], phi) for a in range(4)]  # exactly


def test_add_scaled_with_one_or_per_feature_step_sizes():
    rng = np.random.default_rng(1)
    x, phi = rng.normal(size=10), rng.normal(size=10)
    one = add_scaled(x.copy(), 0.5, np.array([0.1]), phi)
    per = add_scaled(x.copy(), 0.5, np.full(10, 0.1), phi)
    np.testing.assert_array_equal(one, x + (0.1 * 0.5) * phi)
    np.testing.assert_array_equal(one, per)


def test_epsilon_greedy_explores_below_epsilon_and_breaks_ties_low():
    q = np.array([1.0, 3.0, 3.0, 0.0])
    assert epsilon_greedy_action(q, 0.5, 0.99, 0.1) == 1  # greedy, lowest of the tie
    assert epsilon_greedy_action(q, 0.05, 0.99, 0.1) == 3  # explores: ⌊0.99 · 4⌋
    assert epsilon_greedy_action(q, 0.05, 0.0, 0.1) == 0


def test_softmax_and_its_inverse_cdf():
    pi = softmax(np.array([[0.0, np.log(3.0)]]), 1.0)[0]
    np.testing.assert_allclose(pi, [0.25, 0.75])
    assert sample_action(pi, 0.2) == 0
    assert sample_action(pi, 0.25) == 1
    assert sample_action(pi, 0.999) == 1


def test_discounted_sum_adds_in_order():
    r, g = np.array([1.0, 2.0, 4.0]), np.array([1.0, 0.5, 0.25])
    assert discounted_sum(r, g, 3) == (1.0 + 0.5 * 2.0) + 0.25 * 4.0
    assert discounted_sum(r, g, 1) == 1.0


def test_work_is_shared_out_by_cost():
    cheap, dear = list(range(10)), list(range(100, 104))
    cost = {**dict.fromkeys(cheap, 1), **dict.fromkeys(dear, 10)}
    chunks = split_batches([cheap, dear], workers=2, cost=lambda ch: sum(cost[x] for x in ch))
    assert sorted(x for ch in chunks for x in ch) == sorted(cheap + dear)
    for ch in chunks:  # no chunk mixes groups
        assert set(ch) <= set(cheap) or set(ch) <= set(dear)
    # the dear group (40 of 50) is more than one worker's share, so it is split
    assert sum(1 for ch in chunks if set(ch) <= set(dear)) >= 2
    assert split_batches([cheap, dear], workers=1) == [cheap, dear]
