"""``gp-wadv+global``: gp-wadv, and where it stalls or is hit the global planner for the rest.

gp-wadv plans (with its own recovery, the paper's Remark 1); if it ends ``stalled`` (or at the step
limit, a stall that kept creeping), the plan is cut back to the state that had made the most
progress along the path, and the global planner (`sidestep.planning.global_plan`) plans the rest
from there: from that tip position (gp-wadv may have left the path inside a safety zone) straight to
the waypoint it was pursuing, then through the remaining ones, the spheres on their schedule from
that instant, its first motion within the acceleration limits of gp-wadv's last velocity (the
handover) and the whole within the steps gp-wadv left (``max_steps``). Where a stall is a trap the
rest cannot be planned from, it tries again from halfway back, then from the start (`RETREATS`: from
the start it is the global plan of the whole path), and where no chain is found at the problem's
resolution, from the start once more with `FINER` times the samples. If gp-wadv ends in a
``collision`` (a moving sphere it could not get out of the way of, seen reactively: the global
planner knows the spheres' schedule), the plan is cut back to before the hit (`COLLISION_RETREATS`),
where there is still time to get out of the way, and the global planner plans the rest from there in
the same way. The two parts form one `Trajectory` whose ``segments`` say which rows came from which
method. A stall or a collision the global planner cannot get out of stays what it was, its reason
saying why. The rest is the problem's with its self-collision pairs (`Problem.self_collision`),
which the global planner keeps apart as gp-wadv does.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from sidestep.limits import MAX_GLOBAL_SAMPLES
from sidestep.planning.global_plan import NO_CHAIN, plan_global
from sidestep.planning.path import TipPath
from sidestep.planning.planner import plan
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory

LOCAL = "gp-wadv"
GLOBAL = "global"
#: Where the global planner takes over, as shares of the row of most progress, in order.
RETREATS = (1.0, 0.5, 0.0)
#: Where it takes over after a collision, as shares of the row of the hit: before it, with time
#: to get out of the way.
COLLISION_RETREATS = (0.75, 0.5, 0.0)
#: Where no handover finds a chain at the problem's resolution, the plan from the start is tried
#: once more with this many times the samples: of 45 held-out Panda tasks with no chain at 16
#: samples (seeds 4 and 6), 15 have one at 64 (docs/global-plan.md, "The label's resolution").
FINER = 4


def plan_with_fallback(problem: Problem, method: str = "gp-wadv+global") -> Trajectory:
    """gp-wadv, then the global planner from where it stalled or from before it was hit, or from
    further back (module docstring)."""
    local = plan(problem, LOCAL)
    if local.status in ("stalled", "step_limit"):
        last, shares = _most_progress(problem.path, local), RETREATS
    elif local.status == "collision":
        last, shares = len(local.t) - 1, COLLISION_RETREATS
    else:
        return dataclasses.replace(local, method=method, segments=((LOCAL, 0),))
    for row in dict.fromkeys(int(share * last) for share in shares):
        ahead = _plan_rest(problem, local, row)
        if ahead.reached:
            return _joined(problem, method, local, row, ahead)
    finer = _finer(problem) if ahead.reason.startswith(NO_CHAIN) else None
    if finer is not None:  # the whole path again, from the start (the last retreat's row 0)
        row = 0
        ahead = _plan_rest(finer, local, row)
        if ahead.reached:
            return _joined(problem, method, local, row, ahead)
    reason = f"{local.reason}; the global planner from step {row}: {ahead.reason}"
    return dataclasses.replace(local, method=method, reason=reason, segments=((LOCAL, 0),))


def _plan_rest(problem: Problem, local: Trajectory, row: int) -> Trajectory:
    """The global planner's plan of the rest of ``problem`` from row ``row`` of ``local``, its
    first motion tied to the velocity local had there."""
    rest = _rest_of_problem(problem, local, row)
    handover = local.qd[row - 1] if row > 0 else None
    return plan_global(rest, GLOBAL, float(local.t[row]), handover)


def _finer(problem: Problem) -> Problem | None:
    """The problem with `FINER` times the global planner's samples (at most
    `MAX_GLOBAL_SAMPLES`), or None where it already has the most."""
    samples = problem.params.global_samples
    finer = min(FINER * samples, MAX_GLOBAL_SAMPLES)
    if finer <= samples:
        return None
    return dataclasses.replace(
        problem, params=dataclasses.replace(problem.params, global_samples=finer)
    )


def _most_progress(path: TipPath, trajectory: Trajectory) -> int:
    """The row at which the least of the path was left (the first such), where the global
    planner takes over."""
    remaining = [
        path.remaining(tip, int(target), rotation)
        for tip, target, rotation in zip(
            trajectory.tip, trajectory.target, trajectory.tip_rotation, strict=True
        )
    ]
    return int(np.argmin(remaining))


def _rest_of_problem(problem: Problem, local: Trajectory, row: int) -> Problem:
    """The problem from row ``row`` of ``local`` on: its joint positions, its tip to the waypoint
    it pursued, then the remaining waypoints, within the steps ``local`` left."""
    path = problem.path
    target = int(local.target[row])
    points = np.vstack([local.tip[row], path.points[target:]])
    rotations = None
    if path.rotations is not None:
        rotations = np.concatenate([local.tip_rotation[row][None], path.rotations[target:]])
    rest = dataclasses.replace(path, points=points, rotations=rotations)
    steps = problem.max_steps - row
    return dataclasses.replace(problem, q0=local.q[row].copy(), path=rest, max_steps=steps)


def _joined(
    problem: Problem, method: str, local: Trajectory, row: int, ahead: Trajectory
) -> Trajectory:
    """Rows 0..row-1 of ``local``, then every row of ``ahead`` (whose first is local's row)."""
    offset = int(local.target[row]) - 1  # the waypoints before the one pursued at the switch

    def joined(name: str) -> np.ndarray:
        before, after = getattr(local, name)[:row], getattr(ahead, name)
        if name == "target":
            after = after + offset
        return np.concatenate([before, after])

    arrays: dict[str, Any] = {name: joined(name) for name in local.row_arrays()}
    reason = (
        f"reached all waypoints ({problem.path.n_waypoints}): {LOCAL} to step {row} "
        f"(t = {local.t[row]:.6g} s), then the global planner ({LOCAL} alone: {local.reason})"
    )
    return Trajectory(
        method=method,
        status="reached",
        reason=reason,
        waypoints_reached=offset + ahead.waypoints_reached,
        limit_kind=local.limit_kind[:row] + ahead.limit_kind,
        wall_time_s=local.wall_time_s + ahead.wall_time_s,
        segments=((LOCAL, 0), (GLOBAL, row)),
        **arrays,
    )
