"""ncrrt: Narrow Channel RRT and the RRT variants it is compared with, fast and exact.

>>> import ncrrt
>>> r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="ncrrt", seed=1)
>>> r.success, r.path[0].tolist(), r.path[-1].tolist()
(True, [60.0, 250.0], [440.0, 250.0])
"""

from __future__ import annotations

from . import (
    goals,
    searchplanner,  # noqa: F401  (registers lazy-theta)
)
from ._config import CacheWarning
from .codes import Status
from .core import RunControl, plan
from .cspace import ArmSpace, DiscObstacle, FootprintSpace
from .demo import demo_map
from .errors import EnvironmentProblem, InputError
from .families import Family, families, get_family, register_family
from .families.base import loop_slots
from .formats import load_map
from .maps import GridMap
from .params import Param, pack_values, param_slots
from .planners import PARAMETERS, Planner, Slot, get_planner, planners, register_planner
from .problem import Problem
from .result import PlanResult
from .samplers import Sampler, get_sampler, register_sampler, samplers
from .scenario import Scenario, load_scenario, scenarios
from .session import Session
from .simplify import simplify
from .spaces import BoxSpace
from .warm import warmup

#: Old public names, kept for one release: each use warns and names the new one.
_RENAMED = {"Disc": ("DiscObstacle", "ncrrt.goals.Disc is a goal region")}


def __getattr__(name: str):
    if name in _RENAMED:
        import warnings

        new, note = _RENAMED[name]
        warnings.warn(f"ncrrt.{name} is now ncrrt.{new} ({note})", DeprecationWarning, stacklevel=2)
        return globals()[new]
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
        "SmoothedPath": "smoothing",
        "smooth_path": "smoothing",
    }
    if name in lazy:
        import importlib

        return getattr(importlib.import_module(f".{lazy[name]}", __name__), name)
    raise AttributeError(f"module 'ncrrt' has no attribute {name!r}")


def _version() -> str:
    """The installed distribution's version (pyproject.toml's, its one source)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ncrrt")
    except PackageNotFoundError:  # a source tree that was never installed
        return "0+unknown"


__version__ = _version()

__all__ = [
    "PARAMETERS",
    "AnyAngleResult",
    "ArmSpace",
    "BoxSpace",
    "CacheWarning",
    "CurvePath",
    "DiscObstacle",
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
    "Problem",
    "ReedsSheppSpace",
    "RunControl",
    "Sampler",
    "Scenario",
    "Session",
    "Slot",
    "SmoothedPath",
    "Status",
    "__version__",
    "any_angle_path",
    "demo_map",
    "dubins_path",
    "families",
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
    "samplers",
    "scenarios",
    "simplify",
    "smooth_path",
    "warmup",
]
