"""Planners as data: a family (how the tree grows) plus a schedule (which sampler gives
each iteration's target), with defaults.

The paper's planners differ only in their schedule (SPEC sections 2-3). A planner's
parameter table is the union of the loop's common parameters, its family's, the
parameters its schedule names (``alpha``, ``goal_bias``, ...) and its samplers'; each is
declared once, beside the code that reads it. Add your own with `register_planner` (see
docs/EXTENDING.md).
"""

from __future__ import annotations

import difflib
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from .errors import InputError
from .families import Family, get_family
from .params import COMMON, SCHEDULE, Param
from .registry import Registry
from .samplers import Sampler, get_sampler

_TEMPLATE = re.compile(r"\{(\w+)\}")


@dataclass(frozen=True, init=False)
class Slot:
    """One entry of a schedule.

    sampler : a sampler name (or a `Sampler`); a name may hold ``{param}`` for a choice
        parameter, e.g. ``"narrow-{narrow_test}"``.
    every : name of an int parameter: the slot is used on iterations ``k % value == 0``.
    prob_param : name of a float parameter: the slot is used with that parameter's value
        as its probability (``Slot("goal", prob_param="goal_bias")``).
    Neither: the slot is always used; the last slot of a schedule must be such a one,
    and it is where every other slot falls back. (``prob=`` is the old name of
    `prob_param`, kept for one release.)
    """

    sampler: str | Sampler
    every: str | None = None
    prob_param: str | None = None

    def __init__(
        self,
        sampler: str | Sampler,
        every: str | None = None,
        prob_param: str | None = None,
        *,
        prob: str | None = None,
    ) -> None:
        if prob is not None:
            warnings.warn(
                "Slot(prob=...) is now Slot(prob_param=...): it names a parameter",
                DeprecationWarning,
                stacklevel=2,
            )
            if prob_param is not None:
                raise InputError("give prob_param only (prob is its old name)")
            prob_param = prob
        object.__setattr__(self, "sampler", sampler)
        object.__setattr__(self, "every", every)
        object.__setattr__(self, "prob_param", prob_param)
        if every is not None and prob_param is not None:
            raise InputError("a slot is used either every k-th iteration or with a probability")

    @property
    def prob(self) -> str | None:
        """The old name of `prob_param` (deprecated)."""
        warnings.warn("Slot.prob is now Slot.prob_param", DeprecationWarning, stacklevel=2)
        return self.prob_param


def _schedule_from(goal_draw: str, special: Any) -> tuple[Slot, ...]:
    slots = []
    if special == "narrow":
        slots.append(Slot("narrow-{narrow_test}", every="alpha"))
    elif special is not None:
        slots.append(Slot(special, every="alpha"))
    if goal_draw == "point":
        slots.append(Slot("goal", prob_param="goal_bias"))
    elif goal_draw == "zoom":
        slots.append(Slot("goal-zoom", prob_param="goal_bias"))
    elif special is not None:
        slots.append(Slot("goal", prob_param="goal_bias"))
    slots.append(Slot("uniform"))
    return tuple(slots)


@dataclass(frozen=True, eq=False)
class Planner:
    """A named planner: a family plus a schedule, with defaults.

    name, description : what `ncrrt planners` shows.
    schedule : the `Slot`s, in order; default: uniform targets only.
    family : a family name or `Family` (default ``"rrt"``).
    defaults : parameter defaults that differ from the declared ones.
    goal_draw, special : a shorthand for the paper's schedules, used when `schedule` is
        empty: ``goal_draw`` "point" (goal) or "zoom" (goal-zoom) with probability
        ``goal_bias``; ``special`` "narrow" (narrow-{narrow_test}) or a sampler every
        ``alpha``-th iteration.
    """

    name: str
    description: str
    schedule: tuple[Slot, ...] = ()
    family: str | Family = "rrt"
    defaults: Mapping[str, Any] = field(default_factory=dict)
    goal_draw: str = "none"
    special: Any = None
    #: a complete grid search (`ncrrt.searchplanner.SearchPlanner`) rather than a tree
    search = False

    def __post_init__(self) -> None:
        if self.goal_draw not in ("none", "point", "zoom"):
            raise InputError(f"goal_draw must be 'none', 'point' or 'zoom', got {self.goal_draw!r}")
        # the shorthand without goal_draw aims at the goal only when goal_bias is set
        object.__setattr__(self, "_no_goal_bias", not self.schedule and self.goal_draw == "none")
        sched = tuple(self.schedule) or _schedule_from(self.goal_draw, self.special)
        if not sched or any(not isinstance(s, Slot) for s in sched):
            raise InputError(f"planner {self.name}: a schedule is a non-empty list of Slots")
        last = sched[-1]
        if last.every is not None or last.prob_param is not None:
            raise InputError(
                f"planner {self.name}: the last slot of a schedule must be unconditional"
            )
        object.__setattr__(self, "schedule", sched)
        object.__setattr__(self, "family", get_family(self.family))
        table: dict[str, Param] = {p.name: p for p in COMMON}
        owners: dict[str, str] = {p.name: "the loop" for p in COMMON}
        samplers: dict[str, Sampler] = {}

        def add(p: Param, owner: str) -> None:
            have = table.get(p.name)
            if (
                have is not None
                and have is not p
                and (have.kind, have.default)
                != (
                    p.kind,
                    p.default,
                )
            ):
                raise InputError(
                    f"planner {self.name}: parameter {p.name} of {owner} differs from the "
                    f"one of {owners[p.name]}"
                )
            table.setdefault(p.name, p)
            owners.setdefault(p.name, owner)

        for p in self.family.params:
            add(p, f"family {self.family.name}")
        for slot in sched:
            for ref in (slot.every, slot.prob_param):
                if ref is not None:
                    add(self._schedule_param(ref), "the schedule")
            for sname in self._expand(slot, add):
                s = get_sampler(sname) if isinstance(sname, str) else sname
                samplers[s.name] = s
                for p in s.params:
                    add(p, f"sampler {s.name}")
        object.__setattr__(self, "_table", MappingProxyType(table))
        object.__setattr__(self, "_samplers", MappingProxyType(samplers))
        unknown = set(self.defaults) - set(table)
        if unknown:
            raise InputError(
                f"planner {self.name}: defaults for parameters it does not take: "
                f"{', '.join(sorted(unknown))}"
            )
        for k, v in self.defaults.items():
            if v is not None or table[k].default is not None:
                table[k].coerce(v)

    def _schedule_param(self, name: str) -> Param:
        for p in self.family.params:
            if p.name == name:
                return p
        try:
            return SCHEDULE[name]
        except KeyError:
            raise InputError(
                f"planner {self.name}: the schedule names {name!r}, which is not a schedule "
                f"parameter ({', '.join(SCHEDULE)})"
            ) from None

    def _expand(self, slot: Slot, add) -> list[str | Sampler]:
        if isinstance(slot.sampler, Sampler):
            return [slot.sampler]
        refs = _TEMPLATE.findall(slot.sampler)
        if not refs:
            return [slot.sampler]
        if len(refs) > 1:
            raise InputError(f"planner {self.name}: one {{param}} per sampler name")
        p = self._schedule_param(refs[0])
        if not p.choices:
            raise InputError(f"planner {self.name}: {{{p.name}}} must be a choice parameter")
        add(p, "the schedule")
        return [slot.sampler.replace("{" + p.name + "}", str(c)) for c in p.choices]

    def __reduce__(self):
        # travels with its samplers, so a planner (and samplers) registered at run time
        # in one process work in a worker process or on a Dask worker
        fields = {
            "name": self.name,
            "description": self.description,
            "schedule": self.schedule,
            "family": self.family,
            "defaults": dict(self.defaults),
            "goal_draw": self.goal_draw,
            "special": self.special,
        }
        if self._no_goal_bias:
            fields["schedule"] = ()
        return (_rebuild_planner, (fields, dict(self._samplers)))

    # ---- the parameter table
    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(self._table)

    @property
    def parameter_table(self) -> Mapping[str, Param]:
        """Every parameter this planner takes, declared where its code lives."""
        return self._table

    def parameters(self) -> dict[str, Any]:
        """Every parameter this planner takes, with its default."""
        out = {}
        for n, p in self._table.items():
            if n in self.defaults:
                out[n] = self.defaults[n]
            elif n == "goal_bias" and self._no_goal_bias:
                out[n] = 0.0
            else:
                out[n] = p.default
        return out

    def resolve(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """Defaults overlaid with `params`, each checked; an unknown name is refused with
        the nearest valid one suggested."""
        names = self.parameter_names
        for k in params:
            if k not in self._table:
                near = difflib.get_close_matches(str(k), names, n=1)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise InputError(
                    f"planner {self.name} has no parameter {k!r}{hint} "
                    f"(its parameters: {', '.join(names)})"
                )
        out = self.parameters()
        for k, v in params.items():
            if v is None and self._table[k].default is None:
                out[k] = None
                continue
            out[k] = self._table[k].coerce(v)
        return out

    # ---- what plan() runs
    def slots(self, params: Mapping[str, Any]) -> list[tuple[Slot, Sampler]]:
        """The schedule with every sampler name filled in from `params`."""
        out = []
        for slot in self.schedule:
            s = slot.sampler
            if isinstance(s, str):
                s = _TEMPLATE.sub(lambda m: str(params[m.group(1)]), s)
                s = self._samplers[s]
            out.append((slot, s))
        return out


def _rebuild_planner(fields: dict, samplers: dict) -> Planner:
    from .samplers import _SAMPLERS

    for name, s in samplers.items():
        if name not in _SAMPLERS.parts and name not in _SAMPLERS.builtin:
            _SAMPLERS.parts[name] = s
    return Planner(**fields)


_PLANNERS: Registry[Planner] = Registry("planner", Planner)


def register_planner(planner: Planner, *, replace: bool = False) -> Planner:
    """Add `planner` to the registry so `plan(..., planner=name)` and the CLI find it."""
    return _PLANNERS.register(planner, replace=replace)


def get_planner(name: str | Planner) -> Planner:
    """The planner registered as `name` (a `Planner` is returned as it is)."""
    return _PLANNERS.get(name)


def planners() -> dict[str, Planner]:
    """The registered planners by name (a copy)."""
    return _PLANNERS.all()


_BLOSSOM_DOC = (
    "RRT-Connect whose EXTENDed node also blossoms (Kalisiak and van de Panne 2006): one "
    "step along each grid-neighbourhood direction, kept when free and not regressing; "
    "uniform targets."
)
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
    Planner(
        "rrt-connect",
        "RRT-Connect (Kuffner and LaValle 2000): trees from start and goal, uniform "
        "targets; one EXTENDs, the other CONNECTs to the new node, then they swap.",
        family="rrt-connect",
    ),
    Planner(
        "ncrrt-connect",
        "RRT-Connect with NCRRT's schedule: every alpha-th target a narrow configuration, "
        "else uniform.",
        family="rrt-connect",
        special="narrow",
        defaults={"goal_bias": 0.0},
    ),
    Planner(
        "rrt-dd",
        "Dynamic-domain RRT (Yershova et al. 2005): uniform targets, each rejected when "
        "outside its nearest node's domain (R = dd_radius_steps x step once blocked).",
        family="rrt-dd",
    ),
    Planner(
        "ncrrt-dd",
        "Dynamic-domain RRT with NCRRT's schedule: every alpha-th target a narrow "
        "configuration, else uniform.",
        family="rrt-dd",
        special="narrow",
        defaults={"goal_bias": 0.0},
    ),
    Planner(
        "bridge-rrt",
        "RRT with bridge-test targets (Hsu et al. 2003) every alpha-th iteration, else uniform.",
        special="bridge",
        defaults={"alpha": 2},
    ),
    Planner(
        "gaussian-rrt",
        "RRT with Gaussian-sampling targets (Boor et al. 1999) every alpha-th iteration, "
        "else uniform.",
        special="gaussian",
        defaults={"alpha": 2},
    ),
    Planner(
        "obstacle-rrt",
        "RRT with obstacle-based targets (OMPL's ObstacleBasedValidStateSampler) every "
        "alpha-th iteration, else uniform.",
        special="obstacle-based",
        defaults={"alpha": 3},
    ),
    Planner(
        "rrt-goal-zoom-msl",
        "RRTGoalZoom as MSL's source has it: goal 0.05, zoom box [g - d, g + 3d] 0.5, "
        "else uniform.",
        schedule=(Slot("goal-zoom-msl"),),
    ),
    Planner(
        "ncrrt-bridge",
        "The project's own: every alpha-th target from the exact bridge map of the grid "
        "(the bridge test elsewhere), else the goal with probability goal_bias, else "
        "uniform.",
        goal_draw="point",
        special="bridge-map",
        defaults={"alpha": 2, "bridge_reach": 0.5},
    ),
    Planner(
        "bridge-connect",
        "RRT-Connect with bridge-test targets (Hsu et al. 2003) every alpha-th iteration, "
        "else uniform.",
        family="rrt-connect",
        special="bridge",
        defaults={"alpha": 2},
    ),
    Planner(
        "ncrrt-bridge-connect",
        "RRT-Connect with ncrrt-bridge's schedule: every alpha-th target from the exact "
        "bridge map (the bridge test elsewhere), else the goal with probability goal_bias, "
        "else uniform.",
        family="rrt-connect",
        goal_draw="point",
        special="bridge-map",
        defaults={"alpha": 2, "bridge_reach": 0.5},
    ),
    Planner(
        "rrt-star",
        "RRT* (Karaman and Frazzoli 2011): uniform targets, goal bias; choose-parent and "
        "rewire, anytime (runs its whole budget, improving the path).",
        family="rrt-star",
        goal_draw="point",
    ),
    Planner(
        "ncrrt-star",
        "RRT* with NCRRT's schedule: every alpha-th target a narrow configuration, goal bias "
        "on the others.",
        family="rrt-star",
        goal_draw="point",
        special="narrow",
    ),
    Planner("rrt-blossom-connect", _BLOSSOM_DOC, family="rrt-blossom-connect"),
    Planner(
        "informed-rrt-star",
        "Informed RRT* (Gammell, Srinivasa and Barfoot 2014): RRT* whose targets, once a "
        "path of cost c exists, are uniform in the prolate hyperspheroid of the start, "
        "the goal and c; goal bias.",
        schedule=(Slot("goal", prob_param="goal_bias"), Slot("informed")),
        family="rrt-star",
    ),
):
    register_planner(_pl)

#: The built-in planners, in registry order (what ``ncrrt bench --suite narrow`` runs).
BUILTIN: tuple[str, ...] = tuple(_PLANNERS.parts)


def _all_parameters() -> Mapping[str, Param]:
    table: dict[str, Param] = {}
    for pl in _PLANNERS.parts.values():
        for n, p in pl.parameter_table.items():
            table.setdefault(n, p)
    return MappingProxyType(table)


#: Every parameter a built-in planner takes (name -> `Param`), with its paper symbol.
PARAMETERS: Mapping[str, Param] = _all_parameters()
