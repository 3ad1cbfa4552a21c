"""Parameters: one declared table entry per parameter (name, default, type, the paper's
symbol, a check), and the parameters every planner shares.

Samplers and families declare their own `Param`s beside their kernels; a planner's
table is the union of its family's, its schedule's and its samplers' (see planners.py).
"""

from __future__ import annotations

import math
import pickle
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from .errors import InputError
from .limits import MAX_INT
from .limits import MAX_ITERATIONS as _MAX_K


@dataclass(frozen=True)
class Param:
    """One planner parameter: its name, default, the paper's symbol and a check."""

    name: str
    default: Any
    kind: type
    symbol: str
    doc: str
    check: Callable[[Any], bool] = field(default=lambda v: True, repr=False)
    rule: str = ""
    choices: tuple = ()

    def __reduce__(self):
        # A check written as a lambda cannot be pickled. Values are checked where a run
        # is set up (the bench's parent process), so a copy sent to a worker may go
        # without it; the rule text stays.
        check = self.check
        try:
            pickle.dumps(check)
        except (pickle.PicklingError, AttributeError, TypeError):
            check = _anything
        fields = (self.name, self.default, self.kind, self.symbol, self.doc, check)
        return (Param, (*fields, self.rule, self.choices))

    def coerce(self, value: Any) -> Any:
        """Turn `value` (maybe a command-line string) into this parameter's type, checked."""
        v = value
        try:
            if self.kind is bool:
                if isinstance(v, str):
                    low = v.strip().lower()
                    if low not in ("true", "false", "1", "0", "yes", "no"):
                        raise ValueError
                    v = low in ("true", "1", "yes")
                elif not isinstance(v, bool):
                    raise ValueError
            elif self.kind is int:
                if isinstance(v, bool):
                    raise ValueError
                if isinstance(v, str):
                    v = int(v.strip().replace("_", ""))
                elif isinstance(v, float):
                    if not v.is_integer():
                        raise ValueError
                    v = int(v)
                else:
                    v = int(v)  # numpy integers
                    if v != value:
                        raise ValueError
            elif self.kind is float:
                if isinstance(v, bool):
                    raise ValueError
                v = float(v)
            elif self.kind is str:
                v = str(v).strip()
        except (TypeError, ValueError):
            raise InputError(
                f"parameter {self.name} must be {_kind_name(self.kind)}, got {value!r}"
            ) from None
        if self.choices and v not in self.choices:
            raise InputError(
                f"parameter {self.name} must be one of {', '.join(map(str, self.choices))}, "
                f"got {value!r}"
            )
        if self.kind is int and not -MAX_INT <= v <= MAX_INT:
            raise InputError(f"parameter {self.name} must be at most 2**62 in size, got {value!r}")
        if self.kind is float and not math.isfinite(v):
            raise InputError(f"parameter {self.name} must be finite, got {value!r}")
        if not self.check(v):
            raise InputError(f"parameter {self.name} must satisfy {self.rule}, got {value!r}")
        return v


def _anything(value: Any) -> bool:
    return True


def _kind_name(kind: type) -> str:
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string"}[kind]


STEP = Param(
    "step",
    20.0,
    float,
    "epsilon",
    "Largest edge length: EXTEND moves at most this far toward a target, and the goal step "
    "runs when the tree is within it of the goal.",
    lambda v: v > 0,
    "step > 0",
)
MAX_ITERATIONS = Param(
    "max_iterations",
    1500,
    int,
    "K",
    "Iteration budget; failure is reported when it passes.",
    lambda v: 1 <= v <= _MAX_K,
    f"1 <= max_iterations <= {_MAX_K:_}",
)
RESOLUTION = Param(
    "resolution",
    None,
    float,
    "-",
    "Spacing of the motion check for spaces with a validity function (default: the "
    "space's own). Grid maps are checked exactly and ignore it.",
    lambda v: v > 0,
    "resolution > 0",
)
GOAL_BIAS = Param(
    "goal_bias",
    0.1,
    float,
    "1 - p",
    "Probability that a non-narrow iteration aims at the goal (RRTGoalBias) or the zoom "
    "box (RRTGoalZoom). Table 5's p = 0.9 is the uniform probability.",
    lambda v: 0.0 <= v <= 1.0,
    "0 <= goal_bias <= 1",
)
ALPHA = Param(
    "alpha",
    3,
    int,
    "alpha",
    "Every alpha-th iteration (k mod alpha == 0) aims at a special (narrow) target.",
    lambda v: 1 <= v <= MAX_INT,
    "alpha >= 1",
)
NARROW_TEST = Param(
    "narrow_test",
    "cluster",
    str,
    "-",
    "'cluster': the paper's test, a random cluster per candidate (sampler narrow-cluster). "
    "'map' (grid maps only): draw narrow targets directly from the exact narrowness map, "
    "the cluster test's large-cluster limit, computed once per map (sampler narrow-map).",
    choices=("cluster", "map"),
)
MAX_CHECKS = Param(
    "max_checks",
    0,
    int,
    "-",
    "Collision-check budget (point checks + motion checks, cluster and other probes "
    "included); 0 for none. The run stops before the first iteration that would start at "
    "or past it. Without an explicit max_iterations the iteration budget is then 10**6.",
    lambda v: 0 <= v <= 10**12,
    "0 <= max_checks <= 10**12",
)
MAX_TIME = Param(
    "max_time",
    0.0,
    float,
    "-",
    "Planning-time budget in seconds (looked at every 256 iterations); 0 for none. Without "
    "an explicit max_iterations the iteration budget is then 10**6.",
    lambda v: 0.0 <= v <= 1e7,
    "0 <= max_time <= 1e7",
)
GOAL_TOLERANCE = Param(
    "goal_tolerance",
    0.0,
    float,
    "-",
    "Distance from the goal (in the space's metric) within which a node counts as "
    "reaching it (OMPL's goal threshold); 0 keeps the exact goal point (the paper's).",
    lambda v: v >= 0.0,
    "goal_tolerance >= 0",
)
#: Parameters of the loop itself, shared by every family.
COMMON = (STEP, MAX_ITERATIONS, MAX_CHECKS, MAX_TIME, RESOLUTION, GOAL_TOLERANCE)
#: The iteration budget when only a check or time budget is given.
OPEN_ITERATIONS = 10**6
#: Parameters a schedule may refer to, by name.
SCHEDULE = {p.name: p for p in (GOAL_BIAS, ALPHA, NARROW_TEST)}
