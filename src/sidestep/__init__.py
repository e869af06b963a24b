"""sidestep: obstacle-avoiding motion of redundant manipulators with the GP-WADV method.

The flow: a scenario (file or `Problem`) -> `plan` -> `Trajectory` -> `summarize` / `write_results`;
`Controller` gives the same velocity law one control cycle at a time. Every name in `__all__` has
an entry in the API reference (docs/reference/).
"""

from importlib.metadata import PackageNotFoundError, version

from sidestep.control.methods import (
    DEFAULT_METHOD,
    METHODS,
    AvoidanceParams,
    Controller,
    Method,
    StepController,
    VelocityCommand,
    get_method,
)
from sidestep.errors import (
    BenchError,
    ControllerInputError,
    ExtraUnavailableError,
    MethodUnavailableError,
    OutputError,
    OutputWarning,
    RobotModelError,
    RobotModelWarning,
    ScenarioError,
    ShapeUnsupportedError,
    SidestepError,
    SidestepWarning,
)
from sidestep.export.timed import RecheckError
from sidestep.export.timing import TimingError
from sidestep.geometry.cloud import CloudArrays, PointCloud
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere, SphereArrays
from sidestep.geometry.rings import sphere_ring
from sidestep.geometry.shapes import Box, Plane, ShapeArrays
from sidestep.outputs import write_results
from sidestep.planning.metrics import summarize
from sidestep.planning.path import TipPath
from sidestep.planning.planner import plan
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.robots import (
    BUILTIN_ARMS,
    POSE_ROWS,
    Bodies,
    Chain,
    Rail,
    builtin_arm,
    iiwa14,
    load_urdf,
    panda,
    planar,
    sliding,
)
from sidestep.robots.self_collision import SelfCollision, self_collision
from sidestep.scenario import Scenario, builtin_scenarios, load_scenario

try:
    __version__ = version("sidestep")
    """The installed distribution's version (pyproject.toml's ``version``, its one source)."""
except PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    "BUILTIN_ARMS",
    "DEFAULT_METHOD",
    "METHODS",
    "POSE_ROWS",
    "AvoidanceParams",
    "BenchError",
    "Bodies",
    "Box",
    "Chain",
    "CloudArrays",
    "Controller",
    "ControllerInputError",
    "ExtraUnavailableError",
    "Method",
    "MethodUnavailableError",
    "Motion",
    "Obstacles",
    "OutputError",
    "OutputWarning",
    "Plane",
    "PointCloud",
    "Problem",
    "Rail",
    "RecheckError",
    "RobotModelError",
    "RobotModelWarning",
    "Scenario",
    "ScenarioError",
    "SelfCollision",
    "ShapeArrays",
    "ShapeUnsupportedError",
    "SidestepError",
    "SidestepWarning",
    "Sphere",
    "SphereArrays",
    "StepController",
    "TimingError",
    "TipPath",
    "Trajectory",
    "VelocityCommand",
    "__version__",
    "builtin_arm",
    "builtin_scenarios",
    "get_method",
    "iiwa14",
    "load_scenario",
    "load_urdf",
    "panda",
    "plan",
    "planar",
    "self_collision",
    "sliding",
    "sphere_ring",
    "summarize",
    "write_results",
]
