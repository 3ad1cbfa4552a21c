"""Points and paths of a space, checked and measured: `check_point` (what plan() and
the grid searches refuse as a start or goal) and `path_length` (in the space's metric)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import codes
from .errors import InputError
from .maps import GridMap
from .protocol import Space


def check_point(name: str, point: Sequence[float], space: Space) -> np.ndarray:
    """`point` as a float array, or an InputError naming `name` and what is wrong.

    On a grid, a point that touches a blocked cell or the map's edge is refused: cells
    are closed squares (SPEC section 1), so every motion leaving a point on a blocked
    cell's edge or corner touches that cell, and the tree could never leave it.
    """
    if isinstance(space, GridMap):  # the common case, without building messages
        try:
            p = np.array(point, dtype=float)
        except (TypeError, ValueError):
            p = None
        if p is not None and p.shape == (2,) and space.touched_cell(p) is None:
            return p
    try:
        p = np.asarray(point, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of numbers, got {point!r}") from None
    if p.size != space.dim:
        raise InputError(f"{name} has {p.size} coordinates; the space has {space.dim}")
    shown = "(" + ", ".join(f"{v:g}" for v in p) + ")"
    if not np.all(np.isfinite(p)):
        raise InputError(f"{name} {shown} is not finite")
    if not space.contains(p):
        what = "map" if isinstance(space, GridMap) else "space"
        raise InputError(f"{name} {shown} is outside the {what} ({space.describe_bounds()})")
    if not space.is_free(p):
        if isinstance(space, GridMap):
            c, r = space.cell_of(p)
            raise InputError(f"{name} {shown} is in an obstacle ({_cell_words(space, c, r)})")
        raise InputError(f"{name} {shown} is in an obstacle (the validity function says so)")
    if isinstance(space, GridMap):
        cell = space.touched_cell(p)
        if cell is not None:
            cc, rr = cell
            inside = 0 <= cc < space.cols and 0 <= rr < space.rows
            where = "an obstacle" if inside else "outside the map"
            u, v = ((p - space.lo) / space.cell_size).tolist()
            on = "a cell corner" if u == math.floor(u) and v == math.floor(v) else "a cell edge"
            raise InputError(
                f"{name} {shown} lies on {on} that touches {where} "
                f"({_cell_words(space, cc, rr)}); every motion leaving it would touch that "
                "cell: move it off the edge"
            )
    return p


def _cell_words(grid_map: GridMap, col: int, row: int) -> str:
    """Stored cell (col, row) as a message names it: in the file's own rows (a y-up ROS
    map is stored flipped: its image row, counted from the top), as `GridMap.describe_cell`."""
    if grid_map.y_up:
        return f"image pixel col {col}, row {grid_map.rows - 1 - row} counted from the top"
    return f"cell col {col}, row {row}"


def path_length(path: np.ndarray, space: Any = None) -> float:
    """Sum of the segment lengths of `path` (nan for an empty path), in `space`'s metric
    when it has wrapped axes (the shortest way round)."""
    if len(path) == 0:
        return math.nan
    if getattr(space, "kind", None) in codes.CAR_KINDS:
        return space.path_length(path)
    if space is not None and any(getattr(space, "wrap", ())):
        d = space.delta(path[:-1], path[1:])
        return float(np.sqrt((d**2).sum(axis=1)).sum())
    return float(np.sqrt((np.diff(path, axis=0) ** 2).sum(axis=1)).sum())
