"""What a run returns (SPEC section 4)."""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field, fields
from typing import Any

import numpy as np

from .codes import Status


def _budget_words(chosen_by: dict) -> str:
    """The budget the default ran with, as `PlanResult.summary` says it: its time, else
    the budget given by name (iterations or checks)."""
    if chosen_by["max_time"] > 0:
        return f"budget {chosen_by['max_time']:g} s"
    p = chosen_by["stages"][0]["params"] if chosen_by["stages"] else {}
    given = [
        f"{p[k]} {what}"
        for k, what in (("max_iterations", "iterations"), ("max_checks", "checks"))
        if p.get(k)
    ]
    return f"budget {' and '.join(given)}" if given else "no budget"


@dataclass(frozen=True)
class PlanResult:
    """The outcome of one planning run.

    success : a path to the goal was found.
    status : a `ncrrt.Status`; its ``label`` (also its ``str``, and it compares equal to
        it): "success", "budget" (the iteration, check or time budget ran out),
        "approximate" (the budget ran out and ``plan(approximate=True)`` asked for the
        path to the node nearest the goal; never a success), "sampler_exhausted" (no
        free point found in 10 million draws), "infeasible" (a complete search proved
        there is no path: start and goal are not connected), "crash" (a user's validity
        function or
        sampler raised) or "abort" (interrupted: Ctrl-C, SIGTERM, `RunControl.stop`).
    path : (m, d) array, start first and goal last (for a goal region: the node that
        satisfied it, see `ncrrt.goals`); (0, d) when no path was found; the path to
        the node nearest the goal for status "approximate".
    length : sum of the path's segment lengths; nan when no path was found.
    iterations : loop iterations run (one target draw + EXTEND + goal step each).
    nodes, parents : the tree (from the start); ``parents[0] == -1`` and
        ``parents[i] < i`` (except for rrt-star, whose rewiring re-links nodes to later
        ones).
    nodes2, parents2 : the goal tree of two-tree families (rrt-connect; rooted at the
        goal, same layout); empty for one-tree families.
    time_s : wall time of the compiled planning call alone.
    counts : collision checks, samples, narrow candidates and more (see `COUNT_NAMES`).
    seed, planner, params, start, goal : what reproduces the run.
    stop_reason : why an unsuccessful run stopped: "iterations", "collision_checks",
        "time" (a budget ran out), "interrupted", "crash"; None on success.
    clearance : least distance from the path to an obstacle on a grid map, in its units
        (computed on first use; nan without a path or for other spaces).
    goal_node : index in `nodes` of the node that satisfied the goal (-1: none).
    approx_node, approx_goal_distance, approx_path : for a failed run, the tree node
        nearest the goal, its distance to the goal (region) and the path to it
        (computed on first use).
    simplified_path, simplified_length, simplification_time : ``plan(simplify=...)``'s
        simplified copy of `path` (`ncrrt.simplify`), its length and the seconds it took.
    rng_state : the run's random state where it ended (``plan(resume=...)`` continues it).
    chosen_by : for ``plan`` with no planner named, what the default rule ran and why
        (`ncrrt.defaults`): a dict with ``rule`` (the kind of space and goal), ``why``,
        ``max_time`` (the budget of the whole plan, seconds) and ``stages``, one dict per
        planner run (``planner``, its budget ``params``, ``status``, ``iterations``,
        ``time_s``); None when the planner was named.
    goal_region : the resolved goal region (`ncrrt.goals.ResolvedGoal`), None for a point.
    extras : what only some runs give, by name (also readable as attributes):

        - ``progress``: an anytime family's (rrt-star) best cost over the run: rows
          (seconds since the start of the compiled call, the origin of ``time_s``, so
          never later than ``time_s``; iteration; cost), one per improvement
          (`best_cost`);
        - ``targets``, ``target_kinds``, ``target_slots``, ``cluster``: the per-iteration
          trace (``record_targets=True``): the target, its kind (the outcome name its
          sampler declared: "uniform", "goal", "zoom", "narrow", "narrow_miss", ...), the
          schedule slot that drew it, and what the sampler kept: ``(infeasible,
          probed)`` for cluster tests, ``(node, -1)`` for zoom draws (the tree node
          nearest the goal, which set the zoom box), (-1, -1) otherwise.

    A result is frozen: `dataclasses.replace` makes a changed copy.
    """

    success: bool
    status: Status
    path: np.ndarray
    length: float
    iterations: int
    nodes: np.ndarray
    parents: np.ndarray
    time_s: float
    counts: dict[str, int]
    seed: int
    planner: str
    params: dict[str, Any]
    start: np.ndarray
    goal: np.ndarray
    nodes2: np.ndarray = field(default_factory=lambda: np.empty((0, 2)), repr=False)
    parents2: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64), repr=False)
    stop_reason: str | None = None
    space: Any = field(default=None, repr=False, compare=False)
    goal_node: int = -1
    simplified_path: np.ndarray | None = field(default=None, repr=False)
    simplified_length: float = math.nan
    simplification_time: float = math.nan
    rng_state: np.ndarray | None = field(default=None, repr=False, compare=False)
    chosen_by: dict[str, Any] | None = field(default=None, repr=False)
    goal_region: Any = field(default=None, repr=False, compare=False)
    extras: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)
    #: values computed on first use (clearance, the node nearest the goal)
    _cache: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.status, Status):  # a label or a number
            st = Status.from_label(self.status) if isinstance(self.status, str) else None
            object.__setattr__(self, "status", Status(self.status) if st is None else st)

    # ---- what only some runs give (`extras`)
    @property
    def progress(self) -> np.ndarray | None:
        return self.extras.get("progress")

    @property
    def targets(self) -> np.ndarray | None:
        return self.extras.get("targets")

    @property
    def target_kinds(self) -> np.ndarray | None:
        return self.extras.get("target_kinds")

    @property
    def target_slots(self) -> np.ndarray | None:
        return self.extras.get("target_slots")

    @property
    def cluster(self) -> np.ndarray | None:
        return self.extras.get("cluster")

    def _nearest_to_goal(self) -> tuple[int, float]:
        got = self._cache.get("approx")
        if got is None:
            if self.success or self.nodes.shape[0] == 0:
                got = (-1, math.nan)
            else:
                if self.goal_region is not None:
                    dist = self.goal_region.distance(self.nodes)
                else:  # the shortest way round on circular axes
                    from .goals import wrapped_delta

                    per = np.asarray(getattr(self.space, "period", np.zeros(0)), dtype=float)
                    dist = np.linalg.norm(wrapped_delta(self.nodes, self.goal, per), axis=1)
                i = int(np.argmin(dist))  # ties: the lowest index
                got = (i, float(dist[i]))
            self._cache["approx"] = got
        return got

    @property
    def approx_node(self) -> int:
        """Index of the tree node nearest the goal of a failed run (-1 on success)."""
        return self._nearest_to_goal()[0]

    @property
    def approx_goal_distance(self) -> float:
        """Distance from `approx_node` to the goal (its region); nan on success."""
        return self._nearest_to_goal()[1]

    @property
    def clearance(self) -> float:
        got = self._cache.get("clearance")
        if got is None:
            fn = getattr(self.space, "path_clearance", None)
            ok = self.success and fn is not None and len(self.path) > 0
            got = self._cache["clearance"] = float(fn(self.path)) if ok else math.nan
        return got

    @property
    def approx_path(self) -> np.ndarray:
        """Tree path from the start to `approx_node` (the node nearest the goal of a failed
        run); empty when there is none."""
        i = self.approx_node
        if i < 0:
            return np.empty((0, self.nodes.shape[1] if self.nodes.ndim == 2 else 2))
        chain = []
        while i >= 0:
            chain.append(i)
            i = int(self.parents[i])
        return self.nodes[chain[::-1]].copy()

    @property
    def best_cost(self) -> np.ndarray:
        """An anytime family's trace of its best solution cost: rows (time in seconds
        since the run started, iteration, cost), one per improvement; (0, 3) otherwise."""
        return np.empty((0, 3)) if self.progress is None else self.progress

    @property
    def tree_size(self) -> int:
        """Nodes in the tree, or in both trees of a two-tree family."""
        return int(self.nodes.shape[0] + self.nodes2.shape[0])

    @property
    def tree_motions(self) -> int:
        """Edges in the tree, or in both trees (each tree's root has no parent)."""
        return sum(max(0, int(n.shape[0]) - 1) for n in (self.nodes, self.nodes2))

    def summary(self) -> str:
        if self.success:
            head = f"path found: length {self.length:.1f}, {len(self.path)} nodes"
        else:
            head = f"no path ({self.status.label.replace('_', ' ')})"
        tail = ""
        if self.chosen_by is not None:
            cb = self.chosen_by
            ran = " then ".join(s["planner"] for s in cb["stages"])
            tail = f" (the default for a {cb['rule']}: {ran}; {_budget_words(cb)})"
        return (
            f"{self.planner}: {head}; {self.iterations} iterations, tree {self.tree_size} "
            f"nodes, {self.time_s * 1e3:.2f} ms, seed {self.seed}{tail}"
        )

    def to_dict(self, *, tree: bool = False) -> dict[str, Any]:
        """A JSON-ready dict (the CLI's --json contract); `tree` adds nodes and parents,
        and nodes2 and parents2 (the goal tree; empty lists for one-tree families)."""
        out: dict[str, Any] = {
            "success": self.success,
            "status": self.status.label,
            "path": self.path.tolist(),
            "length": None if math.isnan(self.length) else float(self.length),
            "iterations": self.iterations,
            "tree_size": self.tree_size,
            "time_s": self.time_s,
            "planner": self.planner,
            "params": dict(self.params),
            "seed": self.seed,
            "start": self.start.tolist(),
            "goal": self.goal.tolist(),
            "stats": dict(self.counts),
            "stop_reason": self.stop_reason,
        }
        if self.chosen_by is not None:
            out["chosen_by"] = self.chosen_by
        if not math.isnan(self.approx_goal_distance):
            out["approx_goal_distance"] = self.approx_goal_distance
        if self.simplified_path is not None:
            out["simplified_path"] = self.simplified_path.tolist()
            out["simplified_length"] = self.simplified_length
            out["simplification_time"] = self.simplification_time
        if tree:
            out["nodes"] = self.nodes.tolist()
            out["parents"] = self.parents.tolist()
            out["nodes2"] = self.nodes2.tolist()
            out["parents2"] = self.parents2.tolist()
        return out


#: every field of a PlanResult at its default (None where it has none, or a factory)
_BLANK = {f.name: None if f.default is MISSING else f.default for f in fields(PlanResult)}

#: the fields plan() sets on every result, in `planned`'s argument order (`counts` given
#: as the counters' values in `codes.COUNT_NAMES` order)
PLANNED = (
    "success",
    "status",
    "path",
    "length",
    "iterations",
    "nodes",
    "parents",
    "nodes2",
    "parents2",
    "time_s",
    "counts",
    "seed",
    "planner",
    "params",
    "start",
    "goal",
    "stop_reason",
    "space",
    "goal_node",
    "rng_state",
    "goal_region",
    "extras",
)


def _planned_builder():
    """`planned(*values)`: a `PlanResult` from plan()'s own, already checked values (the
    fields `PLANNED` names, positionally), every other field at its default and a fresh
    ``_cache``, stored as the frozen dataclass's ``__dict__`` (no per-field
    ``__setattr__``, no keyword call), the counters' dict built in the same call.
    Written out from the names: a copy of `_BLANK` and one store per field, which is
    faster than one display of every field (CPython splits a display of more than 16
    items into a display and updates)."""
    from .codes import COUNT_NAMES

    scope: dict[str, Any] = {"_new": object.__new__, "_set": object.__setattr__}
    scope.update(_cls=PlanResult, _blank=_BLANK)
    cs = [f"c{i}" for i in range(len(COUNT_NAMES))]
    head = ", ".join(f"{n!r}: {c}" for n, c in zip(COUNT_NAMES[:16], cs, strict=False))
    lines = [
        f"def planned({', '.join(PLANNED)}):",
        f"    ({', '.join(cs)},) = counts",
        f"    counts = {{{head}}}",
        *(f"    counts[{n!r}] = {c}" for n, c in zip(COUNT_NAMES[16:], cs[16:], strict=True)),
        "    v = _blank.copy()",
        *(f"    v[{f!r}] = {f}" for f in PLANNED),
        "    v['_cache'] = {}",
        "    obj = _new(_cls)",
        "    _set(obj, '__dict__', v)",
        "    return obj",
    ]
    exec("\n".join(lines) + "\n", scope)
    return scope["planned"]


planned = _planned_builder()
