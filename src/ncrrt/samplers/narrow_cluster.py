"""narrow-cluster: NARROW_STATE, the paper's cluster test (section III, Figure 5; SPEC
section 3). Draw a free candidate by RANDOM_STATE and a cluster of `cluster_size` points
uniformly in the ball of radius `radius` (lambda) around it; the candidate is narrow when
MORE than a fraction `sigma` of the cluster is infeasible (outside the space counts as
infeasible; on wrapped axes a cluster point is taken the shortest way round, never
outside). The first narrow candidate of up to `narrow_attempts` is the target; when
they run out the last candidate is used as an ordinary uniform target and a miss is
counted.

The cluster points of each candidate come from a SplitMix64 sub-stream seeded by one
draw of the run's stream, so stopping a cluster early (`early_stop`, same verdicts)
never shifts the run's stream, and a batch validity function gets the same points, in
one call per cluster; it also gets the clusters of the next candidates, checked ahead
(`clusters_ahead`), whose verdicts later attempts take: the same tree in fewer calls.
"""

from __future__ import annotations

import numpy as np
from numba import carray, types

from .._config import CFUNC, JIT_NORC, JIT_RECORD
from .._jit import cfunc, njit
from .._kernels.callee import address_call, call_check
from .._kernels.pick import I0
from .._kernels.rng import _next_u64, ball_point
from .._kernels.world import (
    X_LEN,
    point_free,
    random_state,
    sampler_args,
    world_from_ctx,
    wrap_point,
)
from ..codes import (
    C_CLUSTER_POINTS,
    C_NARROW_ACCEPTED,
    C_NARROW_MISSED,
    C_NARROW_TRIED,
    C_POINT_CHECKS,
    EXHAUSTED,
    WORLD_FN_BATCH,
)
from ..limits import MAX_ATTEMPTS
from ..params import Param, param_slots
from .base import Sampler

RADIUS = Param(
    "radius",
    20.0,
    float,
    "lambda",
    "Radius of the neighbourhood probed by the narrowness test.",
    low=0,
    low_open=True,
)
SIGMA = Param(
    "sigma",
    0.4,
    float,
    "sigma",
    "A candidate is narrow when MORE than this fraction of its neighbourhood is infeasible. "
    "Table 5's sigma = 40 is a percentage.",
    low=0.0,
    high=1.0,
    high_open=True,
)
CLUSTER_SIZE = Param(
    "cluster_size",
    20,
    int,
    "-",
    "Cluster points drawn around each candidate (the paper does not say).",
    low=1,
    high=MAX_ATTEMPTS,
)
NARROW_ATTEMPTS = Param(
    "narrow_attempts",
    100,
    int,
    "-",
    "Candidates NARROW_STATE tries before the last one is used as a uniform target and a "
    "miss is counted.",
    low=1,
    high=MAX_ATTEMPTS,
)
EARLY_STOP = Param(
    "early_stop",
    True,
    bool,
    "-",
    "Stop probing a cluster once its verdict is certain (same verdicts, fewer checks).",
)
NARROW, MISS = 0, 1


@njit(**JIT_NORC, forceinline=True)  # the kernel's, inlined; the tests call it too
def cluster_infeasible(world, seed, x, radius, n, sigma, early):
    """The cluster test of Figure 5 around `x`: (infeasible count, points probed).

    Draws `n` points uniformly in the `radius` ball around x from a SplitMix64 sub-stream
    seeded by `seed` (in ``world.sub``) and counts the infeasible ones. With `early`,
    probing stops as soon as the verdict ``count > sigma * n`` is certain; the points
    drawn are the same either way, so the verdict is too. (Batch worlds run
    `clusters_ahead` instead.)
    """
    sub = world.sub
    sub[0] = seed
    bound = sigma * n
    cbuf = world.buf
    bad = I0  # int64 from the first pass of type inference (`pick.I0`)
    probed = I0
    p = cbuf[0]
    for i in range(n):
        ball_point(sub, x, radius, p)
        wrap_point(world, p)
        probed += 1
        if not point_free(world, p):
            bad += 1
        if early and (bad > bound or bad + (n - probed) <= bound):
            break
    world.counts[C_CLUSTER_POINTS] += probed
    return bad, probed


@njit(**JIT_NORC)
def _verdict(world, r0, n, sigma, early):
    """(infeasible count, points probed) of the cluster in rows r0.. of ``world.buf``,
    checked in ``world.okbuf``: as `cluster_infeasible` counts them."""
    lo = world.lo
    hi = world.hi
    cbuf = world.buf
    bound = sigma * n
    bad = 0
    probed = 0
    for i in range(r0, r0 + n):
        probed += 1
        ok = world.okbuf[i] != 0
        for j in range(lo.shape[0]):
            if not (cbuf[i, j] >= lo[j] and cbuf[i, j] <= hi[j]):
                ok = False
        if not ok:
            bad += 1
        if early and (bad > bound or bad + (n - probed) <= bound):
            break
    return bad, probed


@njit(**JIT_NORC)
def clusters_ahead(world, rng, seed, x, radius, n, sigma, early, left):
    """The cluster test of candidate `x` (its sub-stream `seed`) in a batch world, with
    the tests of the next candidates checked ahead in the same call.

    The next candidates are the block's next free rows (`random_state` hands them out in
    order) and their seeds the next draws of `rng` (one per candidate, as this sampler
    draws them), up to `left` - 1 of them and as many clusters as ``world.buf`` holds. A
    later attempt whose row and seed are those takes its verdict; the counts are those of
    one call per cluster. Returns (infeasible count, points probed)."""
    counts = world.counts
    ahead = world.ahead
    pm = world.pmeta
    ok = world.poolok
    row = pm[0] - 1  # the candidate just handed out
    s64 = np.int64(seed)
    if row >= 0 and ahead[row, 0] == 1 and ahead[row, 1] == s64:
        ahead[row, 0] = 0
        counts[C_POINT_CHECKS] += n
        counts[C_CLUSTER_POINTS] += ahead[row, 3]
        return ahead[row, 2], ahead[row, 3]
    d = x.shape[0]
    cbuf = world.buf
    sub = world.sub
    fits = (cbuf.shape[0] - 1) // n
    r0, r1, r2, r3 = rng[0], rng[1], rng[2], rng[3]  # drawn ahead below, then put back
    sub[0] = seed
    for i in range(n):
        ball_point(sub, x, radius, cbuf[i])
        wrap_point(world, cbuf[i])
    rows = n
    j = row + 1
    got = 1
    while got < left and got < fits and j < pm[1]:
        if ok[j] == 0:  # a blocked candidate: random_state passes over it
            j += 1
            continue
        sj = _next_u64(rng)
        ahead[j, 0] = 2  # in this call
        ahead[j, 1] = np.int64(sj)
        sub[0] = sj
        for i in range(n):
            ball_point(sub, world.pool[j], radius, cbuf[rows + i])
            wrap_point(world, cbuf[rows + i])
        rows += n
        got += 1
        j += 1
    rng[0], rng[1], rng[2], rng[3] = r0, r1, r2, r3
    counts[C_POINT_CHECKS] += n
    call_check(world.check, cbuf.ctypes.data, rows, d, world.okbuf.ctypes.data)
    r = n
    for j in range(row + 1, pm[1]):
        if ahead[j, 0] == 2:
            bj, pj = _verdict(world, r, n, sigma, early)
            ahead[j, 0] = 1
            ahead[j, 2] = bj
            ahead[j, 3] = pj
            r += n
    bad, probed = _verdict(world, 0, n, sigma, early)
    counts[C_CLUSTER_POINTS] += probed
    return bad, probed


# ---------------------------------------------------------------- batch worlds, by address
# `clusters_ahead` serves batch (Python) validity functions only, so it sits behind a
# cfunc compiled the first time a plan on such a space uses this sampler (`prepare`
# gives the kernel its address); a plan on a grid or with a compiled function compiles
# none of it.
AHEAD_SIG = types.void(
    types.CPointer(types.int64),  # the world context
    types.CPointer(types.uint64),  # rng
    types.uint64,  # the candidate's sub-stream seed
    types.CPointer(types.float64),  # the candidate
    types.float64,  # radius
    types.int64,  # cluster size
    types.float64,  # sigma
    types.int64,  # early stop (0 or 1)
    types.int64,  # attempts left
    types.CPointer(types.int64),  # out: (infeasible count, points probed)
)


def _ahead_entry(wctx, rng_p, seed, x_p, radius, n, sigma, early, left, out_p):
    world = world_from_ctx(carray(wctx, (X_LEN,)))
    x = carray(x_p, (world.lo.shape[0],))
    out = carray(out_p, (2,))
    bad, probed = clusters_ahead(
        world, carray(rng_p, (4,)), seed, x, radius, n, sigma, early != 0, left
    )
    out[0] = bad
    out[1] = probed


#: ``_call_ahead(addr, (wctx, rng, seed, x, radius, n, sigma, early, left, out))``
_call_ahead = address_call(AHEAD_SIG)


_AHEAD: list = []


def ahead_address() -> int:
    """The address of `_ahead_entry`, compiled (or loaded from the disk cache) on first
    use."""
    if not _AHEAD:
        _AHEAD.append(cfunc(AHEAD_SIG, **CFUNC)(_ahead_entry))
    return int(_AHEAD[0].address)


def prepare(space, params):
    """data[0]: the address of the checked-ahead cluster test for a space whose validity
    function is a Python one (a batch world), else 0."""
    from ..spaces import BoxSpace, _is_numba_function

    batch = (
        isinstance(space, BoxSpace)
        and space.is_free_fn is not None
        and not _is_numba_function(space.is_free_fn)
    )
    return np.array([ahead_address() if batch else 0], dtype=np.int64)


#: where the kernel reads each parameter (fp / ip slots, by name)
P = param_slots((RADIUS, SIGMA, CLUSTER_SIZE, NARROW_ATTEMPTS, EARLY_STOP))


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    radius = fp[P.radius]
    sigma = fp[P.sigma]
    n = ip[P.cluster_size]
    early = ip[P.early_stop] != 0
    counts = world.counts
    left = ip[P.narrow_attempts]  # attempts left, this one included
    for _ in range(ip[P.narrow_attempts]):
        if not random_state(world, rng, out):
            return EXHAUSTED
        seed = _next_u64(rng)
        counts[C_NARROW_TRIED] += 1
        if world.kind == WORLD_FN_BATCH:
            _call_ahead(
                data[0],
                (
                    world.wctx.ctypes.data,
                    rng.ctypes.data,
                    seed,
                    out.ctypes.data,
                    radius,
                    n,
                    sigma,
                    ip[P.early_stop],
                    left,
                    info.ctypes.data,
                ),
            )
            bad, probed = info[0], info[1]
        else:
            bad, probed = cluster_infeasible(world, seed, out, radius, n, sigma, early)
        left -= 1
        info[0] = bad
        info[1] = probed
        if bad > sigma * n:
            counts[C_NARROW_ACCEPTED] += 1
            return NARROW
    counts[C_NARROW_MISSED] += 1
    return MISS  # the last (free) candidate is the target


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler(
    "narrow-cluster",
    kernel,
    "NARROW_STATE: the first free candidate whose random cluster is more than sigma "
    "infeasible (the paper's section III).",
    params=(RADIUS, SIGMA, CLUSTER_SIZE, NARROW_ATTEMPTS, EARLY_STOP),
    outcomes=("narrow", "narrow_miss"),
    scratch=lambda p: p["cluster_size"] + 1,
    prepare=prepare,
    entry=entry,
    module=__name__,
)
