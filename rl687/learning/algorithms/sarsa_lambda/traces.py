"""The two vector steps of Sarsa(λ) with accumulating traces (Sutton & Barto, 2018, §12.7).

With q̂(s, a, w) = w_a·φ(s), the gradient ∇q̂(S, A, w) is φ(S) in the block of A
and zero in the others, so the trace z has the shape of w, one block per action.
Both functions are compiled once and called by the reference loop and the
engine's kernel alike, so the two compute every number by the same operations.
"""

from __future__ import annotations

from rl687.numerics.formulas import add_scaled
from rl687.numerics.jit import compiled


@compiled(forceinline=True)
def accumulate_trace(z, decay, action, phi):
    """The trace step z ← γλ z + ∇q̂(S, A, w): each entry times ``decay`` = γλ, φ(S) added to A's.

    Each entry is ``decay · z`` (then ``+ φ`` in the block of A): with λ = 0 that
    is ±0 everywhere but block A, which becomes φ(S) exactly.
    """
    for b in range(z.shape[0]):
        zb = z[b]
        if b == action:
            for f in range(zb.shape[0]):
                zb[f] = decay * zb[f] + phi[f]
        else:
            for f in range(zb.shape[0]):
                zb[f] = decay * zb[f]
    return z


@compiled(forceinline=True)
def traced_update(w, delta, alpha, z):
    """The update w ← w + α δ z, block by block by `rl687.numerics.formulas.add_scaled`."""
    for b in range(w.shape[0]):
        add_scaled(w[b], delta, alpha, z[b])
    return w
