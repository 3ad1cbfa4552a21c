"""Calling compiled functions by integer address.

The loops receive every callee (a user's validity function, each sampler of the
schedule) as a plain integer address and call it through the intrinsics below: an address
costs the dispatcher nothing to type, the compiled loops stay cacheable on disk (no
address is baked in), and one compiled loop serves compiled and Python callees alike.
"""

from __future__ import annotations

import ctypes

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

# A point-validity function as the loops call it:
#   check(points: float64*, m: int64, d: int64, free_out: uint8*) -> None
CHECK_SIG = types.void(
    types.CPointer(types.float64), types.int64, types.int64, types.CPointer(types.uint8)
)
CHECK_CTYPE = ctypes.CFUNCTYPE(
    None,
    ctypes.POINTER(ctypes.c_double),
    ctypes.c_int64,
    ctypes.c_int64,
    ctypes.POINTER(ctypes.c_uint8),
)
# The same function type with plain integer addresses, so a Python callback receives ints
# (cheaper than ctypes pointer objects) and keys its cached numpy views by them.
CHECK_CTYPE_ADDR = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_int64, ctypes.c_int64, ctypes.c_void_p
)
# A user's motion validator as the loops call it:
#   motion(a: float64*, b: float64*, d: int64) -> int64 (nonzero: the motion a-b is free)
MOTION_SIG = types.int64(types.CPointer(types.float64), types.CPointer(types.float64), types.int64)
MOTION_CTYPE = ctypes.CFUNCTYPE(
    ctypes.c_int64, ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double), ctypes.c_int64
)
# A world kind's entry (`ncrrt._kernels.kinds`): kind(wctx: int64*, op: int64, a: int64,
# b: int64) -> int64, `a` and `b` the addresses of its float64 arguments.
KIND_SIG = types.int64(types.CPointer(types.int64), types.int64, types.int64, types.int64)
# The goal scan (`ncrrt._kernels.goal_scan`): scan(wctx: int64*, nodes: float64*, i0,
# n, goal: float64*, region: float64*, fn) -> int64, the first of nodes i0..n-1 in a box
# or predicate goal, or -1.
SCAN_SIG = types.int64(
    types.CPointer(types.int64),
    types.CPointer(types.float64),
    types.int64,
    types.int64,
    types.CPointer(types.float64),
    types.CPointer(types.float64),
    types.int64,
)
# A sampler's entry point: sample(ctx: int64*) -> int64 outcome. `ctx` is the context
# array of `ncrrt._kernels.world` (addresses and sizes of the world, the tree, the goal,
# the random state, the sampler's parameters and the output vector).
SAMPLER_SIG = types.int64(types.CPointer(types.int64))


def address_of(fn) -> int:
    """The integer address of a numba cfunc or a ctypes callback."""
    if hasattr(fn, "address"):
        return int(fn.address)
    return int(ctypes.cast(fn, ctypes.c_void_p).value)


@intrinsic
def call_check(typingctx, addr, pts, m, d, out):
    """check(pts, m, d, out) through the function at integer address `addr`."""
    sig = types.void(types.int64, types.uintp, types.int64, types.int64, types.uintp)

    def codegen(context, builder, signature, args):
        f64p = ir.DoubleType().as_pointer()
        u8p = ir.IntType(8).as_pointer()
        i64 = ir.IntType(64)
        fnty = ir.FunctionType(ir.VoidType(), [f64p, i64, i64, u8p])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(
            fn,
            [builder.inttoptr(args[1], f64p), args[2], args[3], builder.inttoptr(args[4], u8p)],
        )
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_motion(typingctx, addr, a, b, d):
    """motion(a, b, d) through the function at integer address `addr`; its int64 result."""
    sig = types.int64(types.int64, types.uintp, types.uintp, types.int64)

    def codegen(context, builder, signature, args):
        f64p = ir.DoubleType().as_pointer()
        i64 = ir.IntType(64)
        fnty = ir.FunctionType(i64, [f64p, f64p, i64])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(
            fn, [builder.inttoptr(args[1], f64p), builder.inttoptr(args[2], f64p), args[3]]
        )

    return sig, codegen


@intrinsic
def call_kind(typingctx, addr, wctx, op, a, b):
    """kind(wctx, op, a, b) through the world kind's entry at integer address `addr`."""
    sig = types.int64(types.int64, types.uintp, types.int64, types.uintp, types.uintp)

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        fnty = ir.FunctionType(i64, [i64.as_pointer(), i64, i64, i64])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        wctx = builder.inttoptr(args[1], i64.as_pointer())
        return builder.call(fn, [wctx, args[2], args[3], args[4]])

    return sig, codegen


def address_call(sig):
    """An intrinsic ``call(addr, args)`` that calls the C function at integer address
    `addr`, whose numba signature is `sig` (a cfunc's), with the tuple `args`: one
    value per parameter, an integer address for each pointer parameter. Returns what
    the function returns (nothing for void)."""
    void = sig.return_type == types.void

    @intrinsic
    def call(typingctx, addr, args):
        def codegen(context, builder, signature, llargs):
            params = [context.get_value_type(t) for t in sig.args]
            ret = (
                ir.VoidType()
                if sig.return_type == types.void
                else context.get_value_type(sig.return_type)
            )
            fn = builder.inttoptr(llargs[0], ir.FunctionType(ret, params).as_pointer())
            values = []
            for j, t in enumerate(sig.args):
                v = builder.extract_value(llargs[1], j)
                if isinstance(t, types.CPointer):
                    v = builder.inttoptr(v, params[j])
                else:
                    v = context.cast(builder, v, args[j], t)
                values.append(v)
            got = builder.call(fn, values)
            return context.get_dummy_value() if void else got

        return sig.return_type(addr, args), codegen

    return call


#: ``call_scan(addr, (wctx, nodes, i0, n, goal, region, fn))``: the goal scan (SCAN_SIG).
call_scan = address_call(SCAN_SIG)


@intrinsic
def call_sampler(typingctx, addr, ctx):
    """sample(ctx) through the sampler entry at integer address `addr`; its outcome."""
    sig = types.int64(types.int64, types.uintp)

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        fnty = ir.FunctionType(i64, [i64.as_pointer()])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(fn, [builder.inttoptr(args[1], i64.as_pointer())])

    return sig, codegen


def _pointer_intrinsic(elem):
    @intrinsic
    def as_pointer(typingctx, addr):
        sig = types.CPointer(elem)(types.int64)

        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(signature.return_type))

        return sig, codegen

    return as_pointer


#: ``f64_ptr(addr)``, ``i64_ptr(addr)``, ``u64_ptr(addr)``, ``u8_ptr(addr)``: typed
#: pointers from integer addresses, for `numba.carray` inside a sampler entry.
f64_ptr = _pointer_intrinsic(types.float64)
i64_ptr = _pointer_intrinsic(types.int64)
u64_ptr = _pointer_intrinsic(types.uint64)
u8_ptr = _pointer_intrinsic(types.uint8)


@intrinsic
def call_clock(typingctx, addr, clock_id, ts):
    """clock_gettime(clock_id, ts) through the libc function at integer address `addr`;
    `ts` is the address of two int64 words (seconds, nanoseconds)."""
    sig = types.int32(types.int64, types.int32, types.uintp)

    def codegen(context, builder, signature, args):
        i32 = ir.IntType(32)
        i64p = ir.IntType(64).as_pointer()
        fnty = ir.FunctionType(i32, [i32, i64p])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(fn, [args[1], builder.inttoptr(args[2], i64p)])

    return sig, codegen


def clock_address() -> tuple[int, int]:
    """(address of libc's clock_gettime, CLOCK_MONOTONIC), or (0, 0) where there is none."""
    import time

    try:
        fn = ctypes.CDLL(None).clock_gettime
        return int(ctypes.cast(fn, ctypes.c_void_p).value), int(time.CLOCK_MONOTONIC)
    except (AttributeError, OSError):  # pragma: no cover - not on this platform
        return 0, 0
