"""Nearest neighbour: a bucket k-d tree with bounding boxes, grown one point at a time.

The index is five arrays, so a call passes few array structs:
``nn_i[node] = (split axis or -1 for a leaf, left child, right child, bucket)``; a
leaf's row also holds its bucket's count in place of the left child (`NN_COUNT`) and an
inner node's its split value's bits in place of the bucket (`NN_SPLIT`, read through a
float64 view of ``nn_i``), so a descent finds both in the row it has just read;
``nn_f[node] = (split value, bounding box lo[0..d), bounding box hi[0..d))``,
``leaf_i[bucket] = (count, point indices...)``, ``leaf_p[bucket, t]`` = coordinates of the
bucket's t-th point, ``meta = (nodes used, buckets used, fallback to linear scan, points)``.
Distances are Euclidean on flat axes and the shortest way round on circular ones (the
query's `period`, as in `ncrrt._kernels.world.pdist2`). Points are stored in canonical
coordinates, so a box [a, b] on a circular axis is an arc, and its lower bound is the
circular distance from the query to the nearer end of that arc (0 inside it).

These kernels are compiled by numba into every caller (a move, a family's loop): the
word is named here so that `ncrrt._config.fresh_cache`, which counts only the sources
that mention it, drops the callers' cached code when this file changes (the callers
read the layout above directly).
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from .._config import JIT_INLINE_NRT, JIT_INNER, JIT_IR_INLINE, JIT_LEAF, JIT_NORC, JIT_RECORD
from .._jit import njit
from . import alloc
from .pick import I0, I1, IM1, lt_pick, pick

NN_BUCKET = 16  # points per leaf

NN_AX = 0
NN_LEFT = 1
NN_RIGHT = 2
NN_LEAF = 3
NN_COUNT = NN_LEFT  # a leaf's row: its bucket's count (= leaf_i[bucket, 0])
NN_SPLIT = NN_LEAF  # an inner node's row: its split value (= nn_f[node, 0]), as float64 bits


@intrinsic
def prefetch(typingctx, arr, i, off):
    """Ask for the cache line `off` bytes past the start of row `i` of array `arr` (of
    element i of a 1-D one): a hint, no effect on any value (LLVM's prefetch, for
    reading, kept in every cache level). An intrinsic of the array itself, so a call
    site compiles no address arithmetic of its own (``a.ctypes.data`` typed slowly)."""
    if not (isinstance(arr, types.Array) and isinstance(i, types.Integer)):
        return None
    if not isinstance(off, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        from numba.core import cgutils
        from numba.np.arrayobj import make_array

        i64 = ir.IntType(64)
        ary = make_array(signature.args[0])(context, builder, value=args[0])
        row = context.cast(builder, args[1], signature.args[1], types.int64)
        at = context.cast(builder, args[2], signature.args[2], types.int64)
        stride = builder.extract_value(ary.strides, 0)
        addr = builder.add(
            builder.ptrtoint(ary.data, i64), builder.add(builder.mul(row, stride), at)
        )
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        one = ir.Constant(i32, 1)
        builder.call(
            fn, [builder.inttoptr(addr, i8p), ir.Constant(i32, 0), ir.Constant(i32, 3), one]
        )
        return context.get_dummy_value()

    return types.void(arr, i, off), codegen


@intrinsic
def _bits(typingctx, x):
    """The int64 holding float64 `x`'s bits (`NN_SPLIT`; a float64 view of ``nn_i``
    compiled numpy's view for each caller)."""
    if not isinstance(x, types.Float):
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _float(typingctx, b):
    """The float64 whose bits int64 `b` holds (`_bits` undone)."""
    if not isinstance(b, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@njit(**JIT_INLINE_NRT)
def nn_alloc(cap, d):
    """An empty index for up to `cap` points: one leaf (node 0, bucket 0)."""
    n_leaves = cap // (NN_BUCKET // 4) + 2
    n_nn = 2 * n_leaves + 1
    nn_i = alloc.i64_empty(n_nn, 4)  # rows set as nodes are made
    nn_f = alloc.f64(n_nn, 1 + 2 * d, np.nan)
    leaf_i = alloc.i64_empty(n_leaves, NN_BUCKET + 1)  # rows set as buckets are made
    leaf_p = alloc.f64_3(n_leaves, NN_BUCKET, d)
    meta = alloc.i64(1, 4, 0)[0]
    nn_i[0, NN_AX] = -1
    nn_i[0, NN_LEAF] = 0
    nn_i[0, NN_COUNT] = 0
    leaf_i[0, 0] = 0
    meta[0] = 1
    meta[1] = 1
    return nn_i, nn_f, leaf_i, leaf_p, meta


@njit(**JIT_RECORD)
def _gap(lo, q, hi):
    """``max(lo - q, 0.0, q - hi)`` (the distance from `q` to [lo, hi] along an axis), as
    Python's max computes it, NaN included: numba's builtin max is resolved against every
    overload of max at each call site and compiles one unit per argument types and
    compiler flags (a first plan compiled seven such units, about 0.5 CPU-s with their
    typing); this helper is typed once and inlined by LLVM. Its choices are selects
    (`ncrrt._kernels.pick`), which numba types far more cheaply than branches."""
    m = lo - q
    m = lt_pick(m, 0.0, 0.0, m)
    u = q - hi
    return lt_pick(m, u, u, m)


@njit(**JIT_RECORD)
def _grow(nn_f, node, d, j, x):
    """Node `node`'s box grown to hold `x` along axis `j`: ``min(lo, x)`` and
    ``max(hi, x)`` as Python computes them (``x if x < lo else lo``, as `lt_pick`),
    written out as `_gap` is."""
    lo = nn_f[node, 1 + j]
    hi = nn_f[node, 1 + d + j]
    nn_f[node, 1 + j] = lt_pick(x, lo, x, lo)
    nn_f[node, 1 + d + j] = lt_pick(hi, x, x, hi)


@njit(**JIT_NORC)
def nn_insert(nn_i, nn_f, leaf_i, leaf_p, meta, i, p):
    """`_nn_insert`, for Python (the tests): compiled code calls `_nn_insert`, which has
    no CPython wrapper (numba compiles one for every kernel Python may call, about 0.15
    CPU-s here, also where compiled code alone calls it)."""
    _nn_insert(nn_i, nn_f, leaf_i, leaf_p, meta, i, p)


@njit(**JIT_INNER)  # compiled once (not IR-inlined into its move)
def _nn_insert(nn_i, nn_f, leaf_i, leaf_p, meta, i, p):
    """Add point `p` with index `i`.

    Every node keeps the bounding box of its points, so queries far from the tree prune
    whole subtrees. A full bucket splits at the mean of its axis of largest spread, in
    place (no allocation). A bucket of identical points cannot split; the index then
    falls back to linear scans (meta[2]).

    The boxes grow by `_grow`: Python's ``min(lo, v)`` and ``max(hi, v)`` exactly,
    without numba's builtins, each of which is resolved against every overload of min /
    max and compiles a unit of its own (see `_gap`).
    """
    if meta[2] != 0:
        return
    d = p.shape[0]
    B = leaf_p.shape[1]
    node = I0  # int64 from the first pass of type inference (`pick.I0`)
    first = meta[3] == 0
    meta[3] += 1
    while nn_i[node, NN_AX] >= 0:
        for j in range(d):
            _grow(nn_f, node, d, j, p[j])
        if p[nn_i[node, NN_AX]] < nn_f[node, 0]:  # a branch, as in the query
            node = nn_i[node, NN_LEFT]
        else:
            node = nn_i[node, NN_RIGHT]
    slot = nn_i[node, NN_LEAF]
    c = leaf_i[slot, 0]
    if c == 0 or first:
        for j in range(d):
            nn_f[node, 1 + j] = p[j]
            nn_f[node, 1 + d + j] = p[j]
    else:
        for j in range(d):
            _grow(nn_f, node, d, j, p[j])
    if c < B:
        leaf_i[slot, 1 + c] = i
        for j in range(d):
            leaf_p[slot, c, j] = p[j]
        leaf_i[slot, 0] = c + 1
        nn_i[node, NN_COUNT] = c + 1
        return
    nl = meta[0]
    ns = meta[1]
    ax = I0
    spread = -1.0
    for j in range(d):
        w = nn_f[node, 1 + d + j] - nn_f[node, 1 + j]
        wider = spread < w
        ax = pick(wider, j, ax)
        spread = pick(wider, w, spread)
    if not (spread > 0.0) or ns >= leaf_i.shape[0] or nl + 2 > nn_i.shape[0]:
        meta[2] = 1
        return
    split = p[ax]
    for t in range(c):
        split += leaf_p[slot, t, ax]
    split /= c + 1
    if not (split > nn_f[node, 1 + ax]):  # rounding: keep both sides non-empty
        split = nn_f[node, 1 + d + ax]
    ln = nl
    rn = nl + 1
    meta[0] = nl + 2
    meta[1] = ns + 1
    nn_i[node, NN_AX] = ax
    nn_f[node, 0] = split
    nn_i[node, NN_LEFT] = ln
    nn_i[node, NN_RIGHT] = rn
    nn_i[ln, NN_AX] = -1
    nn_i[ln, NN_LEAF] = slot
    nn_i[rn, NN_AX] = -1
    nn_i[rn, NN_LEAF] = ns
    cl = I0
    cr = I0
    for t in range(c + 1):  # in place: entry t is read before entry cl <= t is written
        if t < c:
            idx = leaf_i[slot, 1 + t]
            v = leaf_p[slot, t, ax]
        else:
            idx = i
            v = p[ax]
        left = v < split
        dst = pick(left, slot, ns)
        k = pick(left, cl, cr)
        tgt = pick(left, ln, rn)
        cl += pick(left, 1, 0)
        cr += pick(left, 0, 1)
        leaf_i[dst, 1 + k] = idx
        for j in range(d):
            x = leaf_p[slot, t, j] if t < c else p[j]
            leaf_p[dst, k, j] = x
            if k == 0:
                nn_f[tgt, 1 + j] = x
                nn_f[tgt, 1 + d + j] = x
            else:
                _grow(nn_f, tgt, d, j, x)
    leaf_i[slot, 0] = cl
    leaf_i[ns, 0] = cr
    nn_i[ln, NN_COUNT] = cl
    nn_i[rn, NN_COUNT] = cr
    nn_i[node, NN_SPLIT] = _bits(split)  # the bucket column is free now


@njit(**JIT_NORC)
def nn_query(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, stack, period):
    """Index of the point nearest to `q`; ties go to the lowest index, as a linear scan.

    `stack` is scratch space: (capacity, 2) floats holding (node, lower bound); `period`
    the axis periods (empty: flat; see the module docs).
    """
    if period.shape[0] != 0:
        return nn_query_wrapped(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, stack, period)
    return nn_query_flat(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, stack)


@njit(**JIT_INNER)
def nn_query_flat(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, stack):
    """`nn_query` in a flat space (no circular axes)."""
    d = q.shape[0]
    best = IM1  # int64 from the first pass of type inference (`pick.I0`)
    bestd = np.inf
    if meta[2] != 0:
        for i in range(n_nodes):
            dd = 0.0
            for j in range(d):
                u = nodes[i, j] - q[j]
                dd += u * u
            if dd < bestd:
                bestd = dd
                best = i
        return best
    stack[0, 0] = 0.0
    stack[0, 1] = 0.0
    top = I1
    while top > 0:
        top -= 1
        if stack[top, 1] > bestd:
            continue
        node = np.int64(stack[top, 0])  # int(): a unit of its own
        while nn_i[node, NN_AX] >= 0:
            a = nn_i[node, NN_LEFT]
            b = nn_i[node, NN_RIGHT]
            da = 0.0
            db = 0.0
            if d <= 3:
                for j in range(d):
                    qj = q[j]
                    ta = _gap(nn_f[a, 1 + j], qj, nn_f[a, 1 + d + j])
                    tb = _gap(nn_f[b, 1 + j], qj, nn_f[b, 1 + d + j])
                    da += ta * ta
                    db += tb * tb
            else:  # a bound past the best prunes its child whatever its exact value
                for j in range(d):
                    qj = q[j]
                    ta = _gap(nn_f[a, 1 + j], qj, nn_f[a, 1 + d + j])
                    da += ta * ta
                    if da > bestd:
                        break
                for j in range(d):
                    qj = q[j]
                    tb = _gap(nn_f[b, 1 + j], qj, nn_f[b, 1 + d + j])
                    db += tb * tb
                    if db > bestd:
                        break
            if db < da:  # a branch: a select here puts the child's choice before
                a, b = b, a  # the next load and slows the query (bench_speed_ab)
                da, db = db, da
            if db <= bestd:
                stack[top, 0] = b
                stack[top, 1] = db
                top += 1
            if da > bestd:
                node = -1
                break
            node = a
        if node < 0:
            continue
        slot = nn_i[node, NN_LEAF]
        for t in range(leaf_i[slot, 0]):
            dd = 0.0
            if d <= 3:
                for j in range(d):
                    u = leaf_p[slot, t, j] - q[j]
                    dd += u * u
            else:  # partial sums only grow: stop once past the best (same answer)
                for j in range(d):
                    u = leaf_p[slot, t, j] - q[j]
                    dd += u * u
                    if dd > bestd:
                        break
            if dd <= bestd:
                idx = leaf_i[slot, 1 + t]
                if dd < bestd or idx < best:
                    bestd = dd
                    best = idx
    return best


@njit(**JIT_INNER)
def _axis_d(t, per):
    """|t| on a flat axis (per = 0), the shortest way round on a circular one."""
    u = abs(t)
    if per > 0.0 and u > 0.5 * per:
        return abs(u - per * math.floor(u / per + 0.5))
    return u


@njit(**JIT_INNER)
def _arc_bound(qj, a, b, per):
    """Distance from qj to the interval [a, b] of an axis (circular when per > 0)."""
    if per <= 0.0:
        return max(a - qj, 0.0, qj - b)
    u = qj - a
    u = u - per * math.floor(u / per)  # how far past a, going up, in [0, per)
    if u <= b - a:
        return 0.0
    return max(0.0, min(u - (b - a), per - u))


@njit(**JIT_INNER)
def nn_query_wrapped(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, stack, period):
    """`nn_query` on a space with circular axes."""
    d = q.shape[0]
    best = -1
    bestd = np.inf
    if meta[2] != 0:
        for i in range(n_nodes):
            dd = 0.0
            for j in range(d):
                u = _axis_d(nodes[i, j] - q[j], period[j])
                dd += u * u
            if dd < bestd:
                bestd = dd
                best = i
        return best
    stack[0, 0] = 0.0
    stack[0, 1] = 0.0
    top = 1
    while top > 0:
        top -= 1
        if stack[top, 1] > bestd:
            continue
        node = int(stack[top, 0])
        while nn_i[node, NN_AX] >= 0:
            a = nn_i[node, NN_LEFT]
            b = nn_i[node, NN_RIGHT]
            da = 0.0
            db = 0.0
            for j in range(d):
                ta = _arc_bound(q[j], nn_f[a, 1 + j], nn_f[a, 1 + d + j], period[j])
                tb = _arc_bound(q[j], nn_f[b, 1 + j], nn_f[b, 1 + d + j], period[j])
                da += ta * ta
                db += tb * tb
            if db < da:  # a branch: a select here puts the child's choice before
                a, b = b, a  # the next load and slows the query (bench_speed_ab)
                da, db = db, da
            if db <= bestd:
                stack[top, 0] = b
                stack[top, 1] = db
                top += 1
            if da > bestd:
                node = -1
                break
            node = a
        if node < 0:
            continue
        slot = nn_i[node, NN_LEAF]
        for t in range(leaf_i[slot, 0]):
            dd = 0.0
            for j in range(d):
                u = _axis_d(leaf_p[slot, t, j] - q[j], period[j])
                dd += u * u
                if dd > bestd:
                    break
            if dd <= bestd:
                idx = leaf_i[slot, 1 + t]
                if dd < bestd or idx < best:
                    bestd = dd
                    best = idx
    return best


# ---------------------------------------------------------------- near sets (RRT*)
# Radius and k-nearest queries over the same index, for RRT*'s choose-parent and
# rewire. A point's squared distance is computed exactly as `world.pdist2(period,
# point, q)` computes it (point minus query, wrapped the shortest way round on circular
# axes, summed over the axes in order), so the set found is the set a linear scan with
# pdist2 finds, bit for bit; boxes only prune. On flat axes a box's bound is never above
# the distance of a point inside it (rounding is monotone); on circular axes the bound
# is lowered by a relative margin, which costs at most a few extra leaves. The indices
# come back in increasing order: the order a linear scan visits them.


@njit(**JIT_INNER)
def _point_d2(pts, t, q, period, wrapped):
    """Squared distance from row `t` of `pts` to `q`, as `world.pdist2(period, pts[t], q)`."""
    s = 0.0
    if not wrapped:
        for j in range(q.shape[0]):
            u = pts[t, j] - q[j]
            s += u * u
        return s
    for j in range(q.shape[0]):
        u = pts[t, j] - q[j]
        per = period[j]
        if per > 0.0:
            u = u - per * math.floor(u / per + 0.5)  # world.wrap_delta
        s += u * u
    return s


@njit(**JIT_INNER)
def _leaf_d2(leaf_p, slot, t, q, period, wrapped):
    """`_point_d2` of the t-th point of bucket `slot`."""
    s = 0.0
    if not wrapped:
        for j in range(q.shape[0]):
            u = leaf_p[slot, t, j] - q[j]
            s += u * u
        return s
    for j in range(q.shape[0]):
        u = leaf_p[slot, t, j] - q[j]
        per = period[j]
        if per > 0.0:
            u = u - per * math.floor(u / per + 0.5)  # world.wrap_delta
        s += u * u
    return s


@njit(**JIT_INNER)
def _box_d2(nn_f, node, q, period, wrapped):
    """A lower bound of the squared distance from `q` to any point in `node`'s box."""
    d = q.shape[0]
    s = 0.0
    if not wrapped:
        for j in range(d):
            qj = q[j]
            t = max(nn_f[node, 1 + j] - qj, 0.0, qj - nn_f[node, 1 + d + j])
            s += t * t
        return s
    for j in range(d):
        qj = q[j]
        a = nn_f[node, 1 + j]
        b = nn_f[node, 1 + d + j]
        per = period[j]
        if per > 0.0:
            t = _arc_bound(qj, a, b, per) - 1e-9 * (per + abs(qj) + abs(a) + abs(b))
            if t < 0.0:
                t = 0.0
        else:
            t = max(a - qj, 0.0, qj - b)
        s += t * t
    return s


@njit(**JIT_LEAF)
def sort_indices(a, b, m):
    """Sort ``a[:m]`` (int64) in increasing order, in place, ``b[:m]`` (float64) moved
    along with it (Shell's sort: no allocation)."""
    gap = 1
    while gap < m // 3:
        gap = 3 * gap + 1
    while gap >= 1:
        for i in range(gap, m):
            v = a[i]
            w = b[i]
            j = i
            while j >= gap and a[j - gap] > v:
                a[j] = a[j - gap]
                b[j] = b[j - gap]
                j -= gap
            a[j] = v
            b[j] = w
        gap //= 3


@njit(**JIT_INNER)
def within_flat(nn_i, nn_f, leaf_i, leaf_p, q, r2, stack, out, out_d):
    """`nn_within` on flat axes, its distances written out here (the same sums, in the
    same order, as `_box_d2` and `_leaf_d2`: the helpers, called per box and per point,
    were most of the query's time). A child's box is tested when its parent is taken
    off the stack; the nearer child is descended at once. Two axes (every grid) have a
    body of their own, unrolled (`within_2d`), which `nn_within` calls instead."""
    d = q.shape[0]
    m = I0
    stack[0, 0] = 0.0
    top = I1
    while top > 0:
        top -= 1
        node = int(stack[top, 0])
        while nn_i[node, NN_AX] >= 0:
            a = nn_i[node, NN_LEFT]
            b = nn_i[node, NN_RIGHT]
            da = 0.0
            db = 0.0
            for j in range(d):
                qj = q[j]
                ta = max(nn_f[a, 1 + j] - qj, 0.0, qj - nn_f[a, 1 + d + j])
                tb = max(nn_f[b, 1 + j] - qj, 0.0, qj - nn_f[b, 1 + d + j])
                da += ta * ta
                db += tb * tb
            if da <= r2:
                if db <= r2:
                    stack[top, 0] = b
                    top += 1
                node = a
            elif db <= r2:
                node = b
            else:
                node = -1
                break
        if node < 0:
            continue
        slot = nn_i[node, NN_LEAF]
        for t in range(leaf_i[slot, 0]):
            dd = 0.0
            for j in range(d):
                u = leaf_p[slot, t, j] - q[j]
                dd += u * u
            # written whatever dd is, kept by counting it: a branch here is mispredicted
            # about every other point (half the points tested are in the ball); the
            # slot written lies below the points tested so far, within `out`
            out[m] = leaf_i[slot, 1 + t]
            out_d[m] = dd
            m += 1 if dd <= r2 else 0
    return m


@njit(**JIT_IR_INLINE)
def _scan_leaves(stack, n_leaves, leaf_i, leaf_p, q0, q1, r2, out, out_d):
    """The leaf scan of a two-axis radius query (`within_2d`, `within_2d_rows`): the
    leaves noted in ``stack[:n_leaves, 1]`` as (bucket << 8) | count, in the order
    reached. Every leaf's lines are asked for before any is read (the scans run longer
    than the processor looks ahead, so their misses did not all overlap); then each
    scan writes every point to `out` / `out_d` and counts those within squared distance
    `r2` of (q0, q1) (no branch on the distance). Returns the count."""
    m = I0
    for k in range(n_leaves):
        v = _bits(stack[k, 1])
        slot = v >> 8
        c = v & 255
        for off in range(0, 16 * c, 64):
            prefetch(leaf_p, slot, off)
        prefetch(leaf_p, slot, 16 * c - 1)
        for off in range(8, 8 + 8 * c, 64):
            prefetch(leaf_i, slot, off)
        prefetch(leaf_i, slot, 8 * c)
    for k in range(n_leaves):  # the leaves' scans, their addresses all known by now
        v = _bits(stack[k, 1])
        slot = v >> 8
        for t in range(v & 255):
            u0 = leaf_p[slot, t, 0] - q0
            u1 = leaf_p[slot, t, 1] - q1
            dd = u0 * u0 + u1 * u1
            out[m] = leaf_i[slot, 1 + t]
            out_d[m] = dd
            m += 1 if dd <= r2 else 0
    return m


@njit(**JIT_INNER)
def within_2d(nn_i, nn_f, leaf_i, leaf_p, q0, q1, r2, stack, out, out_d):
    """`within_flat` on two axes: the same set, with the same distances (the same sums,
    axis 0 then axis 1), in the same order. Where the ball lies on one side of a node's
    split it goes down that side reading only the node's row of ``nn_i`` (split axis,
    value and children); only where the ball crosses the split does it read the
    children's boxes (`within_flat`'s test). A miss into ``nn_f`` after each row of
    ``nn_i`` was a third of the query's time at 10^5 nodes, and the count of a leaf's
    bucket read from ``leaf_i`` (now in the leaf's row) another fifth. The far side of a
    split holds no point within: a point p there has |p[ax] - q[ax]| >= |split - q[ax]|
    (rounding is monotone), so its squared distance is at least that of the split. The
    leaves reached are noted first (in ``stack[:, 1]``) and scanned after the descent,
    in the same order (`_scan_leaves`): their addresses are then all known, so their
    misses overlap."""
    n_leaves = I0  # the leaves to scan, in the order reached, in stack[:, 1]
    stack[0, 0] = 0.0
    top = I1
    while top > 0:
        top -= 1
        node = _bits(stack[top, 0])
        while True:
            ax = nn_i[node, NN_AX]
            if ax < 0:
                break
            t = (q0 if ax == 0 else q1) - _float(nn_i[node, NN_SPLIT])
            if t * t > r2:  # the ball on one side: q's (points on the split go right)
                node = nn_i[node, NN_RIGHT] if t >= 0.0 else nn_i[node, NN_LEFT]
                continue
            a = nn_i[node, NN_LEFT]
            b = nn_i[node, NN_RIGHT]
            ta0 = max(nn_f[a, 1] - q0, 0.0, q0 - nn_f[a, 3])
            ta1 = max(nn_f[a, 2] - q1, 0.0, q1 - nn_f[a, 4])
            tb0 = max(nn_f[b, 1] - q0, 0.0, q0 - nn_f[b, 3])
            tb1 = max(nn_f[b, 2] - q1, 0.0, q1 - nn_f[b, 4])
            in_b = tb0 * tb0 + tb1 * tb1 <= r2
            if ta0 * ta0 + ta1 * ta1 <= r2:
                stack[top, 0] = _float(b)
                top += 1 if in_b else 0
                node = a
            elif in_b:
                node = b
            else:
                node = -1
                break
        if node >= 0:  # the leaf's bucket and count, from the row just read
            stack[n_leaves, 1] = _float((nn_i[node, NN_LEAF] << 8) | nn_i[node, NN_COUNT])
            n_leaves += 1
    return _scan_leaves(stack, n_leaves, leaf_i, leaf_p, q0, q1, r2, out, out_d)


def nn_sizes(cap: int) -> tuple[int, int]:
    """(rows of ``nn_i`` and ``nn_f``, leaves) of the index `nn_alloc` makes for `cap`
    points, for Python that lays an index out or sizes scratch to it (`records.layout`,
    `nn_rows`); tests/test_records.py checks it against `nn_alloc`."""
    n_leaves = cap // (NN_BUCKET // 4) + 2
    return 2 * n_leaves + 1, n_leaves


def nn_rows(cap: int) -> int:
    """The rows of ``nn_i`` (and ``nn_f``) that `nn_alloc` makes for `cap` points (for
    a caller that sizes scratch to the index in Python: `rows_of` on it)."""
    return nn_sizes(cap)[0]


# A row index of the descent's own (`rows_build`, `rows_sync`, `within_2d_rows`): the
# rows of ``nn_i`` a two-axis radius query reads, 16 bytes a node instead of the 32 of
# ``nn_i`` and the 40 of ``nn_f``: ``rows[node] = (split value's bits, (left child << 2)
# | split axis)`` for an inner node (its right child is left + 1, `nn_insert` makes the
# two together), ``(0, (((bucket << 8) | count) << 2) | 3)`` for a leaf. At 10^5 points
# the index's rows and boxes (1.3 MB) do not stay in a core's cache between two RRT*
# insertions and the descent is a chain of misses; these rows (0.3 MB) mostly do. A
# caller keeps them in step with the index (`rows_sync` after each insertion) and gives
# them an address 16 bytes past a cache line's start, so that a node's two children
# (rows 2j + 1 and 2j + 2) share one line.
ROWS_LEAF = 3


@njit(**JIT_INNER)
def rows_build(rows, nn_i, meta):
    """Every node's row of `rows` from the index (``meta``: its ``nn_meta``)."""
    rows_sync(rows, nn_i, meta, 0, -1)


@njit(**JIT_INNER)
def rows_leaf(rows, nn_i, nn_f, p0, p1):
    """The leaf that `nn_insert` will add the two-axis point (p0, p1) to, found in
    `rows` (in step with the index); on the way, the index's rows and boxes of every
    node down to it are asked for (a hint: `nn_insert` reads and writes each, and the
    radius query no longer reads them, so they are no longer in the cache)."""
    node = I0
    while True:
        prefetch(nn_i, node, 0)
        prefetch(nn_i, node, 31)
        prefetch(nn_f, node, 0)
        prefetch(nn_f, node, 39)
        w = rows[node, 1]
        tag = w & 3
        if tag == ROWS_LEAF:
            return node
        left = w >> 2
        node = left if (p0 if tag == 0 else p1) < _float(rows[node, 0]) else left + 1


@njit(**JIT_INNER)
def rows_sync(rows, nn_i, meta, n_before, leaf):
    """Bring `rows` up to date after `nn_insert` added a point to node `leaf` (what
    `rows_leaf` found), `n_before` the index's node count before (``meta[0]``): the
    leaf's row (its count), and when the leaf split, its row and its two new leaves'
    (rows ``nn_i`` has just written; the left one's index, then the next). `leaf` < 0:
    every node's row (`rows_build`). One body for both, so that a caller compiles one
    function: each row from ``nn_i``'s."""
    lo, hi = (0, meta[0]) if leaf < 0 else (leaf, leaf + 1)
    own = hi - lo
    extra = 2 if leaf >= 0 and meta[0] != n_before else 0
    for k in range(own + extra):
        node = lo + k if k < own else nn_i[leaf, NN_LEFT] + (k - own)
        ax = nn_i[node, NN_AX]
        if ax >= 0:
            rows[node, 0] = nn_i[node, NN_SPLIT]
            rows[node, 1] = (nn_i[node, NN_LEFT] << 2) | ax
        else:
            rows[node, 0] = 0
            rows[node, 1] = (((nn_i[node, NN_LEAF] << 8) | nn_i[node, NN_COUNT]) << 2) | ROWS_LEAF


@njit(**JIT_INNER)
def within_2d_rows(rows, leaf_i, leaf_p, q0, q1, r2, stack, out, out_d):
    """`within_2d` from the descent's rows (`rows_build`): the same set, with the same
    distances, in the same order. The children's boxes are not read where the ball
    crosses a split (both children are taken): at 10^5 points they pruned about 2 of
    the 17 children tested per query, and each test was a miss into ``nn_f``; a child
    so taken whose points are all farther adds its leaves' points, none counted (a
    leaf's scan keeps what is within, in the order the index holds them, so the points
    kept and their order are `within_2d`'s)."""
    n_leaves = I0  # the leaves to scan (bucket << 8 | count), in the order reached
    stack[0, 0] = 0.0
    top = I1
    while top > 0:
        top -= 1
        node = _bits(stack[top, 0])
        while True:
            w = rows[node, 1]
            tag = w & 3
            if tag == ROWS_LEAF:
                break
            t = (q0 if tag == 0 else q1) - _float(rows[node, 0])
            left = w >> 2
            if t * t > r2:  # the ball on one side: q's (points on the split go right)
                node = left + 1 if t >= 0.0 else left
                continue
            stack[top, 0] = _float(left + 1)
            top += 1
            node = left
        stack[n_leaves, 1] = _float(w >> 2)
        n_leaves += 1
    return _scan_leaves(stack, n_leaves, leaf_i, leaf_p, q0, q1, r2, out, out_d)


@njit(**JIT_INNER)
def within_scan(nodes, n_nodes, q, r2, out, out_d):
    """`nn_within` on flat axes when the index fell back to linear scans: every point
    of the first `n_nodes` rows of `nodes` within squared distance `r2` of `q` (the
    same sums as `_point_d2`), in index order; returns their count."""
    m = I0
    for i in range(n_nodes):
        s = 0.0
        for j in range(q.shape[0]):
            u = nodes[i, j] - q[j]
            s += u * u
        if s <= r2:
            out[m] = i
            out_d[m] = s
            m += 1
    return m


@njit(**JIT_INNER)
def nn_within(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, r2, period, stack, out, out_d):
    """`nn_radius`'s set, unordered: every point whose squared distance to `q` is at most
    `r2`, their indices in ``out[:m]`` in the order the index holds them (the linear
    scan's when it fell back to scans), their squared distances in ``out_d[:m]``; returns
    m. For callers whose use of the set does not depend on its order (RRT*'s
    choose-parent and rewire: `ncrrt.families.rrt_star`), which so skip the sort.
    `out` and `out_d` must have room for every point of the index (the leaf scans
    write each point they test and keep it by counting it)."""
    wrapped = period.shape[0] != 0
    m = 0
    if meta[2] != 0:
        for i in range(n_nodes):
            dd = _point_d2(nodes, i, q, period, wrapped)
            if dd <= r2:
                out[m] = i
                out_d[m] = dd
                m += 1
        return m
    if not wrapped:
        if q.shape[0] == 2:
            return within_2d(nn_i, nn_f, leaf_i, leaf_p, q[0], q[1], r2, stack, out, out_d)
        return within_flat(nn_i, nn_f, leaf_i, leaf_p, q, r2, stack, out, out_d)
    stack[0, 0] = 0.0
    top = 1
    while top > 0:
        top -= 1
        node = int(stack[top, 0])
        if nn_i[node, NN_AX] >= 0:
            a = nn_i[node, NN_LEFT]
            b = nn_i[node, NN_RIGHT]
            if _box_d2(nn_f, a, q, period, wrapped) <= r2:
                stack[top, 0] = a
                top += 1
            if _box_d2(nn_f, b, q, period, wrapped) <= r2:
                stack[top, 0] = b
                top += 1
            continue
        slot = nn_i[node, NN_LEAF]
        for t in range(leaf_i[slot, 0]):
            dd = _leaf_d2(leaf_p, slot, t, q, period, wrapped)
            out[m] = leaf_i[slot, 1 + t]  # counted when within (`within_flat`)
            out_d[m] = dd
            m += 1 if dd <= r2 else 0
    return m


@njit(**JIT_NORC)
def nn_radius(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, r2, period, stack, out, out_d):
    """Every point whose squared distance to `q` is at most `r2`: their indices written to
    ``out[:m]`` in increasing order, their squared distances to ``out_d[:m]``; returns m.
    `nodes` (the first `n_nodes` rows) is scanned instead when the index fell back to
    linear scans; `stack` is `nn_query`'s scratch; `period` the axis periods (empty: flat;
    see the module docs). `nn_within` without the sort."""
    m = nn_within(
        nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, r2, period, stack, out, out_d
    )
    sort_indices(out, out_d, m)
    return m


@njit(**JIT_INNER)
def _heap_push(hi, hd, m, kk, idx, dd):
    """Offer (dd, idx) to the max-heap ``hd[:m], hi[:m]`` of the `kk` least pairs (by
    distance, then index); returns the heap's new size."""
    if m == kk:
        if dd > hd[0] or (dd == hd[0] and idx > hi[0]):
            return m
        # replace the worst and sift it down
        p = 0
        while True:
            c = 2 * p + 1
            if c >= m:
                break
            if c + 1 < m and (hd[c + 1] > hd[c] or (hd[c + 1] == hd[c] and hi[c + 1] > hi[c])):
                c += 1
            if hd[c] > dd or (hd[c] == dd and hi[c] > idx):
                hd[p] = hd[c]
                hi[p] = hi[c]
                p = c
            else:
                break
        hd[p] = dd
        hi[p] = idx
        return m
    p = m
    while p > 0:
        up = (p - 1) // 2
        if hd[up] < dd or (hd[up] == dd and hi[up] < idx):
            hd[p] = hd[up]
            hi[p] = hi[up]
            p = up
        else:
            break
    hd[p] = dd
    hi[p] = idx
    return m + 1


@njit(**JIT_NORC)
def nn_knearest(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, kk, period, stack, out, out_d):
    """The `kk` points nearest to `q` (ties: the lower index; that is, the `kk` least
    pairs (squared distance, index)): their indices written to ``out[:m]`` in increasing
    order, their squared distances to ``out_d[:m]``, m = min(kk, points); returns m. The
    other arguments as in `nn_radius`."""
    wrapped = period.shape[0] != 0
    m = 0
    if kk <= 0:
        return 0
    if meta[2] != 0:
        for i in range(n_nodes):
            m = _heap_push(out, out_d, m, kk, i, _point_d2(nodes, i, q, period, wrapped))
        sort_indices(out, out_d, m)
        return m
    stack[0, 0] = 0.0
    stack[0, 1] = 0.0
    top = 1
    while top > 0:
        top -= 1
        if m == kk and stack[top, 1] > out_d[0]:
            continue
        node = int(stack[top, 0])
        while nn_i[node, NN_AX] >= 0:  # down the nearer side, the other one kept
            a = nn_i[node, NN_LEFT]
            b = nn_i[node, NN_RIGHT]
            da = _box_d2(nn_f, a, q, period, wrapped)
            db = _box_d2(nn_f, b, q, period, wrapped)
            if db < da:  # a branch: a select here puts the child's choice before
                a, b = b, a  # the next load and slows the query (bench_speed_ab)
                da, db = db, da
            if m < kk or db <= out_d[0]:
                stack[top, 0] = b
                stack[top, 1] = db
                top += 1
            if m == kk and da > out_d[0]:
                node = -1
                break
            node = a
        if node < 0:
            continue
        slot = nn_i[node, NN_LEAF]
        for t in range(leaf_i[slot, 0]):
            dd = _leaf_d2(leaf_p, slot, t, q, period, wrapped)
            m = _heap_push(out, out_d, m, kk, leaf_i[slot, 1 + t], dd)
    sort_indices(out, out_d, m)
    return m
