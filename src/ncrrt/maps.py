"""Occupancy-grid maps: load an image, a ROS map or a MovingAI map, or take a boolean array.

Coordinates (SPEC section 1): x runs right along columns, y runs down along rows, and
cell (col, row) covers [col, col+1) x [row, row+1) in cell units. With `cell_size` and
`origin` the map works in world units: cell (col, row) covers
[ox + col*s, ox + (col+1)*s) x [oy + row*s, oy + (row+1)*s).

A ROS map has y up with `origin` at its lower-left pixel. It is stored flipped vertically
(``blocked[0]`` is the image's bottom row), so the rule above holds in world coordinates
and ``y_up`` is True; `to_pixel` and `pixel_center` convert to and from the image's own
(col, row), row 0 at the top of the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import InputError
from .protocol import space_changed

#: Images with more pixels than this are refused (decompression bombs); pass
#: ``max_pixels`` to `load_map` to raise the limit deliberately.
MAX_PIXELS = 100_000_000


@dataclass(eq=False)
class GridMap:
    """A 2-D occupancy grid. ``blocked[row, col]`` is True where the cell is an obstacle.

    `blocked` must be a boolean array (True = obstacle); any other dtype is refused, since
    a uint8 image (255 = free) and a 0/1 flag array (1 = obstacle) cannot be told apart.
    Say which: ``GridMap(a != 0)``, or ``load_map(a, threshold=0.5)`` for grey levels.
    `y_up` says the rows run up in the world (a ROS map, stored flipped); `units` names
    the world unit ("px" for images, "cells" for MovingAI, "m" for ROS). An inflated map
    (`inflate`) keeps its `robot_radius` and the map it came from in `base`.
    """

    blocked: np.ndarray
    cell_size: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    source: str | None = None
    y_up: bool = False
    units: str = "px"
    robot_radius: float = 0.0
    base: GridMap | None = field(default=None, repr=False)
    _narrowness: dict = field(default_factory=dict, init=False, repr=False)
    #: its checks and packed world are pure functions of its fields (`protocol.Space`);
    #: a field reassigned drops what was kept (`__setattr__`)
    fixed_world = True

    def __post_init__(self) -> None:
        self._check_fields()

    def _check_fields(self) -> None:
        """What the constructor checks and makes of `blocked`, `cell_size` and `origin`
        (stored with ``object.__setattr__``: `__setattr__` calls this)."""
        b = np.asarray(self.blocked)
        if b.ndim != 2 or b.shape[0] < 1 or b.shape[1] < 1:
            raise InputError(f"a map must be a non-empty 2-D array, got shape {b.shape}")
        if b.dtype != np.bool_:
            raise InputError(
                f"a map array must be boolean (True = obstacle), got {b.dtype}: pass "
                "`a != 0` if non-zero means obstacle, or load_map(a, threshold=0.5) to read "
                "grey levels (0 = black = obstacle, 255 = white = free)"
            )
        # the map's grid is read-only; a writable array is the caller's, who may go on
        # using it: the map keeps its own copy and leaves the caller's flags alone
        b = b.copy() if b.flags.writeable else np.ascontiguousarray(b)
        b.setflags(write=False)
        object.__setattr__(self, "blocked", b)
        if not (math.isfinite(self.cell_size) and self.cell_size > 0):
            raise InputError(f"cell_size must be a positive number, got {self.cell_size}")
        ox, oy = (float(v) for v in self.origin)
        if not (math.isfinite(ox) and math.isfinite(oy)):
            raise InputError(f"origin must be finite, got {self.origin}")
        object.__setattr__(self, "origin", (ox, oy))

    def __setattr__(self, name: str, value: Any) -> None:
        """A field reassigned on a built map (``m.origin = (5, 5)``) is checked as the
        constructor checks it, and what was worked out from the map goes: its own caches
        (the packed world, the suggested step, the narrowness tables) and every call
        plan() kept for it (`protocol.space_changed`), so the next plan sees the new map."""
        built = "_narrowness" in self.__dict__
        old = self.__dict__.get(name)
        object.__setattr__(self, name, value)
        if not built or name == "_narrowness":  # the constructor's own stores
            return
        if name in ("blocked", "cell_size", "origin"):
            try:
                self._check_fields()
            except InputError:
                object.__setattr__(self, name, old)  # refused: the map stays as it was
                raise
        object.__setattr__(self, "_narrowness", {})
        space_changed(self)

    # ---- geometry
    @property
    def dim(self) -> int:
        return 2

    @property
    def rows(self) -> int:
        return int(self.blocked.shape[0])

    @property
    def cols(self) -> int:
        return int(self.blocked.shape[1])

    @property
    def lo(self) -> np.ndarray:
        return np.array(self.origin, dtype=float)

    @property
    def hi(self) -> np.ndarray:
        return self.lo + self.cell_size * np.array([self.cols, self.rows], dtype=float)

    @property
    def free_fraction(self) -> float:
        return float(1.0 - self.blocked.mean())

    def describe_bounds(self) -> str:
        lo, hi = self.lo, self.hi
        return f"x in [{lo[0]:g}, {hi[0]:g}), y in [{lo[1]:g}, {hi[1]:g})"

    def cell_of(self, point) -> tuple[int, int]:
        """(col, row) of the cell holding `point` (it may lie outside the grid)."""
        c = math.floor((float(point[0]) - self.origin[0]) / self.cell_size)
        r = math.floor((float(point[1]) - self.origin[1]) / self.cell_size)
        return int(c), int(r)

    def cell_center(self, col: ArrayLike, row: ArrayLike) -> tuple:
        """World (x, y) of the centre of stored cell (col, row); arrays give arrays."""
        s, (ox, oy) = self.cell_size, self.origin
        x = ox + (np.asarray(col, dtype=float) + 0.5) * s
        y = oy + (np.asarray(row, dtype=float) + 0.5) * s
        return (float(x), float(y)) if x.ndim == 0 else (x, y)

    def to_pixel(self, point: ArrayLike) -> tuple:
        """(col, row) of the image pixel holding `point`, row 0 at the top of the source
        image (for a y-up map, stored row r is image row rows-1-r). `point` may be one
        (x, y) (ints returned) or an (m, 2) array (int arrays returned)."""
        p = np.asarray(point, dtype=float)
        c = np.floor((p[..., 0] - self.origin[0]) / self.cell_size).astype(np.int64)
        r = np.floor((p[..., 1] - self.origin[1]) / self.cell_size).astype(np.int64)
        if self.y_up:
            r = self.rows - 1 - r
        return (int(c), int(r)) if c.ndim == 0 else (c, r)

    def pixel_center(self, col: ArrayLike, row: ArrayLike) -> tuple:
        """World (x, y) of the centre of image pixel (col, row), row 0 at the top of the
        source image: the inverse of `to_pixel` up to the pixel's extent."""
        row = np.asarray(row)
        return self.cell_center(col, self.rows - 1 - row if self.y_up else row)

    def describe_cell(self, col: int, row: int) -> str:
        """How a message names stored cell (col, row): in the source file's own rows. For a
        y-up map (ROS, stored flipped) that is image row rows-1-row, counted from the top
        of the image; otherwise the stored row itself (an image's or a .map's row)."""
        if self.y_up:
            return f"image pixel col {col}, row {self.rows - 1 - row} (row 0 at the top)"
        return f"cell col {col}, row {row}"

    def inflate(self, robot_radius: float) -> GridMap:
        """A new map in which a disc robot of radius `robot_radius` (world units) fits.

        A cell becomes blocked when some point of it (a closed square) is closer than
        `robot_radius` to an obstacle cell (a closed square) or to the outside of the map.
        So every point of every free cell keeps a clearance of at least `robot_radius`:
        a robot whose centre stays in free cells never touches an obstacle. Radius 0
        gives an equal copy. The result keeps this map as `base`.
        """
        from .clearance import inflate_blocked

        r = float(robot_radius)
        if not (math.isfinite(r) and r >= 0):
            raise InputError(f"robot_radius must be a non-negative number, got {robot_radius}")
        blocked = inflate_blocked(self.blocked, r / self.cell_size)
        blocked.setflags(write=False)  # its own: GridMap need not copy it
        base = self.base if self.base is not None else self
        return GridMap(
            blocked,
            cell_size=self.cell_size,
            origin=self.origin,
            source=self.source,
            y_up=self.y_up,
            units=self.units,
            robot_radius=self.robot_radius + r,
            base=base,
        )

    def __repr__(self) -> str:
        return (
            f"GridMap({self.cols} x {self.rows} cells, cell_size={self.cell_size:g} "
            f"{self.units}, origin={self.origin}, y_up={self.y_up}, "
            f"robot_radius={self.robot_radius:g}, source={self.source!r})"
        )

    def info(self) -> dict:
        """Size, resolution, origin, units, free fraction, free components and the
        suggested parameters (`ncrrt info` adds the default planner, `ncrrt.defaults`).

        Components are 4-connected (cells sharing an edge): the planner never passes
        between two cells that touch only at a corner, so these are the regions a path
        can join. ``largest_component`` is the largest one's share of the free cells.
        """
        from scipy import ndimage

        labels, n = ndimage.label(~self.blocked)
        sizes = np.bincount(labels.ravel())[1:]
        free = int(sizes.sum())
        return {
            "source": self.source,
            "cols": self.cols,
            "rows": self.rows,
            "cell_size": self.cell_size,
            "units": self.units,
            "origin": list(self.origin),
            "y_up": self.y_up,
            "bounds": [self.lo.tolist(), self.hi.tolist()],
            "robot_radius": self.robot_radius,
            "free_fraction": self.free_fraction,
            "components": int(n),
            "largest_component": float(sizes.max() / free) if n else 0.0,
            "suggested_params": self.suggested_params(),
        }

    def path_clearance(self, path: ArrayLike) -> float:
        """Least distance (world units) from the polyline `path` to an obstacle cell or
        the outside of the map, measured on the map before inflation; see
        `ncrrt.clearance.path_clearance`."""
        from .clearance import path_clearance

        return path_clearance(self, path)

    def pack_world(self, flags, errors, *, step, span, resolution=None, ahead=False):
        """The compiled world of this grid (`ncrrt.protocol.Space`): the grid as
        read-only uint8, origin and cell size, then its clearance field
        (`ncrrt._kernels.collision.field_words`, which the motion check certifies short
        motions with); motions are checked cell by cell, so the scratch rows do not depend
        on their length. Kept per map and cell size."""
        key = ("world", self.cell_size, self.origin)
        got = self._narrowness.get(key)
        if got is None:  # the pack itself is kept: every field is read-only or a number
            from .codes import WORLD_GRID
            from .protocol import WorldPack

            head = [self.origin[0], self.origin[1], 1.0 / self.cell_size, self.cell_size, 0.0]
            data = np.concatenate((head, _field_words(self.blocked)))
            blocked = self.blocked.view(np.uint8)
            blocked.flags.writeable = False  # every world's grid is read-only: one type
            got = WorldPack(WORLD_GRID, blocked, data, self.lo, self.hi, 0, 2)
            self._narrowness[key] = got
        return got

    def suggested_params(self, takes=None) -> dict:
        """Planner parameters that fit this map: {} for plain images (pixels, so the
        paper's step 20 and radius 20 stay), else {"step": s, "radius": s} in world units.
        With `takes` (parameter names, e.g. ``get_planner(name).parameters()``), only
        those.

        Rule: s = 2 x the median clearance of the free cells (distance from a free cell's
        centre to the nearest blocked cell's centre or the outside of the map, computed by
        a Euclidean distance transform), clipped to [2 cells, map diagonal / 20]. Across a
        corridor w cells wide the clearances run 1, 2, ..., 2, 1, so a map of such
        corridors gets a step of about w / 2 + 1 cells; open space gives a longer one.
        On an inflated map the clearances are what is left for the robot's centre.
        Which planner runs by default on such a map: `ncrrt.defaults`.
        """
        if self.units == "px":
            return {}
        key = ("suggested",)
        if key not in self._narrowness:
            from scipy import ndimage

            free = ~self.blocked
            if not free.any():
                return {}
            padded = np.pad(free, 1, constant_values=False)
            dist = ndimage.distance_transform_edt(padded)[1:-1, 1:-1][free]
            clear = float(np.median(dist)) * self.cell_size
            diag = math.hypot(*(self.hi - self.lo))
            step = min(max(2.0 * clear, 2.0 * self.cell_size), diag / 20.0)
            step = float(f"{step:.3g}")
            self._narrowness[key] = {"step": step, "radius": step}
        return _only(dict(self._narrowness[key]), takes)

    def contains(self, point) -> bool:
        c, r = self.cell_of(point)
        return 0 <= c < self.cols and 0 <= r < self.rows

    def is_free(self, points) -> np.ndarray | bool:
        """Point validity for one point (returns bool) or an (m, 2) array (returns (m,))."""
        p = np.asarray(points, dtype=float)
        if p.ndim == 1:
            if not (math.isfinite(p[0]) and math.isfinite(p[1])):
                return False
            c, r = self.cell_of(p)
            return bool(0 <= c < self.cols and 0 <= r < self.rows and not self.blocked[r, c])
        single = False
        p = np.atleast_2d(p)
        u = np.floor((p[:, 0] - self.origin[0]) / self.cell_size)
        v = np.floor((p[:, 1] - self.origin[1]) / self.cell_size)
        inside = (u >= 0) & (v >= 0) & (u < self.cols) & (v < self.rows)
        out = np.zeros(len(p), dtype=bool)
        ui = u[inside].astype(np.int64)
        vi = v[inside].astype(np.int64)
        out[inside] = ~self.blocked[vi, ui]
        return bool(out[0]) if single else out

    def touched_cell(self, point) -> tuple[int, int] | None:
        """A blocked cell, or a cell outside the map, that the finite `point` touches, as
        (col, row); None when it touches none. The corner rule (SPEC section 1): cells are
        closed squares, so a point on a cell's edge or corner touches that cell; within
        the traversal's margin (`ncrrt._kernels.collision.touch_margin`), computed as the
        traversal computes it, so this is its verdict on a motion of length 0. A start or
        goal that touches one is refused: every motion leaving it would touch it too. A
        point that is not finite touches the outside: (-1, -1). The grid is read-only, so
        a point found to touch nothing stays so: those are kept (repeated plans from one
        start and goal, a bench or a seed sweep, check each once)."""
        x, y = float(point[0]), float(point[1])
        free = self._narrowness.setdefault(_FREE_POINTS, {})
        key = (x, y, self.cell_size, self.origin, id(self.blocked))
        if key in free:
            return None
        cell = self._touched_cell(x, y)
        if cell is None:
            if len(free) >= _FREE_POINTS_MAX:
                free.clear()
            free[key] = True
        return cell

    def _touched_cell(self, x: float, y: float) -> tuple[int, int] | None:
        rows, cols = self.blocked.shape
        inv = 1.0 / self.cell_size
        u = (x - self.origin[0]) * inv
        v = (y - self.origin[1]) * inv
        if not (math.isfinite(u) and math.isfinite(v)):
            return -1, -1
        fu, fv = math.floor(u), math.floor(v)
        if 1e-5 < u - fu < 1.0 - 1e-5 and 1e-5 < v - fv < 1.0 - 1e-5 and max(rows, cols) < 10**8:
            # well inside one cell: farther from its edges than the margin can be
            if 0 <= fu < cols and 0 <= fv < rows and not self.blocked[fv, fu]:
                return None
            return fu, fv
        e = _touch_margin(cols, rows)
        r0, r1 = math.ceil(v - 1.0 - e), math.floor(v + e)
        c0, c1 = math.ceil(u - 1.0 - e), math.floor(u + e)
        inside = u > e and v > e and u < cols - e and v < rows - e  # as the traversal
        b = self.blocked
        for r in range(r0, r1 + 1):  # the first cell it touches outside or blocked
            for c in range(c0, c1 + 1):
                if not (0 <= c < cols and 0 <= r < rows) or b[r, c]:
                    return c, r
        return None if inside else (fu, fv)  # the latter: rounding at the edge

    def motion_free(self, a, b) -> bool:
        """Exact motion validity (the corner rule, SPEC section 1): the segment a-b touches
        no blocked cell, along an edge or at a corner, and stays off the map's edge."""
        from . import _kernels as K

        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        counts = np.zeros(K.N_COUNTS, dtype=np.int64)
        return bool(
            K.grid_motion_free(
                self.blocked.view(np.uint8),
                self.lo,
                1.0 / self.cell_size,
                a[0],
                a[1],
                b[0],
                b[1],
                counts,
            )
        )

    # ---- the narrowness map
    def narrowness(self, radius: float) -> np.ndarray:
        """Infeasible fraction of the radius-`radius` disc around every cell centre.

        This is the paper's cluster test in the limit of an infinitely large cluster
        (outside the map counts as infeasible). Disc coverage of each neighbouring cell
        is computed by 8 x 8 supersampling; the sum over the disc is an FFT convolution.
        Computed once per radius and kept on the map.
        """
        key = float(radius)
        if key not in self._narrowness:
            self._narrowness[key] = _narrowness(self.blocked, key / self.cell_size)
        return self._narrowness[key]

    def narrow_cells(self, radius: float, sigma: float) -> np.ndarray:
        """Flat indices (row * cols + col) of the free cells whose narrowness exceeds
        `sigma`: where `narrow_test="map"` draws its targets. Kept on the map."""
        key = ("cells", float(radius), float(sigma))
        if key not in self._narrowness:
            frac = self.narrowness(radius)
            cells = np.flatnonzero((frac > sigma) & ~self.blocked).astype(np.int64)
            self._narrowness[key] = cells
        return self._narrowness[key]


_MARGIN: list = []


_FREE_POINTS = "free points"  # the _narrowness key of the points touched_cell found free
_FREE_POINTS_MAX = 4096


#: clearance fields by grid content (`_field_words`), the latest last: at most
#: _FIELDS_MAX grids of at most _FIELDS_CELLS cells each (two bytes a cell kept)
_FIELDS: dict = {}
_FIELDS_MAX = 4
_FIELDS_CELLS = 1 << 22


def _field_words(blocked: np.ndarray) -> np.ndarray:
    """`ncrrt._kernels.collision.field_words(blocked)`, kept for the last few grids by
    content: plan() called with the same array again builds a new GridMap each time,
    and a field costs about 10 ms on a 500 x 500 grid (up to 40 ns a cell), where the
    rest of such a call costs 0.3 ms. A crc32 of the cells finds it (about 0.05 ms
    there); the cells are compared before one is used."""
    import zlib

    from ._kernels.collision import field_words

    b = np.ascontiguousarray(blocked, dtype=bool)
    if b.size > _FIELDS_CELLS:  # a large map is a GridMap kept by its caller, mostly
        words = field_words(b)
        words.flags.writeable = False
        return words
    key = (b.shape, zlib.crc32(b.view(np.uint8)))
    got = _FIELDS.pop(key, None)
    if got is None or not np.array_equal(got[0], b):
        got = (b.copy(), field_words(b))
        got[1].flags.writeable = False
    _FIELDS[key] = got
    while len(_FIELDS) > _FIELDS_MAX:
        del _FIELDS[next(iter(_FIELDS))]
    return got[1]


def _touch_margin(cols: int, rows: int) -> float:
    """`ncrrt._kernels.collision.touch_margin`, in Python (its constants read once)."""
    if not _MARGIN:
        from ._kernels.collision import EDGE_EPS, TOUCH_REL

        _MARGIN.extend((EDGE_EPS, TOUCH_REL))
    return _MARGIN[0] + _MARGIN[1] * max(cols, rows)


def _only(params: dict, takes) -> dict:
    """`params` restricted to the names in `takes` (None: all of them)."""
    if takes is None:
        return params
    if isinstance(takes, str):
        raise InputError(
            f"suggested_params takes parameter names, got the string {takes!r}; for a "
            "planner pass ncrrt.get_planner(name).parameters()"
        )
    names = set(takes)
    return {k: v for k, v in params.items() if k in names}


def _disc_kernel(r: float, sub: int = 8) -> np.ndarray:
    """Area fraction of every cell covered by a disc of radius r (cells) at a cell centre."""
    R = int(math.ceil(r + 0.5))
    offs = (np.arange(sub) + 0.5) / sub - 0.5  # subsample offsets inside a cell
    c = np.arange(-R, R + 1, dtype=float)
    # x = cell centre offset + subsample offset
    xs = (c[:, None] + offs[None, :]).reshape(-1)
    inside = (xs[:, None] ** 2 + xs[None, :] ** 2) <= r * r
    n = 2 * R + 1
    return inside.reshape(n, sub, n, sub).mean(axis=(1, 3))


def _narrowness(blocked: np.ndarray, r: float) -> np.ndarray:
    ker = _disc_kernel(r)
    R = ker.shape[0] // 2
    H, W = blocked.shape
    padded = np.ones((H + 2 * R, W + 2 * R))
    padded[R : R + H, R : R + W] = blocked
    shape = (padded.shape[0] + ker.shape[0] - 1, padded.shape[1] + ker.shape[1] - 1)
    conv = np.fft.irfft2(np.fft.rfft2(padded, shape) * np.fft.rfft2(ker, shape), shape)
    # 'valid' part: the disc around cell (r, c) of the original map
    full = conv[2 * R : 2 * R + H, 2 * R : 2 * R + W]
    frac = full / ker.sum()
    return np.clip(frac, 0.0, 1.0)
