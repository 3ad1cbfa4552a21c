"""A planning problem: the space, the start, the goal (a point or a goal region), a name,
what is known of its answer (reference lengths) and its own planner parameters.

One problem is built in one place, from whichever source names it: a map and two
points (`Problem.from_map`), a benchmark scenario or one of its queries
(`Problem.from_scenario`), a MovingAI ``.scen`` query (`Problem.from_scen`) or the
built-in demo (`Problem.demo`). ``plan(problem, planner=..., seed=...)`` plans it.
A problem only holds what it was given: the start and goal are checked against the
space when a plan starts, as for ``plan(space, start, goal)``.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError

#: The reference lengths a problem may carry, and what each is.
REFERENCE_LENGTHS = {
    "optimal": "the shortest path's length (a .scen's octile optimum, or the 16-connected "
    "route `ncrrt.routes.shortest_route` gives)",
    "short_route": "the short route's length (a scenario's short_route_length)",
    "long_route": "the long route's length (a scenario's long_route_length)",
}


@dataclass(frozen=True, eq=False)
class Problem:
    """One planning query, as OMPL's ProblemDefinition holds one.

    space : a `GridMap`, `BoxSpace`, `ArmSpace` or `FootprintSpace`.
    start : a point of the space.
    goal : a point, or a goal region (`ncrrt.goals.Box`, `Disc`, `Predicate`).
    name : what reports and listings call it.
    reference_lengths : known lengths of its answer, by the names of
        `REFERENCE_LENGTHS` ("optimal", "short_route", "long_route").
    params : the problem's own planner parameters (a scenario's ``params``): a plan
        takes those its planner has, under the ones the caller gives.
    """

    space: Any
    start: Sequence[float]
    goal: Any
    name: str = ""
    reference_lengths: Mapping[str, float] = field(default_factory=dict)
    params: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_goal_kind(self.goal)
        unknown = set(self.reference_lengths) - set(REFERENCE_LENGTHS)
        if unknown:
            raise InputError(
                f"unknown reference length(s) {', '.join(sorted(unknown))}; "
                f"known: {', '.join(REFERENCE_LENGTHS)}"
            )

    @classmethod
    def from_map(
        cls, map: Any, start: Sequence[float], goal: Any, *, name: str | None = None, **load: Any
    ) -> Problem:
        """`map` as `ncrrt.load_map` reads it (a file, an array or a `GridMap`; `load`:
        its options, e.g. ``robot_radius``, ``threshold``), or another space as it is."""
        from .cspace import ArmSpace, FootprintSpace
        from .spaces import BoxSpace

        if isinstance(map, (BoxSpace, ArmSpace, FootprintSpace)):
            if load:
                raise InputError(f"{', '.join(load)}: options of a map file, not of a space")
            space = map
        else:
            from .formats import load_map

            space = load_map(map, **load)
        if name is None:
            name = str(map) if isinstance(map, (str, os.PathLike)) else ""
        return cls(space, start, goal, name)

    @classmethod
    def from_scenario(
        cls, scenario: Any, query: int | None = None, *, robot_radius: float = 0.0
    ) -> Problem:
        """A scenario's problem (a `Scenario`, or a name or file `load_scenario` takes);
        `query`: the query of that index of a query scenario (None: its start and goal,
        the first query's for a query scenario). `robot_radius` inflates its map; the
        reference lengths are then dropped (they were measured on the map as it was)."""
        from .scenario import Scenario, load_scenario

        sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        lengths: dict[str, float] = {}
        if query is None:
            start, goal, name = sc.start, sc.goal, sc.name
            for key in ("short_route", "long_route"):
                value = getattr(sc, f"{key}_length")
                if value is not None:
                    lengths[key] = value
        else:
            q = sc.query(query)
            start, goal, name = q.start, q.goal, f"{sc.name} query {q.index}"
            if q.optimal_length is not None:
                lengths["optimal"] = q.optimal_length
        space = sc.map
        if robot_radius:
            if not hasattr(space, "inflate"):
                raise InputError(
                    f"robot_radius inflates a grid map; scenario {sc.name} plans in a C-space "
                    f"({type(space).__name__})"
                )
            space, lengths = space.inflate(robot_radius), {}
        return cls(space, start, goal, name, lengths, dict(sc.params))

    @classmethod
    def from_scen(cls, scen: str | Path, index: int, map: Any, **load: Any) -> Problem:
        """Query `index` (counted from 0) of the MovingAI file `scen` on `map` (a file or a
        `GridMap`, read with `load`'s options): the cell centres of its start and goal,
        its optimal length. The map's size must be the one the query names."""
        from .formats import load_map
        from .formats.movingai import check_query, read_scen

        queries = read_scen(scen)
        if not 0 <= index < len(queries):
            raise InputError(f"query {index}: {scen} has queries 0 to {len(queries) - 1}")
        q = queries[index]
        space = load_map(map, **load)
        check_query(q, space, scen)
        name = f"{Path(scen).name} query {q.index}"
        return cls(space, q.start, q.goal, name, {"optimal": q.optimal_length})

    @classmethod
    def demo(cls, *, robot_radius: float = 0.0) -> Problem:
        """The built-in demo map (`ncrrt.demo_map`), from its start to its goal."""
        from .demo import DEMO_GOAL, DEMO_START, demo_map

        space = demo_map()
        if robot_radius:
            space = space.inflate(robot_radius)
        return cls(space, DEMO_START, DEMO_GOAL, "demo")

    def with_ends(self, start: Sequence[float] | None = None, goal: Any = None) -> Problem:
        """The same space and parameters with another start and/or goal (None keeps it);
        the reference lengths go with a changed end (they were its old ends')."""
        if start is None and goal is None:
            return self
        return dataclasses.replace(
            self,
            start=self.start if start is None else start,
            goal=self.goal if goal is None else goal,
            reference_lengths={},
        )

    def plan_arguments(self, planner: Any, params: Mapping[str, Any]) -> tuple:
        """(space, start, goal, parameters) of ``plan(self, planner, **params)``: the
        problem's own parameters that `planner` has (None: the default planner for this
        problem), under `params`."""
        if not self.params:
            return self.space, self.start, self.goal, dict(params)
        from .defaults import default_planner
        from .planners import get_planner

        if planner is None:
            planner = default_planner(self.space, self.goal, params.get("goal_tolerance", 0.0))
        takes = get_planner(planner).parameter_table
        own = {k: v for k, v in self.params.items() if k in takes}
        return self.space, self.start, self.goal, {**own, **params}


def check_goal_kind(goal: Any) -> None:
    """An InputError when `goal` is an obstacle (a `DiscObstacle`), naming the goal
    region of that shape."""
    if isinstance(goal, (tuple, list, np.ndarray)):  # a point: the common case, at once
        return
    from .cspace import DiscObstacle

    if isinstance(goal, DiscObstacle):
        raise InputError(
            "the goal is a DiscObstacle, an obstacle of an ArmSpace; a disc-shaped goal "
            "region is ncrrt.goals.Disc(center, radius)"
        )


__all__ = ["REFERENCE_LENGTHS", "Problem", "check_goal_kind"]
