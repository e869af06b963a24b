"""Summary metrics of a planned trajectory (what `summary.json` holds)."""

from __future__ import annotations

from typing import Any

import numpy as np

from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory


def joint_accelerations(trajectory: Trajectory, dt: float) -> np.ndarray:
    """Finite-difference joint accelerations between commanded velocities, shape (N - 2, n).

    The last row's zero velocity (the plan ended) is left out, so stopping is not counted as a
    spike.
    """
    commanded = trajectory.qd[:-1]
    if len(commanded) < 2:
        return np.zeros((0, trajectory.qd.shape[1]))
    return np.diff(commanded, axis=0) / dt


def _finite_or_none(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def summarize(problem: Problem, trajectory: Trajectory) -> dict[str, Any]:
    """The plan's summary as a JSON-ready dict.

    Keys: scenario, description, method, status, reason, reached, steps, dt, duration,
    min_clearance, min_clearance_link (1-based), min_clearance_step, max_joint_speed,
    max_joint_speed_per_joint, max_joint_accel, max_path_deviation, rms_path_deviation,
    waypoints_reached, waypoints_total, steps_in_zone, steps_tip_in_zone, wall_time_s, and the
    robot and method parameters. Speeds are in each joint's unit per second (rad/s or length/s).
    """
    dt = problem.path.dt
    clearance = trajectory.link_clearance
    step, link = (int(i) for i in np.unravel_index(int(np.argmin(clearance)), clearance.shape))
    min_clearance = float(clearance[step, link])
    speed = np.abs(trajectory.qd).max(axis=0)
    accel = joint_accelerations(trajectory, dt)
    deviation = problem.path.deviation(trajectory.tip)
    params = problem.params
    return {
        "scenario": problem.name,
        "description": problem.description,
        "method": trajectory.method,
        "status": trajectory.status,
        "reason": trajectory.reason,
        "reached": trajectory.reached,
        "steps": trajectory.steps,
        "dt": dt,
        "duration": float(trajectory.t[-1]),
        "min_clearance": _finite_or_none(min_clearance),
        "min_clearance_link": int(link) + 1 if np.isfinite(min_clearance) else None,
        "min_clearance_step": int(step) if np.isfinite(min_clearance) else None,
        "max_joint_speed": float(speed.max()),
        "max_joint_speed_per_joint": [float(v) for v in speed],
        "max_joint_accel": float(np.abs(accel).max()) if accel.size else 0.0,
        "max_path_deviation": float(deviation.max()),
        "rms_path_deviation": float(np.sqrt(np.mean(deviation**2))),
        "waypoints_reached": trajectory.waypoints_reached,
        "waypoints_total": problem.path.n_waypoints,
        "steps_in_zone": int(np.count_nonzero(trajectory.n_active)),
        "steps_tip_in_zone": int(np.count_nonzero(trajectory.tip_in_zone)),
        "wall_time_s": trajectory.wall_time_s,
        "robot": {
            "name": problem.chain.name,
            "joints": list(problem.chain.joint_names),
            "task_dim": problem.chain.task_dim,
        },
        "parameters": {
            "safety_radius": params.safety_radius,
            "full_priority_radius": params.full_priority_radius,
            "escape_speed": params.escape_speed,
            "nullspace_gain": params.nullspace_gain,
            "nullspace_form": params.nullspace_form,
            "damping": params.damping,
            "feedforward": params.feedforward,
            "tip_deviation": params.tip_deviation,
            "lookahead_steps": params.lookahead_steps,
            "step": problem.path.step,
            "speed": problem.path.speed,
            "tolerance": problem.path.tolerance,
        },
    }
