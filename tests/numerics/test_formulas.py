"""The shared formulas: each computes what its docstring says, in the order it says."""

import math

import numpy as np
import pytest

from rl687.numerics.formulas import (
    DIVERGENCE_THRESHOLD,
    actor_step,
    actor_update,
    add_scaled,
    add_scaled_dots,
    discounted_sum,
    diverged,
    dot,
    epsilon_greedy_action,
    linear_values,
    n_step_return,
    q_values,
    sample_action,
    semi_gradient_update,
    softmax,
    softmax_action,
    td_error,
)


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
    assert epsilon_greedy_action(q, 0.5, 0.99, 0.1, False) == 1  # greedy, lowest of the tie
    assert epsilon_greedy_action(q, 0.05, 0.99, 0.1, False) == 3  # explores: ⌊0.99 · 4⌋
    assert epsilon_greedy_action(q, 0.05, 0.0, 0.1, False) == 0


def test_random_ties_take_the_tied_action_u1_falls_on_and_leave_the_rest_as_it_was():
    q = np.array([3.0, 1.0, 3.0, 0.0, 3.0])  # three tied at 0, 2 and 4
    # greedy: the ⌊u₁ · 3⌋-th of the tied actions
    assert [epsilon_greedy_action(q, 0.5, u1, 0.1, True) for u1 in (0.0, 0.34, 0.67)] == [0, 2, 4]
    assert epsilon_greedy_action(q, 0.5, 0.999, 0.1, True) == 4
    # exploring, and a greedy action without a tie, are the same as with ties first
    for u0, u1 in [(0.05, 0.99), (0.05, 0.0), (0.05, 0.5)]:
        assert epsilon_greedy_action(q, u0, u1, 0.1, True) == epsilon_greedy_action(
            q, u0, u1, 0.1, False
        )
    alone = np.array([0.0, 2.0, 1.0])
    assert {epsilon_greedy_action(alone, 0.5, u1, 0.1, True) for u1 in (0.0, 0.5, 0.9)} == {1}
    # NaN values are never tied (the run stops as diverged before they are used)
    assert epsilon_greedy_action(np.full(3, np.nan), 0.5, 0.9, 0.1, True) == 0


#: The significance level of the chi-square tests of random ties: with the fixed seeds below
#: each test's outcome is decided, and a fair tie-break would fail one in a thousand seeds.
SIGNIFICANCE = 0.001


@pytest.mark.parametrize("epsilon", [0.0, 0.3])
def test_random_ties_pick_each_tied_action_equally_often(epsilon):
    from scipy.stats import chisquare

    q = np.array([2.0, -1.0, 2.0, 2.0, 0.5, 2.0])  # four tied, at 0, 2, 3 and 5
    rng = np.random.default_rng(20251224)
    draws = 40_000
    u = rng.random((draws, 2))  # two uniforms a decision, as a lane draws them
    chosen = np.array([epsilon_greedy_action(q, a, b, epsilon, True) for a, b in u])
    counts = np.bincount(chosen, minlength=len(q))
    # each action ε/|A| of the time by exploring, and each tied one (1 − ε)/4 more
    expected = np.full(len(q), epsilon / len(q))
    expected[[0, 2, 3, 5]] += (1 - epsilon) / 4
    if epsilon == 0.0:
        assert counts[[1, 4]].sum() == 0
        counts, expected = counts[[0, 2, 3, 5]], expected[[0, 2, 3, 5]]
    result = chisquare(counts, expected * draws)
    assert result.pvalue > SIGNIFICANCE, (counts, result)
    # and ties broken first put all the greedy choices on the lowest tied action
    first = np.array([epsilon_greedy_action(q, a, b, epsilon, False) for a, b in u[:2000]])
    assert set(first[u[:2000, 0] >= epsilon]) == {0}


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


@pytest.mark.parametrize("tau_slot", range(5))
@pytest.mark.parametrize("m", [0, 1, 3, 4])
def test_n_step_return_walks_its_ring_from_tau(tau_slot, m):
    rng = np.random.default_rng(10 * tau_slot + m)
    R, gamma_powers = rng.normal(size=5), 0.9 ** np.arange(5)
    window = [R[(tau_slot + 1 + k) % 5] for k in range(m)]  # R_{τ+1}, …, R_{τ+m}
    G = 0.0
    for k in range(m):  # the direct sum, in order
        G += gamma_powers[k] * window[k]
    assert n_step_return(R, tau_slot, m, gamma_powers, False, 123.0) == G  # q unused
    q = rng.normal()
    assert n_step_return(R, tau_slot, m, gamma_powers, True, q) == G + gamma_powers[m] * q
    assert G == pytest.approx(math.fsum(0.9**k * window[k] for k in range(m)))


def test_n_step_return_is_the_books_sum_over_an_episode():
    # G_{τ:τ+n} = R_{τ+1} + γ R_{τ+2} + … + γ^{n−1} R_{τ+n} + γ^n q̂(S_{τ+n}, A_{τ+n})
    rewards, gamma, n = [1.0, -2.0, 0.5, 4.0, 3.0], 0.5, 3
    ring = np.array([0.0] + rewards[:n])  # R_1..R_n in slots 1..n, τ = 0 in slot 0
    want = 1.0 + 0.5 * -2.0 + 0.25 * 0.5 + 0.125 * 10.0
    assert n_step_return(ring, 0, n, gamma ** np.arange(n + 1), True, 10.0) == want


def test_td_error_is_r_plus_gamma_v_next_minus_v():
    assert td_error(1.0, 0.9, 2.0, 0.5) == (1.0 + 0.9 * 2.0) - 0.5
    assert td_error(-1.0, 1.0, 0.0, 3.0) == -4.0  # terminal S′: v̂(S′) = 0


def test_divergence_is_a_large_or_non_finite_error():
    assert not diverged(DIVERGENCE_THRESHOLD) and not diverged(-DIVERGENCE_THRESHOLD)
    assert diverged(DIVERGENCE_THRESHOLD * 1.0001) and diverged(-np.inf)
    assert diverged(np.nan)


def test_semi_gradient_and_actor_updates_are_the_scaled_additions():
    rng = np.random.default_rng(2)
    w, theta, phi = rng.normal(size=9), rng.normal(size=(3, 9)), rng.normal(size=9)
    alpha = np.full(9, 0.1)
    got = semi_gradient_update(w.copy(), 0.7, alpha, phi)
    np.testing.assert_array_equal(got, add_scaled(w.copy(), 0.7, alpha, phi))
    pi = np.array([0.2, 0.5, 0.3])
    steps = actor_step(pi, 1, 0.4, 2.0, np.empty(3))
    np.testing.assert_array_equal(steps, [0.4 * (0 - 0.2) / 2.0, 0.4 * (1 - 0.5) / 2.0, -0.06])
    got = actor_update(theta.copy(), steps, alpha, phi)
    for a in range(3):  # θ_a ← θ_a + α^θ I δ (e_A − π)_a / σ φ, row by row
        np.testing.assert_array_equal(got[a], add_scaled(theta[a].copy(), steps[a], alpha, phi))


def test_softmax_action_is_the_policy_then_its_inverse_cdf():
    h, pi = np.array([0.0, np.log(3.0)]), np.empty(2)
    assert softmax_action(h, 1.0, 0.2, pi) == 0
    np.testing.assert_array_equal(pi, softmax(h[None], 1.0)[0])
    assert softmax_action(h, 1.0, 0.25, pi) == 1
    h3 = np.array([1.0, 2.0, 0.5])
    for u in (0.0, 0.3, 0.7, 0.99):
        assert softmax_action(h3, 0.5, u, pi3 := np.empty(3)) == sample_action(
            softmax(h3[None], 0.5)[0], u
        )
        np.testing.assert_allclose(pi3, np.exp(h3 / 0.5) / np.exp(h3 / 0.5).sum())
