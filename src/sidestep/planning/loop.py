"""The planning loop compiled: every step of a plan with a kernel method in numba.

`run_steps` is `sidestep.planning.planner.plan_stepwise`'s loop for a method of the velocity-law
kernel (a position path or a full pose, obstacles static or moving piecewise-linearly), with the
same kernels for each part: the path's (`sidestep.planning.path`, the orientation's included),
the obstacles' motion
(`sidestep.geometry.obstacles.spheres_at`), the velocity law
(`sidestep.control.law.joint_velocity`, called directly) and the sweep between steps
(`sidestep.planning.sweep.sweep_step`). Both loops end a step with `step_outcome` and record into
the same `Records`; `sidestep.planning.planner` turns them into the `Trajectory`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray, IntArray
from sidestep.control.law import LawParams, joint_velocity
from sidestep.control.self_avoidance import self_avoidance
from sidestep.geometry.cloud import segment_cloud
from sidestep.geometry.distance import point_segment_distance
from sidestep.geometry.obstacles import MotionArrays, SphereArrays, spheres_at
from sidestep.geometry.proxies import (
    CloudFields,
    fill_all_proxies,
    owner_of_proxies,
    proxy_count,
)
from sidestep.geometry.self_pairs import SelfFields
from sidestep.geometry.shape_distance import segment_shape
from sidestep.planning.path import next_pose_target, path_command, pose_remaining
from sidestep.planning.self_sweep import sweep_self
from sidestep.planning.sweep import SweptObstacles, sweep_obstacles
from sidestep.robots.chain import ChainArrays
from sidestep.robots.kinematics import body_segments, joint_poses

#: How a plan ended (`step_outcome`, ``state[STATUS]``); `RUNNING` while it goes on.
RUNNING, REACHED, COLLISION, COLLISION_BETWEEN, STALLED, STEP_LIMIT, DIVERGED, OVERFLOW = range(8)

#: Fields of the integer loop state (shape (5,)): the next step, the waypoint pursued (its index,
#: beyond the last once all are reached), the last step that made progress (or at which a moving
#: sphere that matters was still moving, see `step_outcome`), the status and the rows recorded.
STEP, TARGET, LAST_PROGRESS, STATUS, ROWS = range(5)

#: Fields of the float loop state (shape (2,)): the least distance still to go seen so far, and
#: that distance at a stall.
BEST_REMAINING, STALL_REMAINING = range(2)


#: `run_steps`'s first nine arguments, the problem's (fixed for a whole plan).
LoopArguments = tuple[Any, Any, Any, Any, Any, Any, Any, Any, Any]


class Records(NamedTuple):
    """Everything recorded, one row per recorded state (grown in chunks by the planner: at most
    max_steps + 2 rows, the last for a collision found between steps); fields as `Trajectory`'s,
    ``limit_kind`` as the kernel's code (`sidestep.control.law.NO_LIMIT` ...)."""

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
    limit_kind: IntArray

    @classmethod
    def allocate(cls, rows: int, n_joints: int, tip_dim: int) -> Records:
        """Room for ``rows`` rows of an arm of ``n_joints`` joints, tips of ``tip_dim``."""

        def ints(*shape: int) -> IntArray:
            return np.empty(shape, dtype=np.int64)

        return cls(
            np.empty(rows),
            np.empty((rows, n_joints)),
            np.empty((rows, n_joints)),
            np.empty((rows, tip_dim)),
            np.empty((rows, 3, 3)),
            np.empty((rows, n_joints)),
            ints(rows, n_joints),
            np.empty(rows),
            ints(rows),
            ints(rows),
            ints(rows),
            np.empty(rows),
            ints(rows),
            ints(rows),
        )


def initial_state() -> tuple[IntArray, FloatArray]:
    """The loop state (see `STEP` and `BEST_REMAINING`) before step 0."""
    state = np.zeros(5, dtype=np.int64)
    state[TARGET] = 1
    state[STATUS] = RUNNING
    return state, np.array([np.inf, np.nan])


@njit(cache=True)
def moving_sphere_near(
    chain: ChainArrays,
    q: FloatArray,
    centers: FloatArray,
    safety_radii: FloatArray,
    motion_ends: FloatArray,
    t: float,
) -> bool:
    """True when some sphere that is still moving at time t matters to the arm at q: its motion
    has not ended (t < ``motion_ends[j]``, `sidestep.geometry.obstacles.Motion.end_time`) and
    some capsule is within one zone radius of its safety zone, d < 2 d_m + r_capsule (d the
    distance from the sphere's centre, at time t, to the capsule's segment; inside the zone,
    d < d_m + r_capsule, included).

    Args:
        chain: the chain's `ChainArrays`.
        q: joint positions, shape (n,).
        centers: the spheres' centres at time t, shape (s, 3).
        safety_radii: d_m, shape (s,).
        motion_ends: shape (s,).
        t: time, s.
    """
    s = centers.shape[0]
    any_moving = False
    for j in range(s):
        if t < motion_ends[j]:
            any_moving = True
            break
    if not any_moving:
        return False
    rotations, origins, _ = joint_poses(chain, q)
    starts, ends = body_segments(chain, rotations, origins)
    for j in range(s):
        if not t < motion_ends[j]:
            continue
        for b in range(starts.shape[0]):
            reach = 2.0 * safety_radii[j] + chain.body_radii[b]
            if point_segment_distance(starts[b], ends[b], centers[j]) < reach:
                return True
    return False


@njit(cache=True)
def moving_shape_near(
    starts: FloatArray,
    ends: FloatArray,
    body_radii: FloatArray,
    kinds: IntArray,
    centers: FloatArray,
    rotations: FloatArray,
    half_extents: FloatArray,
    safety_margins: FloatArray,
    motion_ends: FloatArray,
    t: float,
) -> bool:
    """`moving_sphere_near` for shapes: some shape still moving at time t (t <
    ``motion_ends[k]``) has a capsule within one zone width of its safety zone, closer than
    2 margins + r_capsule to its surface.

    Args:
        starts, ends: the capsules' world segments at q, each shape (k, 3); body_radii: (k,).
        kinds, centers, rotations, half_extents, safety_margins: the shapes at time t
            (`sidestep.geometry.shapes.ShapeArrays`' fields).
        motion_ends: shape (S,).
    """
    on_shape = np.empty(3)
    for k in range(kinds.shape[0]):
        if not t < motion_ends[k]:
            continue
        for b in range(starts.shape[0]):
            d, _ = segment_shape(
                kinds[k], starts[b], ends[b], centers[k], rotations[k], half_extents[k], on_shape
            )
            if d < 2.0 * safety_margins[k] + body_radii[b]:
                return True
    return False


@njit(cache=True)
def moving_cloud_near(
    starts: FloatArray,
    ends: FloatArray,
    body_radii: FloatArray,
    clouds: CloudFields,
    motion_ends: FloatArray,
    t: float,
) -> bool:
    """`moving_shape_near` for point clouds: some cloud still moving at time t has a capsule
    closer than 2 margins + r_capsule to its balls (``clouds``: the clouds at time t,
    `sidestep.geometry.cloud.CloudArrays.fields`)."""
    grid, offsets, _, margins, _ = clouds
    on_cloud = np.empty(3)
    for c in range(margins.shape[0]):
        if not t < motion_ends[c]:
            continue
        for b in range(starts.shape[0]):
            limit = 2.0 * margins[c] + body_radii[b]
            if segment_cloud(grid, c, starts[b], ends[b], offsets[c], limit, on_cloud)[0] < limit:
                return True
    return False


@njit(cache=True)
def clouds_at(
    motions: MotionArrays,
    references: FloatArray,
    t: float,
    offsets: FloatArray,
    velocities: FloatArray,
) -> None:
    """Write every cloud's offset from its own frame and its velocity at time t into
    ``offsets`` and ``velocities`` (each (C, 3)), from their packed motions and each motion's
    first point (``references``, (C, 3))."""
    spheres_at(motions.times, motions.points, motions.first, t, offsets, velocities)
    for c in range(offsets.shape[0]):
        for r in range(3):
            offsets[c, r] -= references[c, r]


@njit(cache=True)
def step_outcome(
    qd: FloatArray,
    clearance: float,
    done: bool,
    remaining: float,
    obstacle_moving: bool,
    step: int,
    stall_steps: int,
    min_progress: float,
    max_steps: int,
    state: IntArray,
    fstate: FloatArray,
) -> int:
    """How a step ends, checked in this order: `DIVERGED` (qd not finite), `COLLISION`
    (``clearance`` < 0), `REACHED` (``done``), `STALLED` (``remaining`` has not shrunk by
    ``min_progress`` below the least seen for ``stall_steps`` steps), `STEP_LIMIT`, else `RUNNING`.

    A stall while an obstacle is still moving is not yet a stall (METHOD.md section 5, item 4):
    while ``obstacle_moving`` (a sphere that matters is still moving, `moving_sphere_near`) the
    step counts as the last one of progress, so the ``stall_steps`` window starts only once every
    such sphere rests or has gone away. The least distance seen is not changed by it.

    Updates the progress record in ``state`` and ``fstate`` (``remaining`` is not read when
    ``done``).
    """
    for i in range(qd.shape[0]):
        if not np.isfinite(qd[i]):
            return DIVERGED
    if clearance < 0:
        return COLLISION
    if done:
        return REACHED
    if remaining < fstate[BEST_REMAINING] - min_progress:
        fstate[BEST_REMAINING] = remaining
        state[LAST_PROGRESS] = step
    elif obstacle_moving:
        state[LAST_PROGRESS] = step
    elif step - state[LAST_PROGRESS] >= stall_steps:
        fstate[STALL_REMAINING] = remaining
        return STALLED
    if step == max_steps:
        return STEP_LIMIT
    return RUNNING


@njit(cache=True)
def record_row(
    records: Records,
    row: int,
    t: float,
    q: FloatArray,
    tip: FloatArray,
    rotation: FloatArray,
    out: tuple[FloatArray, FloatArray, IntArray, float, int, bool, float, int, int],
    aim: int,
) -> None:
    """Write one state and the velocity law's result there into row ``row`` of ``records``: the
    one writer of a row, for the compiled loop and (as its ``py_func``) the step-by-step one.

    Args:
        records: the rows (`Records`), with room for row ``row``.
        row: the row to write.
        t: the state's time, s.
        q: joint positions, shape (n,) (rad or length).
        tip: the tip's position, shape (m_p,) (length).
        rotation: the tip's orientation (world from tip), shape (3, 3).
        out: `sidestep.control.law.joint_velocity`'s result: qd (shape (n,), rad/s or length/s),
            each link's clearance (shape (n,), length) and closest sphere (shape (n,)), Lambda,
            the active pairs, whether the tip deviates in a zone, the limit scale, the limiting
            joint and the limit's kind code (`sidestep.control.law.NO_LIMIT` ...).
        aim: the index (1-based) of the waypoint pursued.
    """
    records.t[row] = t
    records.q[row] = q
    records.qd[row] = out[0]
    records.tip[row] = tip
    records.tip_rotation[row] = rotation
    records.link_clearance[row] = out[1]
    records.closest_sphere[row] = out[2]
    records.priority[row] = out[3]
    records.n_active[row] = out[4]
    records.tip_in_zone[row] = 1 if out[5] else 0
    records.target[row] = aim
    records.limit_scale[row] = out[6]
    records.limiting_joint[row] = out[7]
    records.limit_kind[row] = out[8]


class Scene(NamedTuple):
    """The obstacles as `run_steps` moves them, and the rows the law reads: the spheres first,
    then the slots of the shapes' and clouds' proxies (`sidestep.geometry.proxies`; none
    without shapes and clouds). Built once per call (`_scene`), before the step loop."""

    motions: MotionArrays  #: the spheres' motions
    radii: FloatArray  #: the spheres' radii, shape (s,)
    safety_radii: FloatArray  #: the spheres' d_m, shape (s,)
    motion_ends: FloatArray  #: when each sphere's motion ends, shape (s,)
    #: the law's rows: centres and velocities (each (s + P, 3)), safety and full-priority radii
    slots: tuple[FloatArray, FloatArray, FloatArray, FloatArray]
    slot_radii: FloatArray  #: the law's rows' radii (0 for a proxy), shape (s + P,)
    owner: IntArray  #: each proxy's shape (the clouds after the shapes), shape (P,)
    shape_motions: MotionArrays  #: the boxes' and planes' motions
    #: the shapes at time t: kinds, centres, velocities, rotations, half extents, safety and
    #: full-priority margins
    shapes_now: tuple[
        IntArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray
    ]
    shape_ends: FloatArray  #: when each shape's motion ends, shape (S,)
    cloud_motions: tuple[MotionArrays, FloatArray]  #: the clouds' motions and first points
    clouds_now: CloudFields  #: the clouds at time t
    cloud_ends: FloatArray  #: when each cloud's motion ends, shape (C,)
    hints: IntArray  #: each capsule's (and the tip's) last nearest cloud points, (k + 1, C)
    horizon: float  #: how far ahead the law looks, s (its look-ahead plus one period)
    has_proxies: bool  #: there are shapes or clouds
    swept: SweptObstacles  #: the obstacles as `sweep_obstacles` takes them


@njit(cache=True)
def _scene(
    chain: ChainArrays,
    law: LawParams,
    motion_fields: tuple[FloatArray, FloatArray, IntArray],
    zones: tuple[FloatArray, FloatArray, FloatArray],
    motion_ends: FloatArray,
    shapes: tuple,  # type: ignore[type-arg]
) -> Scene:
    """The `Scene` of `run_steps`'s obstacle arguments.

    Args:
        chain: the chain's arrays; law: the method's parameters (its horizon).
        motion_fields: the spheres' `MotionArrays`.
        zones: the spheres' radii, safety radii and full-priority radii.
        motion_ends: when each sphere's motion ends (`Obstacles.motion_ends`).
        shapes: the boxes and planes: their `MotionArrays` fields, their kinds, rotations and
            half extents, safety and full-priority margins (`sidestep.geometry.shapes`) and when
            each one's motion ends; then the point clouds: their `MotionArrays` fields, each
            motion's first point (C, 3), their `sidestep.geometry.cloud.CloudGrid` fields,
            safety and full-priority margins and when each one's motion ends (then the
            self-collision pairs, not read here).
    """
    radii, safety_radii, full_priority_radii = zones
    shape_motion_fields, kinds, rotations, halves, margins, full_margins, shape_ends, cloud = (
        shapes[:8]
    )
    cloud_motion_fields, references, grid, cloud_margins, cloud_full, cloud_ends = cloud
    motions = MotionArrays(*motion_fields)
    shape_motions = MotionArrays(*shape_motion_fields)
    cloud_motions = MotionArrays(*cloud_motion_fields)
    s = radii.shape[0]
    n_shapes = kinds.shape[0]
    n_clouds = cloud_margins.shape[0]
    n_bodies = chain.body_links.shape[0]
    total = s + proxy_count(n_bodies, n_shapes + n_clouds)
    slot_radii = np.zeros(total)
    safety = np.empty(total)
    full = np.empty(total)
    slot_radii[:s] = radii
    safety[:s] = safety_radii
    full[:s] = full_priority_radii
    return Scene(
        motions,
        radii,
        safety_radii,
        motion_ends,
        (np.empty((total, 3)), np.empty((total, 3)), safety, full),
        slot_radii,
        np.empty(total - s, dtype=np.int64),
        shape_motions,
        (
            kinds,
            np.empty((n_shapes, 3)),
            np.empty((n_shapes, 3)),
            rotations,
            halves,
            margins,
            full_margins,
        ),
        shape_ends,
        (cloud_motions, references),
        (grid, np.zeros((n_clouds, 3)), np.zeros((n_clouds, 3)), cloud_margins, cloud_full),
        cloud_ends,
        np.full((n_bodies + 1, n_clouds), -1, dtype=np.int64),
        law.lookahead + law.period,
        n_shapes + n_clouds > 0,
        (
            motions,
            radii,
            shape_motions,
            (kinds, rotations, halves),
            (cloud_motions, references, grid),
        ),
    )


@njit(cache=True)
def _tip(chain: ChainArrays, q: FloatArray, m_p: int) -> tuple[FloatArray, FloatArray]:
    """The tip's task position, shape (m_p,) (the task's first ``m_p`` rows, its position rows),
    and orientation (3, 3) at q."""
    rotations, origins, _ = joint_poses(chain, q)
    n = q.shape[0]
    tip = np.empty(m_p)
    for r in range(m_p):
        tip[r] = origins[n, chain.task_rows[r]]
    return tip, rotations[n].copy()


@njit(cache=True, inline="always")
def _command(
    chain: ChainArrays,
    path: tuple[FloatArray, FloatArray, float, float, float, float, FloatArray, float, float],
    q: FloatArray,
    target: int,
    hold: bool,
    waypoint: FloatArray,
) -> tuple[FloatArray, FloatArray, int, bool, int, FloatArray]:
    """The tip at q and its command along the path (METHOD.md section 6): the waypoint pursued
    moves on where the tip has reached ``target`` (`next_pose_target`), and the command aims at
    it (`path_command`), or is zero once all are reached or while ``hold``.

    Args:
        path: the path's points (k + 1, m_p), the length beyond each (`TipPath.rest`), step,
            speed, dt and tolerance, then its orientations as unit quaternions
            (`TipPath.quaternions`: (k + 1, 4) for a full pose, (0, 4) for a position path),
            angular speed and angular tolerance.
        target: the waypoint pursued before this step (its index, beyond the last once all are
            reached).
        waypoint: the kernel's waypoint, shape (3,): written (NaN where the command is zero).

    Returns:
        The tip's position (m_p,) and orientation (3, 3), the waypoint pursued, whether all are
        reached, the waypoint aimed at (the last once all are) and the command, shape (m,).
    """
    points, _, step_length, speed, dt, tolerance, quaternions, angular_speed, turn = path
    m_p = points.shape[1]  # the task's position rows (all m but for a full pose)
    n_waypoints = points.shape[0] - 1
    tip, rotation = _tip(chain, q, m_p)
    target = next_pose_target(points, quaternions, (tolerance, turn), tip, rotation, target)
    done = target > n_waypoints
    aim = min(target, n_waypoints)
    if done or hold:
        xd = np.zeros(chain.task_rows.shape[0])
        waypoint[:] = np.nan
    else:
        motion = (step_length, speed, angular_speed, dt)
        xd = path_command(points, quaternions, motion, tip, rotation, aim)
        for r in range(m_p):
            waypoint[chain.task_rows[r]] = points[aim, r]
    return tip, rotation, target, done, aim, xd


@njit(cache=True, inline="always")
def _remaining(
    path: tuple[FloatArray, FloatArray, float, float, float, float, FloatArray, float, float],
    tip: FloatArray,
    rotation: FloatArray,
    aim: int,
) -> float:
    """How far the tip still has to go along ``path`` (`_command`'s) from waypoint ``aim`` on
    (`pose_remaining`)."""
    points, rest, _, speed, _, _, quaternions, angular_speed, _ = path
    return pose_remaining(points, rest, quaternions, (speed, angular_speed), tip, rotation, aim)


@njit(cache=True, inline="always")
def _proxies_at(
    chain: ChainArrays, scene: Scene, q: FloatArray, t: float, moving: bool
) -> tuple[bool, int, float]:
    """The shapes and clouds moved to time t (into ``scene.shapes_now`` and
    ``scene.clouds_now``) and their proxies near the arm at q written after the spheres' rows
    of ``scene.slots`` (`sidestep.geometry.proxies.fill_proxies`, then `fill_cloud_proxies`;
    the capsules' last nearest cloud points, ``scene.hints``, updated).

    Returns:
        Whether an obstacle that matters is still moving (``moving``: a sphere is, or a
        recovery holds the tip; else `moving_cloud_near`, `moving_shape_near`), how many
        proxies were written and a lower bound of the capsules' clearance to the clouds (inf
        without clouds).
    """
    motions, shapes, clouds = scene.shape_motions, scene.shapes_now, scene.clouds_now
    kinds, centers, velocities, rotations, halves, margins, _ = shapes
    spheres_at(motions.times, motions.points, motions.first, t, centers, velocities)
    poses, origins, _ = joint_poses(chain, q)
    starts, ends = body_segments(chain, poses, origins)
    if clouds[3].shape[0] > 0:
        clouds_at(scene.cloud_motions[0], scene.cloud_motions[1], t, clouds[1], clouds[2])
    live, floor = fill_all_proxies(
        starts,
        ends,
        chain,
        origins[q.shape[0]],
        shapes,
        clouds,
        scene.horizon,
        scene.radii.shape[0],
        scene.slots,
        scene.owner,
        scene.hints,
    )
    radii = chain.body_radii
    moving = moving or moving_cloud_near(starts, ends, radii, clouds, scene.cloud_ends, t)
    moving = moving or moving_shape_near(
        starts, ends, radii, kinds, centers, rotations, halves, margins, scene.shape_ends, t
    )
    return moving, live, floor


@njit(cache=True, inline="always")
def _law_spheres(
    slots: tuple[FloatArray, FloatArray, FloatArray, FloatArray], radii: FloatArray, rows: int
) -> SphereArrays:
    """The obstacles the law reads: the first ``rows`` rows of `Scene`'s ``slots`` and
    ``slot_radii``, the spheres' and then the proxies' written after them (`_proxies_at`; the
    law's closest obstacles are turned into the obstacles' indices by `owner_of_proxies`)."""
    centers, velocities, safety, full = slots
    return SphereArrays(centers[:rows], velocities[:rows], radii[:rows], safety[:rows], full[:rows])


@njit(cache=True)
def _self_bias(
    chain: ChainArrays,
    q: FloatArray,
    self_fields: SelfFields,
    law: LawParams,
    bias: FloatArray,
    dampers: tuple[FloatArray, FloatArray],
) -> tuple[FloatArray, float, tuple[FloatArray, FloatArray]]:
    """``bias`` plus the self-collision pairs' escape velocity at q
    (`sidestep.control.self_avoidance`), the pairs' least clearance, and their velocity dampers
    written into ``dampers`` (rows (P, n) and floors (P,), P pairs) and cut to the pairs inside
    their zones (the law's ``self_dampers``); ``bias`` itself, inf and no rows without pairs."""
    rows, floors = dampers
    if self_fields[0].shape[0] == 0:
        return bias, np.inf, (rows[:0], floors[:0])
    out = bias.copy()
    least, count = self_avoidance(chain, q, self_fields, law.escape_speed, out, rows, floors)
    return out, least, (rows[:count], floors[:count])


@njit(cache=True, inline="always")
def _damper_room(self_fields: SelfFields, n: int) -> tuple[FloatArray, FloatArray]:
    """Room for every self-collision pair's damper row, shape (P, n), and floor, (P,), which
    `_self_bias` writes each step."""
    count = self_fields[0].shape[0]
    return np.empty((count, n)), np.empty(count)


@njit(cache=True, inline="always")
def _outcome(
    out: tuple[FloatArray, FloatArray, IntArray, float, int, bool, float, int, int],
    self_clearance: float,
    done: bool,
    remaining: float,
    moving: bool,
    step: int,
    limits: tuple[int, int],
    progress: float,
    state: IntArray,
    fstate: FloatArray,
) -> int:
    """`step_outcome` of a step whose law gave ``out`` (`joint_velocity`'s), the arm's least
    clearance that of its links or of its self-collision pairs (``self_clearance``);
    ``limits``: max_steps and stall_steps; ``progress``: the least that counts as progress."""
    clearance = min(out[1].min(), self_clearance)
    max_steps, stall_steps = limits
    return step_outcome(
        out[0],
        clearance,
        done,
        remaining,
        moving,
        step,
        stall_steps,
        progress,
        max_steps,
        state,
        fstate,
    )


@njit(cache=True, inline="always")
def _first_contact(
    chain: ChainArrays,
    levers: tuple[FloatArray, float],
    swept: SweptObstacles,
    self_fields: SelfFields,
    q: FloatArray,
    q_next: FloatArray,
    t: float,
    dt: float,
    clearance: float,
    self_clearance: float,
) -> tuple[float, FloatArray]:
    """The first contact on the step from q at t to ``q_next`` at t + dt: the obstacles'
    (`sweep_obstacles` over ``swept``, `Scene`'s, from their least ``clearance`` at q) or the
    self-collision's (`sweep_self`, from ``self_clearance``), whichever comes first; its time
    and joint positions (NaN and ``q_next`` if none)."""
    offsets, reach = levers
    n_self = self_fields[0].shape[0]
    if swept[1].shape[0] + swept[3][0].shape[0] + swept[4][1].shape[0] == 0 and n_self == 0:
        return np.nan, q_next
    _, t_hit, q_hit = sweep_obstacles(chain, offsets, reach, swept, q, q_next, t, t + dt, clearance)
    if n_self == 0:
        return t_hit, q_hit
    _, f, q_self = sweep_self(chain, offsets, reach, self_fields, q, q_next, self_clearance)
    if not np.isnan(f) and (np.isnan(t_hit) or t + f * dt < t_hit):
        return t + f * dt, q_self
    return t_hit, q_hit


# Inlined (numba optimises each compiled function with all it calls, so a function of its own
# here would cost the law's compile again), as are the small phases a step calls
@njit(cache=True, inline="always")
def _steps(
    chain: ChainArrays,
    law: LawParams,
    path: tuple[FloatArray, FloatArray, float, float, float, float, FloatArray, float, float],
    obstacles: Scene,
    levers: tuple[FloatArray, float],
    limits: tuple[int, int],
    self_fields: SelfFields,
    q: FloatArray,
    law_state: FloatArray,
    state: IntArray,
    fstate: FloatArray,
    records: Records,
    stop: int,
    bias: FloatArray,
    hold: bool,
) -> int:
    """`run_steps`' loop over its steps (its arguments, ``obstacles`` as `_scene` made them);
    returns how the plan ended, `RUNNING` at ``stop``."""
    motions, slots, slot_radii, owner = (
        obstacles.motions,
        obstacles.slots,
        obstacles.slot_radii,
        obstacles.owner,
    )
    centers, velocities, _, _ = slots
    s = obstacles.radii.shape[0]
    safety_radii, motion_ends = obstacles.safety_radii, obstacles.motion_ends
    dt, progress = path[4], 0.25 * path[2]  # the least progress that counts: a quarter step
    waypoint = np.zeros(3)
    self_rows = _damper_room(self_fields, q.shape[0])
    target, row, status, step = state[TARGET], state[ROWS], RUNNING, state[STEP]
    while step < stop:
        t = step * dt
        tip, rotation, target, done, aim, xd = _command(chain, path, q, target, hold, waypoint)
        spheres_at(motions.times, motions.points, motions.first, t, centers, velocities)
        # a recovery's self-motion (``hold``) makes no progress by design: not a stall either
        moving = hold or moving_sphere_near(chain, q, centers[:s], safety_radii, motion_ends, t)
        live, cloud_floor = 0, np.inf
        if obstacles.has_proxies:
            moving, live, cloud_floor = _proxies_at(chain, obstacles, q, t, moving)
        step_bias, self_clearance, dampers = _self_bias(chain, q, self_fields, law, bias, self_rows)
        spheres = _law_spheres(slots, slot_radii, s + live)
        out = joint_velocity(chain, q, xd, spheres, law, law_state, step_bias, waypoint, dampers)
        owner_of_proxies(out[2], s, owner)
        record_row(records, row, t, q, tip, rotation, out, aim)
        row += 1
        remaining = 0.0 if done else _remaining(path, tip, rotation, aim)
        status = _outcome(
            out, self_clearance, done, remaining, moving, step, limits, progress, state, fstate
        )
        if status != RUNNING:
            break
        q_next = q + out[0] * dt
        if not np.all(np.isfinite(q_next)):
            status = OVERFLOW
            break
        floor = min(out[1].min(), cloud_floor)
        t_hit, q_hit = _first_contact(
            chain, levers, obstacles.swept, self_fields, q, q_next, t, dt, floor, self_clearance
        )
        if not np.isnan(t_hit):  # record the state where, within the step, the arm meets it
            tip, rotation = _tip(chain, q_hit, tip.shape[0])
            spheres_at(motions.times, motions.points, motions.first, t_hit, centers, velocities)
            if obstacles.has_proxies:
                live = _proxies_at(chain, obstacles, q_hit, t_hit, hold)[1]
            xd[:] = 0.0  # no tip command there
            spheres = _law_spheres(slots, slot_radii, s + live)
            out = joint_velocity(
                chain, q_hit, xd, spheres, law, law_state, step_bias, waypoint, dampers
            )
            owner_of_proxies(out[2], s, owner)
            record_row(records, row, t_hit, q_hit, tip, rotation, out, aim)
            row += 1
            status = COLLISION_BETWEEN
            break
        q[:] = q_next
        step += 1
    state[STEP], state[TARGET], state[ROWS] = step, target, row
    return status


@njit(cache=True)
def run_steps(
    chain_fields: tuple,  # type: ignore[type-arg]
    law_fields: tuple,  # type: ignore[type-arg]
    path: tuple[FloatArray, FloatArray, float, float, float, float, FloatArray, float, float],
    motion_fields: tuple[FloatArray, FloatArray, IntArray],
    zones: tuple[FloatArray, FloatArray, FloatArray],
    motion_ends: FloatArray,
    levers: tuple[FloatArray, float],
    limits: tuple[int, int],
    shapes: tuple,  # type: ignore[type-arg]
    q: FloatArray,
    law_state: FloatArray,
    state: IntArray,
    fstate: FloatArray,
    record_fields: tuple,  # type: ignore[type-arg]
    stop: int,
    bias: FloatArray,
    hold: bool,
) -> None:
    """Plan from step ``state[STEP]`` up to (not including) step ``stop``, or until the plan ends.

    A step (`_steps`; METHOD.md section 6, paper Remark 1): the tip's command along the path
    (`_command`), the obstacles at the step's time (and the proxies, `_proxies_at`), the law
    (`joint_velocity`, with the self-collision pairs' escape in its bias and their dampers,
    `_self_bias`), the row recorded, how the step ends (`step_outcome`), then q integrated and
    the step swept for a contact (`_first_contact`). The named tuples come as plain tuples of
    their fields (numba's dispatch types those fast).

    Args:
        chain_fields: `ChainArrays` of a position task (its m rows) or of the full pose
            (`sidestep.robots.chain.POSE_ROWS`).
        law_fields: the method's `LawParams`.
        path: the path (`TipPath`), as `_command` takes it.
        motion_fields, zones, motion_ends, shapes: the spheres, shapes, clouds and
            self-collision pairs (``shapes[8]``, `sidestep.geometry.self_pairs.SelfFields`), as
            `_scene` takes them.
        levers: the chain's fixed offsets and reach (`sidestep.planning.sweep.displacement_bound`).
        limits: max_steps and stall_steps.
        q: joint positions at step ``state[STEP]``; advanced in place.
        law_state: the kernel's state (`joint_velocity`); updated in place.
        state, fstate: the loop state (`STEP`, `BEST_REMAINING`); updated in place, with
            ``state[STATUS]`` set once the plan ends.
        record_fields: the `Records`, filled from row ``state[ROWS]`` on.
        stop: at most max_steps + 1.
        bias: the kernel's secondary null-space velocity, shape (n,) (`joint_velocity`).
        hold: command no tip motion (the self-motion of a recovery,
            `sidestep.planning.recovery`; no stall is declared during it); False follows the
            path.
    """
    chain = ChainArrays(*chain_fields)
    law = LawParams(*law_fields)
    records = Records(*record_fields)
    obstacles = _scene(chain, law, motion_fields, zones, motion_ends, shapes)
    state[STATUS] = _steps(
        chain,
        law,
        path,
        obstacles,
        levers,
        limits,
        shapes[8],
        q,
        law_state,
        state,
        fstate,
        records,
        stop,
        bias,
        hold,
    )
