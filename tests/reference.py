"""Slow, obviously-correct references for the compiled kernels.

Nothing here imports the kernels: random numbers use Python integers, segments are
traversed with exact rational arithmetic, nearest neighbours are a linear scan, and
the RRT loop is written out plainly from SPEC sections 2-3.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

MASK = (1 << 64) - 1


def rotl(x: int, k: int) -> int:
    return ((x << k) | (x >> (64 - k))) & MASK


class Xoshiro:
    """xoshiro256++ with Python ints."""

    def __init__(self, state) -> None:
        self.s = [int(v) for v in state]

    def next_u64(self) -> int:
        s0, s1, s2, s3 = self.s
        result = (rotl((s0 + s3) & MASK, 23) + s0) & MASK
        t = (s1 << 17) & MASK
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= t
        s3 = rotl(s3, 45)
        self.s = [s0, s1, s2, s3]
        return result

    def double(self) -> float:
        return (self.next_u64() >> 11) * 2.0**-53

    def below(self, n: int) -> int:
        limit = MASK - (MASK % n)
        while True:
            x = self.next_u64()
            if x < limit:
                return x % n


class SplitMix:
    def __init__(self, seed: int) -> None:
        self.x = seed & MASK

    def next_u64(self) -> int:
        self.x = (self.x + 0x9E3779B97F4A7C15) & MASK
        z = self.x
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)

    def double(self) -> float:
        return (self.next_u64() >> 11) * 2.0**-53


def ball_point(sm: SplitMix, center, radius):
    d = len(center)
    if d <= 3:
        while True:
            v = [2.0 * sm.double() - 1.0 for _ in range(d)]
            if sum(t * t for t in v) <= 1.0:
                return [c + radius * t for c, t in zip(center, v, strict=True)]
    g = []
    while len(g) < d:
        u1 = 1.0 - sm.double()
        u2 = sm.double()
        rr = math.sqrt(-2.0 * math.log(u1))
        g.append(rr * math.cos(2.0 * math.pi * u2))
        g.append(rr * math.sin(2.0 * math.pi * u2))
    g = g[:d]
    ss = sum(t * t for t in g)
    scale = radius * sm.double() ** (1.0 / d) / math.sqrt(ss)
    return [c + scale * t for c, t in zip(center, g, strict=True)]


# ---------------------------------------------------------------- exact segment cells
#: The traversal's margin (`ncrrt._kernels.collision.touch_margin`), restated here: a
#: segment closer than EDGE_EPS + TOUCH_REL * max(cols, rows) cells to a cell, along
#: both axes, touches it (tests/test_corner_rule.py checks the two agree).
EDGE_EPS = 1e-9
TOUCH_REL = 2.0**-46


def touch_margin(cols: int, rows: int) -> float:
    return EDGE_EPS + TOUCH_REL * max(cols, rows)


def segment_cells_fractions(a, b, margin=0) -> set[tuple[int, int]]:
    """Every cell (col, row) whose closed square [c, c+1] x [r, r+1], widened by `margin`
    on every side, meets the segment a-b (SPEC section 1: cells are closed squares, so
    a segment along a grid line touches the cells on both sides and one through a corner
    the four that meet there). Exact: coordinates are turned into Fractions, and each
    row's part of the segment gives an exact x interval. The definition: `segment_cells`
    is the same in integers (tests/test_corner_rule.py holds the two equal)."""
    x0, y0, x1, y1 = (Fraction(v) for v in (*a, *b))
    e = Fraction(margin)
    ylo, yhi = min(y0, y1), max(y0, y1)
    xlo, xhi = min(x0, x1), max(x0, x1)
    cells = set()
    for r in range(math.ceil(ylo - 1 - e), math.floor(yhi + e) + 1):
        if y0 == y1:
            xa, xb = xlo, xhi
        else:  # the part of the segment with y in [r - e, r + 1 + e]
            ya, yb = max(ylo, r - e), min(yhi, r + 1 + e)
            xs = [x0 + (x1 - x0) * (y - y0) / (y1 - y0) for y in (ya, yb)]
            xa, xb = min(xs), max(xs)
        for c in range(math.ceil(xa - 1 - e), math.floor(xb + e) + 1):
            cells.add((c, r))
    return cells


def _ceil_div(n: int, d: int) -> int:
    return -(-n // d)


def segment_cells(a, b, margin=0) -> set[tuple[int, int]]:
    """`segment_cells_fractions`, computed in Python integers (about 8x faster; the
    suite asks for some 90k segments): every value is a float or a Fraction whose
    denominator divides D, so each is an exact integer over D, and each row's x
    interval an exact integer over D * |y1 - y0|. The same steps as there, the same
    cells."""
    fr = [Fraction(v) for v in (*a, *b, margin)]
    D = math.lcm(*(f.denominator for f in fr))
    x0, y0, x1, y1, e = (f.numerator * (D // f.denominator) for f in fr)
    ylo, yhi = min(y0, y1), max(y0, y1)
    xlo, xhi = min(x0, x1), max(x0, x1)
    cells = set()
    dy = y1 - y0
    if dy < 0:  # x(y) = (x0 * dy + (x1 - x0) * (y - y0)) / (D * dy), with dy > 0
        x0, y0, x1, y1, dy = x1, y1, x0, y0, -dy
    for r in range(_ceil_div(ylo - D - e, D), (yhi + e) // D + 1):
        if dy == 0:  # x in [xlo, xhi] / D
            na, nb, q = xlo, xhi, D
        else:  # the part of the segment with y in [r - e, r + 1 + e], over Q = D * dy
            ya, yb = max(ylo, r * D - e), min(yhi, (r + 1) * D + e)
            xs = [x0 * dy + (x1 - x0) * (y - y0) for y in (ya, yb)]
            na, nb, q = min(xs), max(xs), D * dy
        # c from ceil(xa - 1 - e) to floor(xb + e), xa = na / q, 1 + e = (D + e) / D
        k = q // D
        for c in range(_ceil_div(na - (D + e) * k, q), (nb + e * k) // q + 1):
            cells.add((c, r))
    return cells


def segment_free_exact(blocked: np.ndarray, a, b, margin=None) -> bool:
    """The corner rule: segment a-b touches no blocked cell and no cell outside the grid
    (cell size 1, origin 0). `margin` (cells) widens every cell, as the compiled
    traversal does; None: the traversal's own margin for this grid, 0: the rule alone."""
    rows, cols = blocked.shape
    e = touch_margin(cols, rows) if margin is None else margin
    for c, r in segment_cells(a, b, e):
        if not (0 <= c < cols and 0 <= r < rows) or blocked[r, c]:
            return False
    return True


def segment_free_sampled(is_free, a, b, spacing: float) -> bool:
    """Independent re-check: points at `spacing` along a-b, both ends."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    n = max(1, math.ceil(np.linalg.norm(b - a) / spacing))
    t = np.arange(n + 1) / n
    pts = a + (b - a) * t[:, None]
    pts[-1] = b
    return bool(np.all(is_free(pts)))


def grid_point_free(blocked: np.ndarray, p) -> bool:
    x, y = p
    if not (x >= 0 and y >= 0):
        return False
    c, r = math.floor(x), math.floor(y)
    return c < blocked.shape[1] and r < blocked.shape[0] and not blocked[r, c]


# ---------------------------------------------------------------- the planners
# One plain function per sampler and per family, looked up by the names the library's
# registries use, so every registered planner built from them is covered.
def nearest(nodes, q) -> int:
    best, bestd = -1, math.inf
    for i, n in enumerate(nodes):
        dd = sum((u - v) ** 2 for u, v in zip(n, q, strict=True))
        if dd < bestd:
            best, bestd = i, dd
    return best


def dist2(a, b) -> float:
    return sum((u - v) ** 2 for u, v in zip(a, b, strict=True))


class GridWorld:
    """A grid map (cell size 1, origin 0) with exact motion checks."""

    def __init__(self, blocked: np.ndarray) -> None:
        self.blocked = blocked
        rows, cols = blocked.shape
        self.lo, self.hi = [0.0, 0.0], [float(cols), float(rows)]

    def free(self, p) -> bool:
        return grid_point_free(self.blocked, p)

    def motion_free(self, a, b) -> bool:
        return segment_free_exact(self.blocked, a, b)

    def random_state(self, rng: Xoshiro):
        while True:
            p = [self.lo[j] + (self.hi[j] - self.lo[j]) * rng.double() for j in range(2)]
            if self.free(p):
                return p


# A reference sampler: f(k, world, nodes, goal, near_goal, rng, params, data) ->
# (target or None to fall back to the last slot, outcome name, info)
def ref_uniform(k, world, nodes, goal, near_goal, rng, p, data):
    return world.random_state(rng), "uniform", (-1, -1)


def ref_goal(k, world, nodes, goal, near_goal, rng, p, data):
    return list(goal), "goal", (-1, -1)


def ref_goal_zoom(k, world, nodes, goal, near_goal, rng, p, data):
    zp = p["zoom_goal_prob"]
    if zp > 0 and rng.double() < zp:
        return list(goal), "goal", (near_goal, -1)
    h = max(abs(g - v) for g, v in zip(goal, nodes[near_goal], strict=True))
    for _ in range(p["zoom_attempts"]):
        q = [g - h + 2.0 * h * rng.double() for g in goal]
        inside = all(world.lo[j] <= q[j] <= world.hi[j] for j in range(len(q)))
        if inside and world.free(q):
            return q, "zoom", (near_goal, -1)
    return None, "zoom_fallback", (near_goal, -1)


def ref_narrow_cluster(k, world, nodes, goal, near_goal, rng, p, data):
    n, sigma = p["cluster_size"], p["sigma"]
    for _ in range(p["narrow_attempts"]):
        x = world.random_state(rng)
        sm = SplitMix(rng.next_u64())
        bad = sum(not world.free(ball_point(sm, x, p["radius"])) for _ in range(n))
        if bad > sigma * n:
            return x, "narrow", (bad, n)
    return x, "narrow_miss", (bad, n)


def ref_narrow_map(k, world, nodes, goal, near_goal, rng, p, data):
    if len(data) == 0:
        return None, "narrow_miss", (-1, -1)
    idx = int(data[rng.below(len(data))])
    r, c = divmod(idx, world.blocked.shape[1])
    return [c + rng.double(), r + rng.double()], "narrow", (-1, -1)


def normal(rng: Xoshiro) -> float:
    """Box-Muller, one of the pair (the kernels' next_normal)."""
    u1 = 1.0 - rng.double()
    u2 = rng.double()
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


def uniform_in_bounds(world, rng: Xoshiro):
    return [world.lo[j] + (world.hi[j] - world.lo[j]) * rng.double() for j in range(len(world.lo))]


def ref_bridge(k, world, nodes, goal, near_goal, rng, p, data):
    """Hsu et al. 2003: q1 and q2 ~ N(q1, sigma^2 I) infeasible, the midpoint free."""
    s = p["bridge_sigma"]
    for a in range(p["bridge_attempts"]):
        q1 = uniform_in_bounds(world, rng)
        if world.free(q1):
            continue
        q2 = [v + s * normal(rng) for v in q1]
        if world.free(q2):
            continue
        m = [0.5 * (u + v) for u, v in zip(q1, q2, strict=True)]
        if world.free(m):
            return m, "bridge", (a + 1, -1)
    return None, "bridge_miss", (p["bridge_attempts"], -1)


def ref_gaussian(k, world, nodes, goal, near_goal, rng, p, data):
    """Boor et al. 1999: of q1 uniform and q2 ~ N(q1, sigma^2 I), the free one when
    exactly one is free."""
    s = p["gaussian_sigma"]
    for a in range(p["gaussian_attempts"]):
        q1 = uniform_in_bounds(world, rng)
        q2 = [v + s * normal(rng) for v in q1]
        f1, f2 = world.free(q1), world.free(q2)
        if f1 != f2:
            return (q1 if f1 else q2), "gaussian", (a + 1, 1 if f1 else 2)
    return None, "gaussian_miss", (p["gaussian_attempts"], -1)


def ref_obstacle_based(k, world, nodes, goal, near_goal, rng, p, data):
    """OMPL's ObstacleBasedValidStateSampler: an infeasible point, then a free one, then
    the last free point walking from the free one toward the infeasible one."""
    n_att = p["obstacle_attempts"]
    bad = good = None
    for _ in range(n_att):
        q = uniform_in_bounds(world, rng)
        if not world.free(q):
            bad = q
            break
    if bad is not None:
        for _ in range(n_att):
            q = uniform_in_bounds(world, rng)
            if world.free(q):
                good = q
                break
    if good is None:
        return None, "obstacle_miss", (-1, -1)
    ext = 0.0
    length = 0.0
    for j in range(len(good)):
        ext += (world.hi[j] - world.lo[j]) ** 2
        length += (bad[j] - good[j]) ** 2
    n = math.ceil(math.sqrt(length) / (p["obstacle_resolution"] * math.sqrt(ext)))
    out, last = list(good), 0
    for i in range(1, n):
        f = i / n
        q = [g + (b - g) * f for g, b in zip(good, bad, strict=True)]
        if not world.free(q):
            break
        out, last = q, i
    return out, "obstacle", (last, n)


def ref_goal_zoom_msl(k, world, nodes, goal, near_goal, rng, p, data):
    """MSL's RRTGoalZoom::ChooseState: one draw picks goal, zoom box or uniform."""
    rv = rng.double()
    if rv < p["msl_goal_prob"]:
        return list(goal), "goal", (near_goal, -1)
    if rv < p["msl_goal_prob"] + p["msl_zoom_prob"]:
        h = max(abs(g - v) for g, v in zip(goal, nodes[near_goal], strict=True))
        zf = p["msl_zoom_factor"]
        z = [world.lo[j] + goal[j] - h + 2.0 * rng.double() * zf * h for j in range(len(goal))]
        return z, "zoom", (near_goal, -1)
    return world.random_state(rng), "uniform", (near_goal, -1)


def ref_bridge_map(k, world, nodes, goal, near_goal, rng, p, data):
    if len(data) == 0:
        return None, "bridge_miss", (-1, -1)
    idx = int(data[rng.below(len(data))])
    r, c = divmod(idx, world.blocked.shape[1])
    return [c + rng.double(), r + rng.double()], "bridge", (idx, -1)


def bridge_cells_brute(blocked: np.ndarray, reach: float) -> set[tuple[int, int]]:
    """(row, col) of every free cell whose centre is the midpoint of two blocked (or
    outside) cell centres at most `reach` cells from it: a scan over all offsets."""
    rows, cols = blocked.shape

    def bad(r, c):
        return not (0 <= r < rows and 0 <= c < cols) or bool(blocked[r, c])

    R = int(reach)
    out = set()
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c]:
                continue
            if any(
                bad(r + dy, c + dx) and bad(r - dy, c - dx)
                for dy in range(-R, R + 1)
                for dx in range(-R, R + 1)
                if 0 < dx * dx + dy * dy <= reach * reach
            ):
                out.add((r, c))
    return out


def ref_informed(k, world, nodes, goal, near_goal, rng, p, data):
    """Informed RRT*'s draw (samplers/informed.py) on a 2-D grid toward a goal point:
    uniform before the family's first solution (``world.best``), then uniform in the
    prolate hyperspheroid (foci start and goal, diameter the best cost) and the box."""
    c = getattr(world, "best", math.inf) + 0.0
    if not c < math.inf:
        return world.random_state(rng), "uniform", (-1, -1)
    d = len(goal)
    start = nodes[0]
    c_min = math.sqrt(dist2(start, goal))
    if not c > c_min:
        return world.random_state(rng), "informed_miss", (-1, -1)
    r1 = 0.5 * c
    r2 = 0.5 * math.sqrt(c * c - c_min * c_min)
    v_box = 1.0
    for j in range(d):
        v_box *= world.hi[j] - world.lo[j]
    box = math.pi * r1 * r2 >= v_box  # the unit disc's area times the half-axes
    for attempt in range(p["informed_attempts"]):
        if box:
            out = uniform_in_bounds(world, rng)
            inside = math.sqrt(dist2(start, out)) + math.sqrt(dist2(out, goal)) <= c
        else:
            z = [0.0] * d
            s = 0.0
            while s == 0.0:
                s = 0.0
                for j in range(d):
                    z[j] = normal(rng)
                    s += z[j] * z[j]
            f = math.pow(rng.double(), 1.0 / d) / math.sqrt(s)
            z = [v * f for v in z]
            t = 0.0
            for j in range(d):
                t += z[j] * ((goal[j] - start[j]) / c_min)
            out = [0.0] * d
            for j in range(d):
                a = (goal[j] - start[j]) / c_min
                out[j] = 0.5 * (start[j] + goal[j]) + r1 * t * a + r2 * (z[j] - t * a)
            inside = all(world.lo[j] <= out[j] <= world.hi[j] for j in range(d))
        if inside and world.free(out):
            return out, "informed", (attempt, int(box))
    return world.random_state(rng), "informed_miss", (-1, -1)


SAMPLERS = {
    "uniform": ref_uniform,
    "goal": ref_goal,
    "goal-zoom": ref_goal_zoom,
    "narrow-cluster": ref_narrow_cluster,
    "narrow-map": ref_narrow_map,
    "bridge": ref_bridge,
    "gaussian": ref_gaussian,
    "obstacle-based": ref_obstacle_based,
    "goal-zoom-msl": ref_goal_zoom_msl,
    "bridge-map": ref_bridge_map,
    "informed": ref_informed,
}


def draw_target(world, slots, refs, k, nodes, goal, near_goal, rng, params, data):
    """(target, slot index, outcome name) as the schedule picks it (schedule.py)."""
    for i, (slot, _) in enumerate(slots):
        if slot.every is not None:
            take = k % params[slot.every] == 0
        elif slot.prob_param is not None:
            take = params[slot.prob_param] > 0 and rng.double() < params[slot.prob_param]
        else:
            take = True
        if take:
            t, name, _ = refs[i](k, world, nodes, goal, near_goal, rng, params, data[i])
            if t is None:
                t, _, _ = refs[-1](k, world, nodes, goal, near_goal, rng, params, data[-1])
            return t, i, name
    raise AssertionError("the last slot always takes")


def extend(world, nodes, parents, near, target, step, goal, best):
    """EXTEND from node `near`; returns (reached, new best node nearest the goal)."""
    dd = dist2(nodes[near], target)
    if dd == 0:
        return False, best, False
    if dd <= step * step:
        new, reached = list(target), True
    else:
        f = step / math.sqrt(dd)
        new = [nodes[near][j] + (target[j] - nodes[near][j]) * f for j in range(len(target))]
        reached = False
    if not world.motion_free(nodes[near], new):
        return False, best, False
    nodes.append(new)
    parents.append(near)
    if dist2(new, goal) < dist2(nodes[best], goal):
        best = len(nodes) - 1
    return reached, best, True


def family_rrt(world, start, goal, params, rng, slots, refs, data):
    """The rrt family (SPEC section 2): returns (nodes, parents, iterations, success, kinds)."""
    step = params["step"]
    nodes = [list(map(float, start))]
    parents = [-1]
    kinds = []
    best = 0
    if dist2(start, goal) == 0:
        return np.array(nodes), np.array(parents), 0, True, kinds
    k = 0
    while k < params["max_iterations"]:
        k += 1
        target, _, kind = draw_target(world, slots, refs, k, nodes, goal, best, rng, params, data)
        kinds.append(kind)
        _, best, _ = extend(world, nodes, parents, nearest(nodes, target), target, step, goal, best)
        if dist2(nodes[best], goal) == 0:  # a node on the goal: success
            return np.array(nodes), np.array(parents), k, True, kinds
        if dist2(nodes[best], goal) <= step * step:
            reached, best, _ = extend(world, nodes, parents, best, list(goal), step, goal, best)
            if reached:
                return np.array(nodes), np.array(parents), k, True, kinds
    return np.array(nodes), np.array(parents), k, False, kinds


def family_dd(world, start, goal, params, rng, slots, refs, data):
    """The rrt-dd family (dynamic domains, Yershova et al. 2005): as family_rrt, with a
    target farther than r(nearest node) rejected; r is infinite for a new node and set to
    dd_radius_steps x step when an EXTEND from the node adds nothing."""
    step = params["step"]
    big_r = params["dd_radius_steps"] * step
    nodes = [list(map(float, start))]
    parents = [-1]
    radius = [math.inf]
    kinds = []
    best = 0
    if dist2(start, goal) == 0:
        return np.array(nodes), np.array(parents), 0, True, kinds
    k = 0
    while k < params["max_iterations"]:
        k += 1
        target, _, kind = draw_target(world, slots, refs, k, nodes, goal, best, rng, params, data)
        kinds.append(kind)
        near = nearest(nodes, target)
        if math.sqrt(dist2(nodes[near], target)) <= radius[near]:
            _, best, added = extend(world, nodes, parents, near, target, step, goal, best)
            if added:
                radius.append(math.inf)
            else:
                radius[near] = big_r
        if dist2(nodes[best], goal) == 0:
            return np.array(nodes), np.array(parents), k, True, kinds
        if dist2(nodes[best], goal) <= step * step:
            reached, best, added = extend(world, nodes, parents, best, list(goal), step, goal, best)
            if added:
                radius.append(math.inf)
            if reached:
                return np.array(nodes), np.array(parents), k, True, kinds
    return np.array(nodes), np.array(parents), k, False, kinds


class _Tree:
    """One tree of family_connect: nodes, parents, the node nearest `aim` (the other
    tree's root), and its capacity."""

    def __init__(self, root, aim, cap, min_step=0.0) -> None:
        self.nodes = [list(map(float, root))]
        self.parents = [-1]
        self.aim = list(aim)
        self.best = 0
        self.cap = cap
        self.min_step = min_step

    def extend_halving(self, world, near, target, step):
        """The step rule (families/connect.py): after a Trapped EXTEND, retry at half of
        min(step, distance), halving while at least min_step: the new index or -1."""
        if self.min_step <= 0:
            return -1
        s = 0.5 * min(step, math.sqrt(dist2(self.nodes[near], target)))
        while s >= self.min_step:
            _, i = self.extend_from(world, near, target, s)
            if i >= 0:
                return i
            s *= 0.5
        return -1

    def extend_from(self, world, near, target, step):
        """EXTEND from `near`: (reached, index of the new node or -1)."""
        if len(self.nodes) >= self.cap:
            return False, -1
        reached, self.best, added = extend(
            world, self.nodes, self.parents, near, target, step, self.aim, self.best
        )
        return reached, (len(self.nodes) - 1 if added else -1)

    def connect(self, world, target, step):
        """CONNECT: (reached, index of the node on `target` or -1)."""
        near = nearest(self.nodes, target)
        if dist2(self.nodes[near], target) == 0:
            return True, near
        while True:
            reached, i = self.extend_from(world, near, target, step)
            if i < 0:
                return False, -1
            if reached:
                return True, i
            near = nearest(self.nodes, target)


def _two_tree(family, grow, world, start, goal, params, rng, slots, refs, data):
    """A two-tree family (rrt-connect's loop, `family` its registry name): each iteration
    draws tree A's target, ``grow(world, A, target, step)`` gives A's new nodes, and tree
    B CONNECTs toward each in turn; A and B swap. Returns (nodes, parents, iterations,
    success, kinds, nodes2, parents2, path); the path runs start ... joint ... goal, or
    is empty."""
    import ncrrt

    step = params["step"]
    cap = ncrrt.get_family(family).capacity(params)
    ts = _Tree(start, goal, cap, params.get("min_step", 0.0))
    tg = _Tree(goal, start, cap, params.get("min_step", 0.0))
    kinds = []

    def done(k, success, a=-1, b=-1):
        path = []
        if success:
            i = a
            while i >= 0:
                path.insert(0, ts.nodes[i])
                i = ts.parents[i]
            i = tg.parents[b]
            while i >= 0:
                path.append(tg.nodes[i])
                i = tg.parents[i]
        return (
            np.array(ts.nodes),
            np.array(ts.parents),
            k,
            success,
            kinds,
            np.array(tg.nodes),
            np.array(tg.parents),
            np.array(path).reshape(-1, len(start)),
        )

    if dist2(start, goal) == 0:
        return done(0, True, 0, 0)
    ta, tb = ts, tg
    k = 0
    while k < params["max_iterations"]:
        k += 1
        target, _, kind = draw_target(
            world, slots, refs, k, ta.nodes, ta.aim, ta.best, rng, params, data
        )
        kinds.append(kind)
        for i in grow(world, ta, target, step):
            reached, m = tb.connect(world, list(ta.nodes[i]), step)
            if reached:
                return done(k, True, i, m) if ta is ts else done(k, True, m, i)
        ta, tb = tb, ta
    return done(k, False)


def _connect_grow(world, tree, target, step):
    """rrt-connect's EXTEND toward the target (with the step rule): the new node, if any."""
    near = nearest(tree.nodes, target)
    _, i = tree.extend_from(world, near, target, step)
    if i < 0:
        i = tree.extend_halving(world, near, target, step)
    return [i] if i >= 0 else []


def family_connect(world, start, goal, params, rng, slots, refs, data):
    """The rrt-connect family (Kuffner and LaValle 2000); returns as `_two_tree`."""
    return _two_tree(
        "rrt-connect", _connect_grow, world, start, goal, params, rng, slots, refs, data
    )


def _star_insert(world, tree, target, step, goal, gamma, k_rrt, mode):
    """One RRT* insertion (families/rrt_star.py) into `tree` = dict of nodes, parents,
    cost, best; returns the new index or -1."""
    nodes, parents, cost = tree["nodes"], tree["parents"], tree["cost"]
    d = len(target)
    x_near = nearest(nodes, target)
    src = nodes[x_near]
    dd = dist2(src, target)
    if dd == 0:
        return -1
    if dd <= step * step:
        new = list(target)
    else:
        f = step / math.sqrt(dd)
        new = [src[j] + (target[j] - src[j]) * f for j in range(d)]
    if not world.motion_free(src, new):
        return -1
    n = len(nodes)
    if mode == "radius":
        r = min(gamma * (math.log(n) / n) ** (1.0 / d), step)
        near = [i for i in range(n) if dist2(nodes[i], new) <= r * r]
    else:
        kk = max(1, math.ceil(k_rrt * math.log(n)))
        near = sorted(sorted(range(n), key=lambda i: (dist2(nodes[i], new), i))[:kk])
    parent = x_near
    c_min = cost[x_near] + math.sqrt(dist2(nodes[x_near], new))
    for x in near:
        if x == x_near:
            continue
        c = cost[x] + math.sqrt(dist2(nodes[x], new))
        if c < c_min and world.motion_free(nodes[x], new):
            c_min, parent = c, x
    nodes.append(new)
    parents.append(parent)
    cost.append(c_min)
    i = len(nodes) - 1
    if dist2(new, goal) < dist2(nodes[tree["best"]], goal):
        tree["best"] = i
    for x in near:
        if x == parent:
            continue
        c = c_min + math.sqrt(dist2(nodes[i], nodes[x]))
        if c < cost[x] and world.motion_free(nodes[i], nodes[x]):
            parents[x] = i
            cost[x] = c
            todo = [x]  # the subtree's costs, parents before children
            while todo:
                u = todo.pop()
                for v in range(len(nodes)):
                    if parents[v] == u:
                        cost[v] = cost[u] + math.sqrt(dist2(nodes[u], nodes[v]))
                        todo.append(v)
    return i


def family_rrt_star(world, start, goal, params, rng, slots, refs, data):
    """The rrt-star family (Karaman and Frazzoli 2011, as families/rrt_star.py documents
    it): returns (nodes, parents, iterations, success, kinds)."""
    step = params["step"]
    d = len(start)
    gamma, k_rrt, mode = params["gamma"], params["k_rrt"], params["rewire"]
    if gamma == 0.0:
        free = float(np.count_nonzero(~world.blocked)) * 1.0 * 1.0
        zeta = math.pi  # the unit disc: reference worlds are 2-D grids
        gamma = 1.1 * (2.0 * (1.0 + 1.0 / d)) ** (1.0 / d) * (free / zeta) ** (1.0 / d)
    if k_rrt == 0.0:
        k_rrt = 1.1 * math.e * (1.0 + 1.0 / d)
    tree = {"nodes": [list(map(float, start))], "parents": [-1], "cost": [0.0], "best": 0}
    goals = [0] if dist2(start, goal) == 0 else []
    kinds = []
    best, best_node = math.inf, -1
    k = 0
    while True:
        for g in goals:
            if tree["cost"][g] < best:
                best, best_node = tree["cost"][g], g
        world.best = best  # what the family publishes to its samplers
        if best == 0.0 or best < params["cost_threshold"] or k >= params["max_iterations"]:
            break
        k += 1
        nodes = tree["nodes"]
        target, _, kind = draw_target(
            world, slots, refs, k, nodes, goal, tree["best"], rng, params, data
        )
        kinds.append(kind)
        i = _star_insert(world, tree, target, step, goal, gamma, k_rrt, mode)
        if i >= 0 and dist2(tree["nodes"][i], goal) == 0:
            goals.append(i)
        gd = dist2(tree["nodes"][tree["best"]], goal)
        if 0 < gd <= step * step:
            i = _star_insert(world, tree, list(goal), step, goal, gamma, k_rrt, mode)
            if i >= 0 and dist2(tree["nodes"][i], goal) == 0:
                goals.append(i)
    return np.array(tree["nodes"]), np.array(tree["parents"]), k, best_node >= 0, kinds


def _blossom(world, tree, near, step):
    """The blossom of node `near` (families/blossom_connect.py, 2-D grids): one `step`
    along each of the 8 neighbourhood directions in base-3 order, kept when inside the
    bounds, not regressing (its nearest node is `near`) and free."""
    src = list(tree.nodes[near])
    for r in range(9):
        u = [float((r // 3**j) % 3 - 1) for j in range(2)]
        norm2 = u[0] * u[0] + u[1] * u[1]
        if norm2 == 0:
            continue
        f = step / math.sqrt(norm2)
        p = [src[j] + f * u[j] for j in range(2)]
        if any(p[j] < world.lo[j] or p[j] > world.hi[j] for j in range(2)):
            continue
        if nearest(tree.nodes, p) != near or not world.motion_free(src, p):
            continue
        if len(tree.nodes) >= tree.cap:
            return
        tree.nodes.append(p)
        tree.parents.append(near)
        if dist2(p, tree.aim) < dist2(tree.nodes[tree.best], tree.aim):
            tree.best = len(tree.nodes) - 1


def _blossom_grow(world, tree, target, step):
    """rrt-connect's EXTEND, then the blossom of its q_near: every node gained."""
    n0 = len(tree.nodes)
    near = nearest(tree.nodes, target)
    _, i = tree.extend_from(world, near, target, step)
    if i < 0:
        tree.extend_halving(world, near, target, step)
    _blossom(world, tree, near, step)
    return range(n0, len(tree.nodes))


def family_blossom_connect(world, start, goal, params, rng, slots, refs, data):
    """The rrt-blossom-connect family (RRT-Blossom, Kalisiak and van de Panne 2006, in
    RRT-Connect): rrt-connect's EXTEND, then the blossom of its q_near, then a CONNECT of
    the other tree toward every node gained. Returns as `_two_tree`."""
    return _two_tree(
        "rrt-blossom-connect", _blossom_grow, world, start, goal, params, rng, slots, refs, data
    )


FAMILIES = {
    "rrt": family_rrt,
    "rrt-dd": family_dd,
    "rrt-connect": family_connect,
    "rrt-star": family_rrt_star,
    "rrt-blossom-connect": family_blossom_connect,
}


def reference_plan(blocked, start, goal, planner, seed, params):
    """The plain Python run of `planner` (an `ncrrt.Planner`) on a grid (cell size 1):
    (nodes, parents, iterations, success, kinds). Seeds with numpy's own SeedSequence."""
    import ncrrt

    world = GridWorld(np.asarray(blocked, dtype=bool))
    state = np.random.SeedSequence(seed).generate_state(4, dtype=np.uint64)
    rng = Xoshiro(state)
    slots = planner.slots(params)
    refs = [SAMPLERS[s.name] for _, s in slots]
    space = ncrrt.GridMap(world.blocked)
    data = [s.prepare(space, params) if s.prepare else [] for _, s in slots]
    fam = FAMILIES[planner.family.name]
    return fam(world, list(start), list(goal), params, rng, slots, refs, data)
