"""The code that decides a result, and its digest: what both caches are keyed by.

A learning run's numbers are decided by its algorithm's folder, the engine, the
environments, the features, the book's formulas, the random streams, the
configuration's checks, and how the loops are compiled (numba's options and the
vector intrinsics). Those folders are `RESULT_CODE`; an algorithm's ``page.py``,
what its report page shows of it, lives in its folder but decides nothing
(`PRESENTATION`). Their `digest` names the
compiled-code cache (`rl687.numerics.jit`) and enters every results-cache key
(`rl687.running.keys`); so editing a kernel compiles afresh and recomputes, and
editing a plot, the command line or the report does neither.

This module imports nothing of the package, so that either cache can ask it.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

#: The folders of the package whose code decides a result: the layers from the
#: compiled numerics up to the algorithms.
RESULT_CODE = ("numerics", "envs", "learning")

#: The file name, in an algorithm's folder, of what its report page shows of it.
PRESENTATION = "page.py"

_PACKAGE = Path(__file__).parent


def result_files() -> list[Path]:
    """Every Python file of `RESULT_CODE` but its pages' (`PRESENTATION`), in a fixed order."""
    return [
        f
        for folder in RESULT_CODE
        for f in sorted((_PACKAGE / folder).rglob("*.py"))
        if f.name != PRESENTATION
    ]


@functools.cache
def digest() -> str:
    """A hash of the path and source of every file of `RESULT_CODE` (16 hex digits)."""
    h = hashlib.sha256()
    for f in result_files():
        h.update(f.relative_to(_PACKAGE).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]
