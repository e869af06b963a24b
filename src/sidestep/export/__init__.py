"""A plan taken to a robot: time parametrisation, resampling, ROS formats, servo playback.

Reads a result folder (`load_result`) or an in-memory plan (`from_trajectory`), never the
planner's internals. `time_plan` times, samples and re-checks it; `sidestep.export.formats` and
`sidestep.export.ros` write it; `sidestep.export.servo` and `sidestep.export.bus` play it on
Dynamixel servos. toppra, rosbags and dynamixel-sdk are imported only when used (the ``export``
extra); without them the error names the extra to install. See docs/playback.md.
"""

from sidestep.export.limits import JointLimits, resolve_limits
from sidestep.export.result import PlannedPath, from_trajectory, load_result
from sidestep.export.timed import TimedPlan, time_plan
from sidestep.export.timing import Samples, TimedPath

__all__ = [
    "JointLimits",
    "PlannedPath",
    "Samples",
    "TimedPath",
    "TimedPlan",
    "from_trajectory",
    "load_result",
    "resolve_limits",
    "time_plan",
]
