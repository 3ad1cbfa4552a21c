"""Car-like robots: Dubins (WORLD_DUBINS) and Reeds-Shepp (WORLD_REEDS_SHEPP) worlds.

A car world is a footprint world (`ncrrt._kernels.cspace`: the same header, footprint
polygon, grid, clearance field) whose configurations are (x, y, heading) and whose
motions are curves, not segments. The car's parameters follow the footprint's vertices
in the world data, at ``HEADER + 2 n`` (n = ``data[H_N]``): P_* below.

The metric is the curve's cost (`curves.dubins_path` length; `curves.rs_path` cost:
forward length + reverse_cost x reverse length + cusp_penalty x cusps). Each tree has a
direction: the start tree's edges run parent -> child, so its distance from node v to a
point x is cost(v -> x); the goal tree's run child -> parent (the car drives toward the
goal root), so its distance is cost(x -> v) and EXTEND moves the new node `step` before
v along the curve x -> v. Every edge is the cheapest curve from the node the car drives
from to the one it drives to, computed afresh when the edge is checked, so the path
rebuilt from the nodes is exactly the curves that were checked.

Certified motion check (`car_curve_free`): a robot point p (body frame) moves, per unit
arc length, at speed 1 on a straight segment and |p - c| / r on an arc, c = (0, +-r) the
centre of rotation; the largest over the footprint is at a vertex (P_VL, P_VR). From a
pose with clearance c the car may drive on while the integral of that speed stays below
c: the footprint cannot reach an obstacle. The clearance is the clearance field's bound
(`cspace.robot_clearance`), and within NEAR cells of a wall the exact distance from the
footprint's edges to the nearby blocked cells (`near_clearance`), so a car may pass
walls closer than the field's whole cells allow. The check steps along the curve by that
rule from a start pose that is checked exactly, so an accepted curve never lets the
footprint touch a blocked cell. A motion coming within H_MINC of an obstacle, or needing
more than H_MAXSTEPS steps, is rejected (conservative). On a grid-only world (every car
world) each step first tries the swept box (`_box_clear`): every footprint point stays
within the displacement still to come of where it is, so when the footprint's bounding
box grown by that much holds no blocked cell (nor one within a cell of it, by the
blocked cells' per-row prefix counts) and keeps a cell off the map's edge, the rest of
the curve is free, with at least a cell of clearance. Exact pose tests (`car_hits`, the
samplers' point checks and the curve's end) take the same shortcuts on one pose: a
vertex off the map or in a blocked cell hits, a clear bounding box does not, nor does a
footprint whose rows hold no blocked cell near it (`_strips_clear`); otherwise the
exact footprint test. EXTEND checks the new pose exactly before it computes the edge's
curve (most EXTENDs in a tight street end in an obstacle).

Nearest neighbour (`car_nearest`): the tree's k-d index over (x, y, heading) is searched
best first, by one heap of boxes and nodes, with lower bounds of the curve cost: a curve
is at least as long as the straight line between its ends, at least r x the heading
change phi, and at least |dxy| + r (phi - 2 sin(phi / 2)) (`length_lb`), and it reaches
at most so far to the side of either end's heading line (`lateral_lb`); times
min(1, reverse_cost) these bound the cost of a node (`_point_lb`) and of every pose of
a box (`_box_lb`: the box's least |dxy|, phi and offset from the query's heading line)
from below. Boxes and nodes whose bound exceeds the best cost found are pruned; a node
is costed only when its bound is the least in the heap. The answer is the brute force
scan's (ties: the lowest index). The node's curve is kept in the number block (K_*), and
the EXTEND that follows from that node toward that point takes it instead of computing
it again.

The curve kernels are compiled once, into the world's entry (`car_entry`, reached through
``world.kaddr`` like every non-grid kind); the moves below call it by address for costs
(OP_CAR_COST) and for EXTEND's steer-and-check (OP_CAR_EXTEND), passing numbers in a
block of ``world.spec`` (scratch of batch function worlds, unused by car worlds). The
moves replace rrt's nearest, extend, connect, tree_add and the loop starts for car
worlds (`CAR_MOVES`, chosen by `families.base`), so every family's loop runs unchanged.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import carray, types
from numba.extending import intrinsic

from .._config import CFUNC, CFUNC_MOVE, JIT, JIT_IR_INLINE, JIT_NORC, JIT_RECORD
from .._jit import cfunc, njit
from ..codes import (
    ADVANCED,
    C_CELLS_CHECKED,
    C_EXTEND_ADVANCED,
    C_EXTEND_REACHED,
    C_EXTEND_TRAPPED,
    C_MOTION_CHECKS,
    C_NN_QUERIES,
    C_POINT_CHECKS,
    EXACT_SOLUTION,
    N_COUNTS,
    REACHED,
    TIMEOUT,
    TRAPPED,
    WORLD_FOOTPRINT,
)
from .callee import KIND_SIG, call_kind, f64_ptr
from .collision import _touch_margin
from .cspace import (
    H_GRID,
    H_MAXSTEPS,
    H_MINC,
    H_N,
    H_ND,
    H_NP,
    H_OFF_PRE,
    HEADER,
    STEP_SAFETY,
    point_seg_dist,
    robot_clearance,
    robot_hits,
)
from .curves import STEER, dubins_path, path_point, rs_path
from .link import MoveTable, deref, stable_cfunc, vec
from .nn import (
    NN_AX,
    NN_LEAF,
    NN_LEFT,
    NN_RIGHT,
    _arc_bound,
    _nn_insert,
    nn_knearest,
    nn_radius,
)
from .tree import make_tree, nearest
from .world import (
    LK_CONNECT,
    LK_EXTEND,
    LK_LOOP_BEGIN,
    LK_NEAREST,
    LK_RUN,
    LK_TREE_ADD,
    LK_TWO_BEGIN,
    OP_MOTION,
    OP_POINT,
    X_KADDR,
    X_LEN,
    X_SPEC,
    make_world,
    motion_free,
    pdist2,
    world_data,
    world_from_ctx,
)

TWO_PI = 2.0 * math.pi
# the car's parameters in the world data, after the footprint's vertices
P_RS = 0  # 1: Reeds-Shepp, 0: Dubins
P_R = 1  # turning radius
P_RC = 2  # reverse_cost (Reeds-Shepp)
P_CP = 3  # cusp_penalty (Reeds-Shepp, distance units)
P_LB = 4  # min(1, reverse_cost): the metric's lower-bound factor
P_VL = 5  # largest footprint-point speed per unit arc length on a left arc
P_VR = 6  # ... on a right arc
CAR_N = 8  # then the boundary cells' per-row prefix counts, rows x (cols + 1)
# the entry's ops beyond OP_POINT / OP_MOTION, and their number block (float64[BLK])
OP_CAR_COST = 10  # block[B_RES] = cost(a -> b), or cost(b -> a) when block[B_REV] != 0
OP_CAR_EXTEND = 11  # steer from a toward b by block[B_STEP], check: TRAPPED / ADVANCED /
# REACHED, the new pose in block[B_OUT:B_OUT + 3]
B_A = 0
B_B = 3
B_STEP = 6
B_REV = 7
B_OUT = 8
B_RES = 12
B_LBF = 13  # min(1, reverse_cost) and the turning radius, for the moves (`car_fix`)
B_RT = 14
B_W = 16  # OP_CAR_COST's curve: word, l0..l4, length (7)
# the curve of the node `car_nearest` found, kept for the EXTEND that follows it: valid
# when K_OK is 1 and its poses and direction are EXTEND's (compared exactly: the same
# inputs give the same curve)
K_OK = 23
K_A = 24
K_B = 27
K_REV = 30
K_W = 31
BLK = 40
NEAR = 3  # cells around the footprint searched for the exact clearance near walls
LB_SLACK = 1.0 - 1e-9  # the lower bound, shrunk for rounding: never prunes the best
LB_ABS = 1e-10  # and less this many turning radii (the curve kernels snap segments
# shorter than 1e-12 r to 0, so a tiny curve's length can be a few 1e-16 below its bound)
T_CAR = 3  # tree.meta[T_CAR]: 0 not yet seen by a car move, 1 start tree, 2 goal tree
F_WCTX = 1  # tree.fmeta[F_WCTX]: the world context's address (for tree_add)
W_REV = 1  # world.pmeta[W_REV]: 1 while a goal tree is being grown (OP_MOTION reversed)


# ---------------------------------------------------------------- curves of the world
@njit(**JIT_NORC)
def car_off(data):
    """Where the car's parameters start in the world data."""
    return HEADER + 2 * int(data[H_N])


@njit(**JIT_NORC)
def car_path(data, ax, ay, ath, bx, by, bth):
    """The world's curve from pose a to pose b: (word, l0..l4 in units of r, length,
    cost)."""
    o = car_off(data)
    r = data[o + P_R]
    if data[o + P_RS] != 0.0:
        return rs_path(ax, ay, ath, bx, by, bth, r, data[o + P_RC], data[o + P_CP])
    w, l0, l1, l2, l3, l4, length = dubins_path(ax, ay, ath, bx, by, bth, r)
    return w, l0, l1, l2, l3, l4, length, length


@njit(**JIT_NORC)
def _inside(lo, hi, x, y):
    return x >= lo[0] and x <= hi[0] and y >= lo[1] and y <= hi[1]


@njit(**JIT_NORC)
def _speed(data, o, k):
    if k == 0:
        return 1.0
    return data[o + P_VL] if k > 0 else data[o + P_VR]


@njit(**JIT_NORC)
def _disp_left(data, o, w, segs, r, s, length):
    """The bound on how far any footprint point moves driving from arc length s to the
    end: sum over segments of speed x the part of the segment still ahead."""
    c0 = 0.0
    tot = 0.0
    for i in range(5):
        m = r * abs(segs[i])
        if m > 0.0:
            a = max(s, c0)
            b = c0 + m
            if b > a:
                tot += _speed(data, o, STEER[w, i]) * (b - a)
            c0 = b
    return tot


@njit(**JIT_NORC)
def _advance_s(data, o, w, segs, r, s, budget):
    """The arc length up to which driving on from s moves no footprint point more than
    `budget`."""
    c0 = 0.0
    for i in range(5):
        m = r * abs(segs[i])
        if m <= 0.0:
            continue
        c1 = c0 + m
        if s < c1:
            v = _speed(data, o, STEER[w, i])
            left = c1 - s
            if v * left > budget:
                return s + budget / v
            budget -= v * left
            s = c1
        c0 = c1
    return math.inf


@njit(**JIT_NORC)
def _seg_box(ax, ay, bx, by, x0, y0):
    """Distance from segment a-b to the closed unit square [x0, x0 + 1] x [y0, y0 + 1]
    (cell units); 0 when they meet."""
    # Liang-Barsky: does the segment enter the square?
    dx = bx - ax
    dy = by - ay
    t0 = 0.0
    t1 = 1.0
    meets = True
    for p, q in ((-dx, ax - x0), (dx, x0 + 1.0 - ax), (-dy, ay - y0), (dy, y0 + 1.0 - ay)):
        if p == 0.0:
            if q < 0.0:
                meets = False
        else:
            t = q / p
            if p < 0.0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    if meets and t0 <= t1:
        return 0.0
    best = math.inf
    for px, py in ((ax, ay), (bx, by)):  # the ends to the square
        gx = max(x0 - px, 0.0, px - x0 - 1.0)
        gy = max(y0 - py, 0.0, py - y0 - 1.0)
        best = min(best, math.sqrt(gx * gx + gy * gy))
    for cx, cy in ((x0, y0), (x0 + 1.0, y0), (x0, y0 + 1.0), (x0 + 1.0, y0 + 1.0)):
        best = min(best, point_seg_dist(cx, cy, ax, ay, bx, by))  # the corners to it
    return best


HALF_DIAG = math.sqrt(0.5)  # a cell's centre to its corners (cell units)
CUT_EPS = 1e-9  # a cell is skipped when its bound exceeds the best by this (rounding)


@njit(**JIT_NORC)
def near_clearance(data, blocked, org, inv, q):
    """The footprint's exact distance (cell units) at a free pose q to the blocked cells
    and the map's outside within NEAR cells of its edges, or NEAR when none is nearer:
    a lower bound on its clearance, sharper than the clearance field's near walls. Only
    boundary cells (blocked, with a free 4-neighbour; their per-row prefix counts follow
    the car's parameters in the data) are measured: the point of the obstacles nearest
    the footprint lies in one of them.

    A row, or a cell, is measured only when a cheap lower bound on its distance to the
    edge does not exceed the best found by more than CUT_EPS: the gap between it and the
    edge's bounding box, and for a cell its centre's distance to the edge's line less
    half its diagonal. A skipped cell is at least as far as the best, so the result is
    the one measuring every cell gives, bit for bit."""
    n = int(data[H_N])
    rows = blocked.shape[0]
    cols = blocked.shape[1]
    pre = car_off(data) + CAR_N  # per row, prefix counts of the boundary cells
    c = math.cos(q[2])
    s = math.sin(q[2])
    best = float(NEAR)
    for i in range(n):
        j = (i + 1) % n
        vx = data[HEADER + 2 * i]
        vy = data[HEADER + 2 * i + 1]
        wx = data[HEADER + 2 * j]
        wy = data[HEADER + 2 * j + 1]
        ax = (q[0] + c * vx - s * vy - org[0]) * inv
        ay = (q[1] + s * vx + c * vy - org[1]) * inv
        bx = (q[0] + c * wx - s * wy - org[0]) * inv
        by = (q[1] + s * wx + c * wy - org[1]) * inv
        # the map's outside: the segment's nearest point to it is an end
        best = min(best, ax, ay, cols - ax, rows - ay, bx, by, cols - bx, rows - by)
        if best <= 0.0:
            return 0.0
        mnx = min(ax, bx)
        mxx = max(ax, bx)
        mny = min(ay, by)
        mxy = max(ay, by)
        # the edge's unit normal (0 for a point edge: the line bound is then void)
        ex = bx - ax
        ey = by - ay
        el = math.sqrt(ex * ex + ey * ey)
        nx = -ey / el if el > 0.0 else 0.0
        ny = ex / el if el > 0.0 else 0.0
        c0 = max(0, int(math.floor(mnx - NEAR)))
        c1 = min(cols - 1, int(math.floor(mxx + NEAR)))
        r0 = max(0, int(math.floor(mny - NEAR)))
        r1 = min(rows - 1, int(math.floor(mxy + NEAR)))
        for r in range(r0, r1 + 1):
            k = pre + r * (cols + 1)
            if data[k + c1 + 1] == data[k + c0]:  # no boundary cell in this row's span
                continue
            gy = max(mny - (r + 1.0), 0.0, r - mxy)
            if gy - CUT_EPS >= best:
                continue
            ly = ny * (r + 0.5 - ay)
            # the columns whose centres lie within best + HALF_DIAG + CUT_EPS of the line
            lo_c = c0
            hi_c = c1
            if abs(nx) > 1e-6:
                xl = ax - ly / nx
                half = (best + HALF_DIAG + CUT_EPS) / abs(nx)
                lo_c = max(c0, int(math.floor(xl - half - 0.5)))
                hi_c = min(c1, int(math.floor(xl + half + 0.5)))
                if hi_c < lo_c or data[k + hi_c + 1] == data[k + lo_c]:
                    continue
            for cc in range(lo_c, hi_c + 1):
                if data[k + cc + 1] != data[k + cc]:
                    lb = abs(nx * (cc + 0.5 - ax) + ly) - HALF_DIAG
                    if lb - CUT_EPS >= best:
                        continue
                    gx = max(mnx - (cc + 1.0), 0.0, cc - mxx)
                    if gx * gx + gy * gy >= (best + CUT_EPS) ** 2:
                        continue
                    d = _seg_box(ax, ay, bx, by, float(cc), float(r))
                    if d < best:
                        best = d
                        if best <= 0.0:
                            return 0.0
    return best


@njit(**JIT_NORC)
def car_clearance(data, blocked, org, inv, q, cap):
    """A lower bound on the footprint's clearance at a free pose q (or `cap` if smaller):
    the clearance field's bound (`robot_clearance`), and near walls, where that bound is
    coarse (whole cells), the exact distance to the nearby blocked cells."""
    cf = robot_clearance(WORLD_FOOTPRINT, data, org, inv, q, cap)
    cell = 1.0 / inv
    if cf >= cap or cf >= NEAR * cell:
        return cf
    return max(cf, min(cap, near_clearance(data, blocked, org, inv, q) * cell))


@njit(**JIT_NORC)
def _grid_only(data):
    """The world's obstacles are its grid's cells alone (a car world's)."""
    return data[H_GRID] != 0.0 and data[H_NP] == 0.0 and data[H_ND] == 0.0


@njit(**JIT_NORC)
def _box_clear(data, rows, cols, x0, y0, x1, y1, grow):
    """True when the box [x0, x1] x [y0, y1] (cell units) grown by `grow` cells on every
    side stays a cell off the grid's edge and no blocked cell lies in it or within one
    cell of it (the per-row prefix counts of the blocked cells): then nothing inside
    the grown box touches a blocked cell (within the touch margin, < 1 cell) or the
    grid's edge, and its clearance is at least one cell."""
    x0 -= grow
    y0 -= grow
    x1 += grow
    y1 += grow
    if not (x0 >= 1.0 and y0 >= 1.0 and x1 <= cols - 1.0 and y1 <= rows - 1.0):
        return False
    c0 = int(x0) - 1
    c1 = min(cols - 1, int(x1) + 1)
    r0 = int(y0) - 1
    r1 = min(rows - 1, int(y1) + 1)
    pre = int(data[H_OFF_PRE])
    for r in range(r0, r1 + 1):
        k = pre + r * (cols + 1)
        if data[k + c1 + 1] != data[k + c0]:
            return False
    return True


@njit(**JIT_NORC)
def _fp_box(data, org, inv, q):
    """The bounding box of the footprint's vertices at pose q, in cell units: (x0, y0,
    x1, y1)."""
    c = math.cos(q[2])
    s = math.sin(q[2])
    x0 = math.inf
    y0 = math.inf
    x1 = -math.inf
    y1 = -math.inf
    for i in range(int(data[H_N])):
        vx = data[HEADER + 2 * i]
        vy = data[HEADER + 2 * i + 1]
        x = (q[0] + c * vx - s * vy - org[0]) * inv
        y = (q[1] + s * vx + c * vy - org[1]) * inv
        x0 = min(x0, x)
        y0 = min(y0, y)
        x1 = max(x1, x)
        y1 = max(y1, y)
    return x0, y0, x1, y1


STRIP_EPS = 1e-6  # cells: `_strips_clear` grows the footprint by this (>> touch margin)


@njit(**JIT_NORC)
def _strips_clear(data, org, inv, rows, cols, c, s, q):
    """True when no blocked cell lies within STRIP_EPS cells (along both axes) of the
    footprint at pose q (c, s: the cosine and sine of its heading), its vertices inside
    the grid: row by row, the part of the footprint within STRIP_EPS of the row spans
    an interval of x (its edges clipped to the row, ends included), and the blocked
    cells' prefix counts show none within STRIP_EPS of it. Then the footprint is free
    (the exact test's touch margin is far smaller), as `robot_hits` finds it; a
    non-convex footprint's interval covers it too."""
    n = int(data[H_N])
    pre = int(data[H_OFF_PRE])
    ymin = math.inf
    ymax = -math.inf
    for i in range(n):
        vx = data[HEADER + 2 * i]
        vy = data[HEADER + 2 * i + 1]
        y = (q[1] + s * vx + c * vy - org[1]) * inv
        ymin = min(ymin, y)
        ymax = max(ymax, y)
    r0 = max(0, int(math.floor(ymin - STRIP_EPS)))
    r1 = min(rows - 1, int(math.floor(ymax + STRIP_EPS)))
    for r in range(r0, r1 + 1):
        lo = r - STRIP_EPS
        hi = r + 1.0 + STRIP_EPS
        xmin = math.inf
        xmax = -math.inf
        for i in range(n):
            j = (i + 1) % n
            vx = data[HEADER + 2 * i]
            vy = data[HEADER + 2 * i + 1]
            wx = data[HEADER + 2 * j]
            wy = data[HEADER + 2 * j + 1]
            x0 = (q[0] + c * vx - s * vy - org[0]) * inv
            y0 = (q[1] + s * vx + c * vy - org[1]) * inv
            x1 = (q[0] + c * wx - s * wy - org[0]) * inv
            y1 = (q[1] + s * wx + c * wy - org[1]) * inv
            if max(y0, y1) < lo or min(y0, y1) > hi:
                continue
            if y0 == y1:
                xa = x0
                xb = x1
            else:  # the edge's x where it enters and leaves the row
                k = (x1 - x0) / (y1 - y0)
                xa = x0 + (min(max(y0, lo), hi) - y0) * k
                xb = x0 + (min(max(y1, lo), hi) - y0) * k
            xmin = min(xmin, xa, xb)
            xmax = max(xmax, xa, xb)
        if xmin > xmax:
            continue
        c0 = max(0, int(math.floor(xmin - STRIP_EPS)))
        c1 = min(cols - 1, int(math.floor(xmax + STRIP_EPS)))
        k = pre + r * (cols + 1)
        if c1 >= c0 and data[k + c1 + 1] != data[k + c0]:
            return False
    return True


@njit(**JIT_NORC)
def car_hits(data, blocked, org, inv, q, counts):
    """`robot_hits` of the footprint at pose q (the same answer), with three shortcuts
    on a grid-only world: a vertex off the grid (within the touch margin of its edge) or
    in a blocked cell meets an obstacle, and a footprint whose bounding box passes
    `_box_clear`, or whose rows pass `_strips_clear`, meets none; otherwise the exact
    test. A shortcut counts one cell checked."""
    if not _grid_only(data):
        return robot_hits(WORLD_FOOTPRINT, data, blocked, org, inv, q, counts)
    rows = blocked.shape[0]
    cols = blocked.shape[1]
    e = _touch_margin(cols, rows)
    c = math.cos(q[2])
    s = math.sin(q[2])
    counts[C_CELLS_CHECKED] += 1
    for i in range(int(data[H_N])):
        vx = data[HEADER + 2 * i]
        vy = data[HEADER + 2 * i + 1]
        x = (q[0] + c * vx - s * vy - org[0]) * inv
        y = (q[1] + s * vx + c * vy - org[1]) * inv
        if not (x > e and y > e and x < cols - e and y < rows - e):
            return True
        if blocked[int(y), int(x)] != 0:
            return True
    x0, y0, x1, y1 = _fp_box(data, org, inv, q)
    if _box_clear(data, rows, cols, x0, y0, x1, y1, 0.0):
        return False
    if _strips_clear(data, org, inv, rows, cols, c, s, q):
        return False
    return robot_hits(WORLD_FOOTPRINT, data, blocked, org, inv, q, counts)


@njit(**JIT_NORC)
def car_point_free(data, blocked, org, inv, lo, hi, p, counts):
    """`cspace_point_free` of a car world: within the map's bounds (x, y; the heading
    wraps) and `car_hits` finds no obstacle."""
    if not (_inside(lo, hi, p[0], p[1])):
        return False
    return not car_hits(data, blocked, org, inv, p, counts)


@njit(**JIT_NORC)
def car_curve_free(
    data,
    blocked,
    org,
    inv,
    lo,
    hi,
    ax,
    ay,
    ath,
    w,
    l0,
    l1,
    l2,
    l3,
    l4,
    length,
    q,
    counts,
    end=False,
    checked=False,
):
    """The certified check of the curve (w, l0..l4) from pose a (module docs). `q` is
    float64[3] scratch. Both ends must lie within the map's bounds; the start pose is
    checked exactly, every later one is certified by the clearance it is driven from.
    With `end` the start is known to be free (a tree node) and the end pose is checked
    exactly instead, first: a curve that ends in an obstacle is refused at once (the
    same answer: the certified steps would refuse it too). With `checked` the caller
    has checked that pose (counted) and found it free. Each clearance evaluation
    counts a point check."""
    o = car_off(data)
    r = data[o + P_R]
    ex, ey, eth, _ = path_point(ax, ay, ath, r, w, l0, l1, l2, l3, l4, length)
    if not (_inside(lo, hi, ax, ay) and _inside(lo, hi, ex, ey)):
        return False
    if not checked:
        if end:
            q[0] = ex
            q[1] = ey
            q[2] = eth
        else:
            q[0] = ax
            q[1] = ay
            q[2] = ath
        counts[C_POINT_CHECKS] += 1
        if car_hits(data, blocked, org, inv, q, counts):
            return False
    q[0] = ax
    q[1] = ay
    q[2] = ath
    segs = (l0, l1, l2, l3, l4)
    minc = data[H_MINC]
    s = 0.0
    grid = _grid_only(data)
    rows = blocked.shape[0]
    cols = blocked.shape[1]
    for _ in range(int(data[H_MAXSTEPS])):
        rest = _disp_left(data, o, w, segs, r, s, length)
        if rest <= 0.0:
            return True
        counts[C_POINT_CHECKS] += 1
        if grid:  # the swept box: no footprint point gets further than `rest` from here
            x0, y0, x1, y1 = _fp_box(data, org, inv, q)
            if _box_clear(data, rows, cols, x0, y0, x1, y1, (rest + minc) * inv):
                return True
        c = car_clearance(data, blocked, org, inv, q, rest / STEP_SAFETY + minc)
        if c <= minc:
            return False
        budget = STEP_SAFETY * c
        if budget >= rest:
            return True
        s = _advance_s(data, o, w, segs, r, s, budget)
        if s >= length:
            return True
        x, y, th, _ = path_point(ax, ay, ath, r, w, l0, l1, l2, l3, l4, s)
        q[0] = x
        q[1] = y
        q[2] = th
    return False


@njit(**JIT_NORC)
def car_motion_free(data, blocked, org, inv, lo, hi, a, b, q, counts):
    """The certified check of the world's curve from pose a to pose b."""
    w, l0, l1, l2, l3, l4, length, _ = car_path(data, a[0], a[1], a[2], b[0], b[1], b[2])
    return car_curve_free(
        data, blocked, org, inv, lo, hi, a[0], a[1], a[2], w, l0, l1, l2, l3, l4, length, q, counts
    )


@njit(**JIT_NORC)
def _canon(th, lo):
    """A heading into [lo, lo + 2 pi)."""
    t = th - lo
    if t >= 0.0 and t < TWO_PI:
        return th
    v = lo + (t - TWO_PI * math.floor(t / TWO_PI))
    return v if v < lo + TWO_PI else lo


car_canon = _canon  # for the car simplifier (`ncrrt.simplify`)


@njit(**JIT_NORC)
def _kept(blk):
    """The curve `car_nearest` kept is the one EXTEND from blk[B_A:] toward blk[B_B:]
    in direction blk[B_REV] needs."""
    if blk[K_OK] != 1.0 or blk[K_REV] != blk[B_REV]:
        return False
    for j in range(6):
        if blk[K_A + j] != blk[B_A + j]:
            return False
    return True


@njit(**JIT_NORC)
def car_extend(data, blocked, org, inv, lo, hi, blk, q, counts):
    """EXTEND's steer and motion check from tree node a = blk[B_A:] toward target b =
    blk[B_B:] by arc length blk[B_STEP]; blk[B_REV] != 0 for a goal tree (module docs).
    Writes the new pose to blk[B_OUT:] and returns TRAPPED, ADVANCED or REACHED.

    The curve toward b is the one `car_nearest` kept when it was costed for these poses
    (`K_OK`), else computed. When the car stops short of b, the new pose is checked
    exactly before the edge's curve to it is computed: a pose that meets an obstacle
    refuses the edge at once (the same answer: the certified steps would refuse it)."""
    o = car_off(data)
    r = data[o + P_R]
    step = blk[B_STEP]
    rev = blk[B_REV] != 0.0
    ax, ay, ath = blk[B_A], blk[B_A + 1], blk[B_A + 2]
    bx, by, bth = blk[B_B], blk[B_B + 1], blk[B_B + 2]
    counts[C_MOTION_CHECKS] += 1
    if _kept(blk):
        w = int(blk[K_W])
        l0 = blk[K_W + 1]
        l1 = blk[K_W + 2]
        l2 = blk[K_W + 3]
        l3 = blk[K_W + 4]
        l4 = blk[K_W + 5]
        length = blk[K_W + 6]
    elif rev:
        w, l0, l1, l2, l3, l4, length, _ = car_path(data, bx, by, bth, ax, ay, ath)
    else:
        w, l0, l1, l2, l3, l4, length, _ = car_path(data, ax, ay, ath, bx, by, bth)
    rc = REACHED
    checked = False
    if length <= step:
        nx, ny, nth = bx, by, bth
    else:
        rc = ADVANCED
        if rev:
            nx, ny, nth, _ = path_point(bx, by, bth, r, w, l0, l1, l2, l3, l4, length - step)
        else:
            nx, ny, nth, _ = path_point(ax, ay, ath, r, w, l0, l1, l2, l3, l4, step)
        nth = _canon(nth, lo[2])
        if _inside(lo, hi, ax, ay) and _inside(lo, hi, nx, ny):
            checked = True
            counts[C_POINT_CHECKS] += 1
            q[0] = nx
            q[1] = ny
            q[2] = nth
            if car_hits(data, blocked, org, inv, q, counts):
                return TRAPPED
        # the edge is the curve between its ends, as the path is rebuilt from them
        if rev:
            w, l0, l1, l2, l3, l4, length, _ = car_path(data, nx, ny, nth, ax, ay, ath)
        else:
            w, l0, l1, l2, l3, l4, length, _ = car_path(data, ax, ay, ath, nx, ny, nth)
    if rev:
        free = car_curve_free(
            data,
            blocked,
            org,
            inv,
            lo,
            hi,
            nx,
            ny,
            nth,
            w,
            l0,
            l1,
            l2,
            l3,
            l4,
            length,
            q,
            counts,
            False,
            checked,
        )
    else:  # from tree node a, free already: its new end is checked exactly instead
        free = car_curve_free(
            data,
            blocked,
            org,
            inv,
            lo,
            hi,
            ax,
            ay,
            ath,
            w,
            l0,
            l1,
            l2,
            l3,
            l4,
            length,
            q,
            counts,
            True,
            checked,
        )
    if not free:
        return TRAPPED
    blk[B_OUT] = nx
    blk[B_OUT + 1] = ny
    blk[B_OUT + 2] = nth
    return rc


def _car_entry(wctx, op, a, b):
    c = carray(wctx, (X_LEN,))
    w = world_from_ctx(c)
    data = world_data(w)
    q = w.buf[w.buf.shape[0] - 1]
    if op == OP_CAR_COST:
        blk = carray(f64_ptr(a), (BLK,))
        if blk[B_REV] != 0.0:
            got = car_path(data, blk[3], blk[4], blk[5], blk[0], blk[1], blk[2])
        else:
            got = car_path(data, blk[0], blk[1], blk[2], blk[3], blk[4], blk[5])
        blk[B_RES] = got[7]
        blk[B_W] = got[0]
        blk[B_W + 1] = got[1]
        blk[B_W + 2] = got[2]
        blk[B_W + 3] = got[3]
        blk[B_W + 4] = got[4]
        blk[B_W + 5] = got[5]
        blk[B_W + 6] = got[6]
        return 0
    if op == OP_CAR_EXTEND:
        blk = carray(f64_ptr(a), (BLK,))
        return car_extend(data, w.blocked, w.org, w.inv, w.lo, w.hi, blk, q, w.counts)
    pa = carray(f64_ptr(a), (3,))
    if op == OP_POINT:
        free = car_point_free(data, w.blocked, w.org, w.inv, w.lo, w.hi, pa, w.counts)
        return 1 if free else 0
    if op == OP_MOTION:  # the curve a -> b, or b -> a while a goal tree grows
        pb = carray(f64_ptr(b), (3,))
        if w.pmeta[W_REV] != 0:
            free = car_motion_free(data, w.blocked, w.org, w.inv, w.lo, w.hi, pb, pa, q, w.counts)
        else:
            free = car_motion_free(data, w.blocked, w.org, w.inv, w.lo, w.hi, pa, pb, q, w.counts)
        return 1 if free else 0
    return 0  # OP_RANDOM: the loops' rejection sampling serves car worlds


_ENTRY: list = []


def entry_address() -> int:
    """The address of the car worlds' entry, compiled (or loaded from the disk cache) on
    first use."""
    if not _ENTRY:
        _ENTRY.append(cfunc(KIND_SIG, **CFUNC)(_car_entry))
    return int(_ENTRY[0].address)


# ---------------------------------------------------------------- the moves' pieces
@intrinsic
def _load_i64(typingctx, addr):
    """The int64 stored at integer address `addr` (a field of a world context)."""

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        return builder.load(builder.inttoptr(args[0], i64.as_pointer()))

    return types.int64(types.int64), codegen


@njit(**JIT_RECORD)
def _cost_at(wctx_addr, blk):
    """blk[B_RES] after OP_CAR_COST through the entry of the world at `wctx_addr`."""
    kaddr = _load_i64(wctx_addr + 8 * X_KADDR)
    call_kind(kaddr, wctx_addr, OP_CAR_COST, blk.ctypes.data, 0)
    return blk[B_RES]


@njit(**JIT_IR_INLINE)  # builds an array from an address: runs in its caller's frame
def _block(wctx_addr):
    """The number block the moves hand the entry: ``world.spec``'s first rows."""
    return vec(_load_i64(wctx_addr + 8 * X_SPEC), BLK)


@njit(**JIT_RECORD)
def _goal_cost(wctx_addr, blk, p, goal, rev):
    for j in range(3):
        blk[B_A + j] = p[j]
        blk[B_B + j] = goal[j]
    blk[B_REV] = rev
    return _cost_at(wctx_addr, blk)


@njit(**JIT_RECORD)
def car_fix(world, tree, rev, goal):
    """Make `tree` a car tree of direction `rev` (0 start tree, 1 goal tree) aiming at
    `goal`: remember the world for `tree_add`, and find the node nearest the goal by
    the curve cost (the root's, or a resumed tree's, was found by the Euclidean one)."""
    tree.meta[T_CAR] = 1 + rev
    wa = np.int64(world.wctx.ctypes.data)
    tree.fmeta[F_WCTX] = float(wa)
    blk = _block(wa)
    data = world_data(world)
    o = car_off(data)
    blk[B_LBF] = data[o + P_LB]
    blk[B_RT] = data[o + P_R]
    blk[K_OK] = 0.0
    n = tree.meta[0]
    best = 0
    bc = math.inf
    for i in range(n):
        c = _goal_cost(wa, blk, tree.nodes[i], goal, rev)
        if c < bc:
            bc = c
            best = i
    tree.meta[1] = best
    tree.fmeta[0] = bc * bc


@njit(**JIT_RECORD)
def car_first(world, tree, th, run):
    """`car_fix` of a tree no car move has seen yet (a family that roots its tree
    itself, as rrt-star does): the goal tree when it is ``run.tree2``."""
    if th == run.tree2.hself[0]:
        car_fix(world, tree, 1, run.start)
    else:
        car_fix(world, tree, 0, run.goal)


@njit(**JIT_RECORD)
def car_rev(world, tree):
    """The direction of a car tree (0 start tree, 1 goal tree), also kept where
    OP_MOTION reads it while this tree grows (``world.pmeta[W_REV]``)."""
    rev = tree.meta[T_CAR] - 1
    world.pmeta[W_REV] = rev
    return rev


@njit(**JIT_RECORD)
def car_tree_add(tree, parent, p, goal, wctx_addr):
    """tree_add with the node nearest the goal kept by the curve cost (squared in
    ``fmeta[0]``, as the goal step compares it with step squared). The curve is costed
    only when `_point_lb` does not show it is no cheaper than the best (the same node
    kept: a cost at least the best's is not kept)."""
    i = tree.meta[0]
    if i >= tree.nodes.shape[0]:
        return -1
    for j in range(p.shape[0]):
        tree.nodes[i, j] = p[j]
    tree.parents[i] = parent
    t = tree
    _nn_insert(t.nn_i, t.nn_f, t.leaf_i, t.leaf_p, t.nn_meta, i, p)
    tree.meta[0] = i + 1
    blk = _block(wctx_addr)
    # a node the lower bound shows no nearer the goal than the best is not costed
    cut = math.sqrt(tree.fmeta[0])
    lb = _point_lb_cs(
        blk[B_LBF],
        blk[B_RT],
        p[0],
        p[1],
        p[2],
        math.cos(p[2]),
        math.sin(p[2]),
        goal[0],
        goal[1],
        goal[2],
        cut,
    )
    if lb > 0.0 and lb * lb >= tree.fmeta[0]:
        return i
    c = _goal_cost(wctx_addr, blk, p, goal, tree.meta[T_CAR] - 1)
    if c * c < tree.fmeta[0]:
        tree.fmeta[0] = c * c
        tree.meta[1] = i
    return i


@njit(**JIT_RECORD)
def length_lb(e, phi, r):
    """A lower bound on the length of any Dubins or Reeds-Shepp path between two poses
    `e` apart whose headings differ by `phi` (in [0, pi]): the heading must sweep phi,
    at least r phi of arc, and while it points away from the line between the ends the
    path gains less than its length on it: e <= length - r (phi - 2 sin(phi / 2)).
    phi - 2 sin(phi / 2) = phi^3 / 24 - phi^5 / 1920 + ... (an alternating series of
    shrinking terms for phi <= pi) is at least its first two terms, used instead of the
    sine (within 1% of it). Increasing in e and phi, so the least e and phi over a box
    bound the box."""
    p = min(phi, math.pi)
    p2 = p * p
    return max(r * phi, e + r * p * p2 * (1.0 / 24.0 - p2 / 1920.0))


@njit(**JIT_NORC)  # tests call it from Python: it keeps its wrapper
def lateral_lb(h, r):
    """A lower bound on the length of any path of turning radius r (reversing allowed)
    that ends `h` to the side of its start's heading line: after arc length s the
    heading has turned at most s / r, so the side speed |sin| is at most
    sin(min(s / r, pi / 2)), and the side reach of length L at most r (1 - cos(L / r))
    up to L = pi r / 2, then r + (L - pi r / 2). Inverted: L >= r acos(1 - h / r) for
    h <= r, else pi r / 2 + h - r. Driven backwards a path is one of the same kind from
    its end, so the end's heading line bounds it too. (acos(1 - x) = 2 asin(sqrt(x / 2)),
    and asin(u) >= u + u^3 / 6 (its series' terms are all positive), within 3% of it for
    u <= sqrt(1 / 2), used instead.)"""
    if h <= r:
        u2 = min(1.0, 0.5 * h / r)
        return 2.0 * r * math.sqrt(u2) * (1.0 + u2 / 6.0)
    return 0.5 * math.pi * r + (h - r)


@njit(**JIT_RECORD)
def _point_lb_cs(lbf, r, qx, qy, qth, cq, sq, x, y, th, cut=math.inf):
    """`_point_lb` with cq, sq the cosine and sine of qth (computed once per query). When
    `length_lb`'s part alone already exceeds `cut`, that part is returned (also above
    `cut`; the lateral bound is then not computed)."""
    dth = abs(th - qth)
    if dth > math.pi:
        dth = abs(dth - TWO_PI * math.floor(dth / TWO_PI + 0.5))
    dx = x - qx
    dy = y - qy
    lb = length_lb(math.sqrt(dx * dx + dy * dy), dth, r)
    part = lbf * (lb * LB_SLACK - LB_ABS * r)
    if part > cut:
        return part
    h = max(abs(cq * dy - sq * dx), abs(math.cos(th) * dy - math.sin(th) * dx))
    lb = max(lb, lateral_lb(h, r))
    return lbf * (lb * LB_SLACK - LB_ABS * r)


@njit(**JIT_RECORD)
def _point_lb(lbf, r, qx, qy, qth, x, y, th):
    """A lower bound on the cost between poses q and (x, y, th), either way round:
    `length_lb` and `lateral_lb` from either end's heading line, times
    min(1, reverse_cost), shrunk for rounding."""
    return _point_lb_cs(lbf, r, qx, qy, qth, math.cos(qth), math.sin(qth), x, y, th)


@njit(**JIT_NORC)  # tests call it from Python: it keeps its wrapper
def _box_lb(nn_f, k, lbf, r, q, cq, sq, cut=math.inf):
    """A lower bound on the cost between q and every pose of k-d node k's box (either
    way round): `length_lb` at the box's least distance and heading change, and
    `lateral_lb` at its least offset from q's heading line (a linear function of the
    position: its least absolute value over the box's rectangle is 0 when the corners'
    values change sign, else the least at a corner), times min(1, reverse_cost), shrunk
    for rounding. As `_point_lb_cs`, `length_lb`'s part alone when it exceeds `cut`."""
    x0 = nn_f[k, 1] - q[0]
    y0 = nn_f[k, 2] - q[1]
    x1 = nn_f[k, 4] - q[0]
    y1 = nn_f[k, 5] - q[1]
    gx = max(x0, 0.0, -x1)
    gy = max(y0, 0.0, -y1)
    gt = _arc_bound(q[2], nn_f[k, 3], nn_f[k, 6], TWO_PI)
    lb = length_lb(math.sqrt(gx * gx + gy * gy), gt, r)
    part = lbf * (lb * LB_SLACK - LB_ABS * r)
    if part > cut:
        return part
    # the side offset cq y - sq x at the corners: its least and greatest
    ax = -sq * x0
    bx = -sq * x1
    ay = cq * y0
    by = cq * y1
    lo = min(ax, bx) + min(ay, by)
    hi = max(ax, bx) + max(ay, by)
    if lo > 0.0:
        lb = max(lb, lateral_lb(lo, r))
    elif hi < 0.0:
        lb = max(lb, lateral_lb(-hi, r))
    return lbf * (lb * LB_SLACK - LB_ABS * r)


@njit(**JIT_NORC)
def _heap_push(heap, top, key, code):
    """Push (key, code) on the binary min-heap of `top` rows in heap[:, 0:2]; the new
    row count."""
    i = top
    while i > 0:
        p = (i - 1) >> 1
        if heap[p, 0] <= key:
            break
        heap[i, 0] = heap[p, 0]
        heap[i, 1] = heap[p, 1]
        i = p
    heap[i, 0] = key
    heap[i, 1] = code
    return top + 1


@njit(**JIT_NORC)
def _heap_pop(heap, top):
    """Remove the least row of the binary min-heap of `top` rows: (its key, its code,
    the new row count)."""
    key = heap[0, 0]
    code = heap[0, 1]
    top -= 1
    lk = heap[top, 0]
    lc = heap[top, 1]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= top:
            break
        if c + 1 < top and heap[c + 1, 0] < heap[c, 0]:
            c += 1
        if heap[c, 0] >= lk:
            break
        heap[i, 0] = heap[c, 0]
        heap[i, 1] = heap[c, 1]
        i = c
    if top > 0:
        heap[i, 0] = lk
        heap[i, 1] = lc
    return key, code, top


@njit(**JIT_RECORD)
def _keep_curve(blk):
    """Keep the curve OP_CAR_COST just costed, with its poses and direction (`K_OK`)."""
    for j in range(6):
        blk[K_A + j] = blk[B_A + j]
    blk[K_REV] = blk[B_REV]
    for j in range(7):
        blk[K_W + j] = blk[B_W + j]
    blk[K_OK] = 1.0


@njit(**JIT_RECORD)
def car_nearest(world, tree, q, rev):
    """Index of the node of `tree` nearest `q` by the curve cost of the tree's direction
    (ties: the lowest index): best first over the k-d index, pruned by the lower bounds
    of the module docs. One query counted.

    One min-heap (in ``tree.stack``) holds k-d nodes (code >= 0) keyed by their box's
    bound (`_box_lb`) and tree nodes (code -1 - index) keyed by their own (`_point_lb`):
    the least is taken next, a box opens into its children or its leaf's points, a
    point's curve is costed, and the search ends when the least key exceeds the best
    cost found. So only points whose bound is below the costs found before them are
    costed. Every k-d node enters the heap at most once; a point that finds the heap
    full is costed at once instead (the same answer)."""
    world.counts[C_NN_QUERIES] += 1
    data = world_data(world)
    o = car_off(data)
    r = data[o + P_R]
    lbf = data[o + P_LB]
    wa = np.int64(world.wctx.ctypes.data)
    blk = _block(wa)
    blk[B_REV] = rev
    for j in range(3):
        blk[B_B + j] = q[j]
    cq = math.cos(q[2])
    sq = math.sin(q[2])
    n = tree.meta[0]
    best = -1
    bestd = math.inf
    nodes = tree.nodes
    if tree.nn_meta[2] != 0:  # the index fell back to linear scans
        for i in range(n):
            lb = _point_lb_cs(
                lbf, r, q[0], q[1], q[2], cq, sq, nodes[i, 0], nodes[i, 1], nodes[i, 2], bestd
            )
            if lb > bestd:
                continue
            for j in range(3):
                blk[B_A + j] = nodes[i, j]
            c = _cost_at(wa, blk)
            if c < bestd:
                bestd = c
                best = i
                _keep_curve(blk)
        return best
    nn_i = tree.nn_i
    nn_f = tree.nn_f
    heap = tree.stack
    cap = heap.shape[0]
    top = _heap_push(heap, 0, 0.0, 0.0)
    while top > 0:
        key, code, top = _heap_pop(heap, top)
        if key > bestd:
            break
        k = int(code)
        if k < 0:  # a tree node: its curve
            idx = -1 - k
            for j in range(3):
                blk[B_A + j] = nodes[idx, j]
            c = _cost_at(wa, blk)
            if c < bestd or (c == bestd and idx < best):
                bestd = c
                best = idx
                _keep_curve(blk)
            continue
        if nn_i[k, NN_AX] >= 0:
            for ch in (nn_i[k, NN_LEFT], nn_i[k, NN_RIGHT]):
                b = _box_lb(nn_f, ch, lbf, r, q, cq, sq, bestd)
                if b <= bestd:
                    top = _heap_push(heap, top, b, float(ch))
            continue
        slot = nn_i[k, NN_LEAF]
        lp = tree.leaf_p
        for t in range(tree.leaf_i[slot, 0]):
            idx = tree.leaf_i[slot, 1 + t]
            p = lp[slot, t]
            lb = _point_lb_cs(lbf, r, q[0], q[1], q[2], cq, sq, p[0], p[1], p[2], bestd)
            if lb > bestd:
                continue
            if top < cap:
                top = _heap_push(heap, top, lb, float(-1 - idx))
                continue
            for j in range(3):
                blk[B_A + j] = lp[slot, t, j]
            c = _cost_at(wa, blk)
            if c < bestd or (c == bestd and idx < best):
                bestd = c
                best = idx
                _keep_curve(blk)
    return best


@njit(**JIT_RECORD)
def car_extend_from(world, tree, near, target, step, goal, src, new, rev):
    """EXTEND from node `near` toward `target` along the curve (module docs): (outcome,
    index of the new node or -1); a target on `near` is TRAPPED."""
    d = target.shape[0]
    for j in range(d):
        src[j] = tree.nodes[near, j]
    counts = world.counts
    if pdist2(tree.period, src, target) == 0.0:
        counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    wa = np.int64(world.wctx.ctypes.data)
    blk = _block(wa)
    for j in range(3):
        blk[B_A + j] = src[j]
        blk[B_B + j] = target[j]
    blk[B_STEP] = step
    blk[B_REV] = rev
    rc = call_kind(world.kaddr, wa, OP_CAR_EXTEND, blk.ctypes.data, 0)
    if rc == TRAPPED:
        counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    for j in range(3):
        new[j] = blk[B_OUT + j]
    i = car_tree_add(tree, near, new, goal, wa)
    if i < 0:
        counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    if rc == REACHED:
        counts[C_EXTEND_REACHED] += 1
        return REACHED, i
    counts[C_EXTEND_ADVANCED] += 1
    return ADVANCED, i


@njit(**JIT_RECORD)
def car_connect(world, tree, target, step, goal, src, new, rev):
    """CONNECT along curves: EXTEND from the node nearest `target`, then from each node
    just added, until `target` is reached or the tree is trapped."""
    near = car_nearest(world, tree, target, rev)
    if pdist2(tree.period, tree.nodes[near], target) == 0.0:
        return REACHED, near
    last = -1
    while True:
        rc, i = car_extend_from(world, tree, near, target, step, goal, src, new, rev)
        if rc == REACHED:
            return REACHED, i
        if rc == TRAPPED:
            return TRAPPED, last
        last = i
        near = i


# ---------------------------------------------------------------- RRT* on car worlds
# rrt-star (`ncrrt.families.rrt_star`) hands its insertion here on car worlds: the same
# four steps, with the curve cost in place of the Euclidean distance (a one-tree family:
# the start tree's direction, cost(parent -> child)). The two entry points are called
# only by rrt-star's car insertion move (`families.rrt_star._car_insert_move`),
# so a run on any other world compiles neither.
JIT_STAR = JIT_NORC


@njit(**JIT_RECORD)
def _star_cost(wa, blk, a, b):
    """cost(a -> b), the curve cost of the world whose context is at `wa`."""
    for j in range(3):
        blk[B_A + j] = a[j]
        blk[B_B + j] = b[j]
    blk[B_REV] = 0.0
    return _cost_at(wa, blk)


@njit(**JIT_RECORD)
def _star_link(first, nxt, i, parent):
    nxt[i] = first[parent]
    first[parent] = i


@njit(**JIT_RECORD)
def _star_unlink(first, nxt, i, parent):
    c = first[parent]
    if c == i:
        first[parent] = nxt[i]
        return
    while c >= 0:
        if nxt[c] == i:
            nxt[c] = nxt[i]
            return
        c = nxt[c]


@njit(**JIT_RECORD)
def _star_shift(cost, first, nxt, stack, root, delta):
    """Add `delta` to the cost of every node below `root` (its edges keep their costs)."""
    top = 0
    c = first[root]
    while c >= 0:
        stack[top] = c
        top += 1
        c = nxt[c]
    while top > 0:
        top -= 1
        v = stack[top]
        cost[v] += delta
        c = first[v]
        while c >= 0:
            stack[top] = c
            top += 1
            c = nxt[c]


@njit(**JIT_STAR)
def car_star_costs(world, tree, cost, first, nxt, stack):
    """cost[v] = cost[parent v] + cost(parent v -> v) by the curve cost, for every node
    below the root, parents first (a resumed tree; `first`, `nxt` its children lists)."""
    wa = np.int64(world.wctx.ctypes.data)
    blk = _block(wa)
    cost[0] = 0.0
    top = 0
    c = first[0]
    while c >= 0:
        stack[top] = c
        top += 1
        c = nxt[c]
    while top > 0:
        top -= 1
        v = stack[top]
        p = tree.parents[v]
        cost[v] = cost[p] + _star_cost(wa, blk, tree.nodes[p], tree.nodes[v])
        c = first[v]
        while c >= 0:
            stack[top] = c
            top += 1
            c = nxt[c]


@njit(**JIT_STAR)
def car_star_insert(
    run, tree, target, step, cost, first, nxt, stack, near, near_d, gamma, k_rrt, mode, scan
):
    """One RRT* insertion on a car world (the steps of `ncrrt.families.rrt_star`'s insertion move):

    1. x_near: the node nearest `target` by the curve cost (the car nearest move); x_new
       `step` along the curve x_near -> target (REACHED when that curve is no longer),
       the curve checked (`car_extend`);
    2. the near set: radius mode, every node x with cost(x -> x_new) <= r_n (choose-parent)
       or cost(x_new -> x) <= r_n (rewire), r_n = min(gamma (log n / n)^(1/3), step); the
       candidates are the nodes within the Euclidean radius over (x, y, heading) that
       bounds those costs (cost >= min(1, reverse_cost) max(|dxy|, r |dheading|)),
       found by the k-d index (or a scan, `scan`). k mode: the k nodes nearest by that
       Euclidean distance;
    3. choose-parent: the least cost[x] + cost(x -> x_new) over a free curve x -> x_new;
    4. rewire: a near node x takes x_new as its parent when c + cost(x_new -> x) is less
       than its cost and the curve x_new -> x is free; its subtree's costs shift by the
       same amount.

    Returns (index of the new node or -1, REACHED / ADVANCED / 0), as `insert` does."""
    world = run.world
    counts = world.counts
    src = run.src
    new = run.new
    x_near = nearest(world, tree, target)  # the car move: fixes the tree on first use
    car_rev(world, tree)  # OP_MOTION: the start tree's direction
    for j in range(3):
        src[j] = tree.nodes[x_near, j]
    if pdist2(tree.period, src, target) == 0.0:
        counts[C_EXTEND_TRAPPED] += 1
        return -1, 0
    n = tree.meta[0]
    if n >= tree.nodes.shape[0]:
        counts[C_EXTEND_TRAPPED] += 1
        return -1, 0
    wa = np.int64(world.wctx.ctypes.data)
    blk = _block(wa)
    for j in range(3):
        blk[B_A + j] = src[j]
        blk[B_B + j] = target[j]
    blk[B_STEP] = step
    blk[B_REV] = 0.0
    rc = call_kind(world.kaddr, wa, OP_CAR_EXTEND, blk.ctypes.data, 0)
    if rc == TRAPPED:
        counts[C_EXTEND_TRAPPED] += 1
        return -1, 0
    for j in range(3):
        new[j] = blk[B_OUT + j]
    data = world_data(world)
    o = car_off(data)
    rt = data[o + P_R]
    lbf = data[o + P_LB]
    if mode == 0:
        r = gamma * (math.log(n) / n) ** (1.0 / 3.0)
        if r > step:
            r = step
        re = r / lbf * math.sqrt(1.0 + 1.0 / (rt * rt))
        if scan:
            m = 0
            for x in range(n):
                dd = pdist2(tree.period, tree.nodes[x], new)
                if dd <= re * re:
                    near[m] = x
                    near_d[m] = dd
                    m += 1
        else:
            m = nn_radius(
                tree.nn_i,
                tree.nn_f,
                tree.leaf_i,
                tree.leaf_p,
                tree.nn_meta,
                tree.nodes,
                n,
                new,
                re * re,
                tree.period,
                tree.stack,
                near,
                near_d,
            )
    else:
        r = math.inf
        kk = int(math.ceil(k_rrt * math.log(n)))
        if kk < 1:
            kk = 1
        m = nn_knearest(
            tree.nn_i,
            tree.nn_f,
            tree.leaf_i,
            tree.leaf_p,
            tree.nn_meta,
            tree.nodes,
            n,
            new,
            kk,
            tree.period,
            tree.stack,
            near,
            near_d,
        )
    parent = x_near
    c_min = cost[x_near] + _star_cost(wa, blk, src, new)
    for a in range(m):
        x = near[a]
        if x == x_near or cost[x] >= c_min:
            continue
        px = tree.nodes[x]
        lb = _point_lb(lbf, rt, new[0], new[1], new[2], px[0], px[1], px[2])
        if lb > r or cost[x] + lb >= c_min:
            continue
        e = _star_cost(wa, blk, px, new)
        if e > r:
            continue
        c = cost[x] + e
        if c < c_min and motion_free(world, px, new):
            c_min = c
            parent = x
    i = car_tree_add(tree, parent, new, run.goal, wa)
    cost[i] = c_min
    first[i] = -1
    _star_link(first, nxt, i, parent)
    if rc == REACHED:
        counts[C_EXTEND_REACHED] += 1
    else:
        counts[C_EXTEND_ADVANCED] += 1
    pn = tree.nodes[i]
    for a in range(m):
        x = near[a]
        if x == parent or cost[x] <= c_min:
            continue
        px = tree.nodes[x]
        lb = _point_lb(lbf, rt, new[0], new[1], new[2], px[0], px[1], px[2])
        if lb > r or c_min + lb >= cost[x]:
            continue
        e = _star_cost(wa, blk, pn, px)
        if e > r:
            continue
        c = c_min + e
        if c < cost[x] and motion_free(world, pn, px):
            _star_unlink(first, nxt, x, tree.parents[x])
            tree.parents[x] = i
            _star_link(first, nxt, x, i)
            delta = c - cost[x]
            cost[x] = c
            _star_shift(cost, first, nxt, stack, x, delta)
    return i, rc


# ---------------------------------------------------------------- the moves, by address
CAR_MOVES = MoveTable()


def _types(run_type):
    fields = dict(zip(run_type.fields, run_type.types, strict=True))
    return fields["world"], fields["tree"]


@njit(**JIT_RECORD)
def _move_begin(wh, th, world_t, tree_t, run_t):
    """What the nearest, EXTEND and CONNECT moves do first: the world and the tree from
    their handles (records of types `world_t`, `tree_t`), the tree made a car tree on
    first use (`car_first`, the run's `run_t` record found through the world's link
    table), and the tree's direction (`car_rev`): (world, tree, rev)."""
    world = deref(wh, world_t)
    tree = deref(th, tree_t)
    if tree.meta[T_CAR] == 0:
        car_first(world, tree, th, deref(world.link[LK_RUN], run_t))
    return world, tree, car_rev(world, tree)


def _nearest_move(run_type):
    from .tree import NEAREST_SIG

    world_t, tree_t = _types(run_type)

    @stable_cfunc(NEAREST_SIG, "_car_nearest_move|" + str(run_type), CFUNC_MOVE)
    def car_nearest_move(wh, th, q_p):
        world, tree, rev = _move_begin(wh, th, world_t, tree_t, run_type)
        return car_nearest(world, tree, vec(q_p, 3), rev)

    return car_nearest_move


def _extend_move(run_type):
    from .tree import EXTEND_SIG

    world_t, tree_t = _types(run_type)

    @stable_cfunc(EXTEND_SIG, "_car_extend_move|" + str(run_type), CFUNC_MOVE)
    def car_extend_move(wh, th, near, target_p, step, goal_p, src_p, new_p):
        world, tree, rev = _move_begin(wh, th, world_t, tree_t, run_type)
        rc, i = car_extend_from(
            world,
            tree,
            near,
            vec(target_p, 3),
            step,
            vec(goal_p, 3),
            vec(src_p, 3),
            vec(new_p, 3),
            rev,
        )
        return (i + 1) * 4 + rc

    return car_extend_move


def _connect_move(run_type):
    from .tree import EXTEND_SIG

    world_t, tree_t = _types(run_type)

    @stable_cfunc(EXTEND_SIG, "_car_connect_move|" + str(run_type), CFUNC_MOVE)
    def car_connect_move(wh, th, _near, target_p, step, goal_p, src_p, new_p):
        world, tree, rev = _move_begin(wh, th, world_t, tree_t, run_type)
        rc, i = car_connect(
            world,
            tree,
            vec(target_p, 3),
            step,
            vec(goal_p, 3),
            vec(src_p, 3),
            vec(new_p, 3),
            rev,
        )
        return (i + 1) * 4 + rc

    return car_connect_move


def _tree_add_move(run_type):
    from .tree import TREE_ADD_SIG, _tree_add

    _, tree_t = _types(run_type)

    @stable_cfunc(TREE_ADD_SIG, "_car_tree_add_move|" + str(run_type), CFUNC_MOVE)
    def car_tree_add_move(th, parent, p_p, goal_p):
        tree = deref(th, tree_t)
        p = vec(p_p, 3)
        goal = vec(goal_p, 3)
        if tree.meta[T_CAR] == 0:  # no car move has seen the tree: it is fixed later
            return _tree_add(tree, parent, p, goal)
        return car_tree_add(tree, parent, p, goal, np.int64(tree.fmeta[F_WCTX]))

    return car_tree_add_move


def _loop_begin_move(run_type):
    from .run import _BEGIN_SIG, budget_start, goal_node_in_tree, tree_start

    @stable_cfunc(_BEGIN_SIG, "_car_loop_begin_move|" + str(run_type), CFUNC_MOVE)
    def car_loop_begin_move(rh, which):
        run = deref(rh, run_type)
        tree = run.tree if which == 0 else run.tree2
        tree_start(run, tree, run.start)
        car_fix(run.world, tree, 0, run.goal)
        budget_start(run)
        node = goal_node_in_tree(run, tree)
        status = EXACT_SOLUTION if node >= 0 else TIMEOUT
        return (node + 1) * 16 + status

    return car_loop_begin_move


def _two_tree_begin_move(run_type):
    from .run import _BEGIN_SIG, budget_start
    from .tree import tree_root

    @stable_cfunc(_BEGIN_SIG, "_car_two_tree_begin_move|" + str(run_type), CFUNC_MOVE)
    def car_two_tree_begin_move(rh, _which):
        run = deref(rh, run_type)
        tree_root(run.tree, run.start, run.goal)
        tree_root(run.tree2, run.goal, run.start)
        car_fix(run.world, run.tree, 0, run.goal)
        car_fix(run.world, run.tree2, 1, run.start)
        budget_start(run)
        if run.tree.fmeta[0] == 0.0:
            return EXACT_SOLUTION
        return TIMEOUT

    return car_two_tree_begin_move


CAR_MOVES.register(LK_NEAREST, _nearest_move)
CAR_MOVES.register(LK_EXTEND, _extend_move)
CAR_MOVES.register(LK_CONNECT, _connect_move)
CAR_MOVES.register(LK_TREE_ADD, _tree_add_move)
CAR_MOVES.register(LK_LOOP_BEGIN, _loop_begin_move)
CAR_MOVES.register(LK_TWO_BEGIN, _two_tree_begin_move)
CAR_SLOTS = (LK_NEAREST, LK_EXTEND, LK_CONNECT, LK_TREE_ADD, LK_LOOP_BEGIN, LK_TWO_BEGIN)


# ---------------------------------------------------------------- from Python
@njit(**JIT)
def py_cost(data, a, b):
    """The world's curve cost from pose a to pose b."""
    return car_path(data, a[0], a[1], a[2], b[0], b[1], b[2])[7]


@njit(**JIT)
def py_motion_free(data, blocked, org, inv, lo, hi, a, b):
    """The certified check of the curve a -> b (what the loops run)."""
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    q = np.empty(3)
    return car_motion_free(data, blocked, org, inv, lo, hi, a, b, q, counts)


@njit(**JIT)
def py_nearest(kind, blocked, wf, lo, hi, kaddr, nodes, queries, rev):
    """For each query, the index of the node of `nodes` nearest it by the car metric of
    direction `rev`, found by `car_nearest` over a k-d index of the nodes (what the loops
    run; tests compare it with a brute-force scan)."""
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    flags = np.zeros(4, dtype=np.int64)
    world = make_world(kind, blocked, wf, lo, hi, 0, kaddr, counts, flags, 3, 3)
    cap = nodes.shape[0]
    tree = make_tree(np.empty((cap, 3)), np.empty(cap, dtype=np.int64), world.period)
    for i in range(cap):
        for j in range(3):
            tree.nodes[i, j] = nodes[i, j]
        t = tree
        _nn_insert(t.nn_i, t.nn_f, t.leaf_i, t.leaf_p, t.nn_meta, i, nodes[i])
    tree.meta[0] = cap
    out = np.empty(queries.shape[0], dtype=np.int64)
    for k in range(queries.shape[0]):
        out[k] = car_nearest(world, tree, queries[k], rev)
    return out
