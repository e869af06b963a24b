"""The planning loop (METHOD.md section 6, the paper's Remark 1).

`plan` runs a plan in one compiled call where it can (`sidestep.planning.loop.run_steps`: a
method of the velocity-law kernel, on a position path or a full pose) and step by step in Python
otherwise (`plan_stepwise`: the peer methods, which are Python objects). Both loops use
the same kernels for the path, the obstacles, the sweep between steps and the end of a step, and
record into the same arrays; `_trajectory` turns those into the `Trajectory`, reason included.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, get_type_hints

import numpy as np

from sidestep.control.law import LawParams, initial_law_state
from sidestep.control.methods import (
    DEFAULT_METHOD,
    LIMIT_KINDS,
    Controller,
    StepController,
    VelocityCommand,
    get_method,
)
from sidestep.geometry.cloud import cloud_references
from sidestep.geometry.obstacles import Obstacles
from sidestep.geometry.self_pairs import least_self_clearance
from sidestep.planning.loop import (
    COLLISION,
    COLLISION_BETWEEN,
    DIVERGED,
    LAST_PROGRESS,
    OVERFLOW,
    REACHED,
    ROWS,
    RUNNING,
    STALL_REMAINING,
    STALLED,
    STATUS,
    STEP,
    STEP_LIMIT,
    TARGET,
    LoopArguments,
    Records,
    initial_state,
    moving_cloud_near,
    moving_shape_near,
    moving_sphere_near,
    record_row,
    run_steps,
    step_outcome,
)
from sidestep.planning.problem import Problem, tip_pose
from sidestep.planning.recovery import MAX_RECOVERIES, RecoveryPlan, recover, stuck
from sidestep.planning.restart import plan_restarts, restart_laws
from sidestep.planning.self_sweep import sweep_self
from sidestep.planning.shape_support import check_shapes
from sidestep.planning.sweep import first_collision_between, levers
from sidestep.planning.trajectory import Status, Trajectory
from sidestep.robots.chain import POSE_ROWS, ChainArrays
from sidestep.robots.kinematics import body_segments, joint_poses
from sidestep.robots.self_collision import no_self_fields

ProgressCallback = Callable[[int, int], None]

#: With a progress callback, the compiled loop runs this many steps per call and reports after
#: each call.
PROGRESS_STEPS = 250
#: The recorded rows grow by at least this many at a time (doubling), never to more than a plan
#: uses: a plan of ``max_steps: 1e9`` that ends in 45 steps allocates rows for thousands, not for
#: a billion. The compiled loop runs at most this many steps per call.
CHUNK_STEPS = 4096

_STATUS: dict[int, Status] = {
    REACHED: "reached",
    COLLISION: "collision",
    COLLISION_BETWEEN: "collision",
    STALLED: "stalled",
    STEP_LIMIT: "step_limit",
    DIVERGED: "diverged",
    OVERFLOW: "diverged",
}
_LIMIT_CODES = {kind: code for code, kind in LIMIT_KINDS.items()}
#: The type of every `LawParams` field, so the compiled loop always sees the same types.
_LAW_TYPES = tuple(get_type_hints(LawParams).values())


def _law_field(kind: Any, value: Any) -> Any:
    """A `LawParams` field as its declared type (an array field as a float64 array)."""
    if kind in (bool, int, float):
        return kind(value)
    return np.ascontiguousarray(value, dtype=float)


def plan(
    problem: Problem, method: str = DEFAULT_METHOD, progress: ProgressCallback | None = None
) -> Trajectory:
    """Plan the joint trajectory that follows the problem's path.

    Each step: forward kinematics, distances to the obstacles at time t, the velocity law, then
    q <- q + qd dt. The plan ends when the last waypoint is reached, or fails on a collision
    (clearance < 0 at a step, or on the way to the next one, see
    `sidestep.planning.sweep.first_collision_between`), a stall (no progress for
    ``problem.stall_steps`` steps, counted only once no sphere near the arm is still moving:
    `sidestep.planning.loop.step_outcome`) or the step limit; a non-finite joint velocity ends it as
    ``diverged``. The failure is the trajectory's status, not an exception. A recovering
    method's plan that does not reach is planned again from the first step with other null-space
    criteria (`sidestep.planning.restart`, the paper's Remark 1).

    A method of the velocity-law kernel (every method but the peers) is planned in one compiled
    call (`sidestep.planning.loop.run_steps`), on a position path or a full pose; a peer method
    step by step in Python (`plan_stepwise`), which gives the kernel's methods the same result.
    A method that plans the whole path at once (``global``,
    `sidestep.control.methods.Method.planner`) is called with the problem (``progress`` unused).

    Args:
        problem: what to plan.
        method: a name registered in `sidestep.control.methods.METHODS`.
        progress: called as ``progress(step, max_steps)`` as the plan goes on: after every step
            in Python, every `PROGRESS_STEPS` steps in the compiled loop.

    Raises:
        MethodUnavailableError: a peer method whose library is not installed.
        ShapeUnsupportedError: the problem has boxes or planes and the method cannot take them
            (the peers and the global planner: `check_shapes`).
    """
    registered = get_method(method)
    check_shapes(problem.obstacles, method)
    if registered.plans_whole_path:
        trajectory: Trajectory = registered.path_planner()(problem, method)
        return trajectory
    chain, path = problem.chain, problem.path
    if registered.configure is None or not _compiled_task(problem):
        return plan_stepwise(problem, method, progress)
    law = registered.configure(chain, problem.params, path.dt)
    first = _plan_compiled(problem, method, law, progress)
    if not _recovers(problem, method):
        return first
    return plan_restarts(
        first,
        restart_laws(law, chain.lower, chain.upper),
        lambda other: _plan_compiled(problem, method, other, progress),
    )


def _compiled_task(problem: Problem) -> bool:
    """The path and the chain's task are what `run_steps` takes: a position path of the task's
    coordinates, or a full-pose path (positions in space, orientations) of a `POSE_ROWS` task."""
    chain, path = problem.chain, problem.path
    if path.has_orientation:
        return tuple(chain.task_rows) == POSE_ROWS and path.points.shape[1] == 3
    return not chain.has_orientation and path.points.shape[1] == chain.task_dim


def plan_stepwise(
    problem: Problem, method: str = DEFAULT_METHOD, progress: ProgressCallback | None = None
) -> Trajectory:
    """`plan` step by step in Python, for any method (each step through its `StepController`)
    and any path, a full pose included: what `plan` uses for the peers.

    Args:
        problem, method: as `plan`'s.
        progress: called as ``progress(step, max_steps)`` after every step.
    """
    path = problem.path
    controller = get_method(method).controller(
        problem.chain, problem.params, path.dt, problem.self_collision
    )
    return _run_stepwise(problem, method, controller, progress)


def _run_stepwise(
    problem: Problem,
    method: str,
    controller: StepController,
    progress: ProgressCallback | None,
) -> Trajectory:
    path, chain, obstacles = problem.path, problem.chain, problem.obstacles
    dt = path.dt
    # compile (or load) the kernel before timing, so wall_time_s is planning time
    task_dim = chain.task_dim
    controller.evaluate(problem.q0, np.zeros(task_dim), obstacles.at(0.0))
    controller.reset()
    started = time.perf_counter()
    min_progress = 0.25 * path.step
    records = Records.allocate(
        min(problem.max_steps + 2, CHUNK_STEPS), chain.n_joints, len(chain.position_rows)
    )
    arrays = chain.arrays()
    motion_ends = obstacles.motion_ends()
    state, fstate = initial_state()
    q = problem.q0.copy()
    target = 1
    row = 0
    status = RUNNING
    for step in range(problem.max_steps + 1):
        t = step * dt
        tip, rotation = tip_pose(chain, q)
        while target <= path.n_waypoints and path.at_waypoint(tip, rotation, target):
            target += 1
        done = target > path.n_waypoints
        aim = min(target, path.n_waypoints)
        xd = np.zeros(task_dim) if done else path.command(tip, aim)
        if path.has_orientation and not done:
            xd = np.concatenate([xd, path.angular_command(tip, rotation, aim)])
        spheres = obstacles.at(t)
        obstacle_moving = moving_sphere_near(
            arrays, q, spheres.centers, spheres.safety_radii, motion_ends, t
        ) or _moving_shape(arrays, q, obstacles, t)
        command = _evaluate(controller, q, xd, obstacles, t, None if done else path.points[aim])
        clearance = float(command.link_clearance.min()) if len(obstacles) else np.inf
        self_gap = _self_clearance(problem, q)
        records = with_room(records, row + 2)  # this step's row and a contact's
        _store(records, row, t, q, tip, rotation, command, aim)
        row += 1
        remaining = 0.0 if done else path.remaining(tip, aim, rotation)
        status = step_outcome(
            command.qd,
            min(clearance, self_gap),
            done,
            remaining,
            obstacle_moving,
            step,
            problem.stall_steps,
            min_progress,
            problem.max_steps,
            state,
            fstate,
        )
        if status != RUNNING:
            break
        q_next = q + command.qd * dt
        if not np.all(np.isfinite(q_next)):
            status = OVERFLOW
            break
        hit = first_collision_between(chain, obstacles, q, q_next, t, t + dt, clearance)
        hit = _first_self_hit(problem, q, q_next, t, dt, self_gap, hit)
        if hit is not None:  # record where, within the step, the arm meets the sphere
            t_hit, q_hit = hit
            tip_hit, rotation_hit = tip_pose(chain, q_hit)
            command = _evaluate(controller, q_hit, np.zeros(task_dim), obstacles, t_hit)
            _store(records, row, t_hit, q_hit, tip_hit, rotation_hit, command, aim)
            row += 1
            status = COLLISION_BETWEEN
            break
        q = q_next
        if progress is not None:
            progress(step + 1, problem.max_steps)
    state[TARGET], state[ROWS], state[STATUS] = target, row, status
    return _trajectory(problem, method, records, state, fstate, started)


def _self_clearance(problem: Problem, q: np.ndarray) -> float:
    """The least clearance of the problem's self-collision pairs at q (inf with none)."""
    pairs = problem.self_collision
    if pairs is None:
        return np.inf
    arrays = problem.chain.arrays()
    return float(least_self_clearance(arrays, np.ascontiguousarray(q), pairs.fields)[0])


def _first_self_hit(
    problem: Problem,
    q: np.ndarray,
    q_next: np.ndarray,
    t: float,
    dt: float,
    self_gap: float,
    hit: tuple[float, np.ndarray] | None,
) -> tuple[float, np.ndarray] | None:
    """``hit``, the obstacles' first contact on the step, or the self-collision's
    (`sidestep.planning.self_sweep.sweep_self`) where it comes first."""
    pairs = problem.self_collision
    if pairs is None or not len(pairs.pairs):
        return hit
    offsets, reach = levers(problem.chain)
    _, f, q_self = sweep_self(
        problem.chain.arrays(),
        offsets,
        reach,
        pairs.fields,
        np.ascontiguousarray(q),
        np.ascontiguousarray(q_next),
        max(self_gap, 0.0),
    )
    if np.isnan(f) or (hit is not None and hit[0] <= t + f * dt):
        return hit
    return t + f * dt, q_self


def _evaluate(
    controller: StepController,
    q: np.ndarray,
    xd: np.ndarray,
    obstacles: Obstacles,
    t: float,
    waypoint: np.ndarray | None = None,
) -> VelocityCommand:
    """The controller's command at (q, t), with the shapes and clouds at t if there are any
    (only the kernel's `Controller` takes them)."""
    spheres = obstacles.at(t)
    if not (obstacles.shapes or obstacles.clouds):
        return controller.evaluate(q, xd, spheres, waypoint)
    assert isinstance(controller, Controller)  # `check_shapes` refused every other kind
    if not obstacles.clouds:
        return controller.evaluate(q, xd, spheres, waypoint, obstacles.shapes_at(t))
    return controller.evaluate(
        q, xd, spheres, waypoint, obstacles.shapes_at(t), clouds=obstacles.clouds_at(t)
    )


def _moving_shape(arrays: ChainArrays, q: np.ndarray, obstacles: Obstacles, t: float) -> bool:
    """`moving_shape_near` (and `moving_cloud_near`) for the arm at q and the problem's shapes
    (and clouds) at time t."""
    if not (obstacles.shapes or obstacles.clouds):
        return False
    shapes = obstacles.shapes_at(t)
    starts, ends = body_segments(arrays, *joint_poses(arrays, np.asarray(q, dtype=float))[:2])
    if obstacles.clouds and moving_cloud_near(
        starts,
        ends,
        arrays.body_radii,
        obstacles.clouds_at(t).fields(),
        obstacles.cloud_motion_ends(),
        float(t),
    ):
        return True
    return bool(
        moving_shape_near(
            starts,
            ends,
            arrays.body_radii,
            shapes.kinds,
            shapes.centers,
            shapes.rotations,
            shapes.half_extents,
            shapes.safety_margins,
            obstacles.shape_motion_ends(),
            float(t),
        )
    )


#: The compiled loop's row writer as plain Python (numba's ``py_func``; the function itself under
#: NUMBA_DISABLE_JIT=1): one definition of a row for both loops, without a compiled call per
#: Python step.
_write_row: Callable[..., None] = getattr(record_row, "py_func", record_row)


def _store(
    records: Records,
    row: int,
    t: float,
    q: np.ndarray,
    tip: np.ndarray,
    rotation: np.ndarray,
    command: VelocityCommand,
    aim: int,
) -> None:
    """Write one state and the controller's result there into row ``row``, as
    `sidestep.planning.loop.run_steps` writes a row (`record_row`, as `_write_row`)."""
    out = (
        command.qd,
        command.link_clearance,
        command.closest_sphere,
        command.priority,
        command.n_active,
        command.tip_in_zone,
        command.limit_scale,
        command.limiting_joint,
        _LIMIT_CODES[command.limit_kind],
    )
    _write_row(records, row, t, q, tip, rotation, out, aim)


def _plan_compiled(
    problem: Problem, method: str, law: LawParams, progress: ProgressCallback | None
) -> Trajectory:
    """`plan` for a kernel method, in `run_steps`: the loop runs in chunks
    (`CHUNK_STEPS`, a progress report or a due recovery ends one sooner), the records grown
    between them, a stuck plan handed to `recover` where the method has a recovery."""
    chain = problem.chain
    n = chain.n_joints
    q = np.array(problem.q0, dtype=np.float64)
    if q.shape != (n,):
        raise ValueError(f"q must have shape ({n},) for {chain.name}, got {q.shape}")
    arguments = _loop_arguments(problem, law)
    no_bias = np.zeros(n)
    tip_dim = len(chain.position_rows)
    _compile_loop(arguments, q, n, tip_dim)
    recovery = _recovery_plan(problem, method, law)
    started = time.perf_counter()
    records = Records.allocate(min(problem.max_steps + 2, CHUNK_STEPS), n, tip_dim)
    state, fstate = initial_state()
    law_state = initial_law_state(n)
    last = problem.max_steps + 1
    recoveries, next_try, next_report = 0, 0, PROGRESS_STEPS
    while state[STATUS] == RUNNING and state[STEP] < last:
        step = int(state[STEP])
        stop = min(last, step + CHUNK_STEPS)  # a chunk ends where the loop would stop anyway:
        if progress is not None:  # at a report, or where a recovery is due (not sooner)
            stop = min(stop, next_report)
        if recovery is not None and recoveries < MAX_RECOVERIES:
            due = max(int(state[LAST_PROGRESS]) + recovery.window, next_try)
            stop = min(stop, max(due, step + 1))
        records = with_room(records, int(state[ROWS]) + stop - step + 1)
        fields = tuple(records)
        run_steps(*arguments, q, law_state, state, fstate, fields, stop, no_bias, False)
        step = int(state[STEP])
        if (
            recovery is not None
            and state[STATUS] == RUNNING
            and recoveries < MAX_RECOVERIES
            and step >= next_try
            and stuck(state, recovery)
        ):
            recoveries += 1
            ahead = min(recovery.motion_steps + recovery.window, last - step)
            records = with_room(records, int(state[ROWS]) + ahead + 1)
            recover(arguments, recovery, q, law_state, state, fstate, tuple(records), last)
            next_try = int(state[STEP]) + recovery.window
        if progress is not None and state[STATUS] == RUNNING and state[STEP] >= next_report:
            progress(int(state[STEP]), problem.max_steps)
            next_report = (int(state[STEP]) // PROGRESS_STEPS + 1) * PROGRESS_STEPS
    return _trajectory(problem, method, records, state, fstate, started)


def _loop_arguments(problem: Problem, law: LawParams) -> LoopArguments:
    """`run_steps`'s fixed arguments for ``problem``: the chain's arrays, the law's parameters,
    the path, the obstacles' motions and radii, the sweep's levers, the step limits and the
    shapes."""
    chain, path, obstacles = problem.chain, problem.path, problem.obstacles
    spheres = obstacles.at(0.0)
    offsets, reach = levers(chain)
    return (
        tuple(chain.arrays()),
        tuple(_law_field(kind, value) for kind, value in zip(_LAW_TYPES, law, strict=True)),
        (
            path.points,
            path.rest,
            float(path.step),
            float(path.speed),
            float(path.dt),
            float(path.tolerance),
            path.quaternions,
            float(path.angular_speed),
            float(path.angular_tolerance),
        ),
        tuple(obstacles.motion_arrays()),
        (spheres.radii, spheres.safety_radii, spheres.full_priority_radii),
        obstacles.motion_ends(),
        (offsets, reach),
        (int(problem.max_steps), int(problem.stall_steps)),
        (*_shape_fields(obstacles), _self_fields(problem)),
    )


def _self_fields(problem: Problem) -> tuple[Any, ...]:
    """The self-collision pairs as `run_steps` takes them (none when off)."""
    pairs = problem.self_collision
    return no_self_fields() if pairs is None else pairs.fields


def _compile_loop(arguments: LoopArguments, q: np.ndarray, n: int, tip_dim: int) -> None:
    """Compile (or load) `run_steps` for these argument types with a run of no steps, so that
    the plan's wall_time_s is planning; nothing under NUMBA_DISABLE_JIT=1 (no dispatcher)."""
    if not getattr(run_steps, "signatures", True):
        state, fstate = initial_state()
        records = Records.allocate(1, n, tip_dim)
        run_steps(
            *arguments,
            q.copy(),
            initial_law_state(n),
            state,
            fstate,
            tuple(records),
            0,
            np.zeros(n),
            False,
        )


def _shape_fields(obstacles: Obstacles) -> tuple[Any, ...]:
    """`run_steps`'s ``shapes`` argument: the boxes' and planes' motions, geometry, margins and
    motion ends, then the clouds' (motions, first points, grids, margins, motion ends)."""
    shapes = obstacles.shape_geometry()
    clouds = obstacles.clouds_at(0.0)
    motions = obstacles.cloud_motion_arrays()
    return (
        tuple(obstacles.shape_motion_arrays()),
        shapes.kinds,
        shapes.rotations,
        shapes.half_extents,
        shapes.safety_margins,
        shapes.full_priority_margins,
        obstacles.shape_motion_ends(),
        (
            tuple(motions),
            cloud_references(motions),
            clouds.grid.as_tuple(),
            clouds.safety_margins,
            clouds.full_priority_margins,
            obstacles.cloud_motion_ends(),
        ),
    )


def with_room(records: Records, rows: int) -> Records:
    """``records`` if they hold ``rows`` rows, else a copy with room for at least that many
    (twice as many as before, or more), the rows so far kept."""
    have = len(records.t)
    if rows <= have:
        return records
    size = max(rows, 2 * have)

    def grown(array: np.ndarray) -> np.ndarray:
        out = np.empty((size, *array.shape[1:]), dtype=array.dtype)
        out[:have] = array
        return out

    return Records._make(grown(array) for array in records)


def _recovers(problem: Problem, method: str) -> bool:
    """Whether the plan recovers from stalls and failures (the self-motion search and the
    restarts from the first step): a method the registry says ``recovers``, the problem's
    ``recovery`` on, and obstacles to recover from."""
    return bool(get_method(method).recovers and problem.params.recovery and problem.obstacles)


def _recovery_plan(problem: Problem, method: str, law: LawParams) -> RecoveryPlan | None:
    """How the plan recovers from stalls (`sidestep.planning.recovery`), or None where the
    method does not (every method but the registry's ``recovers`` ones) or the problem says
    not to, or there are no obstacles (`_recovers`)."""
    if not _recovers(problem, method):
        return None
    return RecoveryPlan.create(
        int(problem.stall_steps),
        float(problem.path.step),
        problem.params.escape_speed,
        problem.chain.reach,
        float(problem.path.dt),
        np.asarray(law.joint_scales, dtype=float),
    )


def _collision_reason(problem: Problem, kept: Records, t: float) -> str:
    """What the last recorded row collides with: two of the arm's capsules where their pair's
    clearance is the least there (`sidestep.geometry.self_pairs.least_self_clearance`), else
    the link and the obstacle of the least clearance. Either may still be positive where a
    sweep between steps could not prove the step clear (it then reports a contact)."""
    link = int(np.argmin(kept.link_clearance[-1]))
    clearance = float(kept.link_clearance[-1, link])
    pairs = problem.self_collision
    if pairs is not None and len(pairs.pairs):
        q = np.ascontiguousarray(kept.q[-1])
        gap, pair = least_self_clearance(problem.chain.arrays(), q, pairs.fields)
        if gap <= clearance:
            return (
                f"self-collision: {pairs.pair_label(pair)} at t = {t:.6g} s (clearance {gap:.4g})"
            )
    hit = problem.obstacles.label(int(kept.closest_sphere[-1, link]))
    return (
        f"link {link + 1} hit {hit} (obstacles.json index) at t = {t:.6g} s "
        f"(clearance {clearance:.4g})"
    )


def _trajectory(
    problem: Problem,
    method: str,
    records: Records,
    state: np.ndarray,
    fstate: np.ndarray,
    started: float,
) -> Trajectory:
    """The `Trajectory` of the recorded rows, with the reason for the status in words."""
    rows = int(state[ROWS])
    kept = Records._make(array[:rows].copy() for array in records)
    kept.qd[-1] = 0.0
    code = int(state[STATUS])
    t = float(kept.t[-1])
    n_waypoints = problem.path.n_waypoints
    if code == DIVERGED:
        reason = f"the joint velocity is not finite at t = {t:.6g} s"
    elif code in (COLLISION, COLLISION_BETWEEN):
        reason = _collision_reason(problem, kept, t)
        if code == COLLISION_BETWEEN:
            reason += " (between steps)"
    elif code == REACHED:
        reason = f"reached all waypoints ({n_waypoints})"
    elif code == STALLED:
        reason = (
            f"no progress toward waypoint {int(kept.target[-1])} for {problem.stall_steps} "
            f"steps (t = {t:.6g} s, {fstate[STALL_REMAINING]:.4g} still to go)"
        )
    elif code == STEP_LIMIT:
        reason = f"step limit of {problem.max_steps} reached"
    else:
        reason = f"the joint positions overflow after t = {t:.6g} s"
    wall_time = time.perf_counter() - started
    return Trajectory(
        method=method,
        status=_STATUS[code],
        reason=reason,
        waypoints_reached=min(int(state[TARGET]), n_waypoints + 1) - 1,
        wall_time_s=wall_time,
        **{
            **kept._asdict(),
            "limit_kind": tuple(LIMIT_KINDS[int(kind)] for kind in kept.limit_kind),
        },
    )
