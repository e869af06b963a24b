"""The scene geometry a replay needs that a `Trajectory` alone does not hold, as arrays.

`write_results` stores these arrays in ``trajectory.npz`` beside the per-step arrays (new keys:
a folder written before them still loads everywhere else), so a replay is built from the result
folder alone, without the scenario file or the robot model.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments
from sidestep.planning.trajectory import Trajectory
from sidestep.report.poses import to_world
from sidestep.robots.chain import PRISMATIC
from sidestep.robots.kinematics import joint_frames

#: The keys `scene_arrays` adds to ``trajectory.npz``.
SCENE_KEYS = (
    "capsule_starts",
    "capsule_ends",
    "capsule_radius",
    "capsule_link",
    "path_points",
    "rail",
)


def scene_arrays(problem: Problem, trajectory: Trajectory) -> dict[str, Any]:
    """The arm's capsules at every step, the nominal path and the rail, in the world frame.

    Returns:
        NumPy arrays by name (typed `Any` so that they pass as keywords to `numpy.savez`):
        ``capsule_starts``, ``capsule_ends``: world capsule end points, shape (N, k, 3);
        ``capsule_radius``: shape (k,); ``capsule_link``: link carrying each capsule, shape (k,);
        ``path_points``: the nominal path (start, then the waypoints), shape (w, 3);
        ``rail``: the rail's two ends, shape (2, 3), or shape (0, 3) without a rail.
    """
    pairs = [capsule_segments(problem.chain, q) for q in trajectory.q]
    bodies = problem.chain.collision
    return {
        "capsule_starts": np.array([start for start, _ in pairs]),
        "capsule_ends": np.array([end for _, end in pairs]),
        "capsule_radius": np.asarray(bodies.radii, dtype=float),
        "capsule_link": np.asarray(bodies.links, dtype=np.int64),
        "path_points": to_world(problem, problem.path.points),
        "rail": rail_ends(problem, trajectory),
    }


def rail_ends(problem: Problem, trajectory: Trajectory) -> FloatArray:
    """Ends of the rail (a prismatic first joint), world frame, shape (2, 3); shape (0, 3) when
    the first joint is revolute.

    The rail spans the joint's position limits; where they are infinite, the travel the plan
    used (a tenth of the arm's reach either side when it did not move).
    """
    chain = problem.chain
    if chain.joint_types[0] != PRISMATIC:
        return np.empty((0, 3))
    arrays = chain.arrays()
    origins, axes = joint_frames(arrays, np.zeros(chain.n_joints))
    used = trajectory.q[:, 0]
    margin = 0.1 * chain.reach if np.ptp(used) == 0 else 0.0
    lower = arrays.lower[0] if np.isfinite(arrays.lower[0]) else used.min() - margin
    upper = arrays.upper[0] if np.isfinite(arrays.upper[0]) else used.max() + margin
    return np.array([origins[0] + lower * axes[0], origins[0] + upper * axes[0]])
