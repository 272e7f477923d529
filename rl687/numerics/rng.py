"""Random numbers of a run: its seeds, its uniforms drawn in compiled code, its start states.

Run r of a setting with base seed s draws from two generators, the agent's and
the environment's, both spawned from ``SeedSequence(s, spawn_key=(r,))``
(`lane_seeds`). The engine draws a lane's uniforms (its agent's, and the
GridWorld's) in compiled code, from a copy of the generator's state
(`pcg64_states`, `next_uniform`); CartPole's, Acrobot's and MountainCar's start
states come from blocks drawn ahead (`StartBuffer`). Either way a lane sees exactly
the numbers, in the order, that its reference loop would draw one at a time.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic


def lane_seeds(seed: int, run: int) -> tuple[int, int]:
    """Return the (agent, environment) seeds of run ``run`` under base seed ``seed``.

    Both come from ``SeedSequence(seed, spawn_key=(run,))``, so runs are
    independent streams and a run's numbers do not depend on any other run.
    """
    agent, env = np.random.SeedSequence(seed, spawn_key=(run,)).generate_state(2, np.uint32)
    return int(agent), int(env)


#: PCG64's multiplier, numpy's ``PCG_DEFAULT_MULTIPLIER_128``.
PCG64_MULTIPLIER = (2549297995355413924 << 64) | 4865540595714422341

_WORD = (1 << 64) - 1


def pcg64_states(rngs: list[np.random.Generator]) -> np.ndarray:
    """The PCG64 states of ``rngs``, one row each, for `next_uniform`: (len, 4) uint64.

    A row holds the 128-bit state and increment of numpy's PCG64, low word first,
    read from the generator's public ``bit_generator.state``. The generators
    themselves are left as they were.
    """
    rows = np.empty((len(rngs), 4), dtype=np.uint64)
    for row, rng in zip(rows, rngs, strict=True):
        if not isinstance(rng.bit_generator, np.random.PCG64):
            raise TypeError(f"rngs must draw from PCG64, not {type(rng.bit_generator).__name__}")
        st = rng.bit_generator.state["state"]
        row[:] = [st["state"] & _WORD, st["state"] >> 64, st["inc"] & _WORD, st["inc"] >> 64]
    return rows


@intrinsic
def next_uniform(typingctx, states, i):
    """The next U[0, 1) of stream i of ``states`` (`pcg64_states`): ``Generator.random()``'s.

    numpy's PCG64 (O'Neill, 2014: PCG-XSL-RR 128/64) advances the 128-bit state
    s ← s·M + inc mod 2¹²⁸ (M = `PCG64_MULTIPLIER`) and outputs
    x = rotr₆₄(hi(s) ⊕ lo(s), s ≫ 122); the double is (x ≫ 11)·2⁻⁵³, as numpy's
    ``next_double``. Row i of ``states`` (C-contiguous) is advanced in place.
    Compiled into its caller: no call, where numpy's generator makes one per number.
    """
    if not (isinstance(states, types.Array) and states.dtype == types.uint64
            and states.ndim == 2 and states.layout == "C"):  # fmt: skip
        return None
    sig = types.float64(states, types.intp)

    def codegen(context, builder, signature, args):
        arr = context.make_array(signature.args[0])(context, builder, args[0])
        i128, i64 = ir.IntType(128), ir.IntType(64)
        row = builder.bitcast(arr.data, i128.as_pointer())
        index = builder.mul(args[1], ir.Constant(i64, 2))  # i is an intp, as the signature says
        state_ptr = builder.gep(row, [index])
        inc_ptr = builder.gep(row, [builder.add(index, ir.Constant(i64, 1))])
        s = builder.add(
            builder.mul(builder.load(state_ptr, align=8), ir.Constant(i128, PCG64_MULTIPLIER)),
            builder.load(inc_ptr, align=8),
        )
        builder.store(s, state_ptr, align=8)
        hi = builder.trunc(builder.lshr(s, ir.Constant(i128, 64)), i64)
        rot = builder.trunc(builder.lshr(s, ir.Constant(i128, 122)), i64)
        x = builder.xor(hi, builder.trunc(s, i64))
        left = builder.and_(builder.neg(rot), ir.Constant(i64, 63))
        out = builder.or_(builder.lshr(x, rot), builder.shl(x, left))  # rotate right by rot
        mantissa = builder.uitofp(builder.lshr(out, ir.Constant(i64, 11)), ir.DoubleType())
        return builder.fmul(mantissa, ir.Constant(ir.DoubleType(), 2.0**-53))

    return sig, codegen


class StartBuffer:
    """Per-lane blocks of start states, drawn ahead from each lane's env generator.

    The env generator of CartPole, Acrobot and MountainCar is used for nothing but
    the start states, and ``draw(rng, k)`` makes one call for k of them that returns
    what k calls for one each would (numpy fills a sized draw in order). So a lane's
    episodes start where gymnasium's would, with Python only when a block runs out.
    """

    def __init__(self, rngs: list[np.random.Generator], draw, block: int = 64) -> None:
        self.rngs, self.draw, self.block = rngs, draw, block
        self.buf = np.stack([draw(r, block) for r in rngs])
        self.pos = np.zeros(len(rngs), dtype=np.int64)

    def take(self, lanes: np.ndarray) -> np.ndarray:
        """The next start of each of ``lanes`` (distinct), one row each."""
        out = self.buf[lanes, self.pos[lanes]]
        self.pos[lanes] += 1
        self.refill()
        return out

    def refill(self) -> None:
        """Draw the next block for every lane whose block is used up."""
        for i in np.flatnonzero(self.pos == self.block):
            self.buf[i] = self.draw(self.rngs[i], self.block)
            self.pos[i] = 0

    def compact(self, keep: np.ndarray) -> None:
        """Keep only the lanes ``keep`` (an index array), in that order."""
        self.rngs = [self.rngs[i] for i in keep]
        self.buf, self.pos = self.buf[keep], self.pos[keep]
