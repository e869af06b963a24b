"""The planner's result: everything computed at every step, and how the plan ended."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

import numpy as np

from sidestep.arrays import FloatArray, IntArray

#: How a plan ended; ``no_plan``: the global planner found no chain at its sampling resolution.
Status = Literal["reached", "collision", "stalled", "step_limit", "diverged", "no_plan"]


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Per-step arrays over N recorded states (step 0 is the start).

    Row k holds the state at time ``t[k]`` and the velocity commanded there, which takes the
    arm to row k + 1 (t[k + 1] = t[k] + dt); the last row's ``qd`` is zero (the plan ended there).
    A plan that collides between two steps ends with a row at the first colliding instant found
    within that step, less than a full step after the previous row.

    Attributes:
        method: name of the method that planned it.
        status: how the plan ended.
        reason: the same in words, for the summary.
        waypoints_reached: number of waypoints reached in order.
        t: time, s, shape (N,).
        q: joint positions, shape (N, n).
        qd: joint velocities, shape (N, n).
        tip: task-space tip positions, shape (N, m_p) (x-y planar, x-y-z in space).
        tip_rotation: tip orientations (world from tip) as rotation matrices, shape (N, 3, 3).
        link_clearance: per link, min over spheres of d - r - r_link, shape (N, n); inf where
            there are no obstacles.
        closest_sphere: per link, index of that sphere, shape (N, n); -1 where there are none.
        priority: Lambda, shape (N,).
        n_active: (link, sphere) pairs in a safety zone, shape (N,).
        tip_in_zone: the tip deviates inside a safety zone, shape (N,).
        target: index (1-based) of the waypoint pursued, shape (N,).
        limit_scale: the factor the commanded velocity was scaled by so that no joint passes a
            speed or position limit, shape (N,) (1 where it was not scaled); in a global plan
            re-timed for the acceleration limits, the share of a path step the row advances.
        limiting_joint: the joint that set it, shape (N,) (-1 where none did).
        limit_kind: ``"position"``, ``"velocity"`` or ``"acceleration"`` for the limit that set
            it, ``""`` otherwise; a tuple of N strings.
        wall_time_s: planning time, s.
        segments: for a plan made by more than one method (``gp-wadv+global``), each part's
            method and first row, in order; empty for a plan of one method.
        restart: the null-space criterion of the restart from the first step that made this
            plan (`sidestep.planning.restart`, the paper's Remark 1); empty for a first attempt.
    """

    method: str
    status: Status
    reason: str
    waypoints_reached: int
    t: FloatArray
    q: FloatArray
    qd: FloatArray
    tip: FloatArray
    tip_rotation: FloatArray
    link_clearance: FloatArray
    closest_sphere: IntArray
    priority: FloatArray
    n_active: IntArray
    tip_in_zone: IntArray
    target: IntArray
    limit_scale: FloatArray
    limiting_joint: IntArray
    limit_kind: tuple[str, ...]
    wall_time_s: float
    segments: tuple[tuple[str, int], ...] = ()
    restart: str = ""

    @property
    def reached(self) -> bool:
        """True when every waypoint was reached without collision."""
        return self.status == "reached"

    @property
    def steps(self) -> int:
        """Number of integration steps taken (rows minus one)."""
        return len(self.t) - 1

    @property
    def min_clearance(self) -> FloatArray:
        """Minimum clearance over links at each step, shape (N,)."""
        return self.link_clearance.min(axis=1)

    def row_arrays(self) -> dict[str, FloatArray | IntArray]:
        """Every per-row array (``t`` to ``limiting_joint``; not ``limit_kind``, a tuple), by
        field name in field order, each with N rows."""
        return {
            field.name: getattr(self, field.name)
            for field in dataclasses.fields(self)
            if isinstance(getattr(self, field.name), np.ndarray)
        }
