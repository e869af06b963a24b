"""The poses the snapshot figures draw (2-D and 3-D alike): where the arm is, which steps are
drawn and in which shade, and the task's tip positions as world points. No drawing here."""

from __future__ import annotations

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.kinematics import joint_frames

_SNAPSHOTS = 10  # steps drawn by default


def joint_positions(problem: Problem, trajectory: Trajectory) -> FloatArray:
    """Joint origins then the tip at every step, world frame, shape (N, n + 1, 3)."""
    arrays = problem.chain.arrays()
    return np.array([joint_frames(arrays, np.asarray(q, dtype=float))[0] for q in trajectory.q])


def is_planar(problem: Problem) -> bool:
    """Whether the task's tip position is 2-D (a planar arm in its x-y plane)."""
    return len(problem.chain.position_rows) == 2


def to_world(problem: Problem, points: FloatArray) -> FloatArray:
    """Tip positions of the task, shape (k, m_p) (`Chain.position_rows`), as world points,
    shape (k, 3) (untracked axes at 0)."""
    world = np.zeros((len(points), 3))
    world[:, problem.chain.position_rows] = points
    return world


def snapshot_steps(count: int, most: int = _SNAPSHOTS) -> IntArray:
    """About ``most`` evenly spaced row indices out of ``count``, first and last included."""
    return np.unique(np.linspace(0, count - 1, min(most, count)).round().astype(np.int64))


def with_step(steps: IntArray, step: int) -> IntArray:
    """``steps`` with ``step`` in place of the nearest inner one (or added if none is nearer
    than the first and last, which stay)."""
    if step in steps:
        return steps
    inner = np.arange(1, len(steps) - 1)
    if len(inner):
        nearest = inner[np.argmin(np.abs(steps[inner] - step))]
        if abs(int(steps[nearest]) - step) < min(step - int(steps[0]), int(steps[-1]) - step):
            steps = np.delete(steps, nearest)
    return np.unique(np.append(steps, step))


def step_tones(trajectory: Trajectory, steps: IntArray) -> tuple[FloatArray, FloatArray]:
    """The times, s, of the drawn ``steps`` and their shades in [0, 1] (0 at the plan's start,
    1 at its end; all 1 for a plan of one instant), both shape (k,)."""
    times = trajectory.t[steps]
    span = float(trajectory.t[-1] - trajectory.t[0])
    tones = (times - trajectory.t[0]) / span if span > 0 else np.ones(len(steps))
    return times, tones
