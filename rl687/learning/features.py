"""Linear features: the Fourier cosine basis and one-hot states.

The order-k Fourier basis over a d-dimensional state (Konidaris, Osentoski &
Thomas, 2011) has one feature per coefficient vector c ∈ {0, …, k}^d,

    φ_c(s) = cos(π c · x),    x_j = clip((s_j − low_j) / (high_j − low_j), 0, 1),

so (k + 1)^d features; c = 0 is the constant feature. Evaluated directly that is
(k + 1)^d cosines per state. Since cos(π c·x) = Re ∏_j exp(iπ c_j x_j), the same
features follow from the (k + 1)·d phasors exp(iπ m x_j), m = 0..k, by (k + 1)^d
complex products built one dimension at a time; `FourierBasis` uses that form
when it is the faster one (a fixed rule on the basis' size, so the choice never
changes a result from one run to the next).

Step sizes may be scaled per feature, α_c = α / ‖c‖₂ (α for c = 0), as Konidaris
et al. suggest for higher orders.
"""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import gymnasium as gym
import numpy as np
from numba.core.errors import TypingError
from numba.extending import overload

from rl687.envs import specs
from rl687.errors import ConfigError
from rl687.numerics.jit import INNER, JIT, compiled

#: Use the phasor form from this many features on (measured with ``rl687 bench``).
PHASOR_MIN_FEATURES = 16


def default_bounds(env_id: str, obs_space: gym.Space) -> tuple[tuple[float, float], ...]:
    """Return the Fourier input bounds used for ``env_id`` when none are given.

    Those its declaration gives (`rl687.envs.specs.Environment.bounds`: the
    study's ranges for CartPole, the coordinate range for the GridWorld), else
    its ``Box`` observation space, which must then be finite.
    """
    declared = specs.get(env_id).bounds
    if declared is not None:
        return declared
    if not isinstance(obs_space, gym.spaces.Box):
        raise ConfigError(
            f"bounds must be given for {env_id}: Fourier inputs are defined for Box "
            f"observations, and its observation space is {obs_space}"
        )
    low, high = obs_space.low.astype(float), obs_space.high.astype(float)
    if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
        raise ConfigError(
            f"bounds must be given for {env_id}: its observation space is unbounded "
            f"(low={low.tolist()}, high={high.tolist()})"
        )
    return tuple(zip(low.tolist(), high.tolist(), strict=True))


class FourierBasis:
    """The order-k Fourier cosine basis over a box of d dimensions.

    Parameters
    ----------
    order : int
        The order k >= 0.
    bounds : sequence of (low, high), length d
        Each state dimension is scaled from [low, high] to [0, 1], then clipped.

    Attributes
    ----------
    C : ndarray(int, ndim=2)
        Coefficient vectors, shape ((k + 1) ** d, d), in ``itertools.product``
        order (the first dimension varies slowest).
    n_features : int
        (k + 1) ** d.
    method : str
        ``"phasor"`` or ``"direct"``: how `__call__` evaluates the features.

    Examples
    --------
    Order 1 over two dimensions, the second from 0 to 2: four features, one per c.

    >>> import numpy as np
    >>> from rl687.learning.features import FourierBasis
    >>> basis = FourierBasis(1, [(0.0, 1.0), (0.0, 2.0)])
    >>> basis.n_features, basis.C.tolist()
    (4, [[0, 0], [0, 1], [1, 0], [1, 1]])
    >>> basis.scale(np.array([0.5, 3.0]))  # x, clipped to [0, 1]
    array([0.5, 1. ])
    >>> basis(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]))  # cos(π c·x)
    array([[ 1.,  1.,  1.,  1.],
           [ 1.,  1., -1., -1.],
           [ 1., -1., -1.,  1.]])
    >>> basis.step_sizes(0.1, scaled=True)  # α / ‖c‖₂, α for c = 0
    array([0.1       , 0.1       , 0.1       , 0.07071068])
    """

    def __init__(self, order: int, bounds) -> None:
        bounds = np.asarray(bounds, dtype=float)
        self.order = int(order)
        self.d = bounds.shape[0]
        self.low = bounds[:, 0].copy()
        self.width = bounds[:, 1] - bounds[:, 0]
        self.C = np.array(list(itertools.product(range(order + 1), repeat=self.d)), dtype=np.int64)
        self.n_features = len(self.C)
        self._pi_C = math.pi * self.C.astype(float)
        self._pi_m = math.pi * np.arange(order + 1, dtype=float)
        self.method = "phasor" if self.n_features >= PHASOR_MIN_FEATURES else "direct"

    def scale(self, s: np.ndarray) -> np.ndarray:
        """Map states to x ∈ [0, 1]^d: x = clip((s − low) / (high − low), 0, 1)."""
        x = (np.asarray(s, dtype=float) - self.low) / self.width
        return np.minimum(np.maximum(x, 0.0, out=x), 1.0, out=x)

    def __call__(self, s: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Return φ(s), shape (..., n_features), for states of shape (..., d).

        ``out``, if given, receives the features (a C-contiguous array, such as one
        slot of a ring buffer), so a loop that passes it allocates nothing.
        """
        return self.phasor(s, out) if self.method == "phasor" else self.direct(s, out)

    def kernel_args(self) -> FourierPhasor | FourierDirect:
        """The basis as `features_into` takes it: its arrays for the method it uses."""
        if self.method == "phasor":
            return FourierPhasor(self.low, self.width, self._pi_m)
        return FourierDirect(self.low, self.width, self._pi_C)

    def batch(self, states: np.ndarray, out: np.ndarray) -> np.ndarray:
        """φ of a batch of states (L, d) into ``out`` (L, n_features, C-contiguous)."""
        return self(states, out)

    def _rows(self, s: np.ndarray, out: np.ndarray | None):
        s = np.asarray(s)
        lead = s.shape[:-1]
        if out is None:
            out = np.empty(lead + (self.n_features,))
        return s.reshape(-1, self.d), out.reshape(-1, self.n_features), out

    def direct(self, s: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """φ_c = cos(π c·x) evaluated as written, one cosine per feature."""
        rows, flat, out = self._rows(s, out)
        _fourier_direct(rows, self.low, self.width, self._pi_C, flat)
        return out

    def phasor(self, s: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """φ_c = Re ∏_j exp(iπ c_j x_j), from (k + 1)·d cosines and sines."""
        rows, flat, out = self._rows(s, out)
        _fourier_phasor(rows, self.low, self.width, self._pi_m, flat)
        return out

    def step_sizes(self, alpha: float, scaled: bool) -> np.ndarray:
        """Per-feature step sizes: α, or α / ‖c‖₂ with α for c = 0 (Konidaris et al.)."""
        norms = np.linalg.norm(self.C, axis=1)
        if not scaled:
            return np.full(self.n_features, float(alpha))
        return float(alpha) / np.where(norms == 0, 1.0, norms)


@compiled(inline=True)
def _scaled(s, low, width, x):
    """Scale one state: x = clip((s − low) / (high − low), 0, 1), NaN staying NaN."""
    for j in range(x.shape[0]):
        v = (np.float64(s[j]) - low[j]) / width[j]
        if v < 0.0:
            v = 0.0
        if v > 1.0:
            v = 1.0
        x[j] = v
    return x


@compiled
def _fourier_direct(states, low, width, pi_C, out, which=None):
    """out[i, c] = cos(π c·x_i), the products summed over j = 0, 1, … in order.

    Only the rows i of ``which`` (a mask), if given; the others are left as they are.
    """
    F, d = pi_C.shape
    x = np.empty(d)
    for i in range(states.shape[0]):
        if which is not None and not which[i]:
            continue
        _scaled(states[i], low, width, x)
        for c in range(F):
            z = x[0] * pi_C[c, 0]
            for j in range(1, d):
                z += x[j] * pi_C[c, j]
            out[i, c] = math.cos(z)
    return out


@compiled
def _fourier_phasor(states, low, width, pi_m, out, which=None):
    """out[i, c] = Re ∏_j exp(iπ c_j x_j), built from the last dimension to the first.

    After dimension j the partial products of coordinates j..d−1 lie along one
    axis, c_j varying slowest, which is the order of `FourierBasis.C`. Only the
    rows i of ``which`` (a mask), if given; the others are left as they are.
    """
    d, K = low.shape[0], pi_m.shape[0]
    F = out.shape[1]
    x = np.empty(d)
    re, im = np.empty((d, K)), np.empty((d, K))
    a_re, a_im = np.empty(F), np.empty(F)
    b_re, b_im = np.empty(F), np.empty(F)
    for i in range(states.shape[0]):
        if which is not None and not which[i]:
            continue
        _scaled(states[i], low, width, x)
        for j in range(d):
            for m in range(K):
                angle = x[j] * pi_m[m]
                if angle == 0.0:  # m = 0, or x_j = 0: cos(±0) = 1 and sin(±0) = ±0 exactly
                    re[j, m], im[j, m] = 1.0, angle
                else:
                    re[j, m], im[j, m] = math.cos(angle), math.sin(angle)
        size = K
        for m in range(K):  # element by element: a slice assignment compiles a shape check
            a_re[m], a_im[m] = re[d - 1, m], im[d - 1, m]
        for j in range(d - 2, 0, -1):
            for m in range(K):
                cr, ci = re[j, m], im[j, m]
                base = m * size
                for k in range(size):
                    b_re[base + k] = cr * a_re[k] - ci * a_im[k]
                    b_im[base + k] = cr * a_im[k] + ci * a_re[k]
            size *= K
            a_re, b_re = b_re, a_re
            a_im, b_im = b_im, a_im
        if d == 1:
            for c in range(F):
                out[i, c] = a_re[c]
            continue
        row = out[i]
        for m in range(K):  # the first dimension: only the real part is needed
            cr, ci = re[0, m], im[0, m]
            base = m * size
            for k in range(size):
                row[base + k] = cr * a_re[k] - ci * a_im[k]
    return out


class FourierDirect(NamedTuple):
    """A Fourier basis as `features_into` takes it, evaluated directly (`_fourier_direct`)."""

    low: np.ndarray  # (d,)
    width: np.ndarray  # (d,) high − low
    pi_C: np.ndarray  # (F, d) π c of every coefficient vector c


class FourierPhasor(NamedTuple):
    """A Fourier basis as `features_into` takes it, evaluated by phasors (`_fourier_phasor`)."""

    low: np.ndarray  # (d,)
    width: np.ndarray  # (d,) high − low
    pi_m: np.ndarray  # (k + 1,) π m, m = 0..k


class Table(NamedTuple):
    """Tabular features as `features_into` takes them: φ(s) = table[s]."""

    table: np.ndarray  # (n_states, F)


def features_into(feat, observations, out, which=None):
    """φ of every lane, or of the lanes of the mask ``which``, into ``out`` (from `kernel_args`).

    ``observations`` are what the environment's observations are to the
    features (`rl687.envs.batched.observe_native`): (L, d) states, which a
    Fourier basis reads (`FourierDirect`, `FourierPhasor`), or (L,) integer
    states of a ``Discrete`` environment, whose features are rows of a `Table`.
    In compiled code, the function of ``feat``'s kind, chosen when numba
    compiles the caller for its type: only that one is compiled. The rows of
    lanes outside ``which`` are left as they are.
    """
    if isinstance(feat, FourierDirect):
        return _fourier_direct(observations, feat.low, feat.width, feat.pi_C, out, which)
    if isinstance(feat, FourierPhasor):
        return _fourier_phasor(observations, feat.low, feat.width, feat.pi_m, out, which)
    rows = slice(None) if which is None else which
    out[rows] = feat.table[observations[rows]]
    return out


@overload(features_into, jit_options={**JIT, **INNER})
def _features_into(feat, observations, out, which=None):
    kind = getattr(feat, "instance_class", None)
    if kind is FourierDirect:
        return lambda feat, observations, out, which=None: _fourier_direct(
            observations, feat.low, feat.width, feat.pi_C, out, which
        )
    if kind is FourierPhasor:
        return lambda feat, observations, out, which=None: _fourier_phasor(
            observations, feat.low, feat.width, feat.pi_m, out, which
        )
    if kind is Table:

        def rows(feat, observations, out, which=None):
            for i in range(observations.shape[0]):
                if which is not None and not which[i]:
                    continue
                row = feat.table[observations[i]]
                for f in range(out.shape[1]):  # element by element: see `_fourier_phasor`
                    out[i, f] = row[f]
            return out

        return rows
    raise TypingError(f"features_into takes a feature map's kernel_args(); got {feat}")


class TabularFeatures:
    """Features of a ``Discrete`` environment, precomputed per state: φ(s) = table[s].

    Parameters
    ----------
    table : ndarray(float, ndim=2)
        Row s is φ(s); shape (n_states, n_features).
    basis : FourierBasis, optional
        The basis the table was computed from, if any: its coefficient vectors
        give the per-feature step sizes (`step_sizes`).
    """

    def __init__(self, table: np.ndarray, basis: FourierBasis | None = None) -> None:
        self.table = np.ascontiguousarray(table, dtype=float)
        self.n_features = self.table.shape[1]
        self.basis = basis

    def __call__(self, s, out: np.ndarray | None = None) -> np.ndarray:
        """Return φ(s), shape (..., n_features), for integer states s (into ``out`` if given)."""
        phi = self.table[np.asarray(s, dtype=np.int64)]
        if out is None:
            return phi
        out[...] = phi
        return out

    def kernel_args(self) -> Table:
        """The table as `features_into` takes it."""
        return Table(self.table)

    def batch(self, states: np.ndarray, out: np.ndarray) -> np.ndarray:
        """φ of a batch of integer states (L,) into ``out`` (L, n_features)."""
        return np.take(self.table, states, axis=0, out=out)


def make_features(config, obs_space: gym.Space):
    """Build the feature map of ``config`` for an environment's observation space.

    Returns an object with ``n_features`` and ``__call__(observations) -> φ`` and,
    for Fourier features, ``step_sizes``. For the GridWorld the Fourier inputs
    are the (row, column) coordinates of each cell. With another of the
    environment's observations (``config.observation``), the basis is over that
    observation, bounded by its declaration (`rl687.envs.specs.Observation`), and
    ``obs_space``, gymnasium's, is not read.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import numpy as np
    >>> import rl687
    >>> from rl687.learning.features import make_features
    >>> config = rl687.make_config("sarsa", env_id="CartPole-v1", order=3)
    >>> phi = make_features(config, gym.make("CartPole-v1").observation_space)
    >>> type(phi).__name__, phi.n_features, phi.method  # (3 + 1) ** 4
    ('FourierBasis', 256, 'phasor')

    On the GridWorld, φ is a table with a row per state: the basis at the state's
    cell (row, column), each from 0 to 4; here the rows of the start (0, 0) and
    of the goal (4, 4).

    >>> grid = rl687.make_config("sarsa", env_id=rl687.GRIDWORLD_ID, order=1)
    >>> phi = make_features(grid, gym.make(grid.env_id).observation_space)
    >>> type(phi).__name__, phi.n_features
    ('TabularFeatures', 4)
    >>> phi(np.array([0, 22]))
    array([[ 1.,  1.,  1.,  1.],
           [ 1., -1., -1.,  1.]])

    Another observation the environment declares has its own bounds: Acrobot's state
    (θ₁, θ₂, θ̇₁, θ̇₂), four numbers, so 4⁴ features at order 3 where its six-number
    observation has 4⁶.

    >>> state = rl687.make_config("sarsa", env_id="Acrobot-v1", order=3, observation="state")
    >>> phi = make_features(state, gym.make("Acrobot-v1").observation_space)
    >>> phi.n_features, np.round(phi.low / np.pi, 6).tolist()
    (256, [-1.0, -1.0, -4.0, -9.0])
    """
    view = specs.get(config.env_id).observation(config.observation)
    if view is not None:
        return FourierBasis(config.order, config.bounds or view.bounds)
    if isinstance(obs_space, gym.spaces.Discrete):
        if config.features == "onehot":
            return TabularFeatures(np.eye(obs_space.n))
        from rl687.envs.gridworld import CELLS

        bounds = config.bounds or default_bounds(config.env_id, obs_space)
        basis = FourierBasis(config.order, bounds)
        return TabularFeatures(basis(np.array(CELLS, dtype=float)), basis)
    bounds = config.bounds or default_bounds(config.env_id, obs_space)
    return FourierBasis(config.order, bounds)


def step_sizes(features, alpha: float, scaled: bool) -> np.ndarray:
    """Per-feature step sizes for ``features`` (scaled only for a Fourier basis)."""
    basis = features if isinstance(features, FourierBasis) else features.basis
    if basis is None:
        return np.full(features.n_features, float(alpha))
    return basis.step_sizes(alpha, scaled)
