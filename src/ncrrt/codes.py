"""One vocabulary for Python, the compiled kernels and the database.

Plain integers (the kernels read them as compile-time constants) with enums and name
tuples built from them for Python. Nothing here imports numba.

Run status uses OMPL's ``PlannerStatus`` numbering (0-8), so a results database reads the
same way as one OMPL's benchmark wrote; ncrrt's own outcome ``SAMPLER_EXHAUSTED`` takes
the next free value.
"""

from __future__ import annotations

from enum import IntEnum

# ---------------------------------------------------------------- run status (OMPL numbering)
UNKNOWN = 0
INVALID_START = 1
INVALID_GOAL = 2
UNRECOGNIZED_GOAL_TYPE = 3
TIMEOUT = 4  # a budget ran out (iterations, collision checks or time: stop_reason says)
APPROXIMATE_SOLUTION = 5
EXACT_SOLUTION = 6
CRASH = 7  # a user's validity function or sampler raised
ABORT = 8  # interrupted (Ctrl-C, SIGTERM)
SAMPLER_EXHAUSTED = 9  # RANDOM_STATE found no free point within MAX_REJECTIONS draws
INFEASIBLE = 10  # no path exists: a complete search proved it (OMPL's INFEASIBLE)


class Status(IntEnum):
    """How a run ended. Values are OMPL's ``PlannerStatus`` numbers; ``label`` is ncrrt's
    name for it (``PlanResult.status``, the CLI's JSON)."""

    UNKNOWN = UNKNOWN
    INVALID_START = INVALID_START
    INVALID_GOAL = INVALID_GOAL
    UNRECOGNIZED_GOAL_TYPE = UNRECOGNIZED_GOAL_TYPE
    TIMEOUT = TIMEOUT
    APPROXIMATE_SOLUTION = APPROXIMATE_SOLUTION
    EXACT_SOLUTION = EXACT_SOLUTION
    CRASH = CRASH
    ABORT = ABORT
    SAMPLER_EXHAUSTED = SAMPLER_EXHAUSTED
    INFEASIBLE = INFEASIBLE

    @property
    def label(self) -> str:
        """ncrrt's name for the status: the member's name in lower case, except
        "success" (EXACT_SOLUTION), "approximate" and "budget" (TIMEOUT)."""
        return _LABELS[self]

    def __str__(self) -> str:
        return _LABELS[self]

    def __format__(self, spec: str) -> str:
        return format(_LABELS[self], spec)

    def __eq__(self, other: object) -> bool:
        """Equal to its value, and to its label (``r.status == "success"``)."""
        if isinstance(other, str):
            return _LABELS[self] == other or _OLD_LABELS.get(other) is self
        return int(self) == other

    def __hash__(self) -> int:
        return int.__hash__(self)

    @property
    def description(self) -> str:
        """OMPL's wording where OMPL has the value (the ``enums`` table of a database)."""
        return _DESCRIPTIONS[self]

    @classmethod
    def from_label(cls, label: str) -> Status:
        for s, name in _LABELS.items():
            if name == label:
                return s
        if label in _OLD_LABELS:  # earlier labels: CRASH read "aborted", ABORT "interrupted"
            return _OLD_LABELS[label]
        raise KeyError(label)


_LABELS = {
    Status.UNKNOWN: "unknown",
    Status.INVALID_START: "invalid_start",
    Status.INVALID_GOAL: "invalid_goal",
    Status.UNRECOGNIZED_GOAL_TYPE: "unrecognized_goal_type",
    Status.TIMEOUT: "budget",
    Status.APPROXIMATE_SOLUTION: "approximate",
    Status.EXACT_SOLUTION: "success",
    Status.CRASH: "crash",
    Status.ABORT: "abort",
    Status.SAMPLER_EXHAUSTED: "sampler_exhausted",
    Status.INFEASIBLE: "infeasible",
}
#: labels of earlier releases, still read (a stored JSON, a user's comparison)
_OLD_LABELS = {"aborted": Status.CRASH, "interrupted": Status.ABORT}
_DESCRIPTIONS = {
    Status.UNKNOWN: "Unknown status",
    Status.INVALID_START: "Invalid start",
    Status.INVALID_GOAL: "Invalid goal",
    Status.UNRECOGNIZED_GOAL_TYPE: "Unrecognized goal type",
    Status.TIMEOUT: "Timeout",
    Status.APPROXIMATE_SOLUTION: "Approximate solution",
    Status.EXACT_SOLUTION: "Exact solution",
    Status.CRASH: "Crash",
    Status.ABORT: "Abort",
    Status.SAMPLER_EXHAUSTED: "Sampler exhausted",
    Status.INFEASIBLE: "Infeasible",
}

# ---------------------------------------------------------------- EXTEND outcomes
TRAPPED = 0
ADVANCED = 1
REACHED = 2

# ---------------------------------------------------------------- counters
C_POINT_CHECKS = 0
C_MOTION_CHECKS = 1
C_CELLS_CHECKED = 2  # grid cells motion checks read (1 for a motion the clearance field certifies)
C_SAMPLES_DRAWN = 3
C_SAMPLES_REJECTED = 4
C_NARROW_TRIED = 5
C_NARROW_ACCEPTED = 6
C_NARROW_MISSED = 7
C_CLUSTER_POINTS = 8
C_ZOOM_REDRAWS = 9
C_EXTEND_TRAPPED = 10
C_EXTEND_ADVANCED = 11
C_EXTEND_REACHED = 12
C_NN_QUERIES = 13
C_SPECIAL_TRIED = 14  # candidates drawn by other special samplers (bridge, gaussian, ...)
C_SPECIAL_ACCEPTED = 15
C_SPECIAL_MISSED = 16
C_DD_REJECTED = 17  # targets outside their nearest node's dynamic domain (rrt-dd)
N_COUNTS = 18
#: Names of the counters, in kernel order (``PlanResult.counts`` keys, database columns).
COUNT_NAMES = (
    "point_checks",
    "motion_checks",
    "cells_checked",
    "samples_drawn",
    "samples_rejected",
    "narrow_tried",
    "narrow_accepted",
    "narrow_missed",
    "cluster_points",
    "zoom_redraws",
    "extend_trapped",
    "extend_advanced",
    "extend_reached",
    "nn_queries",
    "special_tried",
    "special_accepted",
    "special_missed",
    "dd_rejected",
)
assert len(COUNT_NAMES) == N_COUNTS

# ---------------------------------------------------------------- what a sampler returns
# A sampler returns the index of one of its declared outcomes (>= 0) after writing a
# target; FALLBACK + i records outcome i and lets the schedule's last slot draw the target;
# EXHAUSTED stops the run with SAMPLER_EXHAUSTED.
FALLBACK = 1 << 16
EXHAUSTED = -1

# ---------------------------------------------------------------- world kinds
WORLD_GRID = 0  # occupancy grid, checked inline
WORLD_FN = 1  # user function, called one point at a time (compiled callee)
WORLD_FN_BATCH = 2  # user function, called with every point of a motion or cluster at once
WORLD_ARM = 3  # planar n-link arm, checked inline (ncrrt._kernels.cspace)
WORLD_FOOTPRINT = 4  # rigid polygon footprint in SE(2) on a grid, checked inline
WORLD_DUBINS = 5  # a footprint driving Dubins curves (ncrrt._kernels.car)
WORLD_REEDS_SHEPP = 6  # a footprint driving Reeds-Shepp curves (ncrrt._kernels.car)
CAR_KINDS = (WORLD_DUBINS, WORLD_REEDS_SHEPP)
