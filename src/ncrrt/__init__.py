"""ncrrt: Narrow Channel RRT and the RRT variants it is compared with, fast and exact.

>>> import ncrrt
>>> r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="ncrrt", seed=1)
>>> r.success, r.path[0].tolist(), r.path[-1].tolist()
(True, [60.0, 250.0], [440.0, 250.0])
"""

from __future__ import annotations

from . import goals
from .codes import Status
from .core import plan
from .cspace import ArmSpace, Disc, FootprintSpace
from .demo import demo_map
from .errors import EnvironmentProblem, InputError
from .families import Family, get_family, register_family
from .formats import load_map
from .maps import GridMap
from .params import Param
from .planners import PARAMETERS, Planner, Slot, get_planner, planners, register_planner
from .result import PlanResult
from .samplers import Sampler, get_sampler, register_sampler
from .scenario import Scenario, load_scenario, scenarios
from .session import Session
from .simplify import simplify
from .spaces import BoxSpace

__version__ = "0.1.0"

__all__ = [
    "PARAMETERS",
    "ArmSpace",
    "BoxSpace",
    "Disc",
    "EnvironmentProblem",
    "Family",
    "FootprintSpace",
    "GridMap",
    "InputError",
    "Param",
    "PlanResult",
    "Planner",
    "Sampler",
    "Scenario",
    "Session",
    "Slot",
    "Status",
    "__version__",
    "demo_map",
    "get_family",
    "get_planner",
    "get_sampler",
    "goals",
    "load_map",
    "load_scenario",
    "plan",
    "planners",
    "register_family",
    "register_planner",
    "register_sampler",
    "scenarios",
    "simplify",
]
