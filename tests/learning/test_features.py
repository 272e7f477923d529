import itertools
import math

import numpy as np
import pytest

import rl687
from rl687.envs import specs
from rl687.learning.features import (
    PHASOR_MIN_FEATURES,
    FourierBasis,
    make_features,
)


@pytest.mark.parametrize("order,d", [(0, 3), (1, 2), (2, 4), (3, 6), (10, 4), (4, 6), (5, 1)])
def test_phasor_form_equals_the_direct_formula(order, d):
    basis = FourierBasis(order, [(0.0, 1.0)] * d)
    x = np.random.default_rng(order * 10 + d).random((7, d))
    np.testing.assert_allclose(basis.phasor(x), basis.direct(x), rtol=0, atol=1e-12)


def test_direct_formula_by_hand():
    basis = FourierBasis(2, [(0.0, 1.0)] * 3)
    x = np.array([0.1, 0.7, 0.35])
    want = [
        math.cos(math.pi * (a * x[0] + b * x[1] + c * x[2]))
        for a, b, c in itertools.product(range(3), repeat=3)
    ]
    np.testing.assert_allclose(basis(x), want, atol=1e-15)
    assert basis.n_features == 27
    assert basis(x)[0] == 1.0  # c = 0 is the constant feature


def test_states_are_scaled_by_bounds_and_clipped():
    basis = FourierBasis(1, specs.get("CartPole-v1").bounds)
    s = np.array([4.8, -4.0, 0.0, 100.0])
    np.testing.assert_array_equal(basis.scale(s), [1.0, 0.0, 0.5, 1.0])


def test_the_faster_form_is_chosen_by_size_and_gives_the_same_row_alone_or_in_a_batch():
    small, large = FourierBasis(1, [(0, 1)] * 3), FourierBasis(3, [(0, 1)] * 6)
    assert small.n_features < PHASOR_MIN_FEATURES <= large.n_features
    assert (small.method, large.method) == ("direct", "phasor")
    x = np.random.default_rng(0).random((5, 6))
    batch = large(x)
    for i in range(5):
        np.testing.assert_array_equal(large(x[i]), batch[i])
    out = np.empty((5, large.n_features))
    assert large(x, out=out) is out
    np.testing.assert_array_equal(out, batch)
    into = np.empty_like(out)
    large.batch(x, into)
    np.testing.assert_array_equal(into, batch)


def test_scaled_step_sizes():
    basis = FourierBasis(2, [(0, 1)] * 2)
    alpha = basis.step_sizes(0.1, scaled=True)
    norms = np.linalg.norm(basis.C, axis=1)
    assert alpha[0] == 0.1
    np.testing.assert_allclose(alpha[1:], 0.1 / norms[1:])
    np.testing.assert_array_equal(basis.step_sizes(0.1, scaled=False), 0.1)


def test_gridworld_features_are_a_table_over_cells():
    import gymnasium as gym

    env = gym.make(rl687.GRIDWORLD_ID)
    c = rl687.make_config("sarsa", env_id=rl687.GRIDWORLD_ID, order=1)
    f = make_features(c, env.observation_space)
    assert f.table.shape == (23, 4)
    # cell (4, 4), the goal, is x = (1, 1): features cos(0), cos(π), cos(π), cos(2π)
    np.testing.assert_allclose(f(22), [1, -1, -1, 1], atol=1e-15)
    onehot = make_features(c.replace(features="onehot"), env.observation_space)
    np.testing.assert_array_equal(onehot(np.array([3, 5])), np.eye(23)[[3, 5]])


def test_features_into_computes_the_rows_of_its_mask_in_compiled_code_and_leaves_the_rest():
    import gymnasium as gym
    from numba import njit

    from rl687.learning.features import TabularFeatures, features_into

    @njit
    def into(feat, observations, out, which):
        return features_into(feat, observations, out, which)

    env = gym.make(rl687.GRIDWORLD_ID)
    table = make_features(
        rl687.make_config("sarsa", env_id=rl687.GRIDWORLD_ID, order=1), env.observation_space
    )
    assert isinstance(table, TabularFeatures)
    rng = np.random.default_rng(1)
    which = np.array([True, False, True, True, False, False, True])
    cases = [
        (FourierBasis(1, [(0, 1)] * 3), rng.random((7, 3))),  # direct
        (FourierBasis(3, [(0, 1)] * 6), rng.random((7, 6))),  # phasor
        (table, rng.integers(23, size=7)),
    ]
    for features, obs in cases:
        full = np.empty((7, features.n_features))
        features.batch(obs, full)
        out = np.full_like(full, -7.0)
        into(features.kernel_args(), obs, out, which)
        np.testing.assert_array_equal(out[which], full[which])
        assert (out[~which] == -7.0).all()


def test_the_basis_and_make_features_show_examples():
    """Each has an ``Examples`` section that pytest runs (``--doctest-modules``)."""
    for obj in (FourierBasis, make_features):
        assert "Examples\n    --------\n" in obj.__doc__, obj.__name__
