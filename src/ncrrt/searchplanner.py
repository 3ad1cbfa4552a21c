"""The complete grid search in the planner registry: ``lazy-theta`` (`SearchPlanner`).

``plan(m, start, goal, planner="lazy-theta")`` returns a `PlanResult` like every
planner's, so the search can be benched beside the RRTs; the search itself is
`ncrrt.gridsearch`. Registered when ncrrt is imported, not in the tree planners' suites.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from .errors import InputError
from .params import GOAL_TOLERANCE, MAX_TIME, Param
from .planners import Planner, register_planner
from .result import PlanResult


@dataclass(frozen=True)
class SearchFamily:
    """What a `SearchPlanner` has in place of a family: the facts other code reads from
    ``planner.family`` (one "tree", no parameters of its own, any goal kind, nothing to
    resume, not anytime). A search has no compiled loop."""

    name: str = "grid-search"
    description: str = "A complete search over the cells of a grid map (no tree of motions)."
    params: tuple = ()
    trees: int = 1
    entry: Any = None
    resumable: bool = False
    anytime: bool = False
    goal_regions: bool = True

    def capacity(self, params: dict) -> int:
        return 2

    def pack(self, params: dict) -> tuple[list[float], list[int]]:
        return [], []


SEARCH_FAMILY = SearchFamily()

MAX_EXPANDED = Param(
    "max_iterations",
    0,
    int,
    "-",
    "Most nodes the search expands (its iterations); 0 for no limit.",
    low=0,
)
SEARCH_MAX_TIME = dataclasses.replace(
    MAX_TIME,
    doc="Planning-time budget in seconds (the clock is read every 1024 expansions); 0 for "
    "none. It leaves max_iterations as it is (0: no limit).",
)
#: The parameters of a grid search: its budgets and the goal tolerance, shared names.
SEARCH_PARAMS = (MAX_EXPANDED, SEARCH_MAX_TIME, GOAL_TOLERANCE)


@dataclass(frozen=True, eq=False)
class SearchPlanner(Planner):
    """A complete grid search in the planner registry (``lazy-theta``): ``plan(m, start,
    goal, planner="lazy-theta")`` returns a `PlanResult` like every planner's, so it can
    be benched beside the RRTs.

    The result: ``path`` from the exact start to the exact goal (any-angle segments, each
    accepted by the exact cell traversal); ``iterations`` the nodes expanded;
    ``nodes``/``parents`` the path's vertices as a chain from the start (a search grows no
    tree of motions; without a path, the start alone); ``counts["cells_checked"]`` the
    cells its line-of-sight checks looked at; ``status`` "success", "infeasible" (start
    and goal in different components of the free cells: certain, no search), "budget"
    (``max_iterations`` expansions or ``max_time`` seconds) or "interrupted". Parameters:
    ``max_iterations`` (most nodes expanded, 0: none), ``max_time`` (seconds, 0: none;
    the clock is read every 1024 expansions) and ``goal_tolerance``. A goal region
    (tolerance, `Box`, `Disc`, `Predicate`): the search runs to its goal point, and the
    path ends at its first vertex inside the region. When the goal point lies in another
    component than the start, a tolerance, `Disc` or `Box` region is searched for in the
    start's component: the search runs to the centre nearest the goal point of a cell of
    that component inside the region, and the status is "infeasible" (certain) when no
    cell of it meets the region; a `Predicate` is reached through its point only. The
    seed is kept but unused (a search draws nothing); ``approximate`` and
    ``record_targets`` change nothing; a search cannot ``resume``. Grid maps only.
    """

    any_angle: bool = True
    search = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "_no_goal_bias", False)
        object.__setattr__(self, "schedule", ())
        object.__setattr__(self, "family", SEARCH_FAMILY)
        object.__setattr__(self, "_table", MappingProxyType({p.name: p for p in SEARCH_PARAMS}))
        object.__setattr__(self, "_samplers", MappingProxyType({}))
        unknown = set(self.defaults) - set(self._table)
        if unknown:
            raise InputError(f"planner {self.name}: no parameters {', '.join(sorted(unknown))}")

    def __reduce__(self):
        fields = (self.name, self.description, (), "rrt", dict(self.defaults), "none", None)
        return (SearchPlanner, (*fields, self.any_angle))

    def plan(
        self,
        space: Any,
        start: Sequence[float],
        goal: Any,
        seed: int | None = 0,
        *,
        control: Any = None,
        resume: Any = None,
        simplify: bool | dict = False,
        **params: Any,
    ) -> PlanResult:
        """`ncrrt.plan` for this planner (plan() calls it; the class docs say what the
        result holds)."""
        from .gridsearch import _plan_search

        return _plan_search(self, space, start, goal, seed, control, resume, simplify, params)


LAZY_THETA = SearchPlanner(
    "lazy-theta",
    "Lazy Theta* (Nash, Koenig and Tovey 2010) over the cell centres, on the exact cell "
    "traversal: complete on grid maps (any-angle paths; 'infeasible' when start and goal "
    "are not connected). Grid maps only.",
)

register_planner(LAZY_THETA)
