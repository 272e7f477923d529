"""The book's quantities, and the small formulas beneath them, shared by both loops.

Each is written once, as a compiled function of one lane (`numba`), and called
from both the single-run reference loops and the batched steps of
`rl687.learning.algorithms` (the array wrappers at the end serve the notebooks). Each
is compiled once, as a function of its own, which LLVM inlines into the loops
that call it (``forceinline``, see `rl687.numerics.jit`); only the few lines beneath
another formula (`softmax_into`, `sample_action`, `discounted_sum`) are
inlined by numba. So every
number is computed by the same floating-point operations in the same order,
whichever loop asks for it: the reference loop and the engine agree by
construction, and ``tests/learning/test_equivalence.py`` checks that they do.

The book's quantities (Sutton & Barto, 2018): the n-step return
(`n_step_return`), the TD error (`td_error`), the ε-greedy and softmax choices
(`epsilon_greedy_action`, `softmax_action`), and the semi-gradient updates of
the weights (`semi_gradient_update`, `actor_step` with `actor_update`, and
their one-pass form `add_scaled_dots`), with the test that stops a diverging
run (`diverged`). Dot products are summed in a fixed order (eight
interleaved partial sums, then combined pairwise), never by BLAS, whose order
depends on the CPU: that is what makes a result the same bit for bit on any
machine.

Randomness comes in as uniforms drawn by the caller from the lane's generator:
ε-greedy takes two per decision (its random ties too), the softmax policy one.
"""

from __future__ import annotations

import math

import numpy as np

from rl687.numerics.jit import compiled
from rl687.numerics.simd import MAX_ROWS, MIN_ROWS, add_scaled_sums8, combine8, partial_sums8

#: A TD error larger than this (or not finite) marks the run as diverged.
DIVERGENCE_THRESHOLD = 1e6


@compiled(forceinline=True)
def epsilon_at(episode, epsilon, decay, every, floor):
    """ε in episode ``episode`` (from 0): max(floor, ε₀ − decay · ⌊episode / every⌋)."""
    return max(floor, epsilon - decay * (episode // every))


# --- the book's quantities -------------------------------------------------------


@compiled(forceinline=True)
def n_step_return(R, tau_slot, m, gamma_powers, bootstrap, q):
    """The n-step return G_{τ:τ+n} of n-step SARSA (Sutton & Barto, 2018, §7.2 and §10.2).

        G_{τ:τ+n} = Σ_{k=0}^{m−1} γ^k R_{τ+1+k}  +  γ^m q̂(S_{τ+m}, A_{τ+m}, w),

    m = min(n, T − τ), the last term only if ``bootstrap``: unless the episode
    terminated at τ + m = T (an episode cut by the time limit bootstraps from
    its last state). The rewards are in a ring: R_{τ+1+k} in slot
    (``tau_slot`` + 1 + k) mod len(R). ``gamma_powers`` is (γ^0, γ^1, …) and
    ``q`` the action value q̂(S_{τ+m}, A_{τ+m}, w), read only if ``bootstrap``.
    The terms are added in order k = 0, 1, …, then the bootstrap.
    """
    n1 = R.shape[0]
    G = 0.0
    slot = tau_slot
    for k in range(m):  # slot = (tau_slot + 1 + k) mod len(R), without a division
        slot = slot + 1 if slot + 1 < n1 else 0
        G += gamma_powers[k] * R[slot]
    if bootstrap:
        G = G + gamma_powers[m] * q
    return G


@compiled(forceinline=True)
def td_error(R, gamma, v_next, v):
    """The TD error δ = R + γ v̂(S′, w) − v̂(S, w) (Sutton & Barto, 2018, eq. 6.5; §13.5).

    ``v_next`` is v̂(S′, w), 0 when S′ is terminal; ``v`` is v̂(S, w).
    """
    return R + gamma * v_next - v


@compiled(forceinline=True)
def diverged(delta):
    """Whether an update of error δ stops the run: ``|δ|`` > `DIVERGENCE_THRESHOLD`, or NaN."""
    return not abs(delta) <= DIVERGENCE_THRESHOLD


@compiled(forceinline=True)
def semi_gradient_update(w, delta, alpha, phi):
    """The semi-gradient update w ← w + α δ ∇v̂(S, w) (Sutton & Barto, 2018, §9.3, §9.4).

    For a linear v̂, ∇v̂(S, w) = φ(S).

    The update of the critic of one-step actor-critic (§13.5) with δ the TD
    error, and of n-step SARSA (§10.2) on the weights w_{A_τ} of action A_τ with
    δ = G_{τ:τ+n} − q̂(S_τ, A_τ, w). α has one entry per feature, or one for
    all (`add_scaled`).
    """
    return add_scaled(w, delta, alpha, phi)


@compiled(forceinline=True)
def epsilon_greedy_action(q, u0, u1, epsilon, random_ties):
    """The ε-greedy choice (Sutton & Barto, 2018, §2.2, §5.4, §10.2), from two uniforms.

    With probability ε an action uniformly at random, ``⌊u₁·|A|⌋`` if u₀ < ε;
    otherwise the greedy argmax_a q(a). A tie between k greedy actions goes to
    the lowest index, or with ``random_ties`` to one of the k uniformly at random,
    as the book's argmax breaks them (§2.4, p. 32): the j-th tied action in index
    order, j = ⌊u₁·k⌋. A greedy choice leaves u₁ unused otherwise, and u₁ is
    independent of u₀, so the tie costs no draw of its own: either way a decision
    takes the same two uniforms, and random ties change nothing but the choice
    among tied values.
    """
    n_actions = q.shape[0]
    best, top = 0, q[0]
    for a in range(1, n_actions):  # written as selects: no branch to mispredict
        better = q[a] > top
        best = a if better else best
        top = q[a] if better else top
    if random_ties and u0 >= epsilon:
        tied = 0
        for a in range(n_actions):
            tied += q[a] == top
        if tied > 1:
            j = min(int(u1 * tied), tied - 1)
            for a in range(n_actions):
                if q[a] == top:
                    if j == 0:
                        best = a
                        break
                    j -= 1
    uniform = min(int(u1 * n_actions), n_actions - 1)
    return uniform if u0 < epsilon else best


@compiled(forceinline=True)
def softmax_action(h, sigma, u, pi):
    """The softmax choice ``A ~ π(·|s, θ)`` (Sutton & Barto, 2018, §13.2, eq. 13.2), one uniform.

        π(a|s, θ) = exp(h(s, a, θ) / σ) / Σ_b exp(h(s, b, θ) / σ)

    of the preferences ``h`` at temperature σ, into ``pi`` (`softmax_into`),
    and the action where u falls in its CDF (`sample_action`).
    """
    softmax_into(h, sigma, pi)
    return sample_action(pi, u)


@compiled(forceinline=True)
def actor_update(theta, steps, alpha_theta, phi):
    """θ_a ← θ_a + α^θ steps_a φ(S) for every action a (Sutton & Barto, 2018, §13.5).

    With ``steps`` = `actor_step` = ``I δ (e_A − π(·|S)) / σ``, this is the actor's
    update ``θ ← θ + α^θ I δ ∇ln π(A|S, θ)`` of one-step actor-critic: for the
    softmax in linear preferences θ_a·φ(S) / σ the eligibility vector is
    ``∇ln π(A|S, θ) = (e_A − π(·|S)) φ(S)ᵀ / σ`` (eq. 13.9, with the temperature).
    """
    for a in range(theta.shape[0]):
        add_scaled(theta[a], steps[a], alpha_theta, phi)
    return theta


# --- the compiled formulas of one lane -------------------------------------------


@compiled(forceinline=True)
def dot(a, b):
    """a·b = Σ_i a_i b_i, summed as eight interleaved partial sums combined pairwise.

    Partial sum j adds a_i b_i for i ≡ j (mod 8) over the whole blocks of eight,
    in order (`rl687.numerics.simd.partial_sums8`); they are combined as
    ((s₀ + s₁) + (s₂ + s₃)) + ((s₄ + s₅) + (s₆ + s₇)), then the last n mod 8
    products are added in order.
    """
    n = a.shape[0]
    if b.shape[0] != n:
        raise ValueError("dot: a and b must have the same length")
    n8 = n - n % 8
    s = combine8(partial_sums8(a, b, n8)) if n8 > 0 else 0.0  # eight zeros sum to 0.0
    for i in range(np.uint64(n8), np.uint64(n)):  # unsigned: no test for negative indices
        s += a[i] * b[i]
    return s


@compiled(forceinline=True)
def add_scaled_dots(x, Y, steps, phi, psi, out):
    """Add steps₀ φ to x and steps_{1+k} φ to each row Y_k; then out = (x·ψ, Y_0·ψ, …).

    The same numbers as `add_scaled` on each vector (α = 1) followed by `dot`
    with ψ, in one pass that reads φ and ψ once (`rl687.numerics.simd.add_scaled_sums8`,
    for `MIN_ROWS` to `MAX_ROWS` rows of Y; else one vector at a time). With
    x = w, the rows of Y = θ and the steps of one-step actor-critic, this is the
    update of a step followed by v̂(S′, w) and the preferences θ_a·φ(S′) the
    next step needs.
    """
    n = x.shape[0]
    K = Y.shape[0]
    if (
        Y.shape[1] != n or phi.shape[0] != n or psi.shape[0] != n
        or steps.shape[0] < 1 + K or out.shape[0] < 1 + K
    ):  # fmt: skip
        raise ValueError(
            "add_scaled_dots: x, the rows of Y, phi and psi must have one length, "
            "steps and out one more entry than Y has rows"
        )
    n8 = n - n % 8 if MIN_ROWS <= K <= MAX_ROWS else 0  # else every element one at a time
    if n8 > 0:
        add_scaled_sums8(x, Y, steps, phi, psi, n8, out)
    for k in range(1 + K):  # x is row 0, then the rows of Y; the elements past n8 in order
        z = x if k == 0 else Y[k - 1]
        if n8 == 0:
            for f in range(n):
                z[f] = z[f] + steps[k] * phi[f]
            out[k] = dot(z, psi)
            continue
        for f in range(n8, n):
            z[f] = z[f] + steps[k] * phi[f]
            out[k] += z[f] * psi[f]
    return out


@compiled(forceinline=True)
def add_scaled(x, c, alpha, phi):
    """Add (α c) φ to x in place; α has one entry per feature, or one for all."""
    if alpha.shape[0] == 1:
        step = alpha[0] * c
        for f in range(x.shape[0]):
            x[f] = x[f] + step * phi[f]
    else:
        for f in range(x.shape[0]):
            x[f] = x[f] + (alpha[f] * c) * phi[f]
    return x


@compiled(forceinline=True)
def q_values(w, phi, out):
    """q̂(s, a, w) = w_a·φ(s) for every action a, into ``out`` (w of shape (|A|, d))."""
    for a in range(w.shape[0]):
        out[a] = dot(w[a], phi)
    return out


@compiled(inline=True)
def softmax_into(h, sigma, out):
    """π(a|s) = exp((h_a − max h) / σ) / Σ_b exp((h_b − max h) / σ), into ``out``."""
    top = h[0]
    for a in range(1, h.shape[0]):
        top = max(top, h[a])
    total = 0.0
    for a in range(h.shape[0]):
        out[a] = math.exp((h[a] - top) / sigma)
        total += out[a]
    for a in range(h.shape[0]):
        out[a] = out[a] / total
    return out


@compiled(inline=True)
def sample_action(pi, u):
    """Invert the CDF: the first a with u < Σ_{b <= a} π(b) (the last action at worst)."""
    cdf = 0.0
    a = 0
    for b in range(pi.shape[0] - 1):
        cdf += pi[b]
        if u >= cdf:
            a += 1
    return a


@compiled(forceinline=True)
def actor_step(pi, action, coef, sigma, out):
    """The actor's step per action, c (e_A − π) / σ, into ``out``: ∇ ln π = (e_A − π) φᵀ / σ.

    With c = I·δ, the actor update of one-step actor-critic is
    θ_a ← θ_a + [I δ (e_A − π)_a / σ] (α^θ ⊙ φ) for each action a.
    """
    for a in range(pi.shape[0]):
        out[a] = (coef * ((1.0 if a == action else 0.0) - pi[a])) / sigma
    return out


@compiled(inline=True)
def discounted_sum(rewards, gamma_powers, m):
    """G = Σ_{k=0}^{m−1} γ^k R_{τ+1+k} of the rewards in order: `n_step_return` without bootstrap.

    The rewards in order are the ring whose slot τ is the last, so the terms
    are those of `n_step_return`, added in the same order k = 0, 1, ….
    """
    return n_step_return(rewards, rewards.shape[0] - 1, m, gamma_powers, False, 0.0)


# --- array versions, for the reference loops and the notebooks -------------------


@compiled
def _dots(a, b, out):
    for i in range(a.shape[0]):
        out[i] = dot(a[i], b[i])
    return out


@compiled
def _softmax_rows(h, sigma, out):
    for i in range(h.shape[0]):
        softmax_into(h[i], sigma[i], out[i])
    return out


def _rows(x: np.ndarray, width: int) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=float).reshape(-1, width)


def linear_values(w: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Linear values w·φ along the last axis: q̂(s, ·, w) for w of shape (..., |A|, d)."""
    w, phi = np.asarray(w, dtype=float), np.asarray(phi, dtype=float)
    if w.ndim > phi.ndim:
        phi = phi[..., None, :]
    w, phi = np.broadcast_arrays(w, phi)
    d = w.shape[-1]
    return _dots(_rows(w, d), _rows(phi, d), np.empty(w.size // d)).reshape(w.shape[:-1])


def epsilon_greedy(q: np.ndarray, u: np.ndarray, epsilon, random_ties: bool = False) -> np.ndarray:
    """ε-greedy actions from q (..., |A|) and two uniforms u (..., 2) per decision.

    Ties between greedy actions go to the lowest index, or with ``random_ties`` to
    one of them at random (`epsilon_greedy_action`).
    """
    q, u = np.asarray(q, dtype=float), np.asarray(u, dtype=float)
    eps = np.broadcast_to(epsilon, q.shape[:-1]).ravel()
    rows, us = _rows(q, q.shape[-1]), _rows(u, 2)
    ties = bool(random_ties)
    actions = [
        epsilon_greedy_action(rows[i], us[i, 0], us[i, 1], eps[i], ties) for i in range(len(rows))
    ]
    return np.array(actions, dtype=np.int64).reshape(q.shape[:-1])


def softmax(h: np.ndarray, sigma) -> np.ndarray:
    """The softmax policy π(·|s) of preferences h (..., |A|) at temperature σ."""
    h = np.asarray(h, dtype=float)
    sig = np.ascontiguousarray(np.broadcast_to(sigma, h.shape[:-1]), dtype=float).ravel()
    rows = _rows(h, h.shape[-1])
    return _softmax_rows(rows, sig, np.empty_like(rows)).reshape(h.shape)
