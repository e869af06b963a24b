"""The planning loop (METHOD.md section 6, the paper's Remark 1)."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from sidestep.control.methods import DEFAULT_METHOD, VelocityCommand, get_method
from sidestep.planning.problem import Problem, tip_pose
from sidestep.planning.sweep import first_collision_between
from sidestep.planning.trajectory import Status, Trajectory

ProgressCallback = Callable[[int, int], None]


def _collision(command: VelocityCommand, t: float) -> str:
    """Which link hit which sphere, for the summary."""
    link = int(np.argmin(command.link_clearance))
    sphere = int(command.closest_sphere[link])
    return (
        f"link {link + 1} hit sphere {sphere} (obstacles.json index) at t = {t:.6g} s "
        f"(clearance {command.link_clearance[link]:.4g})"
    )


def plan(
    problem: Problem, method: str = DEFAULT_METHOD, progress: ProgressCallback | None = None
) -> Trajectory:
    """Plan the joint trajectory that follows the problem's path.

    Each step: forward kinematics, distances to the obstacles at time t, the velocity law, then
    q <- q + qd dt. The plan ends when the last waypoint is reached, or fails on a collision
    (clearance < 0 at a step, or on the way to the next one, see
    `sidestep.planning.sweep.first_collision_between`), a stall (no progress for
    ``problem.stall_steps`` steps) or the step limit; a non-finite joint velocity ends it as
    ``diverged``. The failure is the trajectory's status, not an exception.

    Args:
        problem: what to plan.
        method: a name registered in `sidestep.control.methods.METHODS`.
        progress: called as ``progress(step, max_steps)`` after every step.

    Raises:
        MethodUnavailableError: a peer method whose library is not installed.
    """
    path = problem.path
    controller = get_method(method).controller(problem.chain, problem.params, path.dt)
    dt = path.dt
    # compile (or load) the kernel before timing, so wall_time_s is planning time
    task_dim = problem.chain.task_dim
    controller.evaluate(problem.q0, np.zeros(task_dim), problem.obstacles.at(0.0))
    controller.reset()
    started = time.perf_counter()
    min_progress = 0.25 * path.step

    q = problem.q0.copy()
    target = 1
    best_remaining = np.inf
    last_progress_step = 0
    rows: list[tuple[float, np.ndarray, np.ndarray, VelocityCommand, int]] = []
    orientations: list[np.ndarray] = []
    status: Status = "step_limit"
    reason = f"step limit of {problem.max_steps} reached"
    for step in range(problem.max_steps + 1):
        t = step * dt
        tip, rotation = tip_pose(problem.chain, q)
        while target <= path.n_waypoints and path.at_waypoint(tip, rotation, target):
            target += 1
        done = target > path.n_waypoints
        aim = min(target, path.n_waypoints)
        xd = np.zeros(task_dim) if done else path.command(tip, aim)
        if path.has_orientation and not done:
            xd = np.concatenate([xd, path.angular_command(tip, rotation, aim)])
        command = controller.evaluate(q, xd, problem.obstacles.at(t))
        clearance = float(command.link_clearance.min()) if len(problem.obstacles) else np.inf
        rows.append((t, q.copy(), tip, command, aim))
        orientations.append(rotation)

        if not np.all(np.isfinite(command.qd)):
            status, reason = "diverged", f"the joint velocity is not finite at t = {t:.6g} s"
            break
        if clearance < 0:
            status, reason = "collision", _collision(command, t)
            break
        if done:
            status, reason = "reached", f"reached all waypoints ({path.n_waypoints})"
            break
        remaining = path.remaining(tip, aim, rotation)
        if remaining < best_remaining - min_progress:
            best_remaining, last_progress_step = remaining, step
        elif step - last_progress_step >= problem.stall_steps:
            status, reason = (
                "stalled",
                (
                    f"no progress toward waypoint {aim} for {problem.stall_steps} steps "
                    f"(t = {t:.6g} s, {remaining:.4g} still to go)"
                ),
            )
            break
        if step == problem.max_steps:
            break
        q_next = q + command.qd * dt
        if not np.all(np.isfinite(q_next)):
            status, reason = "diverged", f"the joint positions overflow after t = {t:.6g} s"
            break
        hit = first_collision_between(
            problem.chain, problem.obstacles, q, q_next, t, t + dt, clearance
        )
        if hit is not None:  # record where, within the step, the arm meets the sphere
            t_hit, q_hit = hit
            tip_hit, rotation_hit = tip_pose(problem.chain, q_hit)
            command = controller.evaluate(q_hit, np.zeros(task_dim), problem.obstacles.at(t_hit))
            rows.append((t_hit, q_hit, tip_hit, command, aim))
            orientations.append(rotation_hit)
            status, reason = "collision", _collision(command, t_hit) + " (between steps)"
            break
        q = q_next
        if progress is not None:
            progress(step + 1, problem.max_steps)

    qd = np.array([row[3].qd for row in rows])
    qd[-1] = 0.0
    return Trajectory(
        method=method,
        status=status,
        reason=reason,
        waypoints_reached=min(target, path.n_waypoints + 1) - 1,
        t=np.array([row[0] for row in rows]),
        q=np.array([row[1] for row in rows]),
        qd=qd,
        tip=np.array([row[2] for row in rows]),
        tip_rotation=np.array(orientations),
        link_clearance=np.array([row[3].link_clearance for row in rows]),
        closest_sphere=np.array([row[3].closest_sphere for row in rows]),
        priority=np.array([row[3].priority for row in rows]),
        n_active=np.array([row[3].n_active for row in rows]),
        tip_in_zone=np.array([row[3].tip_in_zone for row in rows], dtype=np.int64),
        target=np.array([row[4] for row in rows]),
        limit_scale=np.array([row[3].limit_scale for row in rows]),
        limiting_joint=np.array([row[3].limiting_joint for row in rows], dtype=np.int64),
        limit_kind=tuple(row[3].limit_kind for row in rows),
        wall_time_s=time.perf_counter() - started,
    )
