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
def segment_cells(a, b) -> set[tuple[int, int]]:
    """Every cell (col, row) holding a point of segment a-b (half-open cells), plus all
    four cells touching any cell corner on the segment when it moves along both axes
    (SPEC section 1). Exact: coordinates are turned into Fractions."""
    x0, y0, x1, y1 = (Fraction(v) for v in (*a, *b))
    dx, dy = x1 - x0, y1 - y0
    ts = {Fraction(0), Fraction(1)}
    for p0, dp in ((x0, dx), (y0, dy)):
        if dp != 0:
            lo, hi = sorted((p0, p0 + dp))
            for g in range(math.ceil(lo), math.floor(hi) + 1):
                t = (g - p0) / dp
                if 0 <= t <= 1:
                    ts.add(t)
    ts = sorted(ts)
    probe = list(ts) + [(ts[i] + ts[i + 1]) / 2 for i in range(len(ts) - 1)]
    cells = set()
    for t in probe:
        x, y = x0 + dx * t, y0 + dy * t
        cells.add((math.floor(x), math.floor(y)))
        if dx != 0 and dy != 0 and x.denominator == 1 and y.denominator == 1:
            for cc in (int(x) - 1, int(x)):
                for rr in (int(y) - 1, int(y)):
                    cells.add((cc, rr))
    return cells


def segment_free_exact(blocked: np.ndarray, a, b) -> bool:
    rows, cols = blocked.shape
    for c, r in segment_cells(a, b):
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


# ---------------------------------------------------------------- the loop
def nearest(nodes, q) -> int:
    best, bestd = -1, math.inf
    for i, n in enumerate(nodes):
        dd = sum((u - v) ** 2 for u, v in zip(n, q, strict=True))
        if dd < bestd:
            best, bestd = i, dd
    return best


def grow_grid(
    blocked, start, goal, params, state, *, goal_draw="none", special=None, narrow_cells=None
):
    """The RRT loop on a grid map (cell size 1, origin 0), in plain Python.

    Returns (nodes, parents, iterations, success, kinds).
    """
    rng = Xoshiro(state)
    rows, cols = blocked.shape
    lo, hi = [0.0, 0.0], [float(cols), float(rows)]
    step = params["step"]
    K = params["max_iterations"]
    goal_bias = params.get("goal_bias", 0.0)
    alpha = params.get("alpha", 0)
    nodes = [list(map(float, start))]
    parents = [-1]
    kinds = []

    def free(p):
        return grid_point_free(blocked, p)

    def random_state():
        while True:
            p = [lo[j] + (hi[j] - lo[j]) * rng.double() for j in range(2)]
            if free(p):
                return p

    def dist2(a, b):
        return sum((u - v) ** 2 for u, v in zip(a, b, strict=True))

    best_goal = 0
    success = False
    k = 0
    while k < K:
        k += 1
        kind = "uniform"
        target = None
        if special is not None and alpha > 0 and k % alpha == 0:
            if special == "cluster":
                n = params["cluster_size"]
                sigma = params["sigma"]
                kind = "narrow_miss"
                for _ in range(params["narrow_attempts"]):
                    target = random_state()
                    sm = SplitMix(rng.next_u64())
                    bad = sum(not free(ball_point(sm, target, params["radius"])) for _ in range(n))
                    if bad > sigma * n:
                        kind = "narrow"
                        break
            else:  # map
                if len(narrow_cells):
                    idx = int(narrow_cells[rng.below(len(narrow_cells))])
                    r, c = divmod(idx, cols)
                    target = [c + rng.double(), r + rng.double()]
                    kind = "narrow"
                else:
                    kind = "narrow_miss"
        elif goal_bias > 0 and rng.double() < goal_bias:
            if goal_draw == "zoom":
                zp = params.get("zoom_goal_prob", 0.0)
                if zp > 0 and rng.double() < zp:
                    target, kind = list(goal), "goal"
                else:
                    near = nodes[best_goal]
                    h = max(abs(g - v) for g, v in zip(goal, near, strict=True))
                    kind = "zoom_fallback"
                    for _ in range(params["zoom_attempts"]):
                        p = [g - h + 2.0 * h * rng.double() for g in goal]
                        inside = all(lo[j] <= p[j] <= hi[j] for j in range(2))
                        if inside and free(p):
                            target, kind = p, "zoom"
                            break
            else:
                target, kind = list(goal), "goal"
        if target is None:
            target = random_state()
        kinds.append(kind)
        for phase in (0, 1):
            if phase == 1:
                if dist2(nodes[best_goal], goal) > step * step:
                    break
                target = list(goal)
            near = nearest(nodes, target) if phase == 0 else best_goal
            dd = dist2(nodes[near], target)
            if dd == 0:
                continue
            if dd <= step * step:
                new, reached = list(target), True
            else:
                f = step / math.sqrt(dd)
                new = [nodes[near][j] + (target[j] - nodes[near][j]) * f for j in range(2)]
                reached = False
            if not segment_free_exact(blocked, nodes[near], new):
                continue
            nodes.append(new)
            parents.append(near)
            if dist2(new, goal) < dist2(nodes[best_goal], goal):
                best_goal = len(nodes) - 1
            if phase == 1 and reached:
                success = True
        if success:
            break
    return np.array(nodes), np.array(parents), k, success, kinds
