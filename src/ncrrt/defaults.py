"""Defaults that fit the map: which planner `plan` runs when none is named.

The paper's planner (NCRRT) and its values (step 20, radius 20) stay the defaults for
pixel maps (images, boolean arrays, the paper's scenarios) and for every other space.
A map in world units, a ROS map (metres) or a MovingAI map (cells), gets:

- its step and narrow radius from `GridMap.suggested_params`: 2 x the median clearance
  of the free cells (cell centre to the nearest blocked cell's centre), clipped to
  [2 cells, diagonal / 20];
- the planner `MAP_PLANNER`, ``rrt-blossom-connect``: RRT-Connect (Kuffner and LaValle
  2000; a tree from the start and one from the goal, each CONNECTing toward the other's
  new nodes) whose EXTENDed node also blossoms (RRT-Blossom, Kalisiak and van de Panne
  2006): one step along each of the 8 grid directions, kept when free and when it does
  not regress into the tree (``families/blossom_connect.py``).

Why two trees. A query on a building or a warehouse map often has its goal in a confined
region: an aisle between shelves, a room behind a door, a dead end. A one-tree planner
enters it only when a target drawn inside it has a nearest tree node that sees it; a
tree rooted at the goal grows out of it from the inside. On a 1674 x 1006 warehouse grid
NCRRT succeeds on 12 queries of 50 within K = 5000 and RRT-Connect on all 50.

Why the blossom. On mazes and in rooms joined by narrow doors three EXTENDs in four are
Trapped (the target's nearest node is across a wall), so RRT-Connect grows by about one
node every four iterations; a blossom grows every direction that is open and new from
the chosen node, a local flood fill. How it was chosen (``benchmarks/bench_map_defaults.py``,
pre-registered in its docstring; K = 5000, 50 queries per map): ">= 95% on every one of
18 maps" (the two sets of ``benchmarks/bench_maps.py``, both seen), else a candidate that
passes on more maps than rrt-connect and is nowhere more than 2 queries below it. No
candidate passed everywhere. Dynamic domains in RRT-Connect (Yershova et al. 2005), a
bridge-map or narrowness-map slot in RRT-Connect, a step measured to the obstacles'
faces, and an EXTEND that stops at the obstacle (with or without dynamic domains) pass
on 8-14 maps; rrt-connect on 14; rrt-blossom-connect on 16. It is below 95% on a maze
of 1-cell corridors (66%) and on 15-cell rooms joined by 1-cell doors (86%). On 10 fresh
maps drawn before the choice and run once after it, it reaches 95% on 4 (rrt-connect on
3): larger 1-cell mazes (18-56%), 19-cell rooms with 1-cell doors (72%), 2- and 3-cell
mazes (92-94%) and a floor whose doors a 0.3 m robot narrows to 0.4 m (90%) stay below.
No candidate measured did better there within K = 5000. A fourth round (the blossom with
the face step rule) passed on 16 of the 18 too and was not adopted; on a second fresh
set, run once after it, the default reaches 95% on 5 of 9 maps (rrt-connect on 2). Per
iteration it costs about 4 times rrt-connect's time (more nearest-node queries and
motion checks; median plan times stay under 6 ms on these maps). At equal time
(rrt-connect given the candidate's median time per map; the clock is read every 256
iterations) it succeeded as often or more on each of the 18 maps.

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
