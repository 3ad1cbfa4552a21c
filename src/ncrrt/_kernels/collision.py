"""Collision checks: grid points and exact cell traversal, and a user's validity function.

Coordinates (SPEC section 1): cell (c, r) covers [c, c+1) x [r, r+1) in cell units
(``u = (x - org) * inv``). Every float-to-index conversion happens only after the float
is known to lie inside the grid, so no coordinate, however large or NaN, can produce an
index outside it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._config import JIT_LEAF, JIT_NORC
from ..codes import C_CELLS_CHECKED

CORNER_EPS = 1e-9  # crossings this close in segment parameter count as a corner


@njit(**JIT_LEAF)
def grid_point_free(blocked, org, inv, x, y):
    """True when (x, y) lies in a free cell of `blocked` (uint8[rows, cols], 1 = obstacle)
    with origin `org` and inverse cell size `inv`."""
    u = (x - org[0]) * inv
    v = (y - org[1]) * inv
    # compared as floats first: also rejects NaN and values that would overflow an int
    if not (u >= 0.0 and v >= 0.0 and u < blocked.shape[1] and v < blocked.shape[0]):
        return False
    return blocked[int(v), int(u)] == 0


@njit(**JIT_LEAF)
def _cell_free(blocked, c, r):
    if c < 0 or r < 0 or c >= blocked.shape[1] or r >= blocked.shape[0]:
        return False
    return blocked[r, c] == 0


@njit(**JIT_LEAF)
def _corner_free(blocked, c, r, counts):
    """The four cells touching corner (c, r) are free."""
    counts[C_CELLS_CHECKED] += 4
    return (
        _cell_free(blocked, c - 1, r - 1)
        and _cell_free(blocked, c, r - 1)
        and _cell_free(blocked, c - 1, r)
        and _cell_free(blocked, c, r)
    )


@njit(**JIT_NORC)
def grid_motion_free(blocked, org, inv, ax, ay, bx, by, counts):
    """Exact cell traversal: True when every cell the segment a-b passes through is free.

    `blocked`, `org`, `inv` as in `grid_point_free`; (ax, ay) and (bx, by) the ends;
    `counts` the run's counters (cells checked are added). Where the segment passes
    through a cell corner while moving along both axes (its ends included; inside it,
    crossings within CORNER_EPS in segment parameter count as a corner), every cell
    touching that corner counts as passed, so a path never slips diagonally between two
    obstacle cells (SPEC section 1).
    """
    x0 = (ax - org[0]) * inv
    y0 = (ay - org[1]) * inv
    x1 = (bx - org[0]) * inv
    y1 = (by - org[1]) * inv
    counts[C_CELLS_CHECKED] += 2
    W = blocked.shape[1]
    H = blocked.shape[0]
    # both ends inside the grid, compared as floats before any int conversion
    if not (x0 >= 0.0 and y0 >= 0.0 and x0 < W and y0 < H):
        return False
    if not (x1 >= 0.0 and y1 >= 0.0 and x1 < W and y1 < H):
        return False
    cx = int(math.floor(x0))
    cy = int(math.floor(y0))
    ex = int(math.floor(x1))
    ey = int(math.floor(y1))
    # both end cells free keeps every cell of the walk inside the grid
    if blocked[cy, cx] != 0 or blocked[ey, ex] != 0:
        return False
    dx = x1 - x0
    dy = y1 - y0
    if dx > 0.0:
        sx = 1
        tdx = 1.0 / dx
        tmx = (cx + 1.0 - x0) * tdx
    elif dx < 0.0:
        sx = -1
        tdx = -1.0 / dx
        tmx = (x0 - cx) * tdx
    else:
        sx = 0
        tdx = np.inf
        tmx = np.inf
    if dy > 0.0:
        sy = 1
        tdy = 1.0 / dy
        tmy = (cy + 1.0 - y0) * tdy
    elif dy < 0.0:
        sy = -1
        tdy = -1.0 / dy
        tmy = (y0 - cy) * tdy
    else:
        sy = 0
        tdy = np.inf
        tmy = np.inf
    if sx != 0 and sy != 0:  # an end exactly on a corner: all four cells touch it
        if x0 == cx and y0 == cy and not _corner_free(blocked, cx, cy, counts):
            return False
        if x1 == ex and y1 == ey and not _corner_free(blocked, ex, ey, counts):
            return False
    nx = abs(ex - cx)  # the walk ends in the end point's cell: these many steps per axis
    ny = abs(ey - cy)
    walked = 0
    while nx > 0 or ny > 0:
        if ny == 0 or (nx > 0 and tmx < tmy - CORNER_EPS):
            cx += sx
            tmx += tdx
            nx -= 1
        elif nx == 0 or tmy < tmx - CORNER_EPS:
            cy += sy
            tmy += tdy
            ny -= 1
        else:  # through a corner: both side cells touch it
            counts[C_CELLS_CHECKED] += 2
            if not _cell_free(blocked, cx + sx, cy) or not _cell_free(blocked, cx, cy + sy):
                return False
            cx += sx
            cy += sy
            tmx += tdx
            tmy += tdy
            nx -= 1
            ny -= 1
        walked += 1
        if blocked[cy, cx] != 0:  # inside the grid: between the two end cells
            counts[C_CELLS_CHECKED] += walked
            return False
    counts[C_CELLS_CHECKED] += walked
    return True
