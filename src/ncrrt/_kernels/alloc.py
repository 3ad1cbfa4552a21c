"""Array allocation for the run's records, in a few compiled shapes.

numba compiles `np.empty` / `np.zeros` / `np.full` once per distinct argument type, and
a literal size (``np.zeros(4)``, ``(POOL, d)``) is a type of its own: the records' two
dozen allocations compiled two dozen numpy implementations. These helpers take their
sizes as plain integers (a literal is cast first, in an IR-inlined wrapper), so each
compiles once, and a 1-D array is row 0 of a one-row 2-D one (the same C-contiguous array
type as ``np.empty(n)``).
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.extending import intrinsic

from .._config import JIT_IR_INLINE, JIT_RECORD_NRT
from .._jit import njit


@intrinsic
def _int(typingctx, x):
    """`x` as a plain int64 (not a literal type)."""

    def codegen(context, builder, signature, args):
        return context.cast(builder, args[0], signature.args[0], types.int64)

    return types.int64(x), codegen


@intrinsic
def _float(typingctx, x):
    """`x` as a plain float64."""

    def codegen(context, builder, signature, args):
        return context.cast(builder, args[0], signature.args[0], types.float64)

    return types.float64(x), codegen


@njit(**JIT_RECORD_NRT)
def _full(rows, cols, fill, dtype):
    """`dtype`[rows, cols], every element `fill` (a float, cast to `dtype`; nan: left
    uninitialised). Compiled once per dtype."""
    a = np.empty((rows, cols), dtype=dtype)
    if fill == fill:
        v = dtype(fill)
        for i in range(rows):
            for j in range(cols):
                a[i, j] = v
    return a


@njit(**JIT_RECORD_NRT)
def _f64_3(a, b, c):
    """float64[a, b, c], uninitialised."""
    return np.empty((a, b, c))


@njit(**JIT_IR_INLINE)
def f64(rows, cols, fill):
    """float64[rows, cols], every element `fill` (nan: left uninitialised)."""
    return _full(_int(rows), _int(cols), _float(fill), np.float64)


@njit(**JIT_IR_INLINE)
def f64_3(a, b, c):
    """float64[a, b, c], uninitialised."""
    return _f64_3(_int(a), _int(b), _int(c))


@njit(**JIT_IR_INLINE)
def i64(rows, cols, fill):
    """int64[rows, cols], every element `fill`."""
    return _full(_int(rows), _int(cols), _float(fill), np.int64)


@njit(**JIT_IR_INLINE)
def i64_empty(rows, cols):
    """int64[rows, cols], uninitialised (an index the caller fills as it grows: a zero
    fill of a tree's k-d index for a large budget costs tens of milliseconds a plan)."""
    return _full(_int(rows), _int(cols), _float(np.nan), np.int64)


@njit(**JIT_IR_INLINE)
def u8(rows, cols, fill):
    """uint8[rows, cols], every element `fill`."""
    return _full(_int(rows), _int(cols), _float(fill), np.uint8)


@njit(**JIT_IR_INLINE)
def u64(rows, cols, fill):
    """uint64[rows, cols], every element `fill`."""
    return _full(_int(rows), _int(cols), _float(fill), np.uint64)
