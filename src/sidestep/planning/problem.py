"""A planning problem: the robot, its start, the path, the obstacles and the method's parameters."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.control.methods import AvoidanceParams
from sidestep.geometry.obstacles import Obstacles
from sidestep.planning.path import TipPath
from sidestep.robots.chain import POSE_ROWS, Chain
from sidestep.robots.self_collision import SelfCollision


def tip_position(chain: Chain, q: FloatArray) -> FloatArray:
    """The tip's position coordinates of the task at q, shape (m_p,) (x-y planar, else x-y-z)."""
    return tip_pose(chain, q)[0]


def tip_pose(chain: Chain, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The tip's task position coordinates, shape (m_p,), and orientation (world from tip),
    shape (3, 3), at q, from one forward-kinematics pass."""
    T_world_tip = chain.tip_pose(q)
    return T_world_tip[chain.position_rows, 3], T_world_tip[:3, :3]


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything the planner needs (built from a scenario file or directly in Python).

    Attributes:
        name: scenario name, used for output folders.
        chain: the robot.
        q0: start joint positions, shape (n,).
        path: start tip position and waypoints.
        obstacles: the spheres.
        params: the method's parameters.
        max_steps: step limit.
        stall_steps: the plan stalls when the remaining path has not shrunk by a quarter step for
            this many steps.
        description: one line on what the scenario shows.
        self_collision: the arm's capsule pairs checked against each other and avoided
            (`sidestep.robots.self_collision`); None: self-collision is not looked at.
    """

    name: str
    chain: Chain
    q0: FloatArray
    path: TipPath
    obstacles: Obstacles
    params: AvoidanceParams
    max_steps: int = 5000
    stall_steps: int = 200
    description: str = ""
    self_collision: SelfCollision | None = None

    @classmethod
    def create(
        cls,
        name: str,
        chain: Chain,
        q0: FloatArray,
        waypoints: FloatArray,
        step: float,
        obstacles: Obstacles,
        params: AvoidanceParams,
        speed: float | None = None,
        tolerance: float = 1e-3,
        max_steps: int = 5000,
        stall_steps: int = 200,
        description: str = "",
        orientations: FloatArray | None = None,
        angular_speed: float = 0.5,
        angular_tolerance: float = 0.01,
        self_collision: SelfCollision | None = None,
    ) -> Problem:
        """A problem whose path starts at the tip's pose at ``q0``.

        Args:
            waypoints: shape (k, m_p), tip positions.
            speed: nominal tip speed, length/s (default: the escape speed v0, METHOD.md section 4).
            orientations: tip orientations (world from tip) at the waypoints, shape (k, 3, 3),
                for a full-pose task (the chain's task becomes `POSE_ROWS`); None: position only.
            angular_speed, angular_tolerance: see `TipPath`.
            self_collision: see the attribute (`sidestep.robots.self_collision.self_collision`
                gives a chain's).
        """
        q0 = np.asarray(q0, dtype=float)
        start, R_start = tip_pose(chain, q0)
        points = np.vstack([start, np.asarray(waypoints, dtype=float)])
        rotations = None
        if orientations is not None:
            chain = chain.with_task(POSE_ROWS)
            rotations = np.concatenate([R_start[None], orientations])
        path = TipPath(
            points,
            step,
            params.escape_speed if speed is None else speed,
            tolerance,
            rotations,
            angular_speed,
            angular_tolerance,
        )
        return cls(
            name,
            chain,
            q0,
            path,
            obstacles,
            params,
            max_steps,
            stall_steps,
            description,
            self_collision,
        )
