"""The memory bound of many lanes: bytes a step must move against this machine's bandwidth.

With many lanes of actor-critic on a large basis, a lane's weights no longer stay
in the caches between its steps: 1000 lanes of Acrobot at order 3 hold
1000 × (1 + |A|) × 4096 float64 weights, 131 MB. One step of a lane then reads
and writes its critic w and its actor θ (one pass over both, the update and the
values at S' together), reads φ(S) and φ(S') and writes φ(S'):

    bytes per step = 8 F (2 (1 + |A|) + 3).

No implementation that keeps its weights in memory can take a step faster than
those bytes take to move: `bound_us` is that time at the bandwidth measured by
`bandwidth`, a read-and-write pass over an array much larger than the caches.
"""

from __future__ import annotations

import time

import numpy as np


def bytes_per_step(n_features: int, n_actions: int) -> int:
    """Bytes one actor-critic step of a lane moves: 8 F (2 (1 + |A|) + 3)."""
    return 8 * n_features * (2 * (1 + n_actions) + 3)


def bandwidth(n_bytes: int = 512 * 2**20, repeats: int = 5) -> float:
    """Bytes per second of a read-and-write pass over ``n_bytes`` of float64 (best of ``repeats``).

    The pass is ``x ← x + c``, in place: every element read once and written
    once, as a lane's weights are in a step.
    """
    x = np.zeros(n_bytes // 8)
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        np.add(x, 1.0, out=x)
        best = min(best, time.perf_counter() - start)
    return 2 * x.nbytes / best


def bound_us(n_features: int, n_actions: int, bytes_per_second: float) -> float:
    """µs per step that moving `bytes_per_step` at ``bytes_per_second`` takes."""
    return bytes_per_step(n_features, n_actions) / bytes_per_second * 1e6
