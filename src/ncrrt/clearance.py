"""Distances to obstacles on a grid: inflating obstacles by a robot's radius, and the
clearance of a path. Obstacle cells are closed squares; outside the map is an obstacle.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError

#: Up to this radius (in cells) the inflation runs as row distances plus one pass per
#: row offset; above it, as one scipy.ndimage.distance_transform_edt. Both are exact and
#: give the same cells (tested); the first is several times faster for small radii.
_ROW_PASS_MAX = 16


def inflate_blocked(blocked: np.ndarray, r: float) -> np.ndarray:
    """Cells closer than `r` (in cells) to an obstacle cell or to the outside.

    Cell c is blocked in the result when the distance between its closed square and the
    closed square of some blocked cell (or of a cell outside the grid) is less than `r`.
    Between cells at offset (di, dj) that distance is hypot(max(|di| - 1, 0),
    max(|dj| - 1, 0)), which is the centre-to-centre distance from c to the 3 x 3
    dilation of the obstacles; so the result is a Euclidean distance transform of that
    dilation, thresholded at `r`. r = 0 returns a copy.
    """
    b = np.asarray(blocked, dtype=bool)
    if r <= 0:
        return b.copy()
    from scipy import ndimage

    p = np.pad(b, 1, constant_values=True)  # the outside ring
    rows = p[:-2] | p[1:-1] | p[2:]
    dil = rows[:, :-2] | rows[:, 1:-1] | rows[:, 2:]  # the 3 x 3 dilation, cropped
    if math.ceil(r) <= _ROW_PASS_MAX:
        return _within_rows(dil, r)
    return ndimage.distance_transform_edt(~dil) < r


def _within_rows(d: np.ndarray, r: float) -> np.ndarray:
    """Cells whose centre is at Euclidean distance < r from some True cell of `d`
    (centre to centre): the distance along each row to the nearest True cell, then one
    comparison per row offset dy, |dy| < r."""
    h, w = d.shape
    small = w < 16000  # int16 halves the memory traffic; g <= w + big stays in range
    big = 2**14 if small else 2**30
    idx = np.arange(w, dtype=np.int16 if small else np.int32)
    left = np.where(d, idx, -big)
    np.maximum.accumulate(left, axis=1, out=left)
    right = np.where(d, idx, big)[:, ::-1]
    right = np.minimum.accumulate(right, axis=1)[:, ::-1]
    g = np.minimum(idx - left, right - idx)  # row distance to the nearest True cell
    out = np.zeros_like(d)
    for dy in range(-math.ceil(r), math.ceil(r) + 1):
        lim = r * r - dy * dy  # need g^2 < lim
        if lim <= 0:
            continue
        t = math.ceil(math.sqrt(lim)) - 1  # the largest integer t with t^2 < lim
        while (t + 1) ** 2 < lim:
            t += 1
        while t > 0 and t * t >= lim:
            t -= 1
        lo, hi = max(0, -dy), min(h, h - dy)
        if lo < hi:
            out[lo:hi] |= g[lo + dy : hi + dy] <= t
    return out


def path_clearance(m: Any, path: ArrayLike) -> float:
    """Minimum Euclidean distance (world units) from any point of the polyline `path`
    to any blocked cell of `m` (closed squares) or to the outside of the map; 0 when the
    path touches one. Exact up to floating point. For an inflated map it is measured to
    the obstacles of the map it came from (`m.base`)."""
    if not (hasattr(m, "blocked") and hasattr(m, "cell_size") and hasattr(m, "base")):
        raise InputError(f"path_clearance needs a GridMap, got {type(m).__name__}")
    m = m.base if m.base is not None else m
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) == 0 or not np.isfinite(p).all():
        raise InputError("path_clearance needs a non-empty path of finite (x, y) points")
    if np.any(p < m.lo) or np.any(p > m.hi):
        return 0.0  # a point outside the map is in the outside obstacle
    s = m.cell_size
    q = (p - m.lo) / s  # in cells: cell (c, r) is the square [c, c+1] x [r, r+1]
    blocked = np.pad(m.blocked, 1, constant_values=True)  # cell (c, r) -> [r+1, c+1]
    segs = [(q[0], q[0])] if len(q) == 1 else list(itertools.pairwise(q))
    best = math.inf
    for a, b in segs:
        best = min(best, _segment_clearance(blocked, a, b, best))
        if best == 0.0:
            break
    return best * s


def _segment_clearance(blocked: np.ndarray, a, b, bound: float) -> float:
    """Distance (cells) from segment a-b to the blocked squares of the padded grid, or
    `bound` when none is nearer. Searches growing windows around the segment."""
    h, w = blocked.shape
    d = 1.0
    while True:
        reach = min(d, bound)
        x0 = max(0, math.ceil(min(a[0], b[0]) - reach))
        x1 = min(w, math.floor(max(a[0], b[0]) + reach) + 2)
        y0 = max(0, math.ceil(min(a[1], b[1]) - reach))
        y1 = min(h, math.floor(max(a[1], b[1]) + reach) + 2)
        rr, cc = np.nonzero(blocked[y0:y1, x0:x1])
        if len(rr):
            dist = float(_seg_square_dist(a, b, cc + x0 - 1.0, rr + y0 - 1.0).min())
            if dist <= reach or reach >= bound:
                return min(dist, bound)
            d = dist  # a nearer square could lie within `dist`: look that far
        elif reach >= bound:
            return bound
        else:
            d *= 2.0


def _seg_square_dist(a, b, cx, cy) -> np.ndarray:
    """Distance from segment a-b to each closed unit square [cx, cx+1] x [cy, cy+1]:
    0 when they meet, else the least vertex-to-other-shape distance."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    d = b - a
    # slab test: does the segment meet the square?
    t0 = np.zeros(len(cx))
    t1 = np.ones(len(cx))
    hit = np.ones(len(cx), bool)
    for k, lo in ((0, cx), (1, cy)):
        hi = lo + 1.0
        if d[k] == 0.0:
            hit &= (a[k] >= lo) & (a[k] <= hi)
        else:
            ta, tb = (lo - a[k]) / d[k], (hi - a[k]) / d[k]
            t0 = np.maximum(t0, np.minimum(ta, tb))
            t1 = np.minimum(t1, np.maximum(ta, tb))
    hit &= t0 <= t1

    def point_square(px, py):
        dx = np.maximum(np.maximum(cx - px, 0.0), px - (cx + 1.0))
        dy = np.maximum(np.maximum(cy - py, 0.0), py - (cy + 1.0))
        return np.hypot(dx, dy)

    best = np.minimum(point_square(a[0], a[1]), point_square(b[0], b[1]))
    dd = float(d @ d)
    for ox, oy in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)):
        px, py = cx + ox, cy + oy
        if dd == 0.0:
            t = np.zeros(len(cx))
        else:
            t = np.clip(((px - a[0]) * d[0] + (py - a[1]) * d[1]) / dd, 0.0, 1.0)
        best = np.minimum(best, np.hypot(a[0] + t * d[0] - px, a[1] + t * d[1] - py))
    return np.where(hit, 0.0, best)
