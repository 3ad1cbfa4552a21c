"""Configuration spaces with exact compiled collision: planar arms and rigid footprints.

* `ArmSpace`: a planar arm of 2 to 7 revolute joints (links are segments from joint to
  joint; joint i's angle is relative to link i - 1, joint 0's to the x axis) among
  polygons, discs and/or a grid map. Joints wrap (SO(2), [-pi, pi)) or have limits.
* `FootprintSpace`: a rectangle or polygon at (x, y, theta) on any map `load_map` reads,
  in its world units; theta wraps.

Both are world kinds of the compiled kernels (`ncrrt._kernels.cspace`): their data are
arrays the loop reads inline, compiled once and cached on disk, for every instance.

Motions are checked by the certified clearance rule, not a fixed resolution: from a
configuration whose workspace clearance is c, a step that moves no robot point by more
than c is free (arm: sum over joints of |delta_j| x the reach beyond joint j; footprint:
translation + radius x rotation). The check steps along each motion by that rule, so
**every returned path is collision-free by construction** (for the exact geometry:
segments, polygons, discs, the cells of the grid). Arm links do not collide with each
other (no self-collision). A motion that comes closer to an obstacle than
`min_clearance` is rejected (conservative).
"""

from __future__ import annotations

import itertools
import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._config import JIT
from ._jit import njit
from ._kernels.cspace import cspace_motion_free, cspace_point_free, robot_clearance, robot_hits
from .codes import N_COUNTS
from .errors import InputError
from .formats import load_map
from .goals import Disc as GoalDisc
from .maps import GridMap, _only
from .protocol import on_space_changed, space_changed

TWO_PI = 2.0 * math.pi
FIELD_WINDOW = 16  # cells searched around each cell for the grid clearance field
MAX_STEPS = 100_000  # certified steps per motion before it is rejected


@dataclass(frozen=True)
class DiscObstacle:
    """A disc obstacle of an `ArmSpace` at (x, y) with radius r. (A disc-shaped goal
    region is `ncrrt.goals.Disc`.)"""

    x: float
    y: float
    r: float


@njit(**JIT)
def _clearance_field(blocked, cell, k):
    """A lower bound on the distance from any point of each cell to a blocked cell or the
    outside of the map: the least rectangle-to-rectangle distance to a blocked cell within
    `k` cells (k x cell where there is none); 0 on blocked cells."""
    rows, cols = blocked.shape
    out = np.empty((rows, cols))
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c]:
                out[r, c] = 0.0
                continue
            best = float(k)
            for dr in range(-k, k + 1):
                for dc in range(-k, k + 1):
                    rr = r + dr
                    cc = c + dc
                    inside = 0 <= rr < rows and 0 <= cc < cols
                    if inside and not blocked[rr, cc]:
                        continue
                    gx = max(abs(dc) - 1, 0)
                    gy = max(abs(dr) - 1, 0)
                    t = math.sqrt(gx * gx + gy * gy)
                    if t < best:
                        best = t
            out[r, c] = best * cell
    return out


def _polygon(p: Any, what: str) -> np.ndarray:
    a = np.asarray(p, dtype=float)
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < 3 or not np.all(np.isfinite(a)):
        raise InputError(f"{what} must be 3 or more finite (x, y) vertices, got {p!r}")
    return a


#: the C-spaces built on each grid map, made anew when it changes (`_CSpace._grid_changed`)
_ON_GRID: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


@on_space_changed
def _rebuild_on(space: Any) -> None:
    for cs in list(_ON_GRID.get(space, ())):
        cs._grid_changed()


class _CSpace:
    """What ArmSpace and FootprintSpace share: bounds, periods, the packed world, checks."""

    kind: int
    lo: np.ndarray
    hi: np.ndarray
    period: np.ndarray
    grid: GridMap | None
    polygons: list[np.ndarray]
    discs: list[DiscObstacle]
    min_clearance: float
    suggested: dict  # parameters a scenario suggests (its iteration budget, ...)
    fixed_world = True  # exact collision data fixed when built (`protocol.Space`)
    _args: tuple  # (args, kwargs) the constructor was given, checked: `_grid_changed`

    def __setattr__(self, name: str, value: Any) -> None:
        """A built space's collision data is packed when it is built, so its fields are
        fixed then: reassigning one (``arm.discs = ...``) would leave a stale world, and is
        refused (build a new space). `suggested` stays free (a scenario's budget). Its
        grid map may change (a `GridMap` field reassigned): the space is built anew on
        it (`_grid_changed`)."""
        if "_wf" in self.__dict__ and name[0] != "_" and name != "suggested":
            kind = type(self).__name__
            raise AttributeError(
                f"{kind}.{name} is fixed when the space is built (its collision data is "
                f"packed then): build a new {kind}"
            )
        object.__setattr__(self, name, value)

    def _built(self, args: tuple, kwargs: dict) -> None:
        """The constructor's last step before packing the world (`_pack`, by the caller):
        its checked arguments kept (`_grid_changed`), the obstacles made immutable."""
        self._args = (args, kwargs)
        self.polygons = tuple(self.polygons)
        self.discs = tuple(self.discs)
        for a in self.polygons:
            a.setflags(write=False)
        self._follow_grid()

    def _follow_grid(self) -> None:
        """Be built anew when the grid map it is built on changes (`_rebuild_on`)."""
        if self.grid is not None:
            _ON_GRID.setdefault(self.grid, weakref.WeakSet()).add(self)

    def __setstate__(self, state: dict) -> None:
        """Unpickled or deep-copied (a bench worker's copy): built on its grid map as the
        original, and its arrays read-only again, as the constructor left them (numpy
        unpickles arrays writable: a writable grid is another compiled world type, and a
        worker's first plan compiled the entry and 18 functions more for it)."""
        self.__dict__.update(state)
        for name in ("_blocked", "links", "footprint", "polygons"):
            value = self.__dict__.get(name)
            for a in value if isinstance(value, tuple) else (value,):
                if isinstance(a, np.ndarray):
                    a.setflags(write=False)
        self._follow_grid()

    def _grid_changed(self) -> None:
        """Its grid map changed in place: everything worked out from it (bounds, the
        clearance field, the packed world) is made anew by the constructor on the same
        arguments, and what plan() kept for this space is dropped."""
        args, kw = self._args
        old = dict(self.__dict__)
        self.__dict__.clear()
        try:
            type(self).__init__(self, *args, **kw)
        except BaseException:
            self.__dict__.update(old)
            raise
        self.suggested = old["suggested"]
        space_changed(self)

    @property
    def dim(self) -> int:
        return int(self.lo.size)

    @property
    def wrap(self) -> tuple[bool, ...]:
        return tuple(bool(p > 0) for p in self.period)

    def describe_bounds(self) -> str:
        return " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(self.lo, self.hi, strict=True))

    def canonical(self, points) -> np.ndarray:
        """`points` with wrapped axes brought into [lo, hi)."""
        p = np.array(points, dtype=float)
        w = self.period > 0
        x, lo, hi = p[..., w], self.lo[w], self.hi[w]
        inside = (x >= lo) & (x < hi)  # in range already: kept bit for bit
        p[..., w] = np.where(inside, x, lo + np.mod(x - lo, self.period[w]))
        return p

    def delta(self, a, b) -> np.ndarray:
        """b - a, the shortest way round on wrapped axes."""
        t = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
        w = self.period > 0
        t[..., w] -= self.period[w] * np.floor(t[..., w] / self.period[w] + 0.5)
        return t

    def distance(self, a, b) -> float:
        return float(np.linalg.norm(self.delta(a, b)))

    def contains(self, point) -> bool:
        p = self.canonical(point)
        return bool(np.all(p >= self.lo) and np.all(p <= self.hi))

    # ---- the packed world
    def _obstacle_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        edges, polys = [], []
        for poly in self.polygons:
            polys.append((len(edges), len(poly)))
            for i in range(len(poly)):
                a, b = poly[i], poly[(i + 1) % len(poly)]
                edges.append((a[0], a[1], b[0], b[1]))
        discs = [(d.x, d.y, d.r) for d in self.discs]
        return (
            np.array(edges, dtype=float).reshape(-1, 4),
            np.array(polys, dtype=float).reshape(-1, 2),
            np.array(discs, dtype=float).reshape(-1, 3),
        )

    def _pack(self, robot: np.ndarray, n: int, base=(0.0, 0.0), rfp: float = 0.0) -> None:
        from ._kernels import cspace as K

        edges, polys, discs = self._obstacle_arrays()
        g = self.grid
        head = np.zeros(K.HEADER)
        head[K.H_N] = n
        head[K.H_BX], head[K.H_BY] = base
        head[K.H_NE], head[K.H_NP], head[K.H_ND] = len(edges), len(polys), len(discs)
        head[K.H_MINC] = self.min_clearance
        head[K.H_MAXSTEPS] = MAX_STEPS
        head[K.H_RFP] = rfp
        parts = [head, robot]
        off = K.HEADER + robot.size
        head[K.H_OFF_EDGES] = off
        parts.append(edges.ravel())
        off += edges.size
        head[K.H_OFF_POLYS] = off
        parts.append(polys.ravel())
        off += polys.size
        head[K.H_OFF_DISCS] = off
        parts.append(discs.ravel())
        off += discs.size
        boxes = np.array(
            [[p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max()] for p in self.polygons],
            dtype=float,
        ).reshape(-1, 4)
        head[K.H_OFF_PBOX] = off
        parts.append(boxes.ravel())
        off += boxes.size
        if g is not None:
            head[K.H_GRID] = 1
            head[K.H_ROWS], head[K.H_COLS] = g.rows, g.cols
            b = np.ascontiguousarray(g.blocked)
            field = _clearance_field(b, float(g.cell_size), FIELD_WINDOW)
            pre = np.zeros((g.rows, g.cols + 1))
            pre[:, 1:] = np.cumsum(b, axis=1)
            head[K.H_OFF_FIELD] = off
            parts.append(field.ravel())
            off += field.size
            head[K.H_OFF_PRE] = off
            parts.append(pre.ravel())
            self._blocked = b.view(np.uint8)
            org, inv = g.origin, 1.0 / g.cell_size
        else:
            self._blocked = np.zeros((1, 1), dtype=np.uint8)
            org, inv = (0.0, 0.0), 1.0
        self._blocked.flags.writeable = False  # one array type for every world
        per = self.period if np.any(self.period > 0) else np.zeros(0)
        self._wf = np.concatenate([[org[0], org[1], inv, 0.0, float(per.size)], per, *parts])
        self._data = self._wf[5 + per.size :]
        self._org = np.array(org, dtype=float)
        self._inv = float(inv)
        self._per = np.ascontiguousarray(per)

    def pack_world(self, flags, errors, *, step, span, resolution=None, ahead=False):
        """The compiled world (`ncrrt.protocol.Space`): the kind's exact collision data
        and the grid; motions are certified by the kernel, whatever their length."""
        from .protocol import WorldPack

        return WorldPack(self.kind, self._blocked, self._wf, self.lo, self.hi, 0, 2)

    # ---- checks from Python (the same compiled kernels the loop runs)
    def is_free(self, points) -> np.ndarray | bool:
        """Validity of one configuration (bool) or of an (m, d) array ((m,) bool)."""
        p = np.atleast_2d(self.canonical(points))
        if p.shape[1] != self.dim:
            raise InputError(f"configurations have {self.dim} coordinates, got {p.shape[1]}")
        out = _points_free(
            self.kind,
            self._data,
            self._blocked,
            self._org,
            self._inv,
            self.lo,
            self.hi,
            self._per,
            np.ascontiguousarray(p),
        )
        return bool(out[0]) if np.ndim(points) == 1 else out

    def motion_free(self, a, b) -> bool:
        """The certified motion check of a-b (module docs)."""
        a = np.ascontiguousarray(self.canonical(a))
        b = np.ascontiguousarray(self.canonical(b))
        return bool(
            _motion_free(
                self.kind,
                self._data,
                self._blocked,
                self._org,
                self._inv,
                self.lo,
                self.hi,
                self._per,
                a,
                b,
            )
        )

    def clearance(self, q) -> float:
        """A lower bound on the workspace clearance of configuration `q` (exact against
        polygons and discs; against a grid, the clearance field's bound); -1 in collision."""
        q = np.ascontiguousarray(self.canonical(q))
        return float(_clearance(self.kind, self._data, self._blocked, self._org, self._inv, q))

    def interpolate(self, a, b, n: int) -> np.ndarray:
        """n + 1 configurations evenly spaced from a to b, the shortest way round."""
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        out = self.canonical(np.asarray(a, dtype=float) + t * self.delta(a, b)[None, :])
        out[-1] = self.canonical(b)
        return out

    def densify(self, path, spacing: float) -> np.ndarray:
        """`path` with configurations added so that consecutive ones are at most `spacing`
        apart (in the space's distance)."""
        path = np.asarray(path, dtype=float)
        if len(path) < 2:
            return path.copy()
        parts = [path[:1]]
        for a, b in itertools.pairwise(path):
            n = max(1, math.ceil(self.distance(a, b) / spacing))
            parts.append(self.interpolate(a, b, n)[1:])
        return np.concatenate(parts)

    def path_length(self, path) -> float:
        path = np.asarray(path, dtype=float)
        return float(sum(self.distance(a, b) for a, b in itertools.pairwise(path)))

    def route_points(self, path) -> np.ndarray:
        """Workspace points a route classification follows along `path`: the arm's tip or
        the footprint's reference point, at dense configurations."""
        dense = self.densify(path, 0.02)
        return np.array([self.reference_point(q) for q in dense]).reshape(-1, 2)

    def reference_point(self, q) -> np.ndarray:  # pragma: no cover - overridden
        raise NotImplementedError


def _as_obstacles(obstacles) -> tuple[list[np.ndarray], list[DiscObstacle], GridMap | None]:
    if obstacles is None:
        return [], [], None
    if isinstance(obstacles, (GridMap, DiscObstacle)):
        obstacles = [obstacles]
    polys: list[np.ndarray] = []
    discs: list[DiscObstacle] = []
    grid = None
    for i, o in enumerate(obstacles):
        if isinstance(o, GridMap):
            if grid is not None:
                raise InputError("give at most one grid map among the obstacles")
            grid = o
        elif isinstance(o, GoalDisc):
            raise InputError(
                f"obstacle {i}: ncrrt.goals.Disc is a goal region; a disc obstacle is "
                "ncrrt.DiscObstacle(x, y, r)"
            )
        elif isinstance(o, DiscObstacle):
            if not (math.isfinite(o.x) and math.isfinite(o.y) and o.r > 0):
                raise InputError(f"obstacle {i}: a disc needs a finite centre and radius > 0")
            discs.append(o)
        else:
            polys.append(_polygon(o, f"obstacle {i}"))
    return polys, discs, grid


class ArmSpace(_CSpace):
    """A planar arm of n = 2..7 revolute joints among obstacles (module docs).

    Parameters
    ----------
    links : the n link lengths (> 0).
    base : the workspace position of joint 0.
    joints : "wrap" (every joint circular on [-pi, pi)), or one entry per joint: None
        for a wrapping joint or (lo, hi) limits in radians for a limited one.
    obstacles : polygons (sequences of (x, y) vertices), `DiscObstacle`s and at most one
        `GridMap`, in one sequence (or a lone GridMap).
    min_clearance : motions closer than this to an obstacle are rejected; default
        1e-6 x the arm's reach.
    route_joint : the arm point a route classification follows (`route_points`): 0 the
        base, i joint i, n (default) the tip.
    """

    def __init__(
        self,
        links: Sequence[float],
        base: Sequence[float] = (0.0, 0.0),
        joints: str | Sequence[Any] = "wrap",
        obstacles: Any = None,
        *,
        min_clearance: float | None = None,
        route_joint: int | None = None,
    ) -> None:
        from .codes import WORLD_ARM

        lengths = np.asarray(links, dtype=float).reshape(-1)
        n = lengths.size
        if not 2 <= n <= 7:
            raise InputError(f"an arm has 2 to 7 links, got {n}")
        if not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
            raise InputError("link lengths must be finite and > 0")
        bx, by = (float(v) for v in base)
        if joints == "wrap":
            joints = [None] * n
        if isinstance(joints, str) or len(joints) != n:
            raise InputError(f'joints must be "wrap" or one entry per joint ({n})')
        lo, hi, per = np.empty(n), np.empty(n), np.zeros(n)
        for j, lim in enumerate(joints):
            if lim is None:
                lo[j], hi[j], per[j] = -math.pi, math.pi, TWO_PI
            else:
                a, b = (float(v) for v in lim)
                if not (math.isfinite(a) and math.isfinite(b) and a < b):
                    raise InputError(f"joint {j}: limits must be finite with lo < hi, got {lim}")
                lo[j], hi[j] = a, b
        self.route_joint = n if route_joint is None else int(route_joint)
        if not 0 <= self.route_joint <= n:
            raise InputError(f"route_joint must be 0..{n}, got {route_joint}")
        self.kind, self.suggested = WORLD_ARM, {}
        lengths.setflags(write=False)  # packed into the world: fixed as the rest
        self.links = lengths
        self.base = (bx, by)
        self.lo, self.hi, self.period = lo, hi, per
        self.polygons, self.discs, self.grid = _as_obstacles(obstacles)
        reach = float(lengths.sum())
        self.min_clearance = 1e-6 * reach if min_clearance is None else float(min_clearance)
        coeff = np.cumsum(lengths[::-1])[::-1]  # R_j: the reach beyond joint j
        obst = (*self.polygons, *self.discs, *([self.grid] if self.grid is not None else []))
        kw = {"min_clearance": min_clearance, "route_joint": route_joint}
        self._built((lengths, (bx, by), joints, obst), kw)
        self._pack(np.concatenate([lengths, coeff]), n, (bx, by))

    def __repr__(self) -> str:
        return (
            f"ArmSpace({len(self.links)} links {self.links.tolist()}, base {self.base}, "
            f"{len(self.polygons)} polygons, {len(self.discs)} discs"
            f"{', a grid' if self.grid is not None else ''})"
        )

    def joint_points(self, q) -> np.ndarray:
        """(n + 1, 2) workspace positions of the joints and the tip at configuration q."""
        phi = np.cumsum(np.asarray(q, dtype=float))
        steps = self.links[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        return np.vstack([self.base, self.base + np.cumsum(steps, axis=0)])

    def reference_point(self, q) -> np.ndarray:
        return self.joint_points(q)[self.route_joint]

    def suggested_params(self, takes=None) -> dict:
        """step 0.25 rad and cluster radius 0.25 rad (joint space), for any planner, then
        `suggested` (a scenario's own, e.g. its iteration budget); with `takes` (parameter
        names), only those."""
        return _only({"step": 0.25, "radius": 0.25, **self.suggested}, takes)


class FootprintSpace(_CSpace):
    """A rigid footprint at (x, y, theta) on a grid map (module docs).

    Parameters
    ----------
    map : a `GridMap` or anything `load_map` reads; coordinates are its world units.
    footprint : (length, width) of a rectangle centred on the reference point, length
        along the heading, or polygon vertices (x, y) in the body frame.
    min_clearance : motions closer than this to an obstacle are rejected; default
        1e-6 x the map's diagonal.
    """

    def __init__(
        self, map: Any, footprint: Sequence[Any], *, min_clearance: float | None = None
    ) -> None:
        from .codes import WORLD_FOOTPRINT

        g = map if isinstance(map, GridMap) else load_map(map)
        fp = np.asarray(footprint, dtype=float)
        if fp.shape == (2,):
            L, W = float(fp[0]), float(fp[1])
            if not (L > 0 and W > 0 and math.isfinite(L) and math.isfinite(W)):
                raise InputError("a rectangle footprint needs length and width > 0")
            fp = np.array([[L / 2, W / 2], [-L / 2, W / 2], [-L / 2, -W / 2], [L / 2, -W / 2]])
        fp = _polygon(fp, "footprint")
        self.kind, self.suggested = WORLD_FOOTPRINT, {}
        self.map = g
        self.grid = g
        self.footprint = fp
        self.polygons, self.discs = [], []
        self.lo = np.array([g.lo[0], g.lo[1], -math.pi])
        self.hi = np.array([g.hi[0], g.hi[1], math.pi])
        self.period = np.array([0.0, 0.0, TWO_PI])
        diag = math.hypot(*(g.hi - g.lo))
        self.min_clearance = 1e-6 * diag if min_clearance is None else float(min_clearance)
        self.radius = float(np.max(np.hypot(fp[:, 0], fp[:, 1])))
        fp.setflags(write=False)
        self._built((g, fp), {"min_clearance": min_clearance})
        self._pack(fp.ravel().copy(), len(fp), rfp=self.radius)

    def __repr__(self) -> str:
        return f"FootprintSpace({self.map!r}, footprint of {len(self.footprint)} vertices)"

    def outline(self, q) -> np.ndarray:
        """(n, 2) workspace vertices of the footprint at configuration q."""
        c, s = math.cos(q[2]), math.sin(q[2])
        fp = self.footprint
        return np.stack([q[0] + c * fp[:, 0] - s * fp[:, 1], q[1] + s * fp[:, 0] + c * fp[:, 1]], 1)

    def reference_point(self, q) -> np.ndarray:
        return np.asarray(q[:2], dtype=float)

    def suggested_params(self, takes=None) -> dict:
        """The map's suggested step and radius (world units), else (pixel maps) half the
        footprint's radius, at least 2 cells, for both; with `takes`, only those."""
        got = self.map.suggested_params(takes)
        if not got:
            s = float(f"{max(2.0 * self.map.cell_size, self.radius / 2):.3g}")
            got = {"step": s, "radius": s}
        return _only({**got, **self.suggested}, takes)


@njit(**JIT)
def _points_free(kind, data, blocked, org, inv, lo, hi, period, pts):
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    out = np.zeros(pts.shape[0], dtype=np.bool_)
    for i in range(pts.shape[0]):
        out[i] = cspace_point_free(kind, data, blocked, org, inv, lo, hi, period, pts[i], counts)
    return out


@njit(**JIT)
def _motion_free(kind, data, blocked, org, inv, lo, hi, period, a, b):
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    q = np.empty(a.shape[0])
    return cspace_motion_free(kind, data, blocked, org, inv, lo, hi, period, a, b, q, counts)


@njit(**JIT)
def _clearance(kind, data, blocked, org, inv, q):
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    if robot_hits(kind, data, blocked, org, inv, q, counts):
        return -1.0
    return robot_clearance(kind, data, org, inv, q, np.inf)


def __getattr__(name: str):
    if name == "Disc":  # its old name, kept for one release
        import warnings

        warnings.warn(
            "ncrrt.cspace.Disc is now ncrrt.DiscObstacle (ncrrt.goals.Disc is a goal region)",
            DeprecationWarning,
            stacklevel=2,
        )
        return DiscObstacle
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
