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

A grid world also carries a clearance field (`clearance_field`, packed into the tail of
``World.wf`` by `field_words`): per cell, how many cells away the nearest blocked cell or
the outside of the grid lies, in the chessboard metric. The runs' motion check
(`_grid_motion_field`, what ``world.motion_free`` calls on a grid) accepts a motion short
enough for the clearance of its end cell, or of its start cell, at once, without the
walk, and gives the walk's answer for every motion (the bound is proved in its docs).

The checks compiled code calls are `_grid_point_free`, `_grid_motion_free`,
`_grid_motion_field` and `_touch_margin`; `grid_point_free`, `grid_motion_free`,
`grid_motion_field` and `touch_margin` call them for Python (and for compiled callers not
moved to them). numba compiles a CPython wrapper for every kernel Python may call, also
where only compiled code calls it: about 0.1 CPU-s a kernel, in a first plan that Python
never calls.
"""

from __future__ import annotations

import math

import numpy as np

from .._config import JIT_INNER, JIT_IR_INLINE, JIT_LEAF, JIT_NORC, JIT_RECORD
from .._jit import njit
from ..codes import C_CELLS_CHECKED
from .callee import u8_ptr
from .link import view
from .pick import I0, IM1, fabs, lt_pick, pick

#: A motion that comes within ``touch_margin(cols, rows)`` cells of a blocked cell or of
#: the grid's edge, along both axes at once (the larger of the two axis gaps is at most
#: that), counts as touching it: EDGE_EPS plus TOUCH_REL per cell of the grid's larger
#: side, which covers the rounding of the traversal's arithmetic at any coordinate inside
#: the grid. So a motion that touches a blocked cell in exact arithmetic is never
#: accepted, and an accepted one keeps a clearance of more than EDGE_EPS cells.
EDGE_EPS = 1e-9
TOUCH_REL = 2.0**-46

#: The clearance field in a grid world's ``wf`` (`field_words`): after the grid's five
#: words (origin x, origin y, inverse cell size, spacing, 0 periods) the word FIELD_TAG,
#: then from word FIELD_AT the field's rows x cols bytes, row-major, eight to a word. A
#: grid world without it (a ``wf`` of another length or without the tag) is walked.
FIELD_AT = 6
FIELD_TAG = -8191.5
#: The largest clearance the field holds (cells): a cell farther from every blocked cell
#: holds FIELD_CAP, a lower bound, which only costs certificates of motions longer than
#: about FIELD_CAP - 2 cells (the default step on a pixel map is 20). Each unit is one
#: pass of `clearance_field` over the grid.
FIELD_CAP = 32


def clearance_field(blocked: np.ndarray, cap: int = FIELD_CAP) -> np.ndarray:
    """uint8[rows, cols]: per cell (c, r) of `blocked` (bool, True = obstacle) the least
    chessboard index distance max(|i - c|, |j - r|) to a blocked cell (i, j), the cells
    outside the grid counted as blocked, clipped to `cap`: 0 exactly on blocked cells, at
    least 1 on free ones. Numpy only (scipy.ndimage's chessboard transform gives the same
    values but costs its import, 0.2 CPU-s, in a first plan): one 3 x 3 dilation of the
    blocked cells per unit, stopped when every cell is reached."""
    rows, cols = blocked.shape
    k = np.zeros((rows, cols), dtype=np.uint8)
    near = np.pad(np.asarray(blocked, dtype=bool), 1, constant_values=True)
    t = np.empty_like(near)
    for _ in range(cap):
        free = ~near[1:-1, 1:-1]  # not within the distance reached so far
        if not free.any():
            break
        k += free
        np.copyto(t, near)  # near grown by one cell along rows, then along columns
        t[:, 1:] |= near[:, :-1]
        t[:, :-1] |= near[:, 1:]
        np.copyto(near, t)
        near[1:, :] |= t[:-1, :]
        near[:-1, :] |= t[1:, :]
    return k


def field_words(blocked: np.ndarray) -> np.ndarray:
    """float64[1 + ceil(rows cols / 8)]: FIELD_TAG, then `clearance_field(blocked)`'s
    bytes (row-major, zero-padded to whole words): the tail a grid's ``wf`` carries."""
    field = clearance_field(blocked)
    out = np.zeros(1 + (field.size + 7) // 8)
    out[0] = FIELD_TAG
    out[1:].view(np.uint8)[: field.size] = field.ravel()
    return out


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


@njit(**JIT_NORC)
def grid_motion_field(blocked, wf, org, inv, ax, ay, bx, by, counts, ka=-1, kb=-1):
    """`_grid_motion_field`, for Python (the tests; see the module docs)."""
    return _grid_motion_field(blocked, wf, org, inv, ax, ay, bx, by, ka, kb, counts)


@njit(**JIT_NORC)
def cell_clearance(blocked, wf, org, inv, x, y):
    """`_cell_clearance` from the field in `wf`, for Python (the tests)."""
    return _cell_clearance(blocked, _field_view(blocked, wf), org, inv, x, y)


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
    [c - e, c + 1 + e] meets it are checked, from a's side. (`_grid_motion_field` with no
    field, here an empty world tail: the one body of the edge tests and the walk.)
    """
    return _grid_motion_field(blocked, org[:0], org, inv, ax, ay, bx, by, IM1, IM1, counts)


@njit(**JIT_INNER)
def _grid_motion_field(blocked, wf, org, inv, ax, ay, bx, by, ka, kb, counts):
    """`_grid_motion_free` of the segment a-b, the same answer for every motion, with the
    grid world's clearance field (``wf``'s tail, `FIELD_AT`; walked alone without one):
    when the end cell's clearance K is 0 the end is blocked; when L + 1 + 2e < K, L =
    max(|x1 - x0|, |y1 - y0|) in cells, or L + 1 + 2e below the start cell's clearance,
    the motion is free without the walk; else walked. `ka`, `kb`: the clearance of a's
    and b's cells when the caller knows them (`_cell_clearance` of the same point, as
    RRT* keeps one per tree node), else -1, and the field is read for them; the same
    answer, the same counts. (The start cell is read second: in
    rewire the start is the new node, whose cell is in cache; the end cell is the
    commonest refusal. With both ends, in-process A/B on a 500 x 500 map, RRT* per
    iteration took 0.85-1.01x of the end cell alone at 10^3 and 10^4 nodes.)

    The bound, for either end. Let p = (x1, y1), or (x0, y0), lie in cell (c, r) (c <= p_x
    < c + 1), of clearance K, and (i, j) be a blocked cell, or one outside the grid, so
    max(|i - c|, |j - r|) >= K. Each point q of the segment has |q_x - p_x| <= L and |q_y -
    p_y| <= L. If i > c, the square [i, i + 1] lies i - q_x >= i - p_x - L > (i - c) - 1 -
    L to the right of q; if i < c, q_x - (i + 1) >= p_x - L - i - 1 >= (c - i) - 1 - L to
    its left; so along the axis where the
    index distance is at least K, q lies more than K - 1 - L > 2e from the cell's square.
    The walk checks only cells that come within e of the segment along both axes (the
    band test of `_grid_motion_free`'s docs), give or take its rounding, which the second
    e covers (`touch_margin`: TOUCH_REL per cell of the larger side bounds it): it meets
    no blocked cell and returns True. The ends' tests against the grid's edge come first,
    as there, so a motion they refuse is refused here too; a blocked end cell is refused
    by both (K = 0). The cells-checked counter then counts the end cell alone (1, also
    when the start cell's clearance gave the bound), where the walk would have counted
    every cell it looked at: the only difference."""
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
    adx = fabs(x1 - x0)
    ady = fabs(y1 - y0)
    cell = np.int64(y1) * W + np.int64(x1)
    field = _field_view(blocked, wf)
    if field.shape[0] != 0:
        k = kb
        if k < 0:  # (a statement, not a select: a known clearance reads no cell)
            k = np.int64(field[cell])
        if k == 0:  # the end cell is blocked
            return False
        reach = lt_pick(adx, ady, ady, adx) + 1.0 + 2.0 * e  # max(adx, ady) + 1 + 2e
        if reach < k:  # the bound, from the end cell
            return True
        k = ka
        if k < 0:
            k = np.int64(field[np.int64(y0) * W + np.int64(x0)])
        if reach < k:  # from the start cell
            return True
    elif blocked[np.int64(y1), np.int64(x1)] != 0:  # the end cell: the commonest refusal
        return False
    # steep: bands of columns, each a run of rows. (`steep` a variable, not a literal
    # True / False: numba would compile the walk once for each literal.)
    steep = ady > adx
    if steep:
        return _bands_free(blocked, y0, x0, y1, x1, e, H, W, steep, counts)
    return _bands_free(blocked, x0, y0, x1, y1, e, W, H, steep, counts)


@njit(**JIT_IR_INLINE)  # a view it makes: returned by IR inlining only (no NRT)
def _field_view(blocked, wf):
    """The clearance field in a grid world's ``wf`` (`field_words`) as uint8[rows cols],
    row-major; empty when wf holds none."""
    n = blocked.shape[0] * blocked.shape[1]
    has = wf.shape[0] == FIELD_AT + (n + 7) // 8 and wf[FIELD_AT - 1] == FIELD_TAG
    return view(u8_ptr(np.int64(wf.ctypes.data) + 8 * FIELD_AT), pick(has, n, I0))


@njit(**JIT_RECORD)
def _field_cell(blocked, field, org, inv, x, y):
    """The cell of `field` (`_field_view`) that point (x, y) lies in, or -1 when the
    field is empty or the point is not more than `_touch_margin` inside the grid (every
    motion check refuses such an end before it reads a cell)."""
    W = blocked.shape[1]
    H = blocked.shape[0]
    e = _touch_margin(W, H)
    u = (x - org[0]) * inv
    v = (y - org[1]) * inv
    if field.shape[0] == 0 or not (u > e and v > e and u < W - e and v < H - e):
        return IM1
    return np.int64(v) * W + np.int64(u)


@njit(**JIT_RECORD)
def _cell_clearance(blocked, field, org, inv, x, y):
    """The clearance of the cell point (x, y) lies in, from `field` (`_field_view`), or
    -1 where `_field_cell` gives none: what `_grid_motion_field` takes as `ka`, `kb`."""
    c = _field_cell(blocked, field, org, inv, x, y)
    if c < 0:
        return IM1
    return np.int64(field[c])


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
    checked = I0  # int64 from the first pass of type inference (`pick.I0`)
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
