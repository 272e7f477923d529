"""The options every compiled function of rl687 is built with (`numba.njit`).

``cache``: compiled once per machine and kept next to the source; ``nogil``:
worker threads could share a process; ``error_model="numpy"``: x / 0 gives inf
or NaN as numpy does, instead of raising. No ``fastmath``: the compiler may not
reorder or fuse floating-point operations, so each result is the IEEE result of
the operations as written.
"""

JIT = {"cache": True, "nogil": True, "error_model": "numpy"}
