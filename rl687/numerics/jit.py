"""How rl687 compiles its loops: `compiled`, numba's ``njit`` with fixed options.

``cache``: compiled once and kept on disk; ``nogil``; ``error_model="numpy"``:
x / 0 gives inf or NaN as numpy does, instead of raising. No ``fastmath``: the
compiler may not reorder or fuse floating-point operations, so each result is
the IEEE result of the operations as written.

The formulas the loops call (`rl687.numerics.formulas`) are compiled once each, as
functions of their own that LLVM must inline into every caller when it
optimises the caller's module (``forceinline``: without it LLVM keeps some as
calls, and the GridWorld's steps, a few features each, take twice as long).
numba's own inlining (``inline``, numba's ``inline="always"``) copies a
function's code into every place it is called before typing it there, so a
formula called from several places is typed, lowered and optimised again at
each: it is kept for a few lines used once (and for what an algorithm's
functions are compiled into, see `rl687.learning.engine.driver`). A function only
compiled code calls is compiled without the wrappers that let Python call it
(`INNER`); and Python's garbage collector is paused while numba compiles
(`_CollectorPaused`).

The compiled runs of the engine take their arrays as `borrowed`: numba's
reference counting of every view taken inside a loop (an atomic increment and
decrement each) cost more than the small formulas of a lane themselves.

numba's cache only notices a change to the file of the function it compiled,
not to the functions it calls from other files; so the cache directory is named
after `rl687.provenance.digest`, the hash of the code that decides results:
editing any of it compiles afresh, and editing anything else (a plot, the
command line, the report) compiles nothing. numba's own setting
``numba.config.CACHE_DIR`` is pointed there for good, so that code numba
compiles on its own behalf (the `rl687.numerics.simd` overloads) is kept there too.
"""

from __future__ import annotations

import gc
import os
import tempfile
from pathlib import Path

import numba
from numba import njit, types
from numba.core import cgutils, event
from numba.extending import intrinsic

from rl687.provenance import digest

JIT = {"cache": True, "nogil": True, "error_model": "numpy"}

_PACKAGE = Path(__file__).parents[1]


def _writable(directory: Path) -> bool:
    """Whether ``directory`` exists or can be created, and can be written to."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(directory, os.W_OK)


def _cache_dir() -> str | None:
    """Where numba keeps rl687's compiled code, or None if nowhere is writable.

    The first writable of: ``$NUMBA_CACHE_DIR``, the package's ``__pycache__``,
    ``$XDG_CACHE_HOME/rl687`` (``~/.cache/rl687``), and the temporary directory
    (if there is one Python can write to), each in a subdirectory named after the
    source hash.
    """
    name = f"numba-{digest()}-{numba.__version__}"
    candidates = []
    if os.environ.get("NUMBA_CACHE_DIR"):
        candidates.append(Path(os.environ["NUMBA_CACHE_DIR"]) / "rl687")
    candidates.append(_PACKAGE / "__pycache__")
    xdg = os.environ.get("XDG_CACHE_HOME")
    try:
        candidates.append(Path(xdg) / "rl687" if xdg else Path.home() / ".cache" / "rl687")
    except RuntimeError:  # no home directory to be found
        pass
    try:  # with no writable temporary directory at all, Python raises FileNotFoundError
        temp = tempfile.gettempdir()
    except OSError:
        temp = None
    if temp is not None:
        candidates.append(Path(temp) / f"rl687-{os.getuid() if hasattr(os, 'getuid') else 0}")
    for base in candidates:
        if _writable(base / name):
            return str(base / name)
    return None


CACHE_DIR = _cache_dir()
if CACHE_DIR is None:  # nowhere to keep compiled code: compile in every process
    JIT = {**JIT, "cache": False}
    CACHE_DIR = ""


numba.config.CACHE_DIR = CACHE_DIR  # read whenever a dispatcher sets up its cache


class _CollectorPaused(event.Listener):
    """Python's cyclic garbage collector paused while numba compiles, from the outermost compile.

    Compiling allocates millions of small objects, and every so many the
    collector walks all that are alive; numba's own take most of it, so a
    collector left running spends about a tenth of a cold start walking them.
    Numba compiles one function at a time (under its compiler lock); the
    collector is enabled again, if it was, when the outermost compile ends.
    """

    def __init__(self) -> None:
        self.depth = 0
        self.was_enabled = False

    def on_start(self, ev) -> None:
        if self.depth == 0:
            self.was_enabled = gc.isenabled()
            gc.disable()
        self.depth += 1

    def on_end(self, ev) -> None:
        self.depth -= 1
        if self.depth == 0 and self.was_enabled:
            gc.enable()


event.register("numba:compile", _CollectorPaused())


#: numba's options for a function called only from compiled code: no wrapper to
#: call it from Python (a CPython one, which unboxes every argument, and a C one).
#: Such a function cannot be called from Python: numba would run it without one.
INNER = {"no_cpython_wrapper": True, "no_cfunc_wrapper": True}


def compiled(fn=None, *, inline: bool = False, forceinline: bool = False, inner: bool = False):
    """``numba.njit`` with rl687's options, cached in `CACHE_DIR`.

    Inlined where it is called: by numba if ``inline`` (its code copied into
    the caller before typing), by LLVM if ``forceinline`` (compiled once, then
    inlined into every caller's module). With the options `INNER` if ``inner``,
    for a function only compiled code calls.
    """
    options = {
        **JIT,
        **({"inline": "always"} if inline else {}),
        **({"forceinline": True} if forceinline else {}),
        **(INNER if inner else {}),
    }

    def decorate(f):
        return njit(**options)(f)

    return decorate if fn is None else decorate(fn)


def _borrow(context, builder, typ, value):
    if isinstance(typ, types.Array):
        a = context.make_array(typ)(context, builder, value)
        a.meminfo = cgutils.get_null_value(a.meminfo.type)
        a.parent = cgutils.get_null_value(a.parent.type)
        return a._getvalue()
    if isinstance(typ, types.BaseTuple):
        for k, t in enumerate(typ):
            item = _borrow(context, builder, t, builder.extract_value(value, k))
            value = builder.insert_value(value, item, k)
    return value


@intrinsic
def borrowed(typingctx, x):
    """``x`` (an array, or a tuple of arrays and numbers) without reference counting.

    numba counts the references to an array's memory, with an atomic increment
    and decrement for every view taken of it (``w[i]``, ``S[s, i]``): the cost
    of a small formula many times over. A compiled loop that holds its arguments
    for the whole call, and lets no view of them escape, borrows them instead:
    views of a borrowed array carry no count, so taking one costs nothing.
    """
    sig = x(x)

    def codegen(context, builder, signature, args):
        return _borrow(context, builder, signature.args[0], args[0])

    return sig, codegen
