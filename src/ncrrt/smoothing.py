"""Smoothing with a guarantee: a cubic B-spline through a simplified path's corners,
never returned unless the space's own exact motion check accepts it.

`smooth_path(result)` first simplifies the path (`ncrrt.simplify`: vertex reduction and
shortcuts), then takes its vertices as the control polygon of a clamped uniform cubic
B-spline (the ends repeated three times, so the curve starts at the start, ends at the
goal and leaves each along the first and last segment). Each span is sampled at most
`spacing` apart, and the curve returned is that polyline of samples: every one of its
segments passes the space's exact motion check (a grid's exact cell traversal, the
certified check of an arm or a footprint, points at the resolution for a `BoxSpace`),
the same check the planner's own motions pass.

Where a segment fails, the vertices that shape its span are made sharp (repeated three
times: the curve then passes through the vertex and runs along the two path segments
beside it), and the curve is sampled and checked again; this ends, because a curve whose
vertices are all sharp is the simplified path itself. When even that is rejected (a
sampled check of a sub-segment can differ from the segment's own), the simplified path
is returned and ``smoothed`` is False, with the reason. So the result is either a
checked smooth curve (``corners`` counts the vertices kept sharp) or the shortcut path,
and it says which.

Curvature is that of the spline, kappa = |v x a| / |v|^3 from its derivatives at each
sample: ``max_curvature`` is the largest over the smooth parts, inf when a corner was
kept (there the tangent turns at a point). On wrapped axes the path is unwrapped (each
step the shortest way round) before the spline is built, and its samples are wrapped
back into range.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import InputError
from .runargs import as_space

__all__ = ["SmoothedPath", "smooth_path"]

#: rounds of "make the failing spans' vertices sharp" before giving up (each round makes
#: at least one vertex sharp, so a path of m vertices needs at most m - 2)
MAX_ROUNDS = 10_000


@dataclass
class SmoothedPath:
    """What `smooth_path` returns.

    path : (m, d) the curve sampled, start and goal included; every segment passes the
        space's exact motion check.
    smoothed : True for a B-spline (maybe with sharp corners); False when the shortcut
        path itself is returned.
    reason : why not smoothed ("" when smoothed).
    simplified : the shortcut path the spline was built on (its control polygon).
    corners : vertices of `simplified` kept sharp so the curve stays free.
    length : the length of `path` (the space's metric).
    max_curvature : the spline's largest curvature over its smooth parts; inf with a
        corner; 0 for a straight path.
    curvature : per sample of `path`, nan where the spline's velocity vanishes (the
        ends, sharp corners).
    checks : motion checks made.
    time_s : wall time of the call (the simplification included).
    """

    path: np.ndarray
    smoothed: bool
    reason: str
    simplified: np.ndarray
    corners: int
    length: float
    max_curvature: float
    curvature: np.ndarray = field(repr=False)
    checks: int = 0
    time_s: float = 0.0


def _basis(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The uniform cubic B-spline basis at parameters `t` in [0, 1]: values, first and
    second derivatives, each (len(t), 4)."""
    s = 1.0 - t
    b = np.stack([s**3, 3 * t**3 - 6 * t**2 + 4, -3 * t**3 + 3 * t**2 + 3 * t + 1, t**3], 1) / 6
    d1 = np.stack([-(s**2), 3 * t**2 - 4 * t, -3 * t**2 + 2 * t + 1, t**2], 1) / 2
    d2 = np.stack([s, 3 * t - 2, -3 * t + 1, t], 1)
    return b, d1, d2


def _curve(ctrl: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Samples of the uniform cubic B-spline of control points `ctrl` (n, d), each span
    at most `spacing` apart along its control polygon: (points, curvature, span of
    each segment from a sample to the next)."""
    pts, kap, span_of = [], [], []
    n_spans = len(ctrl) - 3
    for j in range(n_spans):
        c = ctrl[j : j + 4]
        chord = float(np.linalg.norm(np.diff(c, axis=0), axis=1).sum())
        m = max(1, math.ceil(chord / spacing))
        t = np.linspace(0.0, 1.0, m + 1)
        if j > 0:
            t = t[1:]  # the span's start is the previous span's end
        b, d1, d2 = _basis(t)
        p, v, a = b @ c, d1 @ c, d2 @ c
        vv = (v * v).sum(1)
        cross2 = np.maximum(vv * (a * a).sum(1) - (v * a).sum(1) ** 2, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.sqrt(cross2) / vv**1.5
        small = vv <= 1e-24 * max(1.0, float(np.abs(c).max()) ** 2)
        k[small] = np.nan
        pts.append(p)
        kap.append(k)
        span_of.extend([j] * len(t))
    points = np.vstack(pts)
    return points, np.concatenate(kap), np.array(span_of[1:], dtype=np.int64)


def _control(verts: np.ndarray, sharp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The control sequence (ends tripled, sharp vertices tripled) and, per control
    point, the index of its vertex."""
    mult = np.where(sharp, 3, 1)
    mult[0] = mult[-1] = 3
    owner = np.repeat(np.arange(len(verts)), mult)
    return verts[owner], owner


def smooth_path(
    result_or_path: Any,
    space: Any = None,
    *,
    simplify: bool = True,
    seed: int = 0,
    spacing: float | None = None,
) -> SmoothedPath:
    """A smooth curve along a path, checked by the space's exact motion check.

    result_or_path : a `PlanResult` (its path and space) or an (m, d) array of points.
    space : the path's space (a `GridMap`, `BoxSpace`, `ArmSpace`, `FootprintSpace`);
        needed with a bare path.
    simplify : first shorten the path with `ncrrt.simplify` (seeded by `seed`); False:
        the path is the control polygon as given.
    spacing : the largest gap between samples along each span's control polygon
        (default: half a cell on grids, the space's resolution otherwise; a joint
        space's distance for arms and footprints: a hundredth of the path's length).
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
    if simplify and len(p) >= 3:
        p = _simplify(p, sp, seed=seed)
    delta = getattr(sp, "delta", None)
    wrapped = any(getattr(sp, "wrap", ()))

    def seg_len(a, b) -> float:
        return float(np.linalg.norm(delta(a, b) if wrapped else b - a))

    total = sum(seg_len(p[i], p[i + 1]) for i in range(len(p) - 1))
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

    def free(points: np.ndarray) -> np.ndarray:
        """Per segment of `points`: passes the space's motion check."""
        nonlocal checks
        checks += len(points) - 1
        return np.array(
            [bool(sp.motion_free(points[i], points[i + 1])) for i in range(len(points) - 1)]
        )

    def done(out, smoothed, reason, corners, kmax, kap) -> SmoothedPath:
        length = sum(seg_len(out[i], out[i + 1]) for i in range(len(out) - 1))
        return SmoothedPath(
            out, smoothed, reason, p, corners, length, kmax, kap, checks, time.perf_counter() - t0
        )

    if len(p) < 3:  # a point or one segment: its own curve
        if len(p) == 2 and not free(p).all():
            raise InputError("the path's segment fails the space's motion check")
        return done(p.copy(), True, "", 0, 0.0, np.zeros(len(p)))
    verts = p.copy()
    if wrapped:  # unwrapped: each step the shortest way round
        for i in range(1, len(p)):
            verts[i] = verts[i - 1] + delta(p[i - 1], p[i])
    sharp = np.zeros(len(verts), dtype=bool)
    for _ in range(MAX_ROUNDS):
        ctrl, owner = _control(verts, sharp)
        pts, kap, span_of = _curve(ctrl, spacing)
        out = sp.canonical(pts) if wrapped else pts
        out[0], out[-1] = p[0], p[-1]  # exactly the path's ends
        ok = free(out)
        if ok.all():
            corners = int(sharp[1:-1].sum())
            smooth_k = kap[np.isfinite(kap)]
            kmax = math.inf if corners else (float(smooth_k.max()) if len(smooth_k) else 0.0)
            return done(out, True, "", corners, kmax, kap)
        bad = np.unique(span_of[~ok])
        grow = np.zeros(len(verts), dtype=bool)
        for j in bad:
            grow[owner[j : j + 4]] = True
        grow[0] = grow[-1] = False
        if not (grow & ~sharp).any():  # every vertex of a failing span is sharp already
            break
        sharp |= grow
    if not free(p).all():
        raise InputError("the path fails the space's motion check; it cannot be smoothed")
    reason = "the spline of sharp corners failed the sampled check; the shortcut path instead"
    return done(p.copy(), False, reason, int(len(p) - 2), math.inf, np.full(len(p), np.nan))
