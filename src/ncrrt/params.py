"""Parameters: one declared table entry per parameter (name, default, type, the paper's
symbol, a check), and the parameters every planner shares.

Samplers and families declare their own `Param`s beside their kernels; a planner's
table is the union of its family's, its schedule's and its samplers' (see planners.py).
"""

from __future__ import annotations

import math
import pickle
from collections import namedtuple
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .errors import InputError
from .limits import MAX_INT
from .limits import MAX_ITERATIONS as _MAX_K


@dataclass(frozen=True)
class Param:
    """One planner parameter: its name, default, type, the paper's symbol, a doc line and
    its constraint as data: bounds (`low`, `high`, each closed unless `low_open` /
    `high_open`) or `choices`. The check, the rule in messages and help, and pickling all
    follow from the data. `check` (with its `rule` text) adds a condition bounds cannot
    say (e.g. "0 or at least 2"); a lambda there does not pickle, so a copy sent to a
    bench worker goes without it (values are checked in the parent)."""

    name: str
    default: Any
    kind: type
    symbol: str
    doc: str
    check: Callable[[Any], bool] | None = field(default=None, repr=False)
    rule: str = ""
    choices: tuple = ()
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def __post_init__(self) -> None:
        if not self.rule:
            object.__setattr__(self, "rule", self.bounds_rule())

    def bounds_rule(self) -> str:
        """The bounds as text: "step > 0", "0 <= goal_bias <= 1", "" without bounds."""
        lo, hi, n = self.low, self.high, self.name
        if lo is not None and hi is not None:
            a, b = "<" if self.low_open else "<=", "<" if self.high_open else "<="
            return f"{_num(lo)} {a} {n} {b} {_num(hi)}"
        if lo is not None:
            return f"{n} {'>' if self.low_open else '>='} {_num(lo)}"
        if hi is not None:
            return f"{n} {'<' if self.high_open else '<='} {_num(hi)}"
        return ""

    def satisfied(self, v: Any) -> bool:
        """Whether the (coerced) value `v` meets the bounds and the check."""
        lo, hi = self.low, self.high
        if lo is not None and (v <= lo if self.low_open else v < lo):
            return False
        if hi is not None and (v >= hi if self.high_open else v > hi):
            return False
        return self.check is None or bool(self.check(v))

    def __reduce__(self):
        check = self.check
        if check is not None:
            try:
                pickle.dumps(check)
            except (pickle.PicklingError, AttributeError, TypeError):
                check = None
        fields_ = (self.name, self.default, self.kind, self.symbol, self.doc, check, self.rule)
        more = (self.choices, self.low, self.high, self.low_open, self.high_open)
        return (Param, (*fields_, *more))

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
        if not self.satisfied(v):
            raise InputError(f"parameter {self.name} must satisfy {self.rule}, got {value!r}")
        return v


def _num(v: float) -> str:
    if isinstance(v, int) or (float(v).is_integer() and abs(v) < 2**53):
        v = int(v)
        return f"{v:_}" if abs(v) >= 100_000 else str(v)
    return f"{v:g}"


def pack_values(params: Sequence[Param], values: Mapping[str, Any]) -> tuple[list, list]:
    """Declared parameters' values as a kernel reads them: (floats, ints), each in
    declaration order; int and bool values, and a choice as its index, go with the
    ints. `param_slots` says where each one lands."""
    fs: list[float] = []
    ints: list[int] = []
    for p in params:
        v = values[p.name]
        if p.kind is float:
            fs.append(float(v))
        elif p.choices:
            ints.append(p.choices.index(v))
        else:
            ints.append(int(v))
    return fs, ints


def param_slots(params: Sequence[Param], f0: int = 0, i0: int = 0) -> tuple:
    """Where a kernel reads each declared parameter, by name: a named tuple of indices,
    into ``fp`` for a float parameter and into ``ip`` for the others (`pack_values`'
    layout), offset by `f0` and `i0`. A kernel reads ``fp[P.radius]`` with
    ``P = param_slots(PARAMS)`` at module level (numba takes it as a constant)."""
    names, at = [], []
    nf = ni = 0
    for p in params:
        names.append(p.name)
        if p.kind is float:
            at.append(f0 + nf)
            nf += 1
        else:
            at.append(i0 + ni)
            ni += 1
    return namedtuple("ParamSlots", names)(*at)


def _kind_name(kind: type) -> str:
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string"}[kind]


STEP = Param(
    "step",
    20.0,
    float,
    "epsilon",
    "Largest edge length: EXTEND moves at most this far toward a target, and the goal step "
    "runs when the tree is within it of the goal.",
    low=0,
    low_open=True,
)
MAX_ITERATIONS = Param(
    "max_iterations",
    1500,
    int,
    "K",
    "Iteration budget; failure is reported when it passes.",
    low=1,
    high=_MAX_K,
)
RESOLUTION = Param(
    "resolution",
    None,
    float,
    "-",
    "Spacing of the motion check for spaces with a validity function (default: the "
    "space's own). Grid maps are checked exactly and ignore it.",
    low=0,
    low_open=True,
)
GOAL_BIAS = Param(
    "goal_bias",
    0.1,
    float,
    "1 - p",
    "Probability that a non-narrow iteration aims at the goal (RRTGoalBias) or the zoom "
    "box (RRTGoalZoom). Table 5's p = 0.9 is the uniform probability.",
    low=0.0,
    high=1.0,
)
ALPHA = Param(
    "alpha",
    3,
    int,
    "alpha",
    "Every alpha-th iteration (k mod alpha == 0) aims at a special (narrow) target.",
    low=1,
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
    low=0,
    high=10**12,
)
MAX_TIME = Param(
    "max_time",
    0.0,
    float,
    "-",
    "Planning-time budget in seconds, counted from plan()'s packing of the run (looked at "
    "every 64 iterations); 0 for none. Without an explicit max_iterations the iteration "
    "budget is then 10**6.",
    low=0.0,
    high=1e7,
)
GOAL_TOLERANCE = Param(
    "goal_tolerance",
    0.0,
    float,
    "-",
    "Distance from the goal (in the space's metric) within which a node counts as "
    "reaching it (OMPL's goal threshold); 0 keeps the exact goal point (the paper's).",
    low=0.0,
)
#: Parameters of the loop itself, shared by every family.
COMMON = (STEP, MAX_ITERATIONS, MAX_CHECKS, MAX_TIME, RESOLUTION, GOAL_TOLERANCE)
#: The iteration budget when only a check or time budget is given.
OPEN_ITERATIONS = 10**6
#: Parameters a schedule may refer to, by name.
SCHEDULE = {p.name: p for p in (GOAL_BIAS, ALPHA, NARROW_TEST)}
