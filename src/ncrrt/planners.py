"""The planner registry: named configurations of the one RRT loop.

The paper's planners differ only in how each iteration's target is drawn (SPEC sections
2-3). A `Planner` says which draws it uses; its parameters come from one declared table,
checked when a run starts. Add your own with `register_planner` (see docs/EXTENDING.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from .errors import InputError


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
        if self.kind is float and not math.isfinite(v):
            raise InputError(f"parameter {self.name} must be finite, got {value!r}")
        if not self.check(v):
            raise InputError(f"parameter {self.name} must satisfy {self.rule}, got {value!r}")
        return v


def _kind_name(kind: type) -> str:
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string"}[kind]


def _p(name, default, kind, symbol, doc, check=lambda v: True, rule="", choices=()):
    return Param(name, default, kind, symbol, doc, check, rule, choices)


#: Every parameter any built-in planner takes, with the SPEC section 3 defaults.
PARAMETERS: Mapping[str, Param] = MappingProxyType(
    {
        p.name: p
        for p in (
            _p(
                "step",
                20.0,
                float,
                "epsilon",
                "Largest edge length: EXTEND moves at most this far toward a target, and the "
                "goal step runs when the tree is within it of the goal.",
                lambda v: v > 0,
                "step > 0",
            ),
            _p(
                "max_iterations",
                1500,
                int,
                "K",
                "Iteration budget; failure is reported when it passes.",
                lambda v: v >= 1,
                "max_iterations >= 1",
            ),
            _p(
                "resolution",
                None,
                float,
                "-",
                "Spacing of the motion check for spaces with a validity function (default: 1% "
                "of the longest side). Grid maps are checked exactly and ignore it.",
                lambda v: v > 0,
                "resolution > 0",
            ),
            _p(
                "goal_bias",
                0.1,
                float,
                "1 - p",
                "Probability that a non-narrow iteration aims at the goal (RRTGoalBias) or the "
                "zoom box (RRTGoalZoom). Table 5's p = 0.9 is the uniform probability.",
                lambda v: 0.0 <= v <= 1.0,
                "0 <= goal_bias <= 1",
            ),
            _p(
                "zoom_attempts",
                100,
                int,
                "-",
                "Redraws of an infeasible zoom-box sample before a uniform target is used.",
                lambda v: v >= 1,
                "zoom_attempts >= 1",
            ),
            _p(
                "zoom_goal_prob",
                0.0,
                float,
                "-",
                "Probability that a zoom draw returns x_goal itself (LaValle's Motion Strategy "
                "Library uses 0.05; the project's reading is 0).",
                lambda v: 0.0 <= v <= 1.0,
                "0 <= zoom_goal_prob <= 1",
            ),
            _p(
                "alpha",
                3,
                int,
                "alpha",
                "Every alpha-th iteration (k mod alpha == 0) aims at a narrow configuration.",
                lambda v: v >= 1,
                "alpha >= 1",
            ),
            _p(
                "radius",
                20.0,
                float,
                "lambda",
                "Radius of the neighbourhood probed by the cluster test.",
                lambda v: v > 0,
                "radius > 0",
            ),
            _p(
                "sigma",
                0.4,
                float,
                "sigma",
                "A candidate is narrow when MORE than this fraction of its cluster is "
                "infeasible. Table 5's sigma = 40 is a percentage.",
                lambda v: 0.0 <= v < 1.0,
                "0 <= sigma < 1",
            ),
            _p(
                "cluster_size",
                20,
                int,
                "-",
                "Cluster points drawn around each candidate (the paper does not say).",
                lambda v: v >= 1,
                "cluster_size >= 1",
            ),
            _p(
                "narrow_attempts",
                100,
                int,
                "-",
                "Candidates NARROW_STATE tries before the last one is used as a uniform target "
                "and a miss is counted.",
                lambda v: v >= 1,
                "narrow_attempts >= 1",
            ),
            _p(
                "narrow_test",
                "cluster",
                str,
                "-",
                "'cluster': the paper's test, a random cluster per candidate. 'map' (grid "
                "maps only): draw narrow targets directly from the exact narrowness map, the "
                "cluster test's large-cluster limit, computed once per map.",
                choices=("cluster", "map"),
            ),
            _p(
                "early_stop",
                True,
                bool,
                "-",
                "Stop probing a cluster once its verdict is certain (same verdicts, fewer checks).",
            ),
        )
    }
)

_COMMON = ("step", "max_iterations", "resolution")
_GOAL = ("goal_bias",)
_ZOOM = ("goal_bias", "zoom_attempts", "zoom_goal_prob")
_NARROW = (
    "alpha",
    "radius",
    "sigma",
    "cluster_size",
    "narrow_attempts",
    "narrow_test",
    "early_stop",
)


@dataclass(frozen=True)
class Planner:
    """A named configuration of the RRT loop.

    goal_draw : "none", "point" (x_goal) or "zoom" (the zoom box): what a goal-biased
        iteration aims at.
    special : None, "narrow" (NARROW_STATE), or a `ncrrt.extend.TargetSampler`: what
        every alpha-th iteration aims at.
    defaults : parameter defaults that differ from `PARAMETERS`.
    """

    name: str
    description: str
    goal_draw: str = "none"
    special: Any = None
    defaults: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.goal_draw not in ("none", "point", "zoom"):
            raise InputError(f"goal_draw must be 'none', 'point' or 'zoom', got {self.goal_draw!r}")
        if not (
            self.special is None or self.special == "narrow" or hasattr(self.special, "pointer")
        ):
            raise InputError("special must be None, 'narrow' or a TargetSampler")
        unknown = set(self.defaults) - set(self.parameter_names)
        if unknown:
            raise InputError(
                f"planner {self.name}: defaults for parameters it does not take: "
                f"{', '.join(sorted(unknown))}"
            )

    @property
    def parameter_names(self) -> tuple[str, ...]:
        names = list(_COMMON)
        if self.goal_draw == "point":
            names += _GOAL
        elif self.goal_draw == "zoom":
            names += _ZOOM
        if self.special == "narrow":
            if "goal_bias" not in names:
                names += _GOAL
            names += _NARROW
        elif self.special is not None:
            if "goal_bias" not in names:
                names += _GOAL
            names += ("alpha",)
        return tuple(names)

    def parameters(self) -> dict[str, Any]:
        """Every parameter this planner takes, with its default."""
        out = {}
        for n in self.parameter_names:
            if n in self.defaults:
                out[n] = self.defaults[n]
            elif n == "goal_bias" and self.goal_draw == "none":
                out[n] = 0.0
            else:
                out[n] = PARAMETERS[n].default
        return out

    def resolve(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """Defaults overlaid with `params`, each checked; unknown names are refused."""
        names = self.parameter_names
        unknown = [k for k in params if k not in names]
        if unknown:
            raise InputError(
                f"planner {self.name} has no parameter {unknown[0]!r}; "
                f"its parameters: {', '.join(names)}"
            )
        out = self.parameters()
        for k, v in params.items():
            if v is None and PARAMETERS[k].default is None:
                out[k] = None
                continue
            out[k] = PARAMETERS[k].coerce(v)
        return out


_REGISTRY: dict[str, Planner] = {}


def register_planner(planner: Planner, *, replace: bool = False) -> Planner:
    """Add `planner` to the registry so `plan(..., planner=name)` and the CLI find it."""
    if not isinstance(planner, Planner):
        raise InputError("register_planner takes a Planner")
    if planner.name in _REGISTRY and not replace:
        raise InputError(f"a planner named {planner.name!r} exists; pass replace=True")
    _REGISTRY[planner.name] = planner
    return planner


def get_planner(name: str | Planner) -> Planner:
    if isinstance(name, Planner):
        return name
    try:
        return _REGISTRY[name]
    except KeyError:
        raise InputError(
            f"unknown planner {name!r}; known planners: {', '.join(_REGISTRY)}"
        ) from None


def planners() -> dict[str, Planner]:
    """The registered planners by name (a copy)."""
    return dict(_REGISTRY)


for _pl in (
    Planner("rrt-basic", "RRTBasic (Table 1): uniform targets only."),
    Planner(
        "rrt-goal-bias",
        "RRTGoalBias: the target is x_goal with probability goal_bias, else uniform.",
        goal_draw="point",
    ),
    Planner(
        "rrt-goal-zoom",
        "RRTGoalZoom: with probability goal_bias the target is uniform in a box around "
        "x_goal that shrinks as the tree approaches, else uniform.",
        goal_draw="zoom",
    ),
    Planner(
        "ncrrt",
        "NCRRT (Table 4): every alpha-th target is a narrow configuration, else uniform.",
        special="narrow",
        defaults={"goal_bias": 0.0},
    ),
    Planner(
        "ncrrt-goal-bias",
        "NCRRT with goal bias on its non-narrow iterations (the paper's future work).",
        goal_draw="point",
        special="narrow",
    ),
):
    register_planner(_pl)
