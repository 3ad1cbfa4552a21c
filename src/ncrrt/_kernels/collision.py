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

Minima, maxima and conversions are written out (``lt_pick(b, a, b, a)``, that is
``b if b < a else a``, is Python's ``min(a, b)`` exactly, `np.int64` is ``int``): numba
resolves each builtin ``min``, ``max`` and ``int`` call against all their overloads and
compiles a unit for each argument types and compiler flags, about 0.5 CPU-s of a first
plan; and it types a conditional expression about 8 times as dearly as the same choice
through `ncrrt._kernels.pick` (a select, the same values).

The checks compiled code calls are `_grid_point_free`, `_grid_motion_free` and
`_touch_margin`; `grid_point_free`, `grid_motion_free` and `touch_margin` call them for
Python (and for compiled callers not moved to them). numba compiles a CPython wrapper for
every kernel Python may call, also where only compiled code calls it: about 0.1 CPU-s a
kernel, in a first plan that Python never calls.
"""

from __future__ import annotations

import math

import numpy as np

from .._config import JIT_INNER, JIT_LEAF, JIT_NORC, JIT_RECORD
from .._jit import njit
from ..codes import C_CELLS_CHECKED
from .pick import fabs, lt_pick, pick

#: A motion that comes within ``touch_margin(cols, rows)`` cells of a blocked cell or of
#: the grid's edge, along both axes at once (the larger of the two axis gaps is at most
#: that), counts as touching it: EDGE_EPS plus TOUCH_REL per cell of the grid's larger
#: side, which covers the rounding of the traversal's arithmetic at any coordinate inside
#: the grid. So a motion that touches a blocked cell in exact arithmetic is never
#: accepted, and an accepted one keeps a clearance of more than EDGE_EPS cells.
EDGE_EPS = 1e-9
TOUCH_REL = 2.0**-46


@njit(**JIT_INNER)
def _touch_margin(cols, rows):
    """The margin (cells) within which a motion touches a cell on a cols x rows grid."""
    return EDGE_EPS + TOUCH_REL * lt_pick(cols, rows, rows, cols)  # max(cols, rows)


@njit(**JIT_LEAF)
def touch_margin(cols, rows):
    """`_touch_margin`, for Python (see the module docs)."""
    return _touch_margin(cols, rows)


@njit(**JIT_LEAF)
def grid_point_free(blocked, org, inv, x, y):
    """`_grid_point_free`, for Python (see the module docs)."""
    return _grid_point_free(blocked, org, inv, x, y)


@njit(**JIT_NORC)
def grid_motion_free(blocked, org, inv, ax, ay, bx, by, counts):
    """`_grid_motion_free`, for Python (see the module docs)."""
    return _grid_motion_free(blocked, org, inv, ax, ay, bx, by, counts)


@njit(**JIT_INNER)
def _grid_point_free(blocked, org, inv, x, y):
    """True when (x, y) lies in a free cell of `blocked` (uint8[rows, cols], 1 = obstacle)
    with origin `org` and inverse cell size `inv` (the half-open cell it floors to)."""
    u = (x - org[0]) * inv
    v = (y - org[1]) * inv
    # compared as floats first: also rejects NaN and values that would overflow an int
    if not (u >= 0.0 and v >= 0.0 and u < blocked.shape[1] and v < blocked.shape[0]):
        return False
    return blocked[np.int64(v), np.int64(u)] == 0


@njit(**JIT_INNER)
def _grid_motion_free(blocked, org, inv, ax, ay, bx, by, counts):
    """True when the segment a-b touches no blocked cell (closed squares) and stays off
    the grid's edge: the corner rule of SPEC section 1.

    `blocked`, `org`, `inv` as in `_grid_point_free`; (ax, ay) and (bx, by) the ends (a
    zero-length motion is the point check of the same rule); `counts` the run's counters
    (cells checked are added). A cell counts as touched when the segment comes within
    `_touch_margin` of it along both axes, so a segment through a corner touches the four
    cells that meet there, one along a grid line the cells on both sides, and rounding
    never lets a touching segment through.

    The walk goes band by band across the segment's shorter axis (rows of cells for a
    shallow segment, columns for a steep one), from a's band to b's: in the band of cells
    [b, b+1] along that axis, the part of the segment within [b - e, b + 1 + e] spans an
    interval along the other axis, and the cells of the band whose widened span
    [c - e, c + 1 + e] meets it are checked, from a's side.
    """
    x0 = (ax - org[0]) * inv
    y0 = (ay - org[1]) * inv
    x1 = (bx - org[0]) * inv
    y1 = (by - org[1]) * inv
    W = blocked.shape[1]
    H = blocked.shape[0]
    e = _touch_margin(W, H)
    # both ends off the grid's edge, compared as floats before any int conversion (NaN
    # fails); the segment lies between them, so it stays off the edge too
    if not (x0 > e and y0 > e and x0 < W - e and y0 < H - e):
        return False
    if not (x1 > e and y1 > e and x1 < W - e and y1 < H - e):
        return False
    counts[C_CELLS_CHECKED] += 1
    if blocked[np.int64(y1), np.int64(x1)] != 0:  # the end cell: the commonest refusal, at once
        return False
    # steep: bands of columns, each a run of rows. (`steep` a variable, not a literal
    # True / False: numba would compile the walk once for each literal.)
    steep = fabs(y1 - y0) > fabs(x1 - x0)
    if steep:
        return _bands_free(blocked, y0, x0, y1, x1, e, H, W, steep, counts)
    return _bands_free(blocked, x0, y0, x1, y1, e, W, H, steep, counts)


@njit(**JIT_RECORD)
def _clamp(t, hi):
    """``min(max(t, 0), hi)`` for integers."""
    a = lt_pick(t, 0, 0, t)
    return lt_pick(hi, a, hi, a)


@njit(**JIT_INNER)
def _bands_free(blocked, u0, v0, u1, v1, e, nu, nv, transposed, counts):
    """`grid_motion_free`'s walk, with v the axis across the bands (|v1 - v0| <= |u1 -
    u0|) and u the axis along them: v = row and u = column, or the other way round when
    `transposed`. `nu`, `nv`: the grid's cells along u and v."""
    du = u1 - u0
    dv = v1 - v0
    ulo = lt_pick(u1, u0, u1, u0)  # min(u0, u1), as Python's min (see the module docs)
    uhi = lt_pick(u0, u1, u1, u0)
    up = dv >= 0.0
    vlo = pick(up, v0, v1)
    vhi = pick(up, v1, v0)
    sv = pick(up, 1, -1)
    # the bands lie inside the grid as the ends lie more than e inside it; the clamps
    # only guard against rounding there
    blo = _clamp(math.ceil(vlo - 1.0 - e), nv - 1)
    bhi = _clamp(math.floor(vhi + e), nv - 1)
    flat = not fabs(dv) > 1e-200 * fabs(du)  # dv is 0 (or u per v would overflow)
    k = pick(flat, 0.0, du / dv)  # (numpy's error model: no exception for dv = 0)
    su = pick(du >= 0.0, 1, -1)
    b = pick(up, blo, bhi)  # sv > 0
    checked = 0
    for _ in range(bhi - blo + 1):
        # where its line meets v = b - e and v = b + 1 + e, within its ends; a flat
        # segment lies in every band it meets, whole
        pa = u0 + (b - e - v0) * k
        pb = u0 + (b + 1.0 + e - v0) * k
        mn = lt_pick(pb, pa, pb, pa)
        mx = lt_pick(pa, pb, pb, pa)
        ua = pick(flat, ulo, lt_pick(mn, ulo, ulo, mn))  # max(min(pa, pb), ulo)
        ub = pick(flat, uhi, lt_pick(uhi, mx, uhi, mx))  # min(max(pa, pb), uhi)
        clo = _clamp(math.ceil(ua - 1.0 - e), nu - 1)
        chi = _clamp(math.floor(ub + e), nu - 1)
        c = pick(su > 0, clo, chi)
        n = chi - clo + 1
        if transposed:  # two loops: the test stays out of the inner one
            for j in range(n):
                if blocked[c, b] != 0:
                    counts[C_CELLS_CHECKED] += checked + j + 1
                    return False
                c += su
        else:
            for j in range(n):
                if blocked[b, c] != 0:
                    counts[C_CELLS_CHECKED] += checked + j + 1
                    return False
                c += su
        checked += n
        b += sv
    counts[C_CELLS_CHECKED] += checked
    return True
