"""Goals: an exact point, a point with a tolerance, a box, a disc, or a compiled predicate.

A run succeeds as soon as a tree node satisfies the goal (SPEC section 2's goal step
extended to regions). The path then ends

* at the goal point itself when the goal step reaches it (EXTEND toward the goal point
  from the node nearest it, when that node is within ``step``);
* at the node that satisfied the goal otherwise: for a tolerance or a disc, the node
  nearest the goal point once it is within the tolerance; for a box or a predicate, the
  first node (by insertion order) inside the region.

``goal_tolerance`` is a distance in the space's metric (Euclidean; on a grid map in the
map's units). The default 0 keeps the exact goal point and the paper's semantics bit for
bit. Every goal region has a goal point inside it: what goal-bias and goal-zoom samplers
aim at and what the goal step extends toward (a box's centre unless given; a disc's
centre; a predicate's `point`).

Two-tree families (rrt-connect, rrt-blossom-connect) root their goal tree at the goal
point. A run ends when a node of the start tree satisfies the goal (the path ends at that
node, as a one-tree path does without its goal step) or when the two trees join; a
joined path ends at its first vertex that satisfies the goal (`ResolvedGoal.cut`), so it
never runs on through the region to the goal point.

Approximate solutions (OMPL's notion) measure the distance from a node to the goal: to
the region for a tolerance, a disc or a box, to the goal point for a predicate.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._kernels.tree import GOAL_BALL, GOAL_BOX, GOAL_FN, GOAL_POINT
from .errors import InputError

__all__ = ["Box", "Disc", "Predicate", "ResolvedGoal"]


@dataclass(frozen=True, eq=False)
class Box:
    """The axis-aligned box ``lo <= q <= hi`` as a goal (closed). `point`: the goal point
    (default: the box's centre; give one when the centre is in an obstacle)."""

    lo: Sequence[float]
    hi: Sequence[float]
    point: Sequence[float] | None = None


@dataclass(frozen=True, eq=False)
class Disc:
    """Every point within `radius` of `center` (a ball in d dimensions) as a goal: the
    same goal as ``goal=center, goal_tolerance=radius``. (A disc obstacle of an arm's
    workspace is `ncrrt.DiscObstacle`.)"""

    center: Sequence[float]
    radius: float


@dataclass(frozen=True, eq=False)
class Predicate:
    """A goal given as a numba-compiled ``fn(q) -> bool`` over one point (float64[d]),
    with a goal `point` for which it holds."""

    fn: Callable
    point: Sequence[float]


_WRAPPED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class ResolvedGoal:
    """What the kernels receive: the goal point, the GOAL_* kind, ``region`` =
    float64[1 + 2d] (squared tolerance, box lo, box hi), the predicate's address (0
    without) and the object that keeps the predicate's wrapper alive."""

    point: np.ndarray
    kind: int
    region: np.ndarray
    fn: int
    keep: Any
    tolerance: float
    spec: Any
    #: the space's axis periods (0: a flat axis); empty: every axis flat
    period: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of each row of `points` to the goal (0 inside the region); to the goal
        point for a predicate. The shortest way round on circular axes."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        d = p.shape[1]
        if self.kind == GOAL_BOX:
            gap = box_gaps(p, self.region[1 : 1 + d], self.region[1 + d : 1 + 2 * d], self.period)
            dist = np.sqrt((gap * gap).sum(axis=1)) - self.tolerance
        else:
            dist = np.linalg.norm(wrapped_delta(p, self.point, self.period), axis=-1)
            dist = dist if self.kind == GOAL_FN else dist - self.tolerance
        return np.maximum(dist, 0.0)

    def cut(self, path: np.ndarray) -> np.ndarray:
        """`path` up to and including its first vertex that satisfies the goal (all of it
        when none does)."""
        for i in range(len(path)):
            if self.satisfied(path[i]):
                return path[: i + 1].copy()
        return path

    def satisfied(self, q: Sequence[float]) -> bool:
        """True when point `q` satisfies the goal (the kernels' test, in Python)."""
        q = np.asarray(q, dtype=float)
        if self.kind == GOAL_POINT:
            return bool(np.array_equal(q, self.point))
        if self.kind == GOAL_FN:
            return bool(self.spec.fn(np.ascontiguousarray(q)))
        d = q.size
        if self.kind == GOAL_BALL:
            t = wrapped_delta(q, self.point, self.period)
            return float((t * t).sum()) <= self.region[0]
        gap = box_gaps(q[None, :], self.region[1 : 1 + d], self.region[1 + d :], self.period)
        return float((gap * gap).sum()) <= self.region[0]


def wrapped_delta(p: np.ndarray, q: np.ndarray, period: np.ndarray) -> np.ndarray:
    """p - q per axis, the shortest way round where `period` > 0 (empty: all flat)."""
    t = np.asarray(p, dtype=float) - np.asarray(q, dtype=float)
    if period.size and np.any(period > 0):
        w = period > 0
        t[..., w] -= period[w] * np.floor(t[..., w] / period[w] + 0.5)
    return t


def box_gaps(p: np.ndarray, lo: np.ndarray, hi: np.ndarray, period: np.ndarray) -> np.ndarray:
    """Per row of `p` and axis, the distance to the box side [lo, hi]: on a circular axis
    (`period` > 0) to the arc from lo up to hi, the shorter way (as the kernels'
    `arc_gap`)."""
    gap = np.maximum(np.maximum(lo - p, 0.0), p - hi)
    if period.size and np.any(period > 0):
        w = period > 0
        per, width = period[w], (hi - lo)[w]
        u = np.mod(p[:, w] - lo[w], per)
        arc = np.where(u <= width, 0.0, np.minimum(u - width, per - u))
        gap[:, w] = np.where(width >= per, 0.0, arc)
    return gap


def _vector(name: str, v: Any, d: int) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of numbers, got {v!r}") from None
    if a.size != d or not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be {d} finite numbers, got {v!r}")
    return a


def resolve_goal(
    goal: Any, d: int, tolerance: float, check_point: Callable, period: Any = None
) -> ResolvedGoal:
    """The kernels' form of `goal` (a point or a `Box`, `Disc`, `Predicate`) with
    `tolerance`; `check_point(name, p)` validates the goal point against the space;
    `period`: the space's axis periods (None: flat). On a circular axis a Box's side
    [lo, hi] is the arc from lo up to hi (it may pass the axis's end)."""
    per = np.zeros(0) if period is None else np.asarray(period, dtype=float).reshape(-1)
    if not (math.isfinite(tolerance) and tolerance >= 0.0):
        raise InputError(f"goal_tolerance must be a non-negative number, got {tolerance!r}")
    region = np.zeros(1 + 2 * d)
    fn_addr, keep = 0, None
    if isinstance(goal, Disc):
        r = float(goal.radius)
        if not (math.isfinite(r) and r >= 0.0):
            raise InputError(f"a Disc goal needs a non-negative radius, got {goal.radius!r}")
        point = check_point("goal", goal.center)
        tolerance = tolerance + r
        kind = GOAL_BALL if tolerance > 0 else GOAL_POINT
    elif isinstance(goal, Box):
        lo, hi = _vector("the goal box's lo", goal.lo, d), _vector("the goal box's hi", goal.hi, d)
        if np.any(hi < lo):
            raise InputError("a Box goal needs lo <= hi on every axis")
        centre = (lo + hi) / 2 if goal.point is None else goal.point
        point = check_point("goal", centre)
        if np.any(box_gaps(np.asarray(point, dtype=float)[None, :], lo, hi, per) > 0):
            raise InputError("the goal point of a Box goal must lie inside the box")
        region[1 : 1 + d], region[1 + d :] = lo, hi
        kind = GOAL_BOX
    elif isinstance(goal, Predicate):
        from .spaces import _is_numba_function, _wrap_numba

        if not _is_numba_function(goal.fn):
            raise InputError("a Predicate goal needs a numba.njit function fn(q) -> bool")
        if tolerance > 0:
            raise InputError("goal_tolerance does not apply to a Predicate goal (put it in fn)")
        point = check_point("goal", goal.point)
        if not bool(goal.fn(np.ascontiguousarray(point))):
            raise InputError("the goal point of a Predicate goal must satisfy the predicate")
        keep = _WRAPPED.get(goal)
        if keep is None:
            unbounded = np.full(len(point), np.inf)  # nodes are inside the space already
            keep = _wrap_numba(goal.fn, -unbounded, unbounded)
            _WRAPPED[goal] = keep
        fn_addr = int(keep[1])
        kind = GOAL_FN
    else:
        point = check_point("goal", goal)
        kind = GOAL_BALL if tolerance > 0 else GOAL_POINT
    region[0] = tolerance * tolerance
    return ResolvedGoal(point, kind, region, fn_addr, keep, float(tolerance), goal, per)
