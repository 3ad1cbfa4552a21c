"""rrt-star: RRT* (Karaman and Frazzoli 2011), anytime and asymptotically optimal.

Each iteration k = 1..K draws a target from the schedule and inserts toward it:

1. steer from the nearest node x_near by at most ``step`` to x_new; stop if the motion
   x_near-x_new is blocked (no node);
2. the near set: ``rewire="radius"``: every node within r_n = min(gamma (log n / n)^(1/d),
   step) of x_new, n the nodes in the tree; ``rewire="k"``: the k = ceil(k_rrt log n)
   nodes nearest x_new (ties: the lower index); found by the tree's k-d index
   (``near="kd"``, `ncrrt._kernels.nn.nn_within` / `nn_knearest`: O(log n + |near|) per
   query) or by a linear scan of the tree (``near="scan"``, O(n)). Both give the same
   set with the same squared distances, so the same tree for the same seed (neither
   step below depends on the order the set comes in). (The queries are kernels compiled
   into this family's insertion move, not moves of the link table: only this family
   uses them, and a move would have widened the table every family shares.) On a flat
   grid with the k-d radius rule, the target's near set is found before step 1: when
   not empty it holds x_near (the least (distance, index), what the nearest query
   returns, counted as one) within r_n <= step, so x_new is the target and the set is
   x_new's;
3. choose-parent: x_new joins the node of {x_near} + near set that gives it the least
   cost (path length from the start) over a free motion (ties: x_near, then the lower
   index); the candidates cheaper than x_near are tried cheapest first, and the first
   free one is taken, so most insertions check one motion here;
4. rewire: every near node (index order) whose cost drops when reached through x_new,
   over a free motion, takes x_new as its parent; its subtree's costs are updated (from
   each node's edge length, kept beside its cost).

Then the goal step: while no node lies on the goal point, when the node nearest it is
within ``step``, insert toward the goal point the same way. Every node that satisfies
the goal (`ncrrt.goals`) is a solution; the best cost is the least cost among them,
checked after every iteration, and each improvement is kept in a trace (seconds since
the start, iteration, cost) that `plan` returns as ``PlanResult.progress``. The best
cost is also published to the samplers (`ncrrt.kernels.best_cost`; the informed sampler
aims with it). By default the run does not stop at its first solution: only a budget
(max_iterations, max_checks, max_time, the stop flag) ends it, or a solution of cost 0
(start == goal: 0 iterations, one node). With ``cost_threshold`` c > 0 (OMPL's
``setCostThreshold``) it also ends, successfully, as soon as its best cost is below c;
``cost_threshold=inf`` therefore stops at the first solution. Its path is the best
solution's. The clock is looked at every iteration (not every 64, as the other
families do): an RRT* iteration can take long enough that 64 of them would overrun a
short ``max_time``. The time budget counts from plan()'s packing of the run
(``ip[L_T0]``, as every family's), not from the loop's: the set-up before the loop (the
records, the scratch and their first pages) is inside the budget; compiling or loading
the variant's moves (a first call the warm-up did not cover) is not: the budget then
starts in this entry. The trace's times count from this entry's start, the origin of
the result's ``time_s``, so that no improvement is later than ``time_s``. Rewiring re-links
nodes to later ones, so unlike the other families ``parents[i] < i`` does not hold; the
parent links still form one tree.

gamma = 0 (default) uses 1.1 gamma*, gamma* = (2 (1 + 1/d))^(1/d) (mu(X_free) / zeta_d)^(1/d)
(mu(X_free): the free cells' area on a grid, the box's volume for a `BoxSpace`; zeta_d the
unit ball's volume); k_rrt = 0 uses 1.1 e (1 + 1/d) (OMPL's rewire factor 1.1).
Each node's cost, edge length and children links are one row of the loop's ``rec``
(`R_COST`, ...), not ``tree.val``. A resumed tree (``plan(resume=...)``) gets its costs
recomputed from its parent links.

Compiled variants: the family's entry (`entry`, in Python) runs the entry every family
shares (`ncrrt._kernels.run.entry`) with a loop and an insertion of its own, two moves
(cfuncs compiled once per run type and disk-cached, `_loop_move`, `_insert_move`) whose
addresses it puts in ``ip``, and allocates the loop's scratch (`_arrays`). It picks one
of three variants: the defaults (radius rule from the k-d index), any other near rule
(``rewire="k"``, ``near="scan"``), and car worlds (`ncrrt._kernels.car`'s curve costs);
the defaults' insertion is compiled for the run's axes (`_make_radius`: two flat axes,
every grid, query with `ncrrt._kernels.nn.within_2d_rows`, from a compact copy of the
index's rows, 16 bytes a node, that the insertion keeps in step: `nn.rows_leaf` finds
where x_new goes, and prefetches the rows `nn_insert` will read there, `nn.rows_sync`
updates the rows it changed). A first rrt-star plan on a grid
with the defaults compiles neither the k-nearest query, the scan, the circular-axis
query nor any car code; gamma, k_rrt and the goal slack are computed in Python
(`_constants`).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import types
from numba.extending import intrinsic

from .. import _scratch
from .._config import (
    CFUNC_MOVE,
    JIT,
    JIT_IR_INLINE,
    JIT_RECORD,
    JIT_RECORD_NRT,
)
from .._jit import njit
from .._kernels.callee import address_call
from .._kernels.car import car_star_costs, car_star_insert
from .._kernels.collision import _cell_clearance, _field_cell, _field_view
from .._kernels.link import deref, stable_cfunc
from .._kernels.nn import (
    I0,
    I1,
    nn_knearest,
    nn_rows,
    nn_within,
    prefetch,
    rows_leaf,
    rows_sync,
    within_2d_rows,
    within_flat,
    within_scan,
)
from .._kernels.pick import IM1, pick
from .._kernels.records import ENTRY_ARGS
from .._kernels.records import entry as run_entry
from .._kernels.run import (
    L_CLOCK,
    L_CLOCK_ID,
    L_GOAL_FN,
    L_GOAL_KIND,
    L_GOAL_SCAN,
    L_LOOP,
    L_MAX_TIME,
    L_STEP,
    L_T0,
    LOOP_SIG,
    O_STOP,
    RUN_T,
    STOP_TIME,
    _now_ns,
    loop_end,
    next_target,
    tree_start,
)
from .._kernels.tree import (
    GOAL_BALL,
    GOAL_BOX,
    GOAL_POINT,
    T_N,
    nearest,
    scan_goal,
    tree_add,
)
from .._kernels.world import (
    LK_NEAREST,
    LK_NN_INSERT,
    LK_NN_WRAPPED,
    LK_TREE_ADD,
    W_NPER,
    W_PERIOD,
    motion_free_known,
    pdist2,
    publish_best,
    steer,
    unpublish_best,
)
from ..codes import (
    ABORT,
    C_EXTEND_ADVANCED,
    C_EXTEND_REACHED,
    C_EXTEND_TRAPPED,
    C_NN_QUERIES,
    CAR_KINDS,
    EXACT_SOLUTION,
    REACHED,
    TIMEOUT,
    WORLD_GRID,
)
from ..params import Param
from .base import Family, loop_slots

REWIRE = Param(
    "rewire",
    "radius",
    str,
    "-",
    "RRT*'s near set: 'radius' (every node within r_n = min(gamma (log n / n)^(1/d), "
    "step)) or 'k' (the ceil(k_rrt log n) nearest nodes).",
    choices=("radius", "k"),
)
GAMMA = Param(
    "gamma",
    0.0,
    float,
    "gamma",
    "RRT*'s radius constant; 0: 1.1 times Karaman and Frazzoli's gamma* for the free "
    "space's measure.",
    low=0.0,
)
K_RRT = Param(
    "k_rrt",
    0.0,
    float,
    "k_RRT",
    "RRT*'s k-nearest constant (rewire='k'); 0: 1.1 e (1 + 1/d).",
    low=0.0,
)
NEAR = Param(
    "near",
    "kd",
    str,
    "-",
    "How RRT*'s near set is found: 'kd' (the k-d index: O(log n) per query) or 'scan' "
    "(every node: O(n)). The same set in the same order, so the same tree.",
    choices=("kd", "scan"),
)
#: what ``cost_threshold=inf`` is stored as: any solution's cost is below it
FIRST_SOLUTION = sys.float_info.max


@dataclass(frozen=True)
class _CostThreshold(Param):
    """`Param` that also takes inf (``"inf"`` on the command line), kept as the largest
    float so settings stay finite JSON."""

    def coerce(self, value: Any) -> Any:
        v = value
        if isinstance(v, str) and v.strip().lower() in ("inf", "+inf", "infinity"):
            v = math.inf
        if isinstance(v, float) and v == math.inf:
            return FIRST_SOLUTION
        return super().coerce(v)

    def __reduce__(self):
        return (_CostThreshold, super().__reduce__()[1])


COST_THRESHOLD = _CostThreshold(
    "cost_threshold",
    0.0,
    float,
    "-",
    "Stop, successfully, once the best path is shorter than this (OMPL's "
    "setCostThreshold); 0 (OMPL's default): never, the whole budget runs; inf: stop at "
    "the first solution.",
    rule="cost_threshold >= 0 (or inf)",
    low=0.0,
)


def free_measure(kind: int, blocked: np.ndarray, wf: np.ndarray, lo, hi) -> float:
    """mu(X_free): the free cells' area on a grid (`blocked`, cell size ``wf[3]``), the
    box's volume (`lo`, `hi`) otherwise; the arguments as `plan` packs them."""
    if kind == WORLD_GRID:
        return int(np.count_nonzero(blocked == 0)) * float(wf[3]) * float(wf[3])
    v = 1.0
    for j in range(lo.shape[0]):
        v *= float(hi[j]) - float(lo[j])
    return v


@njit(**JIT)
def unit_ball(d):
    """zeta_d, the volume of the unit ball in d dimensions."""
    z = 1.0 if d % 2 == 0 else 2.0
    j = 2 if d % 2 == 0 else 3
    while j <= d:
        z *= 2.0 * math.pi / j
        j += 2
    return z


# Each node's cost, edge length and children links live in one row of ``rec``,
# int64[cap, 4], two nodes to a cache line: (cost, edge length to the parent, first
# child, next sibling), the two floats read through ``rf = rec.view(float64)``. The
# cost update below a rewired node, and choose-parent and rewire, read them together;
# in four arrays each node visited cost four cache misses at 10^5 nodes.
R_COST = 0  # rf: path cost from the start (`tree.val` of other families' trees)
R_ELEN = 1  # rf: |v - parent v| (`_edge`, kept as the links change)
R_FIRST = 2  # rec: first child, -1 for none
R_NEXT = 3  # rec: next sibling, -1 ends


@njit(**JIT_RECORD)
def _link(rec, i, parent):
    """Make node `i` the first child of `parent` in the children lists."""
    rec[i, R_NEXT] = rec[parent, R_FIRST]
    rec[parent, R_FIRST] = i


@njit(**JIT_RECORD)
def _unlink(rec, i, parent):
    """Take node `i` out of `parent`'s children list."""
    c = rec[parent, R_FIRST]
    if c == i:
        rec[parent, R_FIRST] = rec[i, R_NEXT]
        return
    while c >= 0:
        if rec[c, R_NEXT] == i:
            rec[c, R_NEXT] = rec[i, R_NEXT]
            return
        c = rec[c, R_NEXT]


@njit(**JIT_RECORD)
def _propagate(rec, rf, chain, chain_c, root):
    """cost[v] = cost[parent v] + elen[v] for every node below `root`, each node's cost
    written before its children's. The children lists are walked side by side, one step
    of each list in turn: a step is a cache miss into `rec` at 10^5 nodes, and one list's
    next step waits for its last, but the lists' steps do not wait for one another (the
    depth-first walk took them one list at a time). ``chain[k]`` is a list's next node
    and ``chain_c[k]`` its parent's cost (int64 and float64 scratch, at most one entry
    per node that has children). The same sums, so the same costs bit for bit."""
    first = rec[root, R_FIRST]
    if first < 0:
        return
    chain[0] = first
    chain_c[0] = rf[root, R_COST]
    w = I1  # int64 from the first pass of type inference (`nn.I0`)
    while w > 0:
        k = I0
        while k < w:
            c = chain[k]
            cc = chain_c[k] + rf[c, R_ELEN]
            rf[c, R_COST] = cc
            f = rec[c, R_FIRST]
            nx = rec[c, R_NEXT]
            # the rows read next by either list, asked for now (a hint): the other
            # lists' steps of this round run before they are read
            has_f = f >= 0
            has_nx = nx >= 0
            prefetch(rec, pick(has_f, f, c), 0)
            prefetch(rec, pick(has_nx, nx, c), 0)
            # Without a branch on the data (whether a node has children, or a next
            # sibling, is a coin toss in a tree; each was a mispredicted branch): c's
            # children, a list of their own walked from this round on, written and
            # counted when there are any; then the list goes on with c's next sibling,
            # or when it is done the last list takes its place
            chain[w] = f
            chain_c[w] = cc
            w += pick(has_f, I1, I0)
            w -= pick(has_nx, I0, I1)
            last = chain[w]
            last_c = chain_c[w]
            chain[k] = pick(has_nx, nx, last)
            chain_c[k] = pick(has_nx, chain_c[k], last_c)
            k += pick(has_nx, I1, I0)


@njit(**JIT_RECORD)
def _sq2(period, a, b):
    """`pdist2` on two flat axes, unrolled (`period` empty): the same sum, bit for bit
    (pdist2's 0 + t0^2 is t0^2, a square is never -0). The insertion of a run on two flat
    axes (every grid) measures with it: pdist2's loop over the axes, vectorised by LLVM
    for any number of them, was a large share of the move's code."""
    t0 = a[0] - b[0]
    t1 = a[1] - b[1]
    return t0 * t0 + t1 * t1


@njit(**JIT_IR_INLINE)
def _edge(tree, v):
    """|v - parent v|, as the cost update has always computed it (bit for bit)."""
    return math.sqrt(pdist2(tree.period, tree.nodes[tree.parents[v]], tree.nodes[v]))


@njit(**JIT_RECORD)
def _clr(clr, x, known):
    """Node x's cell's clearance from `clr` when `known`, else -1 (`motion_free_known`)."""
    k = IM1
    if known:
        k = np.int64(clr[x])
    return k


@njit(**JIT_RECORD_NRT)
def _near_set(tree, q, n, radius_mode, r2, kk, near, near_d):
    """The near set of point `q` among the first `n` nodes of `tree`, written to `near`
    in index order, with their squared distances (``pdist2(period, node, q)``) in
    `near_d`: with `radius_mode` every node within squared distance `r2`, else the `kk`
    nearest (ties: the lower index). Returns its size. The linear scan (``near="scan"``)."""
    m = 0
    if radius_mode:
        for i in range(n):
            dd = pdist2(tree.period, tree.nodes[i], q)
            if dd <= r2:
                near[m] = i
                near_d[m] = dd
                m += 1
        return m
    for i in range(n):
        dd = pdist2(tree.period, tree.nodes[i], q)
        if m == kk and dd >= near_d[m - 1]:
            continue
        pos = m if m < kk else kk - 1
        while pos > 0 and near_d[pos - 1] > dd:
            near[pos] = near[pos - 1]
            near_d[pos] = near_d[pos - 1]
            pos -= 1
        near[pos] = i
        near_d[pos] = dd
        if m < kk:
            m += 1
    # choose-parent and rewire see the k nearest in index order, like the radius mode
    for a in range(1, m):
        v = near[a]
        w = near_d[a]
        b = a
        while b > 0 and near[b - 1] > v:
            near[b] = near[b - 1]
            near_d[b] = near_d[b - 1]
            b -= 1
        near[b] = v
        near_d[b] = w
    return m


@njit(**JIT_RECORD)
def near_set(tree, q, n, radius_mode, r2, kk, near, near_d, scan):
    """`_near_set` from the k-d index (`nn.nn_within`, `nn.nn_knearest`), or by the linear
    scan itself when `scan`: the same set with the same squared distances; in index
    order but for the radius query of the index, which leaves it in the index's order
    (`insert` does not depend on it)."""
    if scan:
        return _near_set(tree, q, n, radius_mode, r2, kk, near, near_d)
    if radius_mode:
        return radius_set(tree, q, n, r2, near, near_d)
    return nn_knearest(
        tree.nn_i,
        tree.nn_f,
        tree.leaf_i,
        tree.leaf_p,
        tree.nn_meta,
        tree.nodes,
        n,
        q,
        kk,
        tree.period,
        tree.stack,
        near,
        near_d,
    )


@njit(**JIT_IR_INLINE)
def radius_set(tree, q, n, r2, near, near_d):
    """`near_set` with the defaults (radius, from the k-d index): `nn.nn_within`."""
    return nn_within(
        tree.nn_i,
        tree.nn_f,
        tree.leaf_i,
        tree.leaf_p,
        tree.nn_meta,
        tree.nodes,
        n,
        q,
        r2,
        tree.period,
        tree.stack,
        near,
        near_d,
    )


def _make_radius(flat: bool, two: bool):
    """`radius_set` for a run whose axes are all flat (`flat`), and two of them (`two`,
    every grid): constants of the closure, so a run compiles only its own query
    (`nn.within_2d`, `nn.within_flat`, or `nn.nn_within` on circular axes) and the
    index's fallback scan. The same set, the same distances."""

    @njit(**JIT_IR_INLINE)
    def radius(tree, q, n, r2, near, near_d, rows, rows_ok):
        if not flat:
            return radius_set(tree, q, n, r2, near, near_d)
        if two:  # the descent's rows, kept by the insertion (`rows_ok`: they fit, and the
            if rows_ok:  # index has not fallen back to linear scans)
                return within_2d_rows(
                    rows, tree.leaf_i, tree.leaf_p, q[0], q[1], r2, tree.stack, near, near_d
                )
            return within_scan(tree.nodes, n, q, r2, near, near_d)
        if tree.nn_meta[2] != 0:  # the index fell back to linear scans
            return within_scan(tree.nodes, n, q, r2, near, near_d)
        return within_flat(
            tree.nn_i, tree.nn_f, tree.leaf_i, tree.leaf_p, q, r2, tree.stack, near, near_d
        )

    return radius


def _insert_move(kind: int, run_type, flat: bool, two: bool):
    """The insertion of variant `kind` (DEFAULT, ANY_RULE; CAR: `_car_insert_move`) for
    runs of numba type `run_type`, as a move: a cfunc ``insert(run handle, to_goal)``,
    compiled once per run type (disk-cached) and called by the loop at
    ``ip[S_INSERT]``. Its body is the cfunc's own, so numba neither copies it into the
    loop (IR inlining copied a body this size in about 0.8 s) nor optimises it again
    inside the loop's module (a linked function is). `kind`, `flat` and `two`
    (`_make_radius`) are constants of the closure that numba prunes on, so a run
    compiles only its own near-set queries (an inlined body with a flag argument took
    three times as long to compile)."""
    if kind == CAR:
        return _car_insert_move(run_type)
    general = kind == ANY_RULE
    radius = _make_radius(flat and not general, two and not general)
    use_rows = two and not general
    d2 = _sq2 if two else pdist2  # the squared distance (the same bits either way)

    @stable_cfunc(_INSERT_SIG, f"rrt_star_insert|{kind}|{flat:d}{two:d}|{run_type}", CFUNC_MOVE)
    def insert_move(rh, to_goal):
        """One RRT* insertion into ``run.tree`` toward ``run.target`` (`to_goal` 0) or
        ``run.goal`` (1) (steps 1-4 of the module docs); returns the new node or -1.

        Its scratch (`_arrays`): `rec`, `rf`: each node's cost, edge length and children
        links (`R_COST`, ...); `stack`: int64[cap] scratch for the subtree cost update;
        `near`, `near_d`: int64[cap], float64[cap] scratch for the near set; `cand`,
        `cand_c`: the same for choose-parent's candidates and their costs (then, with
        `stack`, `_propagate`'s lists as it rewires); `consts`: the resolved gamma and
        k_rrt. ``ip[P.rewire]``: 0 radius, 1 k-nearest; ``ip[P.near]``: 1 finds the near
        set by a linear scan instead of the k-d index.

        Neither step depends on the order the near set comes in, so the k-d radius query
        leaves it unsorted: choose-parent takes the least (cost, index) over free motions,
        trying candidates cheapest first and stopping at the first free one (the parent the
        index-order pass found, with fewer motion checks); rewire first keeps the near nodes
        whose cost would drop (costs only fall while it rewires, so no other can join), then
        takes them in index order, each checked against its cost of the moment."""
        run = deref(rh, run_type)
        tree = run.tree
        rec, rf, stack, near, near_d, cand, cand_c, _, _, _, consts, ctl, clr, rows = _arrays(run)
        target = run.goal if to_goal != 0 else run.target
        gamma = consts[0]
        k_rrt = consts[1]
        mode = run.ip[P.rewire]
        scan = run.ip[P.near] == 1
        world = run.world
        step = run.fp[L_STEP]
        src = run.src
        new = run.new
        d = target.shape[0]
        n = tree.meta[T_N]
        # the descent's rows (`nn.within_2d_rows`), built at the first insertion (the
        # tree's first nodes came in by `tree_start`), then kept in step with the index
        # on a grid with a clearance field (`collision._field_view`), each node's
        # clearance is kept in clr, so that its motion checks need not read its cell in
        # the field (a cache miss at every size); -1s where there is none
        field = _field_view(world.blocked, world.wf)
        known = (world.kind == WORLD_GRID) & (field.shape[0] != 0)
        rows_ok = False
        if use_rows and tree.nn_meta[2] == 0 and rows.shape[0] >= tree.nn_i.shape[0]:
            if ctl[0] != tree.nn_meta[3]:
                rows_sync(rows, tree.nn_i, tree.nn_meta, 0, -1)  # `nn.rows_build`'s
                ctl[0] = tree.nn_meta[3]
            rows_ok = True
        # On a flat grid with the k-d radius rule, the near set of the target is found first:
        # when it is not empty it holds the nearest node (the least (distance, index), the
        # nearest query's answer), which lies within r_n <= step, so x_new is the target
        # itself and this set is x_new's. One descent of the index instead of two.
        fused = False
        if two and mode == 0 and not scan and world.kind == WORLD_GRID:  # `two`: flat axes
            r = gamma * (math.log(n) / n) ** (1.0 / d)
            if r > step:
                r = step
            if known:  # the target's cell, read by its motion check (x_new is the target)
                cell = _field_cell(world.blocked, field, world.org, world.inv, target[0], target[1])
                if cell >= 0:
                    prefetch(field, cell, 0)
            m = radius(tree, target, n, r * r, near, near_d, rows, rows_ok)
            if m > 0:
                # the near nodes' rows, read by choose-parent, and their points, read by
                # its and rewire's motion checks: asked for now, so that their misses
                # overlap the work before them (a hint: no value changes)
                nodes = tree.nodes
                for a in range(m):
                    prefetch(rec, near[a], 0)
                    prefetch(nodes, near[a], 0)
                # the least (distance, index), kept in registers (a new least is rare:
                # the branch is predicted; a select on every node waited on the last)
                x_near = near[0]
                bd = near_d[0]
                for a in range(1, m):
                    da = near_d[a]
                    if da < bd or (da == bd and near[a] < x_near):
                        x_near = near[a]
                        bd = da
                world.counts[C_NN_QUERIES] += 1  # as the nearest query counts itself
                fused = True
        if not fused:
            x_near = nearest(world, tree, target)
        for j in range(d):
            src[j] = tree.nodes[x_near, j]
        dd = d2(tree.period, src, target)
        if dd == 0.0:
            world.counts[C_EXTEND_TRAPPED] += 1
            return -1
        rc = steer(world, src, target, dd, step, new)
        k_new = IM1  # new's clearance (-1: none known)
        if known:
            k_new = _cell_clearance(world.blocked, field, world.org, world.inv, new[0], new[1])
        if not motion_free_known(world, src, new, _clr(clr, x_near, known), k_new):
            world.counts[C_EXTEND_TRAPPED] += 1
            return -1
        if n >= tree.nodes.shape[0]:
            world.counts[C_EXTEND_TRAPPED] += 1
            return -1
        leaf = 0
        if rows_ok:  # where new goes in the index, its rows asked for (`nn.rows_leaf`)
            leaf = rows_leaf(rows, tree.nn_i, tree.nn_f, new[0], new[1])
        if fused:
            pass  # near, near_d hold x_new's near set (x_new is the target)
        elif general:
            if mode == 0:
                r = gamma * (math.log(n) / n) ** (1.0 / d)
                if r > step:
                    r = step
                m = near_set(tree, new, n, True, r * r, 0, near, near_d, scan)
            else:
                kk = int(math.ceil(k_rrt * math.log(n)))
                if kk < 1:
                    kk = 1
                m = near_set(tree, new, n, False, 0.0, kk, near, near_d, scan)
        else:
            r = gamma * (math.log(n) / n) ** (1.0 / d)
            if r > step:
                r = step
            m = radius(tree, new, n, r * r, near, near_d, rows, rows_ok)
        parent = x_near
        c_min = rf[x_near, R_COST] + math.sqrt(d2(tree.period, tree.nodes[x_near], new))
        # choose-parent. The candidates: near nodes cheaper than x_near (near_d[a] is
        # pdist2(period, nodes[x], new), bit for bit), in cand, with their costs in cand_c
        # (cost[x] >= c_min gives c >= c_min: the one test keeps the same ones). Written
        # whatever the test says and kept by counting: a branch on the costs here is
        # mispredicted often, and the costs' loads then wait for one another
        w = I0
        for a in range(m):
            x = near[a]
            e = math.sqrt(near_d[a])
            near_d[a] = e  # |x - new| from here on: rewire adds it again (one sqrt each)
            c = rf[x, R_COST] + e
            cand[w] = x
            cand_c[w] = c
            w += 1 if (c < c_min) & (x != x_near) else 0
        # cheapest first (ties: the lower index, as the index-order pass kept the first);
        # x_near wins only when every cheaper one is blocked, as there
        while w > 0:
            b = I0
            for a in range(1, w):
                if cand_c[a] < cand_c[b] or (cand_c[a] == cand_c[b] and cand[a] < cand[b]):
                    b = a
            x = cand[b]
            if motion_free_known(world, tree.nodes[x], new, _clr(clr, x, known), k_new):
                c_min = cand_c[b]
                parent = x
                break
            w -= 1
            cand[b] = cand[w]
            cand_c[b] = cand_c[w]
        nn_before = tree.nn_meta[0]
        i = tree_add(tree, parent, new, run.goal)
        if rows_ok:
            rows_sync(rows, tree.nn_i, tree.nn_meta, nn_before, leaf)
            ctl[0] = tree.nn_meta[3]
        rf[i, R_COST] = c_min
        rf[i, R_ELEN] = math.sqrt(d2(tree.period, tree.nodes[parent], new))  # `_edge`'s
        if known:  # (new lies inside the grid, as its motion check has just shown)
            clr[i] = np.uint8(k_new)
        rec[i, R_FIRST] = -1
        _link(rec, i, parent)
        if rc == REACHED:
            world.counts[C_EXTEND_REACHED] += 1
        else:
            world.counts[C_EXTEND_ADVANCED] += 1
        # rewire. The candidates (their cost would drop through i), packed at the front
        w = I0
        if flat:
            # |new - x| is near_d[a], bit for bit (the square root choose-parent took of
            # |x - new|^2: a negated difference squares the same); cost[x] <= c_min gives
            # c >= cost[x], so the one test keeps the same ones. Written whatever it
            # says, kept by counting (as choose-parent); w <= a
            for a in range(m):
                x = near[a]
                c = c_min + near_d[a]  # near_d[a]: choose-parent's sqrt
                keep = (c < rf[x, R_COST]) & (x != parent)
                near[w] = x
                near_d[w] = c
                w += 1 if keep else 0
        else:
            for a in range(m):
                x = near[a]
                cx = rf[x, R_COST]
                if x == parent or cx <= c_min:  # c_min + a distance cannot be below cost[x]
                    continue
                # the shortest way round is taken from new, as before
                dd = pdist2(tree.period, tree.nodes[i], tree.nodes[x])
                c = c_min + math.sqrt(dd)
                if c < cx:
                    near[w] = x
                    near_d[w] = c
                    w += 1
        parents = tree.parents
        for a in range(w):  # the candidates' parents, read as each is rewired (a hint)
            prefetch(parents, near[a], 0)
        for a in range(1, w):  # index order (a rewire lowers its subtree's costs)
            v = near[a]
            u = near_d[a]
            b = a
            while b > 0 and near[b - 1] > v:
                near[b] = near[b - 1]
                near_d[b] = near_d[b - 1]
                b -= 1
            near[b] = v
            near_d[b] = u
        for a in range(w):
            x = near[a]
            c = near_d[a]
            if c < rf[x, R_COST] and motion_free_known(
                world, tree.nodes[i], tree.nodes[x], k_new, _clr(clr, x, known)
            ):
                _unlink(rec, x, tree.parents[x])
                tree.parents[x] = i
                _link(rec, x, i)
                rf[x, R_COST] = c
                # `_edge`'s length, from x's new parent i
                rf[x, R_ELEN] = math.sqrt(d2(tree.period, tree.nodes[i], tree.nodes[x]))
                _propagate(rec, rf, stack, cand_c, x)
        return i

    return insert_move


def _car_insert_move(run_type):
    """`_insert_move` on a car world: curve costs, steering and near sets
    (`ncrrt._kernels.car.car_star_insert`), over the same rows of `rec`."""

    @stable_cfunc(_INSERT_SIG, f"rrt_star_insert|{CAR}|{run_type}", CFUNC_MOVE)
    def car_insert_move(rh, to_goal):
        run = deref(rh, run_type)
        rec, rf, stack, near, near_d, _, _, _, _, _, consts, _, _, _ = _arrays(run)
        i, _ = car_star_insert(
            run,
            run.tree,
            run.goal if to_goal != 0 else run.target,
            run.fp[L_STEP],
            rf[:, R_COST],
            rec[:, R_FIRST],
            rec[:, R_NEXT],
            stack,
            near,
            near_d,
            consts[0],
            consts[1],
            run.ip[P.rewire],
            run.ip[P.near] == 1,
        )
        return i

    return car_insert_move


def goal_slack_of(kind: int, goal: np.ndarray, region: np.ndarray, period: np.ndarray) -> float:
    """How far from the goal point a solution may end (what `world.goal_slack` tells the
    samplers): 0 for the point, the tolerance for a ball, the farthest point of a box
    (plus the tolerance), inf for a predicate. `kind`: GOAL_*; `region`: the goal
    region as `plan` packs it; `period`: the axes' periods (empty: none circular)."""
    if kind == GOAL_POINT:
        return 0.0
    if kind == GOAL_BALL:
        return math.sqrt(region[0])
    if kind != GOAL_BOX:
        return math.inf
    d = goal.shape[0]
    s = 0.0
    for j in range(d):
        t = max(
            abs(float(goal[j]) - float(region[1 + j])),
            abs(float(region[1 + d + j]) - float(goal[j])),
        )
        if period.shape[0] != 0 and period[j] > 0.0 and t > 0.5 * float(period[j]):
            t = 0.5 * float(period[j])
        s += t * t
    return math.sqrt(s) + math.sqrt(region[0])


def _constants(args) -> tuple[float, float, float]:
    """The run's resolved gamma and k_rrt (0: the defaults of the module docs) and its
    goal slack (`goal_slack_of`), from the entry's arguments (`records.ENTRY_ARGS`):
    computed here, in Python, with the same operations in the same order as the loop
    computed them (the same bits), so the loop compiles none of it."""
    a = dict(zip(ENTRY_ARGS, args, strict=True))
    kind, blocked, wf, lo, hi = (a[k] for k in ("kind", "blocked", "wf", "lo", "hi"))
    goal, fp, ip, region = a["goal"], a["fp"], a["ip"], a["region"]
    d = a["start"].shape[0]
    gamma = float(fp[P.gamma])
    k_rrt = float(fp[P.k_rrt])
    if gamma == 0.0:
        mu = free_measure(kind, blocked, wf, lo, hi)
        gamma = (
            1.1 * (2.0 * (1.0 + 1.0 / d)) ** (1.0 / d) * (mu / unit_ball.py_func(d)) ** (1.0 / d)
        )
    if k_rrt == 0.0:
        k_rrt = 1.1 * math.e * (1.0 + 1.0 / d)
    nper = int(wf[W_NPER])
    period = wf[W_PERIOD : W_PERIOD + nper]
    return gamma, k_rrt, goal_slack_of(int(ip[L_GOAL_KIND]), goal, region, period)


#: where the loop reads each parameter of the family (run.fp / run.ip slots, by name)
P = loop_slots((REWIRE, GAMMA, K_RRT, NEAR, COST_THRESHOLD))


#: the loop and entry variants (`_make_loop`, `_make_entry`)
DEFAULT = 0  # the default near rule (radius, k-d index): `insert`
ANY_RULE = 1  # rewire="k" or near="scan": `insert_any`
CAR = 2  # a car world: `car_insert`


def _loop_move(kind: int, run_type):
    """The loop of variant `kind` (DEFAULT, ANY_RULE, CAR) for runs of numba type
    `run_type`, as a move: a cfunc ``loop(run handle)`` compiled once per run type
    (disk-cached), which the entry every family shares (`run.entry`) calls at
    ``ip[L_LOOP]``, so rrt-star compiles no entry of its own; its body is the cfunc's
    own (as `_insert_move`'s). `kind` is a constant of the closure that numba prunes
    on (only the car variant compiles the curve costs)."""

    @stable_cfunc(LOOP_SIG, f"rrt_star_loop|{kind}|{run_type}", CFUNC_MOVE)
    def loop_move(rh):
        """Set the deadline (from the call's start, ``ip[S_T0]``), then grow
        ``run.tree`` by RRT* until a budget (or the cost threshold) ends the run; report
        in ``run.out``, write the best-cost trace to ``trace[:m]`` = (seconds since the
        entry's start ``ip[S_TRACE0]``, iteration, cost) and m to ``ip[S_NT]``. The
        arrays are the scratch `entry` made (`_arrays`); each insertion is the move at
        ``ip[S_INSERT]``."""
        run = deref(rh, run_type)
        # the budget's start as `entry` set it (plan()'s packing, 0: no clock), so the
        # set-up before this loop (the records, the scratch, their first pages) is inside
        # the budget; the trace's times count from the entry's start, as ``time_s`` does
        if run.fp[L_MAX_TIME] > 0.0:  # `budget_start`, from the call's start
            run.ts[2] = run.ip[S_T0] + np.int64(run.fp[L_MAX_TIME] * 1e9)
        t0 = run.ip[S_TRACE0]
        rec, rf, stack, _, _, _, cand_c, goals, trace, sol, _, _, clr, _ = _arrays(run)
        timed = run.fp[L_MAX_TIME] > 0.0
        world = run.world
        tree = run.tree
        goal = run.goal
        step = run.fp[L_STEP]
        gkind = run.ip[L_GOAL_KIND]
        gfn = run.ip[L_GOAL_FN]
        threshold = run.fp[P.cost_threshold]
        nt = I0  # counters int64 from the first pass of type inference (`nn.I0`)
        publish_best(world, sol)
        tree_start(run, tree, run.start)
        n = tree.meta[T_N]
        for i in range(n):
            rec[i, R_FIRST] = -1
        for i in range(n - 1, 0, -1):  # children lists (a resumed tree's links go anywhere)
            _link(rec, i, tree.parents[i])
        rf[0, R_COST] = 0.0
        for i in range(1, n):
            rf[i, R_ELEN] = _edge(tree, i)
        _propagate(rec, rf, stack, cand_c, 0)
        field = _field_view(world.blocked, world.wf)
        if (world.kind == WORLD_GRID) & (field.shape[0] != 0):  # the nodes' clearances
            for i in range(n):  # (0 for a node outside: no motion to or from it is free)
                x, y = tree.nodes[i, 0], tree.nodes[i, 1]
                k = _cell_clearance(world.blocked, field, world.org, world.inv, x, y)
                clr[i] = np.uint8(pick(k < 0, I0, k))
        if kind == CAR:  # curve costs
            car_star_costs(world, tree, rf[:, R_COST], rec[:, R_FIRST], rec[:, R_NEXT], stack)
        n_goals = I0
        best = np.inf
        best_node = I0 - 1
        status = TIMEOUT
        k = I0
        # One pass per insertion: the nodes lo..hi-1 are tested against the goal (first
        # the tree's first nodes, then each new one), at one call site; then the goal
        # step (no node on the goal yet, the nearest within step) after the target's
        # insertion (phase 0), or the next iteration; the insertion, at one call site
        lo = I0
        hi = n
        phase = I0 + 2  # 0: the target inserted, 1: the goal step's, 2: neither (the start)
        # the goal test (`tree.in_goal`'s): a point or a ball here; a box or a predicate
        # by the goal scan (`tree.scan_goal`, which the frame's goal step compiles for
        # every family), from node lo on, its finds below hi kept
        near_goal = (gkind == GOAL_POINT) | (gkind == GOAL_BALL)
        lim = run.region[0] if gkind == GOAL_BALL else 0.0
        scan = run.ip[L_GOAL_SCAN]
        while True:
            if near_goal:
                for v in range(lo, hi):
                    if pdist2(tree.period, tree.nodes[v], goal) <= lim:
                        goals[n_goals] = v
                        n_goals += 1
            else:
                v = lo
                while v < hi:
                    v = scan_goal(world, tree, v, goal, run.region, gfn, scan)
                    if v < 0 or v >= hi:
                        break
                    goals[n_goals] = v
                    n_goals += 1
                    v += 1
            if phase == 0 and 0.0 < tree.fmeta[0] <= step * step:
                phase = 1
            else:
                for a in range(n_goals):  # costs change as the tree is rewired
                    g = goals[a]
                    if rf[g, R_COST] < best:
                        best = rf[g, R_COST]
                        best_node = g
                if best_node >= 0 and (nt == 0 or best < trace[nt - 1, 2]):
                    trace[nt, 0] = (_now_ns(run) - t0) * 1e-9
                    trace[nt, 1] = k
                    trace[nt, 2] = best
                    nt += 1
                    sol[0] = best
                if best == 0.0:  # start == goal: nothing left to improve
                    break
                if best < threshold:  # the cost threshold is met (OMPL's isSatisfied)
                    status = EXACT_SOLUTION
                    break
                if timed and _now_ns(run) >= run.ts[2]:  # every iteration (module docs)
                    run.out[O_STOP] = STOP_TIME
                    status = TIMEOUT
                    break
                k, stop = next_target(run, tree, k)
                if stop >= 0:
                    status = stop
                    break
                phase = 0
            i = _call_insert(run.ip[S_INSERT], (rh, phase))
            lo = i if i >= 0 else 0
            hi = i + 1 if i >= 0 else 0
        unpublish_best(world)
        if best_node >= 0 and ((status == TIMEOUT) | (status == ABORT)):  # no `in`: a unit
            status = EXACT_SOLUTION
        loop_end(run, status, k, best_node if status == EXACT_SOLUTION else -1, -1)
        run.ip[S_NT] = nt

    return loop_move


# The loop's scratch: one int64 block that `entry` allocates (uninitialised: a node's
# entries are written when it is added, and with only a time budget the capacity is
# 10**6 nodes, whose pages are never mapped in unless written) and whose address it
# puts in ``ip[S_BASE]``; the loop and the insertion read its arrays at these offsets
# (`_arrays`, for a tree of capacity cap). rec int64[cap, 4] first, 64-byte aligned:
# two rows to a cache line (`R_COST`, ...), its float columns read through a float64
# view of the same rows; then stack, near, cand, goals (int64[cap] each), near_d,
# cand_c (float64[cap]), the trace float64[cap + 1, 3] (at most one row per pass that
# inserts a node, and the first), sol float64[2] (what the samplers read: best cost,
# goal slack), consts float64[2] (the resolved gamma and k_rrt, for the insertion), ctl
# int64[2] (the index's point count when the rows below were last in step, -1: never;
# the rows' number, `nn.nn_rows`), clr uint8[cap] (on a grid with a clearance field,
# each node's cell's clearance, `collision._cell_clearance`: its motion checks read it
# here, not in the field) and the descent's rows int64[ctl[1], 2] (`nn.rows_build`),
# 16 bytes past a cache line's start, so that a node's two children share a line.
# The loop writes the trace's length m to ``ip[S_NT]``; ``ip[S_INSERT]`` is the
# address of the variant's insertion move (`_insert_move`).
S_BASE = max(P.rewire, P.near) + 1  # after the family's int parameters
S_NT = S_BASE + 1
S_INSERT = S_BASE + 2
S_T0 = S_BASE + 3  # the budget's start (CLOCK_MONOTONIC, ns): `L_T0`, or `entry`'s clock
S_TRACE0 = S_BASE + 4  # the trace's origin: `entry`'s clock at its start (``time_s``'s)
N_IP = S_BASE + 5


def _scratch_words(cap: int) -> int:
    return 10 * cap + 3 * (cap + 1) + 6 + (cap + 7) // 8 + 2 * nn_rows(cap) + 10


_I64_1 = types.Array(types.int64, 1, "C")
_I64_2 = types.Array(types.int64, 2, "C")
_F64_1 = types.Array(types.float64, 1, "C")
_F64_2 = types.Array(types.float64, 2, "C")
_U8_1 = types.Array(types.uint8, 1, "C")
#: the scratch arrays (`_arrays`), in order, laid out as above: (numba type, where it
#: starts: (anchor, bytes per node of capacity, bytes), shape); the anchors: "base"
#: (rec's start), "at" (base + 32 cap), "f" (at + 48 cap + 24 (cap + 1): sol), "rows"
#: (16 bytes past the cache line after clr); a shape's "cap", "cap+1" and "ctl[1]"
#: (the rows' number, read from ctl) are the run's
_SCRATCH = (
    (_I64_2, ("base", 0, 0), ("cap", 4)),  # rec
    (_F64_2, ("base", 0, 0), ("cap", 4)),  # rf
    (_I64_1, ("at", 0, 0), ("cap",)),  # stack
    (_I64_1, ("at", 8, 0), ("cap",)),  # near
    (_F64_1, ("at", 32, 0), ("cap",)),  # near_d
    (_I64_1, ("at", 16, 0), ("cap",)),  # cand
    (_F64_1, ("at", 40, 0), ("cap",)),  # cand_c
    (_I64_1, ("at", 24, 0), ("cap",)),  # goals
    (_F64_2, ("at", 48, 0), ("cap+1", 3)),  # trace
    (_F64_1, ("f", 0, 0), (2,)),  # sol
    (_F64_1, ("f", 0, 16), (2,)),  # consts
    (_I64_1, ("f", 0, 32), (2,)),  # ctl
    (_U8_1, ("f", 0, 48), ("cap",)),  # clr
    (_I64_2, ("rows", 0, 0), ("ctl[1]", 2)),  # rows
)


@intrinsic
def _scratch_at(typingctx, base, cap):
    """The scratch arrays at integer address `base` for a tree of capacity `cap`
    (`_SCRATCH`), borrowed (no owner, no reference count), as `link.vec` makes a
    vector: one intrinsic for all fourteen (an intrinsic call per array cost 0.35 s of
    lowering at a first rrt-star plan, this one 0.05 s)."""
    if not (isinstance(base, types.Integer) and isinstance(cap, types.Integer)):
        return None
    tup = types.Tuple([t for t, _, _ in _SCRATCH])

    def codegen(context, builder, signature, args):
        from llvmlite import ir as llir
        from numba.core import cgutils
        from numba.np.arrayobj import make_array, populate_array

        i64 = llir.IntType(64)

        def k(v):
            return llir.Constant(i64, v)

        c = context.cast(builder, args[1], signature.args[1], types.int64)
        anchor = {"base": context.cast(builder, args[0], signature.args[0], types.int64)}
        anchor["at"] = builder.add(anchor["base"], builder.mul(c, k(32)))
        f = builder.add(builder.mul(c, k(48 + 24)), k(24))
        anchor["f"] = f = builder.add(anchor["at"], f)
        ctl1 = builder.load(builder.inttoptr(builder.add(f, k(40)), i64.as_pointer()))
        clr_end = builder.add(f, builder.add(c, k(48 + 63)))
        anchor["rows"] = builder.add(builder.and_(clr_end, k(~63)), k(16))
        dims = {"cap": c, "cap+1": builder.add(c, k(1)), "ctl[1]": ctl1}
        out = []
        for aty, (at, per_node, off), shape in _SCRATCH:
            addr = builder.add(anchor[at], builder.add(builder.mul(c, k(per_node)), k(off)))
            dt = context.get_data_type(aty.dtype)
            item = k(context.get_abi_sizeof(dt))
            shp = [dims[d] if isinstance(d, str) else k(d) for d in shape]
            strides = [item] if len(shp) == 1 else [builder.mul(shp[1], item), item]
            ary = make_array(aty)(context, builder)
            populate_array(
                ary,
                data=builder.inttoptr(addr, dt.as_pointer()),
                shape=cgutils.pack_array(builder, shp),
                strides=cgutils.pack_array(builder, strides),
                itemsize=item,
                meminfo=None,
            )
            out.append(ary._getvalue())
        return context.make_tuple(builder, signature.return_type, out)

    return tup(types.int64, types.int64), codegen


@njit(**JIT_IR_INLINE)
def _arrays(run):
    """The scratch arrays at ``run.ip[S_BASE]`` (the layout above): rec, rf, stack,
    near, near_d, cand, cand_c, goals, trace, sol, consts, ctl, clr, rows."""
    return _scratch_at(run.ip[S_BASE], run.tree.nodes.shape[0])


#: The insertion move: insert(run handle, to_goal) -> the new node or -1, toward
#: ``run.target`` (to_goal 0) or ``run.goal`` (1).
_INSERT_SIG = types.int64(types.int64, types.int64)
_call_insert = address_call(_INSERT_SIG)


_LOOP_MOVES: dict[tuple, Any] = {}


def entry(*args):
    """The family's entry (the arguments `records.ENTRY_ARGS` names; `Family.compiled_entry` has
    written the moves' addresses into ``ip``): the entry every family shares, with the
    loop of the run's variant (`_loop_move`) at ``ip[L_LOOP]`` and its scratch, then
    the trace: (out, path, length, tree size, tree2 size, trace). The variants: car
    worlds (curve costs, `car_insert`), a near rule other than the defaults
    (`insert_any`), the defaults (`insert`); so a run compiles only its own loop (a grid
    run with the defaults: no car code, no k-nearest query, no scan)."""
    ip = args[15]
    car = args[0] in CAR_KINDS
    if car:
        kind = CAR
    elif ip[P.rewire] != 0 or ip[P.near] != 0:
        kind = ANY_RULE
    else:
        kind = DEFAULT
    flat = args[2][W_NPER] == 0  # no circular axis
    two = flat and args[7].shape[0] == 2
    key = (kind, args[1].flags.writeable, flat, two)
    fn = _LOOP_MOVES.get(key)
    t_call = ip[L_T0]  # the budget's start: plan()'s packing of the run (`core.pack_run`)
    if fn is None:  # compiled (or loaded) with the cyclic GC paused (`stable_cfunc`)
        fn = (_loop_move(kind, RUN_T), _insert_move(kind, RUN_T, flat, two))
        _LOOP_MOVES[key] = fn
        t_call = 0  # unless the moves were compiled or loaded in this call
    # now, before the set-up of the run: the trace's origin (inside ``time_s``'s span)
    t_now = time.clock_gettime_ns(int(ip[L_CLOCK_ID])) if ip[L_CLOCK] != 0 else 0
    if t_call <= 0:  # and the budget's, when plan() did not set it
        t_call = t_now
    cap = args[17].shape[0]
    block = _scratch.empty(_scratch_words(cap) + 8, np.int64)  # no huge pages
    base = block.ctypes.data
    base += (-base) % 64  # rec's rows two to a cache line
    ip2 = np.empty(N_IP, dtype=np.int64)
    ip2[:S_BASE] = ip[:S_BASE]
    ip2[L_LOOP] = fn[0].address
    ip2[S_BASE] = base
    ip2[S_NT] = 0
    ip2[S_INSERT] = fn[1].address
    ip2[S_T0] = t_call
    ip2[S_TRACE0] = t_now
    at = (base - block.ctypes.data) // 8 + 10 * cap  # the trace, then sol and consts
    floats = block[at:].view(np.float64)
    gamma, k_rrt, slack = _constants(args)
    floats[3 * (cap + 1) : 3 * (cap + 1) + 4] = (np.inf, slack, gamma, k_rrt)
    ints = block[at + 3 * (cap + 1) + 4 : at + 3 * (cap + 1) + 6]
    ints[:] = (-1, nn_rows(cap))  # ctl: the rows not built yet; their number
    res = run_entry(*args[:15], ip2, *args[16:])
    trace = floats[: 3 * (cap + 1)].reshape(cap + 1, 3)
    return (*res, trace[: ip2[S_NT]].copy())


FAMILY = Family(
    "rrt-star",
    "RRT* (Karaman and Frazzoli 2011): choose-parent and rewire; anytime, runs its budget "
    "(or to a cost threshold).",
    loop=None,
    entry=entry,
    params=(REWIRE, GAMMA, K_RRT, NEAR, COST_THRESHOLD),
    module=__name__,
    moves=(LK_NEAREST, LK_TREE_ADD, LK_NN_INSERT, LK_NN_WRAPPED),
    resumable=True,
    anytime=True,
)
