"""Car-like robots: a footprint that drives Dubins or Reeds-Shepp curves on a map.

* `DubinsSpace`: forward only (Dubins 1957), turning radius r.
* `ReedsSheppSpace`: forward and reverse (Reeds and Shepp 1990), with a cost factor for
  reverse driving and a penalty per cusp.

A configuration is (x, y, heading) in the map's world units and radians (heading
wrapped to [-pi, pi)). The footprint is a rectangle (length, width), a polygon in the
body frame (x forward), or a disc (a number: its radius; a point robot with a size),
checked as the regular 16-gon around it (conservative, 2% larger).

**Metric.** The distance from configuration a to b is the cost of the cheapest curve
from a to b (`ncrrt.curves`): for Dubins its length; for Reeds-Shepp

    cost = forward length + reverse_cost x reverse length + cusp_penalty x cusps

(`reverse_cost` > 0 multiplies the arc length driven in reverse, `cusp_penalty` >= 0 is
a distance added per change of gear; 1 and 0 give the shortest path, OMPL's metric).
The metric is not symmetric for Dubins, nor for Reeds-Shepp with weights: a tree grown
from the goal uses cost(x -> node) (the car drives from x into the tree), one from the
start cost(node -> x). EXTEND drives `step` (arc length) along the curve; every edge is
the cheapest curve from the configuration the car drives from to the one it drives to,
so a returned path is the sequence of curves between consecutive configurations
(`curves_of`, `sample`), and ``PlanResult.length`` is their total arc length
(`path_length`; `path_cost` their cost).

**Collision.** Motions are checked along the curve by the certified clearance rule of
`FootprintSpace` (a footprint point moves at most speed x arc length; see
`ncrrt._kernels.car`): no accepted motion lets the footprint touch a blocked cell or
leave the map.

Every one-tree and two-tree family runs on these spaces through the car moves
(`ncrrt._kernels.car`); rrt-star's costs, choose-parent and rewire use the curve cost
(`ncrrt._kernels.car.car_star_insert`), and `ncrrt.simplify` shortens along curves by
the metric. Known limits: goal tolerances and `Disc` goals are refused (use a
`goals.Box`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .codes import WORLD_DUBINS, WORLD_REEDS_SHEPP
from .cspace import TWO_PI, FootprintSpace, _polygon
from .curves import CurvePath, dubins_path, reeds_shepp_path
from .errors import InputError
from .formats import load_map
from .maps import GridMap, _only

__all__ = ["CarSpace", "DubinsSpace", "ReedsSheppSpace"]

DISC_SIDES = 16  # a disc footprint is checked as the regular polygon of this many sides


def _positive(value: Any, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def _footprint(footprint: Any) -> tuple[np.ndarray, float | None]:
    """(polygon vertices in the body frame, disc radius or None)."""
    if isinstance(footprint, (int, float, np.integer, np.floating)) and not isinstance(
        footprint, bool
    ):
        rho = _positive(footprint, "a disc footprint's radius")
        k = np.arange(DISC_SIDES) + 0.5
        big = rho / math.cos(math.pi / DISC_SIDES)  # the polygon's sides touch the disc
        a = TWO_PI * k / DISC_SIDES
        return np.stack([big * np.cos(a), big * np.sin(a)], axis=1), rho
    try:
        fp = np.asarray(footprint, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            "the footprint must be a radius, (length, width) or polygon vertices, "
            f"got {footprint!r}"
        ) from None
    if fp.shape == (2,):
        L, W = float(fp[0]), float(fp[1])
        if not (L > 0 and W > 0 and math.isfinite(L) and math.isfinite(W)):
            raise InputError("a rectangle footprint needs length and width > 0")
        fp = np.array([[L / 2, W / 2], [-L / 2, W / 2], [-L / 2, -W / 2], [L / 2, -W / 2]])
    return _polygon(fp, "footprint"), None


class CarSpace(FootprintSpace):
    """What DubinsSpace and ReedsSheppSpace share (module docs)."""

    reverse_cost: float = 1.0
    cusp_penalty: float = 0.0
    curve_kind: str = ""

    def __init__(
        self,
        map: Any,
        footprint: Any,
        turning_radius: float,
        *,
        min_clearance: float | None = None,
        _kind: int,
        _rc: float = 1.0,
        _cp: float = 0.0,
    ) -> None:
        g = map if isinstance(map, GridMap) else load_map(map)
        fp, rho = _footprint(footprint)
        r = _positive(turning_radius, "the turning radius")
        self.kind, self.suggested = _kind, {}
        self.map = g
        self.grid = g
        self.footprint = fp
        self.disc_radius = rho
        self.turning_radius = r
        self.polygons, self.discs = [], []
        self.lo = np.array([g.lo[0], g.lo[1], -math.pi])
        self.hi = np.array([g.hi[0], g.hi[1], math.pi])
        self.period = np.array([0.0, 0.0, TWO_PI])
        diag = math.hypot(*(g.hi - g.lo))
        self.min_clearance = 1e-6 * diag if min_clearance is None else float(min_clearance)
        self.radius = float(np.max(np.hypot(fp[:, 0], fp[:, 1])))
        from ._kernels import car as K

        car = np.zeros(K.CAR_N)
        car[K.P_RS] = 1.0 if _kind == WORLD_REEDS_SHEPP else 0.0
        car[K.P_R] = r
        car[K.P_RC] = _rc
        car[K.P_CP] = _cp
        car[K.P_LB] = min(1.0, _rc)
        # the fastest footprint point per unit arc length on a left / right arc: its
        # distance from the centre of rotation (0, +-r), over r
        car[K.P_VL] = float(np.max(np.hypot(fp[:, 0], fp[:, 1] - r))) / r
        car[K.P_VR] = float(np.max(np.hypot(fp[:, 0], fp[:, 1] + r))) / r
        # boundary cells: blocked with a free 4-neighbour (`_kernels.car.near_clearance`)
        b = np.asarray(g.blocked, dtype=bool)
        free = ~b
        nb = np.zeros_like(b)
        nb[:-1] |= free[1:]
        nb[1:] |= free[:-1]
        nb[:, :-1] |= free[:, 1:]
        nb[:, 1:] |= free[:, :-1]
        bpre = np.zeros((g.rows, g.cols + 1))
        bpre[:, 1:] = np.cumsum(b & nb, axis=1)
        self._pack(np.concatenate([fp.ravel(), car, bpre.ravel()]), len(fp), rfp=self.radius)

    def __repr__(self) -> str:
        what = f"disc r={self.disc_radius:g}" if self.disc_radius else f"{len(self.footprint)}-gon"
        return (
            f"{type(self).__name__}({self.map!r}, footprint {what}, "
            f"turning radius {self.turning_radius:g})"
        )

    # ---- the curves
    def curve(self, a: Sequence[float], b: Sequence[float]) -> CurvePath:
        """The curve the car drives from configuration a to b (the cheapest)."""
        if self.kind == WORLD_DUBINS:
            return dubins_path(a, b, self.turning_radius)
        return reeds_shepp_path(a, b, self.turning_radius, self.reverse_cost, self.cusp_penalty)

    def curves_of(self, path) -> list[CurvePath]:
        """The curves between consecutive configurations of `path`."""
        path = np.asarray(path, dtype=float)
        return [self.curve(a, b) for a, b in itertools.pairwise(path)]

    def distance(self, a, b) -> float:
        """The metric: the cost of the cheapest curve from a to b (module docs)."""
        from ._kernels.car import py_cost

        a = np.ascontiguousarray(a, dtype=float)
        b = np.ascontiguousarray(b, dtype=float)
        return float(py_cost(self._data, a, b))

    def path_length(self, path) -> float:
        """Total arc length of the curves along `path` (nan for an empty path)."""
        path = np.asarray(path, dtype=float)
        if len(path) == 0:
            return math.nan
        return float(sum(c.length for c in self.curves_of(path)))

    def path_cost(self, path) -> float:
        """Total cost (the metric) of the curves along `path`."""
        path = np.asarray(path, dtype=float)
        return float(sum(self.distance(a, b) for a, b in itertools.pairwise(path)))

    def sample(self, path, spacing: float) -> np.ndarray:
        """Poses along the curves of `path` with no gap above `spacing` (arc length),
        every configuration of `path` included: (m, 4) rows of (x, y, heading, gear)."""
        path = np.asarray(path, dtype=float)
        if len(path) == 0:
            return np.zeros((0, 4))
        if len(path) == 1:
            return np.array([[*path[0], 1.0]])
        parts = []
        for i, c in enumerate(self.curves_of(path)):
            pts = c.points(spacing)
            parts.append(pts if i == 0 else pts[1:])
        return np.concatenate(parts)

    def cusps(self, path) -> np.ndarray:
        """The configurations along `path` where the car changes gear: (k, 3)."""
        out = []
        last = 0
        for c in self.curves_of(path):
            s = 0.0
            for seg in c.segments:
                if seg == 0.0:
                    continue
                g = 1 if seg > 0 else -1
                if last and g != last:
                    out.append(c.at(s)[:3])
                last = g
                s += abs(seg)
        return np.array(out, dtype=float).reshape(-1, 3)

    def interpolate(self, a, b, n: int) -> np.ndarray:
        """n + 1 configurations evenly spaced in arc length along the curve a -> b."""
        c = self.curve(a, b)
        out = np.array([c.at(c.length * i / n)[:3] for i in range(n + 1)])
        out[-1] = self.canonical(b)
        return self.canonical(out)

    def densify(self, path, spacing: float) -> np.ndarray:
        """Configurations along the curves of `path`, no gap above `spacing`."""
        path = np.asarray(path, dtype=float)
        if len(path) < 2:
            return path.copy()
        return self.canonical(self.sample(path, spacing)[:, :3])

    def motion_free(self, a, b) -> bool:
        """The certified check of the curve a -> b (what the planners run)."""
        from ._kernels.car import py_motion_free

        a = np.ascontiguousarray(self.canonical(a))
        b = np.ascontiguousarray(self.canonical(b))
        return bool(
            py_motion_free(self._data, self._blocked, self._org, self._inv, self.lo, self.hi, a, b)
        )

    def nearest(self, nodes, queries, reverse: bool = False) -> np.ndarray:
        """For each query, the index of the node nearest it by the metric, the way the
        planners find it (a k-d index searched best first with the curve cost's lower
        bound; ties: the lowest index). `reverse`: a goal tree's distance, cost(query ->
        node); else cost(node -> query)."""
        from ._kernels.car import entry_address, py_nearest

        nodes = np.ascontiguousarray(self.canonical(np.atleast_2d(nodes)), dtype=float)
        q = np.ascontiguousarray(self.canonical(np.atleast_2d(queries)), dtype=float)
        if nodes.shape[1] != 3 or q.shape[1] != 3 or len(nodes) == 0:
            raise InputError("nearest takes (n >= 1, 3) nodes and (m, 3) queries")
        return py_nearest(
            self.kind,
            self._blocked,
            self._wf,
            self.lo,
            self.hi,
            entry_address(),
            nodes,
            q,
            1 if reverse else 0,
        )

    def suggested_params(self, takes=None) -> dict:
        """step and radius: the map's suggestion (world units), else the larger of the
        turning radius and 2 cells (a step of about r lets EXTEND turn noticeably);
        then the scenario's own; with `takes`, only those."""
        got = self.map.suggested_params(takes)
        if not got:
            s = float(f"{max(2.0 * self.map.cell_size, self.turning_radius):.3g}")
            got = {"step": s, "radius": s}
        return _only({**got, **self.suggested}, takes)


class DubinsSpace(CarSpace):
    """A footprint driving forward-only Dubins curves of turning radius
    `turning_radius` on `map` (anything `load_map` reads; world units). See the module
    docs for the footprint, the metric and the checks.

    Parameters
    ----------
    map : a `GridMap` or a map file.
    footprint : a radius (disc), (length, width) of a rectangle centred on the reference
        point (length along the heading), or polygon vertices (x, y) in the body frame.
    turning_radius : the car's least turning radius (world units, > 0).
    min_clearance : motions closer than this to an obstacle are rejected; default 1e-6
        x the map's diagonal.
    """

    curve_kind = "dubins"

    def __init__(
        self,
        map: Any,
        footprint: Any,
        turning_radius: float,
        *,
        min_clearance: float | None = None,
    ) -> None:
        super().__init__(
            map, footprint, turning_radius, min_clearance=min_clearance, _kind=WORLD_DUBINS
        )


class ReedsSheppSpace(CarSpace):
    """A footprint driving Reeds-Shepp curves (forward and reverse) of turning radius
    `turning_radius` on `map`. Parameters as `DubinsSpace`, and:

    reverse_cost : > 0, multiplies the arc length driven in reverse in the metric
        (default 1).
    cusp_penalty : >= 0, a distance added to the metric per change of gear (default 0).
    """

    curve_kind = "reeds_shepp"

    def __init__(
        self,
        map: Any,
        footprint: Any,
        turning_radius: float,
        *,
        reverse_cost: float = 1.0,
        cusp_penalty: float = 0.0,
        min_clearance: float | None = None,
    ) -> None:
        rc = _positive(reverse_cost, "reverse_cost")
        try:
            cp = float(cusp_penalty)
        except (TypeError, ValueError):
            raise InputError(f"cusp_penalty must be a number, got {cusp_penalty!r}") from None
        if not (math.isfinite(cp) and cp >= 0.0):
            raise InputError(f"cusp_penalty must be a finite number >= 0, got {cusp_penalty!r}")
        self.reverse_cost = rc
        self.cusp_penalty = cp
        super().__init__(
            map,
            footprint,
            turning_radius,
            min_clearance=min_clearance,
            _kind=WORLD_REEDS_SHEPP,
            _rc=rc,
            _cp=cp,
        )
