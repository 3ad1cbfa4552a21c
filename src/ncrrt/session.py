"""`Session`: solve one problem again and again on the same tree (OMPL's continue solving).

>>> import ncrrt
>>> s = ncrrt.Session(ncrrt.demo_map(), (60, 250), (440, 250), "rrt-star", seed=1)
>>> a = s.solve(max_iterations=300)
>>> b = s.solve(max_iterations=300)   # the same tree, 300 iterations more
>>> b.tree_size > a.tree_size and (not a.success or b.length <= a.length)
True
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .core import as_space, plan
from .planners import Planner, get_planner
from .result import PlanResult


class Session:
    """One planning problem (space, start, goal, planner, seed, parameters) and the tree
    grown for it so far.

    Each `solve` grows the previous solve's tree further (``plan(resume=...)``): the
    random stream continues, so a session's results depend only on its seed and the
    budgets of its solves. An anytime planner (rrt-star) never returns a longer path
    than its previous solve. `clear` forgets the tree.
    """

    def __init__(
        self,
        space: Any,
        start: Sequence[float],
        goal: Any,
        planner: str | Planner = "rrt-star",
        seed: int | None = 0,
        **params: Any,
    ) -> None:
        self.space = as_space(space)
        self.start = start
        self.goal = goal
        self.planner = get_planner(planner)
        self.seed = seed
        self.params = dict(params)
        self.last: PlanResult | None = None

    def solve(self, **budget: Any) -> PlanResult:
        """Plan (the first call) or continue the last tree; `budget` overrides parameters
        for this solve only (``max_iterations``, ``max_time``, ``max_checks``, ...)."""
        self.last = plan(
            self.space,
            self.start,
            self.goal,
            planner=self.planner,
            seed=self.seed,
            resume=self.last,
            **{**self.params, **budget},
        )
        return self.last

    def clear(self) -> None:
        """Forget the tree: the next `solve` starts again from the seed."""
        self.last = None
