"""sidestep: obstacle-avoiding motion of redundant manipulators with the GP-WADV method.

The flow: a scenario (file or `Problem`) -> `plan` -> `Trajectory` -> `summarize` / `write_results`;
`Controller` gives the same velocity law one control cycle at a time.
"""

from sidestep.control.methods import (
    DEFAULT_METHOD,
    METHODS,
    AvoidanceParams,
    Controller,
    VelocityCommand,
)
from sidestep.errors import ScenarioError, SidestepError
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere, SphereArrays
from sidestep.geometry.rings import sphere_ring
from sidestep.outputs import write_results
from sidestep.planning.metrics import summarize
from sidestep.planning.path import TipPath
from sidestep.planning.planner import plan
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.robots import Chain, planar, sliding
from sidestep.scenario import Scenario, builtin_scenarios, load_scenario

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_METHOD",
    "METHODS",
    "AvoidanceParams",
    "Chain",
    "Controller",
    "Motion",
    "Obstacles",
    "Problem",
    "Scenario",
    "ScenarioError",
    "SidestepError",
    "Sphere",
    "SphereArrays",
    "TipPath",
    "Trajectory",
    "VelocityCommand",
    "__version__",
    "builtin_scenarios",
    "load_scenario",
    "plan",
    "planar",
    "sliding",
    "sphere_ring",
    "summarize",
    "write_results",
]
