"""ncrrt: Narrow Channel RRT and the RRT variants it is compared with, fast and exact.

>>> import ncrrt
>>> r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="ncrrt", seed=1)
>>> r.success, r.path[0].tolist(), r.path[-1].tolist()
(True, [60.0, 250.0], [440.0, 250.0])
"""

from __future__ import annotations

from . import goals
from ._config import CacheWarning
from .codes import Status
from .core import plan
from .cspace import ArmSpace, Disc, FootprintSpace
from .demo import demo_map
from .errors import EnvironmentProblem, InputError
from .families import Family, get_family, register_family
from .families.base import loop_slots
from .formats import load_map
from .maps import GridMap
from .params import Param, pack_values, param_slots
from .planners import PARAMETERS, Planner, Slot, get_planner, planners, register_planner
from .result import PlanResult
from .samplers import Sampler, get_sampler, register_sampler
from .scenario import Scenario, load_scenario, scenarios
from .session import Session
from .simplify import simplify
from .spaces import BoxSpace
from .warm import warmup


def __getattr__(name: str):
    # the curve and grid-search modules load on first use (import ncrrt stays small)
    lazy = {
        "CurvePath": "curves",
        "DubinsSpace": "car",
        "ReedsSheppSpace": "car",
        "dubins_path": "curves",
        "reeds_shepp_path": "curves",
        "AnyAngleResult": "gridsearch",
        "any_angle_path": "gridsearch",
        "octile_path": "gridsearch",
        "MidGreyWarning": "formats",
    }
    if name in lazy:
        import importlib

        return getattr(importlib.import_module(f".{lazy[name]}", __name__), name)
    raise AttributeError(f"module 'ncrrt' has no attribute {name!r}")


__version__ = "0.1.0"

__all__ = [
    "PARAMETERS",
    "AnyAngleResult",
    "ArmSpace",
    "BoxSpace",
    "CacheWarning",
    "CurvePath",
    "Disc",
    "DubinsSpace",
    "EnvironmentProblem",
    "Family",
    "FootprintSpace",
    "GridMap",
    "InputError",
    "MidGreyWarning",
    "Param",
    "PlanResult",
    "Planner",
    "ReedsSheppSpace",
    "Sampler",
    "Scenario",
    "Session",
    "Slot",
    "Status",
    "__version__",
    "any_angle_path",
    "demo_map",
    "dubins_path",
    "get_family",
    "get_planner",
    "get_sampler",
    "goals",
    "load_map",
    "load_scenario",
    "loop_slots",
    "octile_path",
    "pack_values",
    "param_slots",
    "plan",
    "planners",
    "reeds_shepp_path",
    "register_family",
    "register_planner",
    "register_sampler",
    "scenarios",
    "simplify",
    "warmup",
]
