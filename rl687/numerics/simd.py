"""The two long loops of the learners, written four numbers at a time.

Both produce the eight partial sums of `rl687.numerics.formulas.dot`: partial sum
j (0 <= j < 8) adds the products of the elements i ≡ j (mod 8), in the order of
i. Elements 0–3 and 4–7 of two 4-wide accumulators are those sums, so each is the
same sequence of IEEE additions as in the one-at-a-time loop, and the results
are the same bits; only the instructions differ.

numba compiles without LLVM's SLP vectorizer (switched off after miscompilations,
numba PR #8852), and the loop vectorizer may not reorder a floating-point sum, so
these loops are written here as LLVM vector instructions rather than left to the
compiler:

``partial_sums8(a, b, n8)``
    the partial sums of a·b over the first ``n8`` elements (a multiple of 8);

``add_scaled_sums8(x, Y, steps, phi, psi, n8, out)``
    x ← x + steps[0] φ and Y_k ← Y_k + steps[1 + k] φ for each row of Y (from
    `MIN_ROWS` to `MAX_ROWS` rows; others are left as they are), over the first
    ``n8`` elements, and the partial sums of the updated x·ψ and each Y_k·ψ, each
    eight combined as `combine8` combines them, into out[0] (x) and out[1 + k].
    One pass reads φ and ψ once for all of them: the actor-critic update
    followed by v̂(S′, w) and the preferences at S′.

Arrays must be one-dimensional (Y two-dimensional), C-contiguous and float64;
`partial_sums8` gives any other arrays the same sums from a plain loop.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.errors import TypingError
from numba.extending import intrinsic, overload

from rl687.numerics.jit import compiled

_V4 = ir.VectorType(ir.DoubleType(), 4)
_I32 = ir.IntType(32)


def _is_vector(*arrays) -> bool:
    return all(
        isinstance(a, types.Array) and a.layout == "C" and a.dtype == types.float64 for a in arrays
    )


def _data(context, builder, typ, value):
    return context.make_array(typ)(context, builder, value).data


def _splat(builder, x):
    v = ir.Constant(_V4, ir.Undefined)
    for k in range(4):
        v = builder.insert_element(v, x, ir.Constant(_I32, k))
    return v


def _blocks(builder, n8, sums, body):
    """``for i in range(0, n8, 8)``: ``body(i)`` for i and i + 4, each adding to ``sums``.

    ``sums`` is a count of pairs of 4-wide accumulators; ``body(j)`` returns one
    4-wide term per pair. Returns the 8 · sums partial sums, pair by pair.
    """
    zero = ir.Constant(_V4, [0.0] * 4)
    acc = [[cgutils.alloca_once_value(builder, zero) for _ in range(2)] for _ in range(sums)]
    c = lambda v: ir.Constant(n8.type, v)  # noqa: E731
    with cgutils.for_range_slice(builder, c(0), n8, c(8), n8.type) as (i, _):
        for half in range(2):
            terms = body(builder.add(i, c(4 * half)))
            for k, term in enumerate(terms):
                a = acc[k][half]
                builder.store(builder.fadd(builder.load(a), term), a)
    out = []
    for pair in acc:
        for a in pair:
            v = builder.load(a)
            out += [builder.extract_element(v, ir.Constant(_I32, k)) for k in range(4)]
    return out


def _at(builder, data, j):
    """The 4-wide vector at element j of ``data``."""
    return builder.bitcast(builder.gep(data, [j]), _V4.as_pointer())


def _load(builder, ptr):
    return builder.load(ptr, align=8)


@intrinsic
def _partial_sums8_simd(typingctx, a, b, n8):
    sig = types.UniTuple(types.float64, 8)(a, b, n8)

    def codegen(context, builder, signature, args):
        pa = _data(context, builder, signature.args[0], args[0])
        pb = _data(context, builder, signature.args[1], args[1])

        def body(j):
            a, b = _load(builder, _at(builder, pa, j)), _load(builder, _at(builder, pb, j))
            return [builder.fmul(a, b)]

        sums = _blocks(builder, args[2], 1, body)
        return context.make_tuple(builder, signature.return_type, sums)

    return sig, codegen


#: Rows of Y that `add_scaled_sums8` takes; each count has a loop of its own.
#: (No environment of the study has fewer than two actions.)
MIN_ROWS, MAX_ROWS = 2, 4


def _combine8(builder, s):
    """((s₀ + s₁) + (s₂ + s₃)) + ((s₄ + s₅) + (s₆ + s₇)): `combine8` in LLVM instructions."""
    add = builder.fadd
    return add(add(add(s[0], s[1]), add(s[2], s[3])), add(add(s[4], s[5]), add(s[6], s[7])))


@intrinsic
def _add_scaled_sums8_simd(typingctx, x, Y, steps, phi, psi, n8, out):
    if not (_is_vector(x, Y, steps, phi, psi, out) and x.ndim == 1 and Y.ndim == 2):
        raise TypingError("x, steps, phi, psi, out: C-contiguous float64 vectors; Y: a matrix")
    sig = types.none(x, Y, steps, phi, psi, n8, out)

    def codegen(context, builder, signature, args):
        t = signature.args
        px, ps, pphi, ppsi, pout = (_data(context, builder, t[k], args[k]) for k in (0, 2, 3, 4, 6))
        Ya = context.make_array(t[1])(context, builder, args[1])
        K, F = builder.extract_value(Ya.shape, 0), builder.extract_value(Ya.shape, 1)
        c = lambda v: ir.Constant(F.type, v)  # noqa: E731
        done = builder.append_basic_block("rows.done")
        switch = builder.switch(K, done)
        for rows in range(MIN_ROWS, MAX_ROWS + 1):  # the loop for this many rows of Y
            block = builder.append_basic_block(f"rows.{rows}")
            switch.add_case(c(rows), block)
            with builder.goto_block(block):
                starts = [px] + [builder.gep(Ya.data, [builder.mul(F, c(k))]) for k in range(rows)]
                step = [
                    _splat(builder, builder.load(builder.gep(ps, [c(k)]))) for k in range(1 + rows)
                ]

                def body(j, starts=starts, step=step):
                    f = _load(builder, _at(builder, pphi, j))
                    g = _load(builder, _at(builder, ppsi, j))
                    terms = []
                    for k, start in enumerate(starts):
                        p = _at(builder, start, j)
                        new = builder.fadd(_load(builder, p), builder.fmul(step[k], f))
                        builder.store(new, p, align=8)
                        terms.append(builder.fmul(new, g))
                    return terms

                sums = _blocks(builder, args[5], 1 + rows, body)
                for k in range(1 + rows):
                    builder.store(
                        _combine8(builder, sums[8 * k : 8 * k + 8]), builder.gep(pout, [c(k)])
                    )
                builder.branch(done)
        builder.position_at_end(done)
        return context.get_dummy_value()

    return sig, codegen


def partial_sums8(a, b, n8):
    """The eight partial sums of a·b over a[:n8], b[:n8] (n8 a multiple of 8)."""
    raise NotImplementedError("called only from compiled code")


@overload(partial_sums8, jit_options={"cache": True})
def _partial_sums8(a, b, n8):
    if _is_vector(a, b):
        return lambda a, b, n8: _partial_sums8_simd(a, b, n8)

    def plain(a, b, n8):
        s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
        for i in range(0, n8, 8):
            s0 += a[i] * b[i]
            s1 += a[i + 1] * b[i + 1]
            s2 += a[i + 2] * b[i + 2]
            s3 += a[i + 3] * b[i + 3]
            s4 += a[i + 4] * b[i + 4]
            s5 += a[i + 5] * b[i + 5]
            s6 += a[i + 6] * b[i + 6]
            s7 += a[i + 7] * b[i + 7]
        return s0, s1, s2, s3, s4, s5, s6, s7

    return plain


@compiled(inline=True)
def combine8(s):
    """((s₀ + s₁) + (s₂ + s₃)) + ((s₄ + s₅) + (s₆ + s₇)) of the eight sums ``s``.

    Unpacked by position, not indexed: a tuple indexed by a number known only
    at run time is compiled as a switch over all its elements.
    """
    s0, s1, s2, s3, s4, s5, s6, s7 = s
    return ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))


add_scaled_sums8 = _add_scaled_sums8_simd
