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
from numba import njit

from .._config import JIT_NORC
from .._kernels.callee import call_check
from .._kernels.rng import ball_point, next_u64
from .._kernels.world import point_free, random_state, sampler_args, wrap_point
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
from ..params import Param
from .base import Sampler

RADIUS = Param(
    "radius",
    20.0,
    float,
    "lambda",
    "Radius of the neighbourhood probed by the narrowness test.",
    lambda v: v > 0,
    "radius > 0",
)
SIGMA = Param(
    "sigma",
    0.4,
    float,
    "sigma",
    "A candidate is narrow when MORE than this fraction of its neighbourhood is infeasible. "
    "Table 5's sigma = 40 is a percentage.",
    lambda v: 0.0 <= v < 1.0,
    "0 <= sigma < 1",
)
CLUSTER_SIZE = Param(
    "cluster_size",
    20,
    int,
    "-",
    "Cluster points drawn around each candidate (the paper does not say).",
    lambda v: 1 <= v <= MAX_ATTEMPTS,
    f"1 <= cluster_size <= {MAX_ATTEMPTS:_}",
)
NARROW_ATTEMPTS = Param(
    "narrow_attempts",
    100,
    int,
    "-",
    "Candidates NARROW_STATE tries before the last one is used as a uniform target and a "
    "miss is counted.",
    lambda v: 1 <= v <= MAX_ATTEMPTS,
    f"1 <= narrow_attempts <= {MAX_ATTEMPTS:_}",
)
EARLY_STOP = Param(
    "early_stop",
    True,
    bool,
    "-",
    "Stop probing a cluster once its verdict is certain (same verdicts, fewer checks).",
)
NARROW, MISS = 0, 1


@njit(**JIT_NORC)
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
    bad = 0
    probed = 0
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
        sj = next_u64(rng)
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


@njit(**JIT_NORC)
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    radius = fp[0]
    sigma = fp[1]
    n = ip[0]
    early = ip[2] != 0
    counts = world.counts
    left = ip[1]  # attempts left, this one included
    for _ in range(ip[1]):
        if not random_state(world, rng, out):
            return EXHAUSTED
        seed = next_u64(rng)
        counts[C_NARROW_TRIED] += 1
        if world.kind == WORLD_FN_BATCH:
            bad, probed = clusters_ahead(world, rng, seed, out, radius, n, sigma, early, left)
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
    entry=entry,
    module=__name__,
)
