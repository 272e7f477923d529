"""pow(x, 2.0) as the C library computes it, mostly without calling it.

Gymnasium's Acrobot squares with ``x**2`` on numpy floats, which is the C
library's ``pow(x, 2.0)``. That is not always x·x (the exact square rounded
once), since pow may be off by a little more than half a unit in the last
place (ULP). `square_as_pow` gives pow's number at a fraction of its cost::

    hi = x·x (rounded),  lo = x·x − hi (exact, by a fused multiply-add)

so that x² = hi + lo exactly, with ``abs(lo) <= ULP(hi) / 2``. A pow whose error
is at most `POW_ERROR_ULP` can return only hi when
``abs(lo) < (1 − POW_ERROR_ULP) · ULP(hi)``: every other number lies more than
`POW_ERROR_ULP` from x². Only when x² lies nearer than that to a midpoint
between two numbers (about 8 % of squares), or hi is zero, subnormal, a power
of two or not finite, is pow itself called.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from rl687.numerics.jit import compiled

#: The largest error of the C library's pow, in ULP, 0.54 for glibc's and musl's
#: (both are Arm's optimized routines, whose worst case is 0.54 ULP).
POW_ERROR_ULP = 0.54

_EXPONENT, _MANTISSA = 0x7FF, (1 << 52) - 1


@intrinsic
def fma(typingctx, a, b, c):
    """a·b + c with one rounding (LLVM's ``llvm.fma.f64``), for float64 a, b, c."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        double = ir.DoubleType()
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(double, [double] * 3), "llvm.fma.f64"
        )
        return builder.call(fn, args)

    return sig, codegen


@intrinsic
def float_bits(typingctx, x):
    """The IEEE 754 bits of float64 x, as an int64."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def bits_float(typingctx, bits):
    """The float64 whose IEEE 754 bits are the int64 ``bits``."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@compiled(forceinline=True)
def square_as_pow(x, two):
    """pow(x, two) for ``two`` = 2.0: hi = x·x where pow can only return it, else pow.

    ``two`` is 2.0 as data, so that ``x ** two`` stays a call of pow, which a
    constant exponent would let the compiler turn into x·x.
    """
    hi = x * x
    bits = float_bits(hi)
    exponent = (bits >> 52) & _EXPONENT
    if 52 < exponent < _EXPONENT and bits & _MANTISSA != 0:
        ulp = bits_float((exponent - 52) << 52)  # 2^(e − 52) for hi in [2^e, 2^(e + 1))
        if abs(fma(x, x, -hi)) < (1.0 - POW_ERROR_ULP) * ulp:
            return hi
    return x**two
