"""Choices without branches: ``x if a < b else y`` and ``x if c else y`` as one LLVM
``select``, and ``abs`` of a float as LLVM's ``fabs``.

numba's front end types control flow dearly. A conditional expression, the way the
kernels write Python's ``min`` and ``max`` exactly (``b if b < a else a``, NaN
included), cost 6.3 ms of typing per statement in a kernel of 60 of them, an
``if``-statement 4.0 ms, the same choice through `lt_pick` 0.8 ms and through `pick` 1.7
ms (its comparison typed on its own); a builtin ``abs`` 2.6 ms against 0.8 (one
process, numba 0.68, CPU seconds over 10 -> 60 statements). These are typed as one
intrinsic each, and give the machine code LLVM makes of the branches anyway: the same
values, NaN and signed zeros included (``a < b`` is false when either is NaN, as in
Python).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import types
from numba.core.errors import TypingError
from numba.extending import intrinsic

#: int64 0, 1 and -1, to start counters and indices from: numba types a variable started
#: from the literal 0 as ``Literal[int](0)`` in its first pass of type inference and
#: widens it to int64 in a second, then needs a third to see nothing change (each pass
#: types every statement of the function again); started from these it is int64 from the
#: first pass, and two passes do (rrt-star's insertion move: 3 -> 2, its loop 4 -> 2; a
#: first plan's nearest query 5 -> 2)
I0 = np.int64(0)
I1 = np.int64(1)
IM1 = np.int64(-1)
#: False and True as a plain ``bool``, for the same reason (``False`` is typed
#: ``Literal[bool](False)`` first)
NO = np.False_
YES = np.True_


def _scalar(t):
    t = types.unliteral(t)
    return t if isinstance(t, (types.Float, types.Integer, types.Boolean)) else None


@intrinsic
def lt_pick(typingctx, a, b, x, y):
    """``x if a < b else y``: `a` and `b` both floats or both integers of one type
    (compared as Python compares them), `x` and `y` of one type (scalars or records'
    `Ref`s)."""
    a, b, x, y = (types.unliteral(t) for t in (a, b, x, y))
    if _scalar(a) is None or a != b or x != y:
        raise TypingError(
            f"lt_pick({a}, {b}, {x}, {y}): a and b of one scalar type, x and y of one"
        )

    def codegen(context, builder, signature, args):
        if isinstance(a, types.Float):
            c = builder.fcmp_ordered("<", args[0], args[1])
        elif getattr(a, "signed", False):
            c = builder.icmp_signed("<", args[0], args[1])
        else:
            c = builder.icmp_unsigned("<", args[0], args[1])
        return builder.select(c, args[2], args[3])

    return x(a, b, x, y), codegen


@intrinsic
def pick(typingctx, c, x, y):
    """``x if c else y`` for a bool `c` (a comparison's result), `x` and `y` of one type."""
    c, x, y = (types.unliteral(t) for t in (c, x, y))
    if not isinstance(c, types.Boolean) or x != y:
        raise TypingError(f"pick({c}, {x}, {y}): c a bool, x and y of one type")

    def codegen(context, builder, signature, args):
        cond = context.cast(builder, args[0], c, types.boolean)
        if cond.type != ir.IntType(1):
            cond = builder.trunc(cond, ir.IntType(1))
        return builder.select(cond, args[1], args[2])

    return x(c, x, y), codegen


@intrinsic
def fabs(typingctx, x):
    """``abs(x)`` of a float64 (the sign bit cleared, as Python's abs)."""
    if types.unliteral(x) != types.float64:
        raise TypingError(f"fabs({x}): a float64")

    def codegen(context, builder, signature, args):
        fn = builder.module.declare_intrinsic("llvm.fabs", [ir.DoubleType()])
        return builder.call(fn, [args[0]])

    return types.float64(types.float64), codegen
