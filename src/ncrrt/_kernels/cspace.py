"""Configuration-space worlds checked inline: a planar n-link arm (WORLD_ARM) and a rigid
polygon footprint in SE(2) (WORLD_FOOTPRINT), against polygons, discs or a grid map.

A world's data is one float64 array (`data`, the tail of ``World.wf``), laid out as the
H_* header below, then the robot, then the obstacles:

* arm (d = n joints): ``n`` link lengths, then ``n`` reach coefficients R_j = L_j + ... +
  L_{n-1} (the distance from joint j to the tip can be no more than R_j);
* footprint (d = 3, (x, y, theta)): ``n`` vertices (x, y) in the body frame;
* obstacles: polygon edges (x0, y0, x1, y1) at H_OFF_EDGES, polygons (first edge,
  edge count) at H_OFF_POLYS and their bounding boxes at H_OFF_PBOX, discs (x, y, r)
  at H_OFF_DISCS; with a grid map
  (``blocked``), its clearance field (rows x cols: a lower bound on the distance from any
  point of the cell to a blocked cell or the outside of the map) at H_OFF_FIELD and the
  per-row prefix counts of blocked cells (rows x (cols + 1)) at H_OFF_PRE.

Collision is exact. Arm links are segments; a link collides with a polygon when it
crosses or touches an edge or lies inside it, with a disc when it comes within the
radius, with a grid when the exact cell traversal (`grid_motion_free`) meets a blocked
cell or leaves the map. The links of an arm do not collide with each other. A footprint
collides with a grid when an edge's traversal meets a blocked cell or any blocked cell's
centre lies inside the polygon: with free edges, a blocked cell the footprint touches
lies wholly inside it, so together these cover exactly the cells the footprint touches.

Certified motion (`cspace_motion_free`): from a configuration q with workspace clearance
c (a lower bound on the distance from the robot to every obstacle), any configuration
q + t (b - a) with t * M <= c is free, where M bounds how far a robot point moves per unit
t: the sum over joints of |delta_j| R_j for an arm, |delta_xy| + r |delta_theta| for a
footprint of radius r. The check steps along the motion by that rule, so an accepted
motion is collision-free by construction. It rejects a motion that comes within
H_MINC of an obstacle or needs more than H_MAXSTEPS steps (conservative, never unsound).
"""

from __future__ import annotations

import math

from .._config import JIT_NORC, JIT_PY
from .._jit import njit
from ..codes import C_POINT_CHECKS, WORLD_ARM
from .collision import _grid_motion_free

H_N = 0  # links (arm) or footprint vertices
H_BX = 1  # arm base
H_BY = 2
H_NE = 3  # polygon edges
H_NP = 4  # polygons
H_ND = 5  # discs
H_GRID = 6  # 1: obstacles include the grid `blocked`
H_ROWS = 7
H_COLS = 8
H_MINC = 9  # motions coming closer than this to an obstacle are rejected
H_MAXSTEPS = 10  # certified steps per motion before it is rejected
H_RFP = 11  # footprint radius (largest vertex distance from the reference point)
H_OFF_EDGES = 12
H_OFF_POLYS = 13
H_OFF_DISCS = 14
H_OFF_FIELD = 15
H_OFF_PRE = 16
H_OFF_PBOX = 17  # per polygon its bounding box (x0, y0, x1, y1)
HEADER = 18
STEP_SAFETY = 0.999  # fraction of the clearance a certified step may use


# ---------------------------------------------------------------- planar geometry
@njit(**JIT_PY)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(**JIT_PY)
def _on_seg(ax, ay, bx, by, px, py):
    return min(ax, bx) <= px <= max(ax, bx) and min(ay, by) <= py <= max(ay, by)


@njit(**JIT_NORC)
def seg_seg_touch(ax, ay, bx, by, cx, cy, dx, dy):
    """True when the closed segments a-b and c-d share a point."""
    o1 = _orient(ax, ay, bx, by, cx, cy)
    o2 = _orient(ax, ay, bx, by, dx, dy)
    o3 = _orient(cx, cy, dx, dy, ax, ay)
    o4 = _orient(cx, cy, dx, dy, bx, by)
    if ((o1 > 0 and o2 < 0) or (o1 < 0 and o2 > 0)) and (
        (o3 > 0 and o4 < 0) or (o3 < 0 and o4 > 0)
    ):
        return True
    if o1 == 0 and _on_seg(ax, ay, bx, by, cx, cy):
        return True
    if o2 == 0 and _on_seg(ax, ay, bx, by, dx, dy):
        return True
    if o3 == 0 and _on_seg(cx, cy, dx, dy, ax, ay):
        return True
    return o4 == 0 and _on_seg(cx, cy, dx, dy, bx, by)


@njit(**JIT_PY)
def point_seg_dist(px, py, ax, ay, bx, by):
    """Distance from point p to the closed segment a-b."""
    ux = bx - ax
    uy = by - ay
    ll = ux * ux + uy * uy
    t = 0.0
    if ll > 0.0:
        t = ((px - ax) * ux + (py - ay) * uy) / ll
        t = min(1.0, max(0.0, t))
    qx = ax + t * ux - px
    qy = ay + t * uy - py
    return math.sqrt(qx * qx + qy * qy)


@njit(**JIT_NORC)
def seg_seg_dist(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between the closed segments a-b and c-d (0 when they touch)."""
    if seg_seg_touch(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return min(
        point_seg_dist(ax, ay, cx, cy, dx, dy),
        point_seg_dist(bx, by, cx, cy, dx, dy),
        point_seg_dist(cx, cy, ax, ay, bx, by),
        point_seg_dist(dx, dy, ax, ay, bx, by),
    )


@njit(**JIT_NORC)
def point_in_poly(data, e0, ne, px, py):
    """True when (px, py) lies inside the polygon of edges e0 .. e0 + ne - 1 of `data`'s
    edge table (crossing number; a point on the boundary may go either way, which the
    edge tests cover)."""
    off = int(data[H_OFF_EDGES])
    inside = False
    for e in range(e0, e0 + ne):
        k = off + 4 * e
        x0 = data[k]
        y0 = data[k + 1]
        x1 = data[k + 2]
        y1 = data[k + 3]
        if (y0 > py) != (y1 > py):
            xc = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
            if px < xc:
                inside = not inside
    return inside


# ---------------------------------------------------------------- grid clearance
@njit(**JIT_NORC)
def grid_seg_clearance(data, org, inv, ax, ay, bx, by):
    """The least clearance-field value over the cells the segment a-b passes (a lower
    bound on its distance to the grid's obstacles); 0 when an end is outside the grid."""
    rows = int(data[H_ROWS])
    cols = int(data[H_COLS])
    off = int(data[H_OFF_FIELD])
    x0 = (ax - org[0]) * inv
    y0 = (ay - org[1]) * inv
    x1 = (bx - org[0]) * inv
    y1 = (by - org[1]) * inv
    if not (x0 >= 0.0 and y0 >= 0.0 and x0 < cols and y0 < rows):
        return 0.0
    if not (x1 >= 0.0 and y1 >= 0.0 and x1 < cols and y1 < rows):
        return 0.0
    cx = int(x0)
    cy = int(y0)
    ex = int(x1)
    ey = int(y1)
    best = data[off + cy * cols + cx]
    dx = x1 - x0
    dy = y1 - y0
    sx = 1 if dx > 0.0 else -1
    sy = 1 if dy > 0.0 else -1
    tdx = abs(1.0 / dx) if dx != 0.0 else math.inf
    tdy = abs(1.0 / dy) if dy != 0.0 else math.inf
    if dx > 0.0:
        tmx = (cx + 1.0 - x0) * tdx
    elif dx < 0.0:
        tmx = (x0 - cx) * tdx
    else:
        tmx = math.inf
    if dy > 0.0:
        tmy = (cy + 1.0 - y0) * tdy
    elif dy < 0.0:
        tmy = (y0 - cy) * tdy
    else:
        tmy = math.inf
    nx = abs(ex - cx)
    ny = abs(ey - cy)
    while nx > 0 or ny > 0:
        if ny == 0 or (nx > 0 and tmx <= tmy):
            cx += sx
            tmx += tdx
            nx -= 1
        else:
            cy += sy
            tmy += tdy
            ny -= 1
        v = data[off + cy * cols + cx]
        if v < best:
            best = v
    return best


# ---------------------------------------------------------------- one segment of the robot
@njit(**JIT_PY)
def _box_gap(ax, ay, bx, by, k, data):
    """Distance between the bounding box of segment a-b and polygon box k of `data`."""
    gx = max(data[k] - max(ax, bx), 0.0, min(ax, bx) - data[k + 2])
    gy = max(data[k + 1] - max(ay, by), 0.0, min(ay, by) - data[k + 3])
    return math.sqrt(gx * gx + gy * gy)


@njit(**JIT_NORC)
def _seg_hits(data, blocked, org, inv, ax, ay, bx, by, counts):
    """True when segment a-b meets an obstacle (polygons, discs, the grid), exactly."""
    offb = int(data[H_OFF_PBOX])
    offp = int(data[H_OFF_POLYS])
    offe = int(data[H_OFF_EDGES])
    for i in range(int(data[H_NP])):
        kb = offb + 4 * i
        if _box_gap(ax, ay, bx, by, kb, data) > 0.0:
            continue
        e0 = int(data[offp + 2 * i])
        ne = int(data[offp + 2 * i + 1])
        for e in range(e0, e0 + ne):
            k = offe + 4 * e
            if seg_seg_touch(ax, ay, bx, by, data[k], data[k + 1], data[k + 2], data[k + 3]):
                return True
        if point_in_poly(data, e0, ne, ax, ay):
            return True
    offd = int(data[H_OFF_DISCS])
    for i in range(int(data[H_ND])):
        k = offd + 3 * i
        if point_seg_dist(data[k], data[k + 1], ax, ay, bx, by) <= data[k + 2]:
            return True
    if data[H_GRID] != 0.0:
        if not _grid_motion_free(blocked, org, inv, ax, ay, bx, by, counts):
            return True
    return False


@njit(**JIT_NORC)
def _seg_clearance(data, org, inv, ax, ay, bx, by, cap):
    """A lower bound on the distance from segment a-b to every obstacle, or `cap` when
    that is smaller (obstacles whose bounding box lies `cap` or more away are skipped).
    0 when the segment meets one (touches it, lies inside a polygon, passes a blocked
    cell): so a result above 0 also proves the segment free."""
    best = cap
    offb = int(data[H_OFF_PBOX])
    offp = int(data[H_OFF_POLYS])
    offe = int(data[H_OFF_EDGES])
    for i in range(int(data[H_NP])):
        kb = offb + 4 * i
        gap = _box_gap(ax, ay, bx, by, kb, data)
        if gap >= best:
            continue
        e0 = int(data[offp + 2 * i])
        ne = int(data[offp + 2 * i + 1])
        if gap == 0.0 and point_in_poly(data, e0, ne, ax, ay):
            return 0.0
        for e in range(e0, e0 + ne):
            k = offe + 4 * e
            t = seg_seg_dist(ax, ay, bx, by, data[k], data[k + 1], data[k + 2], data[k + 3])
            if t < best:
                best = t
    offd = int(data[H_OFF_DISCS])
    for i in range(int(data[H_ND])):
        k = offd + 3 * i
        t = point_seg_dist(data[k], data[k + 1], ax, ay, bx, by) - data[k + 2]
        if t < best:
            best = max(t, 0.0)
    if data[H_GRID] != 0.0:
        best = min(best, grid_seg_clearance(data, org, inv, ax, ay, bx, by))
    return best


@njit(**JIT_NORC)
def _interior_blocked(data, blocked, org, inv, q):
    """True when the centre of a blocked cell lies inside the footprint at q (row scan of
    the cell centres, prefix counts per row)."""
    n = int(data[H_N])
    rows = int(data[H_ROWS])
    cols = int(data[H_COLS])
    pre = int(data[H_OFF_PRE])
    c = math.cos(q[2])
    s = math.sin(q[2])
    ymin = math.inf
    ymax = -math.inf
    for i in range(n):
        vx = data[HEADER + 2 * i]
        vy = data[HEADER + 2 * i + 1]
        y = (q[1] + s * vx + c * vy - org[1]) * inv
        ymin = min(ymin, y)
        ymax = max(ymax, y)
    r0 = max(0, int(math.floor(ymin - 0.5)))
    r1 = min(rows - 1, int(math.ceil(ymax - 0.5)))
    for r in range(r0, r1 + 1):
        yc = r + 0.5
        # crossings of the row's centre line, taken in increasing order
        prev = -math.inf
        prev_e = -1
        inside = False
        xstart = 0.0
        while True:
            nxt = math.inf
            nxt_e = n
            for i in range(n):
                j = (i + 1) % n
                ax = data[HEADER + 2 * i]
                ay = data[HEADER + 2 * i + 1]
                bx = data[HEADER + 2 * j]
                by = data[HEADER + 2 * j + 1]
                x0 = ((q[0] + c * ax - s * ay) - org[0]) * inv
                y0 = ((q[1] + s * ax + c * ay) - org[1]) * inv
                x1 = ((q[0] + c * bx - s * by) - org[0]) * inv
                y1 = ((q[1] + s * bx + c * by) - org[1]) * inv
                if (y0 > yc) == (y1 > yc):
                    continue
                xc = x0 + (yc - y0) * (x1 - x0) / (y1 - y0)
                after = xc > prev or (xc == prev and i > prev_e)
                before = xc < nxt or (xc == nxt and i < nxt_e)
                if after and before:
                    nxt = xc
                    nxt_e = i
            if nxt_e == n:
                break
            if inside:
                ca = max(0, int(math.ceil(xstart - 0.5)))
                cb = min(cols - 1, int(math.floor(nxt - 0.5)))
                if (
                    cb >= ca
                    and data[pre + r * (cols + 1) + cb + 1] > data[pre + r * (cols + 1) + ca]
                ):
                    return True
            else:
                xstart = nxt
            inside = not inside
            prev = nxt
            prev_e = nxt_e
    return False


@njit(**JIT_PY)
def _vertex(data, i, q, c, s):
    """Footprint vertex i at configuration q (c, s = cos, sin of its heading)."""
    vx = data[HEADER + 2 * i]
    vy = data[HEADER + 2 * i + 1]
    return q[0] + c * vx - s * vy, q[1] + s * vx + c * vy


@njit(**JIT_NORC)
def robot_hits(kind, data, blocked, org, inv, q, counts):
    """True when the robot of `data` at configuration `q` meets an obstacle (exact)."""
    n = int(data[H_N])
    if kind == WORLD_ARM:
        x = data[H_BX]
        y = data[H_BY]
        phi = 0.0
        for i in range(n):
            phi += q[i]
            ll = data[HEADER + i]
            nx = x + ll * math.cos(phi)
            ny = y + ll * math.sin(phi)
            if _seg_hits(data, blocked, org, inv, x, y, nx, ny, counts):
                return True
            x = nx
            y = ny
        return False
    c = math.cos(q[2])
    s = math.sin(q[2])
    for i in range(n):
        ax, ay = _vertex(data, i, q, c, s)
        bx, by = _vertex(data, (i + 1) % n, q, c, s)
        if _seg_hits(data, blocked, org, inv, ax, ay, bx, by, counts):
            return True
    return data[H_GRID] != 0.0 and _interior_blocked(data, blocked, org, inv, q)


@njit(**JIT_NORC)
def robot_clearance(kind, data, org, inv, q, cap):
    """A lower bound on the workspace clearance of the robot at a FREE configuration `q`
    (the distance from its links or edges to every obstacle), or `cap` if smaller. With
    the robot free, obstacles lie outside it, so its boundary segments decide."""
    n = int(data[H_N])
    best = cap
    if kind == WORLD_ARM:
        x = data[H_BX]
        y = data[H_BY]
        phi = 0.0
        for i in range(n):
            phi += q[i]
            ll = data[HEADER + i]
            nx = x + ll * math.cos(phi)
            ny = y + ll * math.sin(phi)
            best = _seg_clearance(data, org, inv, x, y, nx, ny, best)
            x = nx
            y = ny
        return best
    c = math.cos(q[2])
    s = math.sin(q[2])
    for i in range(n):
        ax, ay = _vertex(data, i, q, c, s)
        bx, by = _vertex(data, (i + 1) % n, q, c, s)
        best = _seg_clearance(data, org, inv, ax, ay, bx, by, best)
    return best


@njit(**JIT_NORC)
def _arm_motion_free(data, org, inv, period, a, b, e, counts):
    """The certified check of the arm's motion a -> b, link by link. Link i at the
    configuration of time t with clearance c_i (0 when it meets an obstacle) stays free
    until t + c_i / M_i, where M_i = M_(i-1) + L_i (|delta_0| + ... + |delta_i|) bounds how
    far a point of link i moves per unit t (a sum of link-radius terms). `e` (n floats of
    scratch) holds each link's certified time; the link certified least far is checked
    again there, until every link is certified to t = 1. False when a link comes within
    H_MINC of an obstacle or the steps run out. One point check is counted per n link
    evaluations."""
    n = int(data[H_N])
    minc = data[H_MINC]
    # t = 0: every link once, the kinematics walked once from the base
    x = data[H_BX]
    y = data[H_BY]
    phi = 0.0
    srate = 0.0
    m = 0.0
    for i in range(n):
        u = b[i] - a[i]
        if period.shape[0] != 0 and period[i] > 0.0:
            u = u - period[i] * math.floor(u / period[i] + 0.5)
        srate += abs(u)
        ll = data[HEADER + i]
        m += ll * srate
        phi += a[i]
        nx = x + ll * math.cos(phi)
        ny = y + ll * math.sin(phi)
        c = _seg_clearance(data, org, inv, x, y, nx, ny, m / STEP_SAFETY + 2.0 * minc)
        if c <= minc:
            counts[C_POINT_CHECKS] += 1
            return False
        e[i] = STEP_SAFETY * c / m if m > 0.0 else 1.0
        x = nx
        y = ny
    evals = n
    ok = False
    for _ in range(int(data[H_MAXSTEPS]) * n):
        # the link certified least far, and the time to check it at
        k = 0
        for i in range(1, n):
            if e[i] < e[k]:
                k = i
        t = max(e[k], 0.0)
        if t >= 1.0:
            ok = True
            break
        x = data[H_BX]
        y = data[H_BY]
        phi = 0.0
        srate = 0.0
        m = 0.0
        nx = x
        ny = y
        for i in range(k + 1):
            u = b[i] - a[i]
            if period.shape[0] != 0 and period[i] > 0.0:
                u = u - period[i] * math.floor(u / period[i] + 0.5)
            srate += abs(u)
            ll = data[HEADER + i]
            m += ll * srate
            phi += a[i] + t * u
            nx = x + ll * math.cos(phi)
            ny = y + ll * math.sin(phi)
            if i < k:
                x = nx
                y = ny
        evals += 1
        cap = (1.0 - t) * m / STEP_SAFETY + 2.0 * minc
        c = _seg_clearance(data, org, inv, x, y, nx, ny, cap)
        if c <= minc:
            break
        e[k] = t + (STEP_SAFETY * c / m if m > 0.0 else 1.0)
    counts[C_POINT_CHECKS] += (evals + n - 1) // n
    return ok


@njit(**JIT_NORC)
def _in_limits(lo, hi, period, p):
    for j in range(p.shape[0]):
        if period.shape[0] != 0 and period[j] > 0.0:
            continue
        if not (p[j] >= lo[j] and p[j] <= hi[j]):
            return False
    return True


@njit(**JIT_NORC)
def cspace_point_free(kind, data, blocked, org, inv, lo, hi, period, p, counts):
    """True when configuration `p` is within the limits (flat axes) and collision-free.
    `kind`: WORLD_ARM or WORLD_FOOTPRINT; `data`: the world's data (module docs);
    `blocked`, `org`, `inv`: the grid map (when the data says there is one); `lo`, `hi`:
    bounds; `period`: axis periods (empty or d); `counts`: the run's counters."""
    if not _in_limits(lo, hi, period, p):
        return False
    return not robot_hits(kind, data, blocked, org, inv, p, counts)


@njit(**JIT_NORC)
def motion_rate(kind, data, period, a, b):
    """M: an upper bound on how far any robot point moves per unit of t along a + t (b -
    a) (shortest way round on wrapped axes)."""
    d = a.shape[0]
    if kind == WORLD_ARM:
        m = 0.0
        n = int(data[H_N])
        for j in range(d):
            t = b[j] - a[j]
            if period.shape[0] != 0 and period[j] > 0.0:
                t = t - period[j] * math.floor(t / period[j] + 0.5)
            m += abs(t) * data[HEADER + n + j]
        return m
    t = b[2] - a[2]
    if period.shape[0] != 0 and period[2] > 0.0:
        t = t - period[2] * math.floor(t / period[2] + 0.5)
    return math.hypot(b[0] - a[0], b[1] - a[1]) + data[H_RFP] * abs(t)


@njit(**JIT_NORC)
def interpolate(period, lo, a, b, t, out):
    """a + t (b - a) into `out`, the shortest way round (and wrapped) on circular axes."""
    for j in range(a.shape[0]):
        u = b[j] - a[j]
        if period.shape[0] != 0 and period[j] > 0.0:
            u = u - period[j] * math.floor(u / period[j] + 0.5)
            x = a[j] + t * u - lo[j]
            out[j] = lo[j] + (x - period[j] * math.floor(x / period[j]))
        else:
            out[j] = a[j] + t * u
    if t == 1.0:
        for j in range(a.shape[0]):
            if period.shape[0] == 0 or period[j] == 0.0:
                out[j] = b[j]


@njit(**JIT_NORC)
def cspace_motion_free(kind, data, blocked, org, inv, lo, hi, period, a, b, q, counts):
    """The certified motion check of a-b (module docs); `q` is d-vector scratch, the other
    arguments as in `cspace_point_free`. `a` is checked exactly; from then on every step
    is certified by the clearance of the configuration it starts from. Each clearance
    evaluation counts a point check."""
    if not (_in_limits(lo, hi, period, a) and _in_limits(lo, hi, period, b)):
        return False
    if kind == WORLD_ARM:  # its clearances also prove each configuration free
        return _arm_motion_free(data, org, inv, period, a, b, q, counts)
    counts[C_POINT_CHECKS] += 1
    if robot_hits(kind, data, blocked, org, inv, a, counts):
        return False
    minc = data[H_MINC]
    m = motion_rate(kind, data, period, a, b)
    t = 0.0
    for j in range(a.shape[0]):
        q[j] = a[j]
    for _ in range(int(data[H_MAXSTEPS])):
        counts[C_POINT_CHECKS] += 1
        if m <= 0.0:
            return True
        c = robot_clearance(kind, data, org, inv, q, (1.0 - t) * m / STEP_SAFETY + minc)
        if c <= minc:
            return False
        t += STEP_SAFETY * c / m
        if t >= 1.0:
            return True
        interpolate(period, lo, a, b, t, q)
    return False
