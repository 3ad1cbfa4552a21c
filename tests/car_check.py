"""An independent check of car paths, in plain Python and numpy.

It shares nothing with the planners' certified check but the definition of an edge (the
cheapest curve between consecutive configurations, `ncrrt.curves`, itself tested against
OMPL): poses are integrated here from the curve's word and segment lengths, the
footprint is placed at each pose sampled at 1/10 of a cell along the curve, and every
cell its closed polygon meets is looked up (vertex in cell, cell corner in polygon,
edge crossing edge), the outside of the map counting as blocked.
"""

from __future__ import annotations

import math

import numpy as np


def curve_poses(start, word: str, segments, r: float, spacing: float) -> np.ndarray:
    """Poses (x, y, heading) along a curve at arc-length spacing <= `spacing`, both ends
    and every segment junction included, integrated from the segments."""
    x, y, th = (float(v) for v in start)
    out = [(x, y, th)]
    for letter, seg in zip(word, segments, strict=True):
        if seg == 0.0:
            continue
        k = {"L": 1.0, "S": 0.0, "R": -1.0}[letter]
        g = 1.0 if seg > 0 else -1.0
        n = max(1, math.ceil(abs(seg) / spacing))
        for i in range(1, n + 1):
            a = g * abs(seg) * i / n
            if k == 0.0:
                out.append((x + a * math.cos(th), y + a * math.sin(th), th))
            else:
                t1 = th + k * a / r
                out.append(
                    (
                        x + r * k * (math.sin(t1) - math.sin(th)),
                        y - r * k * (math.cos(t1) - math.cos(th)),
                        t1,
                    )
                )
        x, y, th = out[-1]
    return np.array(out)


def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def _segments_meet(p, q, a, b) -> np.ndarray:
    """For closed segments p-q (arrays (m, 2)) and a-b (arrays (m, 2)): do they meet."""
    o1 = _orient(p[:, 0], p[:, 1], q[:, 0], q[:, 1], a[:, 0], a[:, 1])
    o2 = _orient(p[:, 0], p[:, 1], q[:, 0], q[:, 1], b[:, 0], b[:, 1])
    o3 = _orient(a[:, 0], a[:, 1], b[:, 0], b[:, 1], p[:, 0], p[:, 1])
    o4 = _orient(a[:, 0], a[:, 1], b[:, 0], b[:, 1], q[:, 0], q[:, 1])
    cross = (o1 * o2 < 0) & (o3 * o4 < 0)

    def on(u, v, w, o):
        return (
            (o == 0)
            & (np.minimum(u[:, 0], v[:, 0]) <= w[:, 0])
            & (w[:, 0] <= np.maximum(u[:, 0], v[:, 0]))
            & (np.minimum(u[:, 1], v[:, 1]) <= w[:, 1])
            & (w[:, 1] <= np.maximum(u[:, 1], v[:, 1]))
        )

    return cross | on(p, q, a, o1) | on(p, q, b, o2) | on(a, b, p, o3) | on(a, b, q, o4)


def _inside(poly: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Crossing-number test of points (m, 2) against a polygon (n, 2)."""
    x, y = pts[:, 0][:, None], pts[:, 1][:, None]
    x0, y0 = poly[:, 0][None, :], poly[:, 1][None, :]
    x1, y1 = np.roll(poly[:, 0], -1)[None, :], np.roll(poly[:, 1], -1)[None, :]
    straddle = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return (straddle & (x < xc)).sum(axis=1) % 2 == 1


def footprint_hits(poly: np.ndarray, blocked: np.ndarray) -> bool:
    """True when the closed polygon `poly` (cell units) meets a blocked cell or leaves
    the map [0, cols] x [0, rows] (touching its border counts)."""
    rows, cols = blocked.shape
    lo = poly.min(axis=0)
    hi = poly.max(axis=0)
    if lo[0] <= 0 or lo[1] <= 0 or hi[0] >= cols or hi[1] >= rows:
        return True
    c0, c1 = max(0, math.ceil(lo[0]) - 1), min(cols - 1, math.floor(hi[0]))
    r0, r1 = max(0, math.ceil(lo[1]) - 1), min(rows - 1, math.floor(hi[1]))
    rr, cc = np.nonzero(blocked[r0 : r1 + 1, c0 : c1 + 1])
    if len(rr) == 0:
        return False
    rr = rr + r0
    cc = cc + c0
    # a vertex in a closed cell
    for v in poly:
        if np.any((cc <= v[0]) & (v[0] <= cc + 1) & (rr <= v[1]) & (v[1] <= rr + 1)):
            return True
    # a cell corner inside the polygon
    corners = np.stack([cc, rr], axis=1).astype(float)
    if np.any(_inside(poly, corners)):
        return True
    # an edge of the polygon meeting an edge of a cell
    m = len(rr)
    sq = [
        (np.stack([cc, rr], 1), np.stack([cc + 1, rr], 1)),
        (np.stack([cc + 1, rr], 1), np.stack([cc + 1, rr + 1], 1)),
        (np.stack([cc + 1, rr + 1], 1), np.stack([cc, rr + 1], 1)),
        (np.stack([cc, rr + 1], 1), np.stack([cc, rr], 1)),
    ]
    for i in range(len(poly)):
        p = np.repeat(poly[i][None, :], m, axis=0)
        q = np.repeat(poly[(i + 1) % len(poly)][None, :], m, axis=0)
        for a, b in sq:
            if np.any(_segments_meet(p, q, a.astype(float), b.astype(float))):
                return True
    return False


def outline(footprint: np.ndarray, pose) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.stack(
        [
            pose[0] + c * footprint[:, 0] - s * footprint[:, 1],
            pose[1] + s * footprint[:, 0] + c * footprint[:, 1],
        ],
        axis=1,
    )


def path_problems(space, path, fraction: float = 0.1) -> list[str]:
    """What is wrong with a car `path` on `space`: empty when its curves join up and the
    footprint, sampled every `fraction` of a cell along them, meets no blocked cell."""
    g = space.map
    cell = float(g.cell_size)
    org = np.asarray(g.origin, dtype=float)
    blocked = np.asarray(g.blocked, dtype=bool)
    fp = np.asarray(space.footprint, dtype=float)
    bad = []
    path = np.asarray(path, dtype=float)
    for i in range(len(path) - 1):
        c = space.curve(path[i], path[i + 1])
        poses = curve_poses(path[i], c.word, c.segments, space.turning_radius, fraction * cell)
        end = poses[-1]
        dth = (end[2] - path[i + 1][2] + math.pi) % (2 * math.pi) - math.pi
        if math.hypot(end[0] - path[i + 1][0], end[1] - path[i + 1][1]) > 1e-6 or abs(dth) > 1e-6:
            bad.append(f"edge {i}: the curve ends at {end}, not at {path[i + 1]}")
        for q in poses:
            poly = (outline(fp, q) - org) / cell
            if footprint_hits(poly, blocked):
                bad.append(f"edge {i}: the footprint at {q} meets a blocked cell")
                break
    return bad
