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

Two-tree families (rrt-connect) root their second tree at the goal point and join the
trees there, so they take the exact goal only (`plan` refuses a tolerance or a region).

Approximate solutions (OMPL's notion) measure the distance from a node to the goal: to
the region for a tolerance, a disc or a box, to the goal point for a predicate.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass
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
    same goal as ``goal=center, goal_tolerance=radius``."""

    center: Sequence[float]
    radius: float


Ball = Disc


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

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of each row of `points` to the goal (0 inside the region); to the goal
        point for a predicate."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        d = p.shape[1]
        if self.kind == GOAL_BOX:
            lo = self.region[1 : 1 + d]
            hi = self.region[1 + d : 1 + 2 * d]
            gap = np.maximum(np.maximum(lo - p, 0.0), p - hi)
            dist = np.sqrt((gap * gap).sum(axis=1)) - self.tolerance
        elif self.kind == GOAL_FN:
            dist = np.sqrt(((p - self.point) ** 2).sum(axis=1))
        else:
            dist = np.sqrt(((p - self.point) ** 2).sum(axis=1)) - self.tolerance
        return np.maximum(dist, 0.0)

    def satisfied(self, q: Sequence[float]) -> bool:
        """True when point `q` satisfies the goal (the kernels' test, in Python)."""
        q = np.asarray(q, dtype=float)
        if self.kind == GOAL_POINT:
            return bool(np.array_equal(q, self.point))
        if self.kind == GOAL_FN:
            return bool(self.spec.fn(np.ascontiguousarray(q)))
        d = q.size
        if self.kind == GOAL_BALL:
            return float(((q - self.point) ** 2).sum()) <= self.region[0]
        lo = self.region[1 : 1 + d]
        hi = self.region[1 + d : 1 + 2 * d]
        gap = np.maximum(np.maximum(lo - q, 0.0), q - hi)
        return float((gap * gap).sum()) <= self.region[0]


def _vector(name: str, v: Any, d: int) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of numbers, got {v!r}") from None
    if a.size != d or not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be {d} finite numbers, got {v!r}")
    return a


def resolve_goal(goal: Any, d: int, tolerance: float, check_point: Callable) -> ResolvedGoal:
    """The kernels' form of `goal` (a point or a `Box`, `Disc`, `Predicate`) with
    `tolerance`; `check_point(name, p)` validates the goal point against the space."""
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
        if np.any(point < lo) or np.any(point > hi):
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
    return ResolvedGoal(point, kind, region, fn_addr, keep, float(tolerance), goal)
