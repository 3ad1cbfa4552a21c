"""Defaults that fit the map: which planner `plan` runs when none is named.

The paper's planner (NCRRT) and its values (step 20, radius 20) stay the defaults for
pixel maps (images, boolean arrays, the paper's scenarios) and for every other space.
A map in world units, a ROS map (metres) or a MovingAI map (cells), gets:

- its step and narrow radius from `GridMap.suggested_params` (2 x the median clearance
  of the free cells, clipped to [2 cells, diagonal / 20]), as before;
- the planner `MAP_PLANNER`, RRT-Connect (Kuffner and LaValle 2000): a tree from the
  start and one from the goal, each CONNECTing toward the other's new nodes.

Why a second tree on real maps. A query on a building or a warehouse map often has its
goal in a confined region: an aisle between shelves, a room behind a door, a dead end.
A one-tree planner enters it only when a target drawn inside it has a nearest tree node
that sees it; with uniform targets that happens about in proportion to the region's
share of the map, and targets beside it pull the tree's nearest nodes across the wall,
where their EXTENDs are Trapped. A tree rooted at the goal grows out of the confined
region from the inside, and each CONNECT needs only a free straight line from one tree's
node to the other tree's new node. Measured with
``benchmarks/bench_maps.py`` (K = 5000, 50 queries per map): on a 1674 x 1006
warehouse grid NCRRT succeeds on 12 queries and RRT-Connect on all 50; the README's
table has every map, held-out ones included.

A goal that is a region (``goal_tolerance``, `ncrrt.goals.Box`, `Disc`, `Predicate`)
cannot root a tree, so such a query keeps the paper's planner. Naming a planner
(``planner=...``, ``--planner``) always wins over this rule.
"""

from __future__ import annotations

from typing import Any

#: The paper's planner: the default for pixel maps and every space that is not a map in
#: world units.
PAPER_PLANNER = "ncrrt"
#: The default planner on ROS and MovingAI maps (world units) with a point goal.
MAP_PLANNER = "rrt-blossom-connect"


def world_units(space: Any) -> bool:
    """True for a `GridMap` in world units (ROS metres, MovingAI cells): the maps whose
    step and radius come from `GridMap.suggested_params`."""
    from .maps import GridMap

    return isinstance(space, GridMap) and space.units != "px"


def default_planner(space: Any, goal: Any = None, goal_tolerance: float = 0.0) -> str:
    """The planner `plan` runs on `space` when none is named (module docs):
    `MAP_PLANNER` on a map in world units with a point goal, else `PAPER_PLANNER`."""
    from .goals import Box, Disc, Predicate

    try:
        tolerance = float(goal_tolerance or 0.0)
    except (TypeError, ValueError):  # refused with its message when the run resolves it
        tolerance = 0.0
    region = isinstance(goal, (Box, Disc, Predicate)) or tolerance != 0.0
    if world_units(space) and not region:
        return MAP_PLANNER
    return PAPER_PLANNER
