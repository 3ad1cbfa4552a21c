"""Collision checks on a grid: points, and motions against closed cells.

Coordinates (SPEC section 1): cell (c, r) covers [c, c+1) x [r, r+1) in cell units
(``u = (x - org) * inv``) for point checks (`grid_point_free`: the cell a point floors
to). Motions follow the corner rule: cells are closed squares [c, c+1] x [r, r+1], and a
motion that touches a blocked cell anywhere, along an edge or at a corner, is not free;
the outside of the grid counts as blocked (`grid_motion_free`). The start and goal check
(`ncrrt.maps.GridMap.touched_cell`), `ncrrt.clearance.path_clearance` and the simplifier
follow the same rule.

Every float-to-index conversion happens only after the float is known to lie inside the
grid, so no coordinate, however large or NaN, can produce an index outside it.
"""

from __future__ import annotations

import math

from numba import njit

from .._config import JIT_LEAF, JIT_NORC
from ..codes import C_CELLS_CHECKED

#: A motion that comes closer than ``touch_margin(cols, rows)`` (in cells, along either
#: axis) to a blocked cell or to the grid's edge counts as touching it: EDGE_EPS plus
#: TOUCH_REL per cell of the grid's larger side, which covers the rounding of the
#: traversal's arithmetic at any coordinate inside the grid. So a motion that touches a
#: blocked cell in exact arithmetic is never accepted, and an accepted one keeps a
#: clearance of at least about EDGE_EPS cells.
EDGE_EPS = 1e-9
TOUCH_REL = 2.0**-46


@njit(**JIT_LEAF)
def touch_margin(cols, rows):
    """The margin (cells) within which a motion touches a cell on a cols x rows grid."""
    return EDGE_EPS + TOUCH_REL * max(cols, rows)


@njit(**JIT_LEAF)
def grid_point_free(blocked, org, inv, x, y):
    """True when (x, y) lies in a free cell of `blocked` (uint8[rows, cols], 1 = obstacle)
    with origin `org` and inverse cell size `inv` (the half-open cell it floors to)."""
    u = (x - org[0]) * inv
    v = (y - org[1]) * inv
    # compared as floats first: also rejects NaN and values that would overflow an int
    if not (u >= 0.0 and v >= 0.0 and u < blocked.shape[1] and v < blocked.shape[0]):
        return False
    return blocked[int(v), int(u)] == 0


@njit(**JIT_NORC)
def grid_motion_free(blocked, org, inv, ax, ay, bx, by, counts):
    """True when the segment a-b touches no blocked cell (closed squares) and stays off
    the grid's edge: the corner rule of SPEC section 1.

    `blocked`, `org`, `inv` as in `grid_point_free`; (ax, ay) and (bx, by) the ends (a
    zero-length motion is the point check of the same rule); `counts` the run's counters
    (cells checked are added). A cell counts as touched when the segment comes within
    `touch_margin` of it along both axes, so a segment through a corner touches the four
    cells that meet there, one along a grid line the cells on both sides, and rounding
    never lets a touching segment through.

    The walk goes row by row from a's row to b's: in row r the part of the segment with
    y in [r - e, r + 1 + e] spans an x interval, and the cells of that row whose widened
    span [c - e, c + 1 + e] meets it are checked, from a's side.
    """
    x0 = (ax - org[0]) * inv
    y0 = (ay - org[1]) * inv
    x1 = (bx - org[0]) * inv
    y1 = (by - org[1]) * inv
    W = blocked.shape[1]
    H = blocked.shape[0]
    e = touch_margin(W, H)
    # both ends off the grid's edge, compared as floats before any int conversion (NaN
    # fails); the segment lies between them, so it stays off the edge too
    if not (x0 > e and y0 > e and x0 < W - e and y0 < H - e):
        return False
    if not (x1 > e and y1 > e and x1 < W - e and y1 < H - e):
        return False
    counts[C_CELLS_CHECKED] += 1
    if blocked[int(y1), int(x1)] != 0:  # the end cell: the commonest refusal, at once
        return False
    dx = x1 - x0
    dy = y1 - y0
    xlo = min(x0, x1)
    xhi = max(x0, x1)
    if y1 >= y0:
        ylo, yhi, sr = y0, y1, 1
    else:
        ylo, yhi, sr = y1, y0, -1
    # the rows and columns lie inside the grid as the ends lie more than e inside it;
    # the clamps only guard against rounding there
    rlo = max(int(math.ceil(ylo - 1.0 - e)), 0)
    rhi = min(int(math.floor(yhi + e)), H - 1)
    kx = dx / dy if dy != 0.0 else 0.0
    r = rlo if sr > 0 else rhi
    checked = 0
    for _ in range(rhi - rlo + 1):
        if dy == 0.0:
            xa = xlo
            xb = xhi
        else:  # the x interval of the segment's part with y in [r - e, r + 1 + e]
            ya = max(ylo, r - e)
            yb = min(yhi, r + 1.0 + e)
            xa = x0 + (ya - y0) * kx
            xb = x0 + (yb - y0) * kx
            if xb < xa:
                xa, xb = xb, xa
            xa = max(xa, xlo)
            xb = min(xb, xhi)
        clo = max(int(math.ceil(xa - 1.0 - e)), 0)
        chi = min(int(math.floor(xb + e)), W - 1)
        if dx >= 0.0:
            c = clo
            sc = 1
        else:
            c = chi
            sc = -1
        for _ in range(chi - clo + 1):
            checked += 1
            if blocked[r, c] != 0:
                counts[C_CELLS_CHECKED] += checked
                return False
            c += sc
        r += sr
    counts[C_CELLS_CHECKED] += checked
    return True
