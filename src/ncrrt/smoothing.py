"""Smoothing with a guarantee: a cubic B-spline through a simplified path's vertices,
never returned unless the space's own exact motion check accepts it.

`smooth_path(result)` first simplifies the path (`ncrrt.simplify`: vertex reduction and
shortcuts), then fits the C2 cubic B-spline that passes through its vertices
(`scipy.interpolate.make_interp_spline`, natural ends, centripetal parameters: the knot
gaps are the square roots of the segment lengths, which keeps the curve close to the
path). A shortcut path bends round obstacle corners with its vertices next to them;
a curve through the vertices leaves each bend on its outer side, away from the corner,
where an approximating spline would cut the corner into the obstacle. The curve is
sampled at most `spacing` apart and the curve returned is that polyline of samples:
every one of its segments passes the space's exact motion check (a grid's exact cell
traversal, the certified check of an arm or a footprint, points at the resolution for
a `BoxSpace`), the check the planner's own motions pass.

Where a segment fails, the path's point halfway along that piece is added to the points
the spline passes through, and it is fitted, sampled and checked again: the curve is
pulled onto the path there (it converges to the path as the points close up). After
`max_rounds` fits, or once the points number more than `MAX_POINTS_PER_VERTEX` per
vertex of the path (or a piece is shorter than a millionth of the path), the simplified
path itself is returned with ``smoothed`` False and the reason. So the result
is either a checked smooth curve or the shortcut path, and it says which.

Curvature is the spline's, kappa = |v x a| / |v|^3 from its derivatives at each sample
(finite: the spline is C2), with ``max_curvature`` its largest. On wrapped axes the path
is unwrapped (each step the shortest way round) before the fit, and the samples are
wrapped back into range.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import codes
from ._config import JIT_PY
from ._jit import njit
from ._kernels.collision import _grid_motion_free
from .errors import InputError
from .run_inputs import as_space

__all__ = ["SmoothedPath", "smooth_path"]

MAX_ROUNDS = 30  # default fits before the shortcut path is returned
MAX_POINTS_PER_VERTEX = 64  # points the spline may be pulled through, per path vertex


@dataclass
class SmoothedPath:
    """What `smooth_path` returns.

    path : (m, d) the curve sampled, start and goal included; every segment passes the
        space's exact motion check.
    smoothed : True for the B-spline; False when the shortcut path itself is returned.
    reason : why not smoothed ("" when smoothed).
    simplified : the shortcut path the spline was fitted to.
    through : the points the spline passes through (the vertices of `simplified`, plus
        those added where the curve had to be pulled onto the path).
    length : the length of `path` (the space's metric).
    max_curvature : the spline's largest curvature at the samples (1 / the map's unit);
        0 for a straight path, inf when the shortcut path is returned (its corners).
    curvature : per sample of `path` (nan for the shortcut path's vertices).
    rounds : fits made.
    checks : motion checks made.
    time_s : wall time of the call (the simplification included).
    """

    path: np.ndarray
    smoothed: bool
    reason: str
    simplified: np.ndarray
    through: np.ndarray
    length: float
    max_curvature: float
    curvature: np.ndarray = field(repr=False)
    rounds: int = 0
    checks: int = 0
    time_s: float = 0.0


@njit(**JIT_PY)
def _grid_segments_free(blocked, org, inv, pts, counts, out):
    """Per segment of `pts` (m, 2) into `out` (bool[m - 1]): the grid's exact cell
    traversal accepts it (`_grid_motion_free`, its compiled body: no Python wrapper of
    it compiled)."""
    for i in range(pts.shape[0] - 1):
        out[i] = _grid_motion_free(
            blocked, org, inv, pts[i, 0], pts[i, 1], pts[i + 1, 0], pts[i + 1, 1], counts
        )


def _fit(q: np.ndarray):
    """The interpolating cubic B-spline through points `q` (centripetal parameters,
    natural ends) and its parameters at the points."""
    from scipy.interpolate import make_interp_spline

    gaps = np.sqrt(np.linalg.norm(np.diff(q, axis=0), axis=1))
    u = np.concatenate([[0.0], np.cumsum(gaps)])
    return make_interp_spline(u, q, k=3, bc_type="natural"), u


def _sample(spline, u: np.ndarray, q: np.ndarray, spacing: float):
    """Samples of `spline` between consecutive parameters `u` (the curve's pieces through
    consecutive points of `q`), about `spacing` apart: (points, curvature, piece of each
    segment from a sample to the next)."""
    ts, piece = [], []
    for i in range(len(u) - 1):
        chord = float(np.linalg.norm(q[i + 1] - q[i]))
        m = max(2, math.ceil(1.5 * chord / spacing))  # the curve can be longer than the chord
        t = np.linspace(u[i], u[i + 1], m + 1)
        ts.append(t if i == 0 else t[1:])
        piece.extend([i] * (len(t) - (1 if i else 0)))
    t = np.concatenate(ts)
    pts = spline(t)
    v, a = spline(t, 1), spline(t, 2)
    vv = (v * v).sum(1)
    cross2 = np.maximum(vv * (a * a).sum(1) - (v * a).sum(1) ** 2, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        kap = np.where(vv > 0, np.sqrt(cross2) / vv**1.5, np.nan)
    return pts, kap, np.array(piece[1:], dtype=np.int64)


def smooth_path(
    result_or_path: Any,
    space: Any = None,
    *,
    simplify: bool = True,
    seed: int = 0,
    spacing: float | None = None,
    max_rounds: int = MAX_ROUNDS,
) -> SmoothedPath:
    """A smooth curve along a path, checked by the space's exact motion check.

    result_or_path : a `PlanResult` (its path and space) or an (m, d) array of points.
    space : the path's space (a `GridMap`, `BoxSpace`, `ArmSpace`, `FootprintSpace`);
        needed with a bare path.
    simplify : first shorten the path with `ncrrt.simplify` (seeded by `seed`); False:
        the path is fitted as given.
    spacing : the largest gap between samples along the curve, about (default: half a
        cell on grids, the space's resolution for a `BoxSpace`, a hundredth of the
        path's length otherwise).
    max_rounds : fits (each after pulling the failing pieces onto the path) before the
        shortcut path is returned instead.
    """
    from .maps import GridMap
    from .result import PlanResult
    from .simplify import simplify as _simplify

    t0 = time.perf_counter()
    if isinstance(result_or_path, PlanResult):
        path = result_or_path.path
        space = result_or_path.space if space is None else space
    else:
        path = result_or_path
    if space is None:
        raise InputError("smooth_path needs the space the path lives in")
    sp = as_space(space)
    try:
        p = np.array(path, dtype=float)
    except (TypeError, ValueError):
        raise InputError("smooth_path takes a PlanResult or an (m, d) array of points") from None
    if p.ndim != 2 or len(p) < 1 or p.shape[1] != sp.dim:
        raise InputError(f"the path must be an (m, {sp.dim}) array of points, got {p.shape}")
    if not np.isfinite(p).all():
        raise InputError("the path holds a non-finite coordinate")
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, int) or max_rounds < 1:
        raise InputError(f"max_rounds must be a positive integer, got {max_rounds!r}")
    if simplify and len(p) >= 3:
        p = _simplify(p, sp, seed=seed)
    wrapped = any(getattr(sp, "wrap", ()))

    def steps(a: np.ndarray) -> np.ndarray:
        return sp.delta(a[:-1], a[1:]) if wrapped else np.diff(a, axis=0)

    total = float(np.linalg.norm(steps(p), axis=1).sum()) if len(p) > 1 else 0.0
    if spacing is None:
        if isinstance(sp, GridMap):
            spacing = 0.5 * sp.cell_size
        elif getattr(sp, "resolution", None):
            spacing = float(sp.resolution)
        else:
            spacing = max(total / 100.0, 1e-9)
    if not (isinstance(spacing, (int, float)) and math.isfinite(spacing) and spacing > 0):
        raise InputError(f"spacing must be a positive number, got {spacing!r}")
    checks = 0
    grid = None
    if isinstance(sp, GridMap):
        grid = (np.ascontiguousarray(sp.blocked).view(np.uint8), sp.lo, 1.0 / sp.cell_size)

    def free(points: np.ndarray) -> np.ndarray:
        """Per segment of `points`: passes the space's motion check."""
        nonlocal checks
        checks += len(points) - 1
        if grid is not None:
            counts = np.zeros(codes.N_COUNTS, dtype=np.int64)
            out = np.empty(len(points) - 1, dtype=np.bool_)
            _grid_segments_free(grid[0], grid[1], grid[2], points, counts, out)
            return out
        return np.array(
            [bool(sp.motion_free(points[i], points[i + 1])) for i in range(len(points) - 1)]
        )

    def done(out, smoothed, reason, through, kap, rounds) -> SmoothedPath:
        length = float(np.linalg.norm(steps(out), axis=1).sum()) if len(out) > 1 else 0.0
        finite = kap[np.isfinite(kap)]
        kmax = (float(finite.max()) if len(finite) else 0.0) if smoothed else math.inf
        elapsed = time.perf_counter() - t0
        return SmoothedPath(
            out, smoothed, reason, p, through, length, kmax, kap, rounds, checks, elapsed
        )

    if len(p) < 3:  # a point or one segment: its own curve
        if len(p) == 2 and not free(p).all():
            raise InputError("the path's segment fails the space's motion check")
        return done(p.copy(), True, "", p.copy(), np.zeros(len(p)), 0)
    verts = p.copy()
    if wrapped:  # unwrapped: each step the shortest way round
        verts = np.concatenate([p[:1], p[0] + np.cumsum(steps(p), axis=0)])
    q = verts.copy()
    shortest = 1e-6 * max(total, 1e-300)
    reason = f"no free spline within {max_rounds} fits; the shortcut path instead"
    for rounds in range(1, max_rounds + 1):
        spline, u = _fit(q)
        pts, kap, piece = _sample(spline, u, q, spacing)
        out = sp.canonical(pts) if wrapped else pts
        out[0], out[-1] = p[0], p[-1]  # exactly the path's ends
        ok = free(out)
        if ok.all():
            return done(out, True, "", q, kap, rounds)
        bad = np.unique(piece[~ok])
        if np.min(np.linalg.norm(q[bad + 1] - q[bad], axis=1)) < shortest or len(q) + len(
            bad
        ) > MAX_POINTS_PER_VERTEX * len(verts):
            reason = "the spline could not be pulled onto the path; the shortcut path instead"
            break
        q = np.insert(q, bad + 1, 0.5 * (q[bad] + q[bad + 1]), axis=0)
    if not free(p).all():
        raise InputError("the path fails the space's motion check; it cannot be smoothed")
    return done(p.copy(), False, reason, q, np.full(len(p), np.nan), rounds)
