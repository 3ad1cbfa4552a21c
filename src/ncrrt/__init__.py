"""ncrrt: Narrow Channel RRT and the RRT variants it is compared with, fast and exact.

>>> import ncrrt
>>> r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="ncrrt", seed=1)
>>> r.success, r.path[0].tolist(), r.path[-1].tolist()
(True, [60.0, 250.0], [440.0, 250.0])
"""

from __future__ import annotations

from .core import plan
from .demo import demo_map
from .errors import InputError
from .extend import TargetSampler
from .maps import GridMap, load_map
from .planners import PARAMETERS, Param, Planner, get_planner, planners, register_planner
from .result import TARGET_KINDS, PlanResult
from .scenario import Scenario, load_scenario, scenarios
from .spaces import BoxSpace

__version__ = "0.1.0"

__all__ = [
    "PARAMETERS",
    "TARGET_KINDS",
    "BoxSpace",
    "GridMap",
    "InputError",
    "Param",
    "PlanResult",
    "Planner",
    "Scenario",
    "TargetSampler",
    "__version__",
    "demo_map",
    "get_planner",
    "load_map",
    "load_scenario",
    "plan",
    "planners",
    "register_planner",
    "scenarios",
]
