"""A run: everything one planning call owns, allocated once by a family's entry point.

`make_run` builds the `World`, one or two `Tree`s, the sampler context and the scratch
vectors from the arrays `plan()` passes in, so a family's loop only reads fields of the
`Run`. The output arrays (nodes, parents, counters, trace) belong to the caller.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from .._config import JIT, JIT_INLINE
from .tree import make_tree
from .world import X_LEN, World, fill_context

#: world: the World; tree, tree2: the trees (tree2 is a one-node stub for one-tree
#: families); start, goal: float64[d]; rng: uint64[4]; ctx: the sampler context;
#: sched_i, sched_f, sfp, sip, sdata: the schedule (see schedule.py); fp, ip: the loop's
#: parameters (L_* below); trace_t, trace_k, trace_c: per-iteration target, (slot,
#: outcome) and sampler info (only with ip[L_RECORD]); target, new, src: d-vector
#: scratch; info: int64[2] what the last sampler kept; out: int64[4] what the loop
#: reports (O_* below).
Run = namedtuple(
    "Run",
    "world tree tree2 start goal rng ctx sched_i sched_f sfp sip sdata fp ip "
    "trace_t trace_k trace_c target new src info out",
)
# loop parameters
L_STEP = 0  # fp
L_MAX_ITER = 0  # ip
L_RECORD = 1
N_LOOP_F = 2
N_LOOP_I = 4
# what the loop reports in run.out
O_STATUS = 0
O_ITERATIONS = 1
O_GOAL_NODE = 2  # index of the node on the goal in tree, or -1
O_JOIN = 3  # two-tree families: index in tree2 of the node joined to O_GOAL_NODE


@njit(**JIT)
def make_run(
    kind,
    blocked,
    wf,
    lo,
    hi,
    check,
    start,
    goal,
    sched_i,
    sched_f,
    sfp,
    sip,
    sdata,
    fp,
    ip,
    rng,
    nodes,
    parents,
    nodes2,
    parents2,
    counts,
    flags,
    trace_t,
    trace_k,
    trace_c,
    buf_rows,
):
    """Allocate a run's scratch space and index, and bundle everything into a `Run`."""
    d = start.shape[0]
    buf = np.empty((buf_rows, d))
    okbuf = np.zeros(buf_rows, dtype=np.uint8)
    vecs = np.empty((4, d))
    sub = np.zeros(4, dtype=np.uint64)
    world = World(
        kind,
        blocked,
        wf[0:2],
        wf[2],
        lo,
        hi,
        check,
        wf[3],
        buf,
        okbuf,
        counts,
        flags,
        vecs,
        sub,
        wf,
    )
    tree = make_tree(nodes, parents)
    tree2 = make_tree(nodes2, parents2)
    ctx = np.zeros(X_LEN, dtype=np.int64)
    scratch = np.empty((3, d))
    info = np.full(2, -1, dtype=np.int64)
    out = np.zeros(4, dtype=np.int64)
    out[2] = -1
    out[3] = -1
    target = scratch[0]
    fill_context(ctx, world, nodes, goal, rng, target, info)
    return Run(
        world,
        tree,
        tree2,
        start,
        goal,
        rng,
        ctx,
        sched_i,
        sched_f,
        sfp,
        sip,
        sdata,
        fp,
        ip,
        trace_t,
        trace_k,
        trace_c,
        target,
        scratch[1],
        scratch[2],
        info,
        out,
    )


@njit(**JIT_INLINE)
def record(run, k, slot, outcome):
    """Keep iteration `k`'s target, (slot, outcome) and sampler info in the trace."""
    if run.ip[L_RECORD] == 0:
        return
    i = k - 1
    for j in range(run.target.shape[0]):
        run.trace_t[i, j] = run.target[j]
    run.trace_k[i, 0] = slot
    run.trace_k[i, 1] = outcome
    run.trace_c[i, 0] = run.info[0]
    run.trace_c[i, 1] = run.info[1]


@njit(**JIT)
def tree_path(tree, node):
    """The tree path from the root to `node` (start first) and its length, summed from the
    start; an empty (0, d) path and nan for node -1."""
    d = tree.nodes.shape[1]
    m = 0
    i = node
    while i >= 0:
        m += 1
        i = tree.parents[i]
    path = np.empty((m, d))
    i = node
    for r in range(m - 1, -1, -1):
        for j in range(d):
            path[r, j] = tree.nodes[i, j]
        i = tree.parents[i]
    if m == 0:
        return path, np.nan
    length = 0.0
    for r in range(1, m):
        s = 0.0
        for j in range(d):
            t = path[r, j] - path[r - 1, j]
            s += t * t
        length += math.sqrt(s)
    return path, length
