"""The global planner for the known tip path (method ``global``): a layered graph of inverse
kinematics samples, one layer per path point, searched for the cheapest collision-free chain.

The approach of ROS-Industrial's Descartes and of Stampede (Rakita et al., ICRA 2019), with
sidestep's own kernels (`sidestep.planning.global_kernels`):

* the path is the local loop's, one ``step`` at a time at the nominal times 0, dt, 2 dt, ...
  (`TipPath.nominal_points`), and each sphere is where its motion puts it at those times;
* at each point, samples of the redundant posture (`AvoidanceParams.global_samples` kept per
  layer) that put the tip on the point (and, on a full-pose path, turned to the orientation
  slerped there, `TipPath.nominal_rotations`) within a tenth of the path's tolerances, inside
  the joint limits, clear of every sphere and, where the problem checks self-collision
  (`Problem.self_collision`), with every checked pair of the arm's own capsules apart;
* consecutive layers linked where every joint stays within its speed limit over dt (a joint
  without one within `UNLIMITED_SPEED`) and the
  conservative-advancement sweeps (`sidestep.planning.sweep.sweep_step`,
  `sidestep.planning.self_sweep.sweep_self`) prove the straight joint motion clear of the
  moving spheres and of itself;
* dynamic programming for the chain of least joint motion (squared lengths in the law's joint
  metric, `joint_scales`) plus a clearance term (the spheres' and the self pairs').

Where the robot has acceleration limits the search carries each sample's motion and links only
motions within them (`search_layers`); where that finds no chain, the chain of the search
without them is timed within them along its own joint path (`timed_rows`,
`sidestep.planning.retime`), the tip slowed where it must be. A plan longer than ``max_steps``
is cut there (status ``step_limit``). The relaxed label (`plan_global_relaxed`) lets the tip
leave the path inside a safety zone, toward the zone's edge (`relaxed_targets`).

The answer is an ordinary `Trajectory` (status ``reached``), or status ``no_plan`` with the
layer where the graph ends and why: no chain exists *at this sampling resolution*, which is not
a proof that none exists.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.control.diagnostics import Diagnostics
from sidestep.control.methods import joint_scales
from sidestep.geometry.distance import point_segment_distance
from sidestep.geometry.self_pairs import SelfFields
from sidestep.planning.global_kernels import (
    FOUND,
    NO_CLEAR_SAMPLE,
    NO_CONNECTION,
    NO_SELF_CLEAR_SAMPLE,
    NO_SOLUTION,
    LayerSearch,
    first_blocked_row,
    search_layers,
)
from sidestep.planning.problem import Problem
from sidestep.planning.retime import point_on_chain, retime_chain
from sidestep.planning.sweep import levers
from sidestep.planning.trajectory import Status, Trajectory
from sidestep.robots.chain import PRISMATIC
from sidestep.robots.kinematics import joint_poses
from sidestep.robots.self_collision import no_self_fields

#: Random seeds per layer, as a share of the samples kept (at least `MIN_RANDOM_SEEDS`).
RANDOM_SHARE = 0.25
MIN_RANDOM_SEEDS = 2
#: rad (metric length per joint): the standard deviation of the random offset added to a
#: sample of the layer before to seed a neighbouring posture (at most half a joint's speed
#: limit times dt).
SPREAD = 0.05
#: Two samples of a layer closer than this share of `SPREAD` (metric length) count as one.
SEPARATION = 0.25
#: Weight of the clearance term: a sample that touches a sphere's safety zone's inner edge
#: costs as much as this many nominal steps of joint motion ((step / reach)^2 each, a radian
#: being about a reach of tip motion); it falls to 0 at the zone's edge.
CLEARANCE_WEIGHT = 1000.0
#: A joint without a speed limit is held to this many times the speed that moves the tip at the
#: path's speed on a lever of the chain's reach (speed / reach rad/s; the path's speed for a
#: prismatic joint), so that a plan stays a motion a controller can follow: gp-wadv's fastest
#: joint on the paper's planar cases moves at about 3 times that.
UNLIMITED_SPEED = 10.0
#: The inverse kinematics' tolerance, as a share of the path's.
IK_TOLERANCE = 0.1
#: The inverse kinematics' damping and largest error per iteration, as shares of the reach.
IK_DAMPING = 1e-3
IK_LARGEST_ERROR = 0.1
#: The seed of the random draws (a plan is reproducible).
SEED = 0

#: The relaxed label's targets inside a safety zone: shares of the way from the path point to
#: the zone's edge, straight out from the sphere's centre (`relaxed_targets`).
RELAXED_SHARES = (0.0, 0.5, 1.0)

#: How the reason of a task shown infeasible whatever the resolution begins.
PROVABLY_INFEASIBLE = "provably infeasible"
#: How the reason of a search that found no chain at its resolution begins (more samples may).
NO_CHAIN = "no chain at this resolution"

#: Why a chain's rows stop short (`TimedRows.why`).
STEP_LIMIT = "step limit"
NO_TIMING = "no timing of the chain within the acceleration limits"
NO_TIMING_FROM_START = (
    "no timing of the chain within the acceleration limits from the velocity at its start"
)
SLOWED_INTO_A_SPHERE = (
    "slowed to keep the acceleration limits, the chain is no longer proved clear of the spheres"
)
SLOWED_INTO_ITSELF = SLOWED_INTO_A_SPHERE + " and of itself"

_WHY = {
    NO_SOLUTION: "no inverse-kinematics solution within the joint limits",
    NO_CLEAR_SAMPLE: "no sample clear of the spheres",
    NO_CONNECTION: "no sample reachable from the layer before (speed limits and the sweep)",
    NO_SELF_CLEAR_SAMPLE: "no sample without self-collision",
}


def plan_global_relaxed(
    problem: Problem,
    method: str = "global-relaxed",
    start_time: float = 0.0,
    start_velocity: FloatArray | None = None,
) -> Trajectory:
    """The *relaxed* label's plan: the strict plan (`plan_global`) if there is one, else the
    search with the relaxed targets (`relaxed_targets`: inside a safety zone the tip may leave
    the path toward the zone's edge, as gp-wadv's tip deviation steers it), so a task feasible
    strictly is feasible relaxed at every resolution (the relaxed search alone shares its
    candidates among the targets and could miss it)."""
    strict = plan_global(problem, method, start_time, start_velocity)
    if strict.reached:
        return strict
    return plan_global(problem, method, start_time, start_velocity, relaxed=True)


def plan_global(
    problem: Problem,
    method: str = "global",
    start_time: float = 0.0,
    start_velocity: FloatArray | None = None,
    relaxed: bool = False,
) -> Trajectory:
    """The cheapest collision-free chain of samples along the problem's path (module docstring),
    a position path or a full pose, timed within the acceleration limits (`timed_rows`) and
    cut at the problem's ``max_steps`` (status ``step_limit``, as for the local loop).

    Args:
        start_time: s, the time of q0 (the spheres' schedule is read from there on: the rest
            of a plan another method began).
        start_velocity: the joint velocity the arm has at q0 (the handover from another
            method), shape (n,): the plan's first motion keeps the acceleration limits from it;
            None: a start from rest, not an interior step.
        relaxed: the relaxed label (`relaxed_targets`) in place of the strict one (the tip on
            every path point).
    """
    chain, path = problem.chain, problem.path
    targets, pursued = path.nominal_points()
    times = start_time + np.arange(len(targets), dtype=float) * path.dt
    searched = min(len(targets), problem.max_steps + 1)
    n = chain.n_joints
    room = np.asarray(chain.acceleration_limits, dtype=float) * path.dt**2
    tied = start_velocity is not None
    start = np.zeros(n) if start_velocity is None else np.asarray(start_velocity) * path.dt
    aims = relaxed_targets(problem, targets, times) if relaxed else targets[:, None, :]
    free = _search_arguments(
        problem, aims[:searched], times[:searched], (np.full(n, np.inf), np.zeros(n), False)
    )
    limited: tuple = (*free[:10], (room, start, tied), *free[11:])  # type: ignore[type-arg]
    diagnostics = Diagnostics(chain, problem.params, path.dt)
    # compile (or load) the kernels before timing, so wall_time_s is planning time
    _compile(problem, free)
    diagnostics.command(np.zeros(n), problem.q0, problem.obstacles.at(start_time))
    started = time.perf_counter()
    found = search_layers(*limited) if np.isfinite(room).any() else None
    if found is None or found.failure != FOUND:
        found = search_layers(*free)
    timed = timed_rows(problem, _cheapest_chain(found), start_time, start_velocity)
    blocked = None if relaxed else tip_envelope_blocked(problem, targets, times)
    return _trajectory(
        problem, method, (found, timed), (times, pursued), diagnostics, blocked, started
    )


class TimedRows(NamedTuple):
    """A chain placed along its joint path one row per dt (`timed_rows`).

    Fields:
        q: the rows' joint positions, shape (N, n).
        progress: each row's place along the chain (sample k at k), shape (N,).
        complete: whether the rows reach the chain's last sample (False: cut at max_steps, or
            no timing found, or a row not clear).
        why: "" when complete, else why not.
    """

    q: FloatArray
    progress: FloatArray
    complete: bool
    why: str


def timed_rows(
    problem: Problem,
    samples: FloatArray,
    start_time: float,
    start_velocity: FloatArray | None,
) -> TimedRows:
    """The chain ``samples`` (shape (L, n), one per path point at the nominal times) timed
    within the chain's acceleration limits by `sidestep.planning.retime.retime_chain` (the joint
    path kept, the tip slowed along it where a motion would change a joint's speed by more
    than its limit over dt), at most ``max_steps + 1`` rows; where the rows leave the nominal
    schedule they are checked again against the spheres on their own times
    (`first_blocked_row`, and against the self-collision pairs), and cut before the first
    that is not clear. A chain that already
    keeps the limits is its own rows."""
    chain, dt = problem.chain, problem.path.dt
    limits = np.asarray(chain.acceleration_limits, dtype=float)
    rows = problem.max_steps + 1
    whole = np.arange(len(samples), dtype=float)
    if not np.isfinite(limits).any():
        cut = min(rows, len(samples))
        why = "" if cut == len(samples) else STEP_LIMIT
        return TimedRows(samples[:cut], whole[:cut], not why, why)
    tied = start_velocity is not None
    start = np.zeros(chain.n_joints) if start_velocity is None else start_velocity * dt
    progress, complete = retime_chain(samples, limits * dt * dt, start, tied, rows)
    if not len(progress):
        why = NO_TIMING_FROM_START if tied else NO_TIMING
        return TimedRows(samples[:1], whole[:1], False, why)
    q = np.empty((len(progress), chain.n_joints))
    for i, s in enumerate(progress):
        point_on_chain(samples, float(s), q[i])
    why = "" if complete else STEP_LIMIT
    if len(progress) != len(samples) or not np.array_equal(progress, whole[: len(progress)]):
        t = start_time + np.arange(len(q), dtype=float) * dt
        obstacles = problem.obstacles
        motions = obstacles.motion_arrays()
        pairs = self_fields(problem)
        row = first_blocked_row(
            tuple(chain.arrays()),
            levers(chain),
            (motions.times, motions.points, motions.first),
            obstacles.at(start_time).radii,
            pairs,
            q,
            t,
        )
        if row >= 0:
            q, progress, complete = q[: max(row, 1)], progress[: max(row, 1)], False
            slowed = SLOWED_INTO_ITSELF if len(pairs[0]) else SLOWED_INTO_A_SPHERE
            why = f"{slowed} at t = {t[row]:.6g} s"
    return TimedRows(q, progress, complete, why)


def relaxed_targets(problem: Problem, points: FloatArray, times: FloatArray) -> FloatArray:
    """The relaxed label's targets at every path point, shape (L, T, m), T =
    len(`RELAXED_SHARES`): where the point lies inside a sphere's safety zone at its nominal
    time (the deepest such zone), the point moved straight out from the sphere's centre by each
    share of its distance to the zone's edge (0: the point itself, 1: on the edge), as gp-wadv's
    tip deviation steers the tip toward the zone's edge; elsewhere the point, T times.

    Args:
        points: the path points, shape (L, m); times: their nominal times, shape (L,).
    """
    chain, obstacles = problem.chain, problem.obstacles
    shares = np.asarray(RELAXED_SHARES)
    out = np.repeat(points[:, None, :], len(shares), axis=1)
    if not len(obstacles):
        return out
    rows = chain.position_rows
    point = np.zeros(3)
    for k, (target, t) in enumerate(zip(points, times, strict=True)):
        point[rows] = target[: len(rows)]
        spheres = obstacles.at(float(t))
        away = point - spheres.centers
        distance = np.linalg.norm(away, axis=1)
        depth = spheres.safety_radii - distance
        j = int(np.argmax(depth))
        if depth[j] <= 0 or distance[j] == 0:
            continue
        direction = (away[j] / distance[j])[rows]
        out[k, :, : len(rows)] = target[: len(rows)] + np.outer(shares * depth[j], direction)
    return out


def tip_envelope_blocked(
    problem: Problem, targets: FloatArray, times: FloatArray
) -> tuple[int, int, int] | None:
    """The first path point at which a capsule of the last link meets a sphere whatever the
    posture, or None: a capsule whose segment passes within delta of the tip (in the link's
    frame) keeps a point within delta of the tip, so a sphere whose centre is closer to the tip
    than its radius plus the capsule's minus delta always overlaps it. A proof that the path
    cannot be followed with the tip on it, at any resolution.

    Args:
        targets: the path points, shape (L, m); times: their nominal times, shape (L,).

    Returns:
        (path point, capsule, sphere) of the first such overlap.
    """
    chain, obstacles = problem.chain, problem.obstacles
    if not len(obstacles):
        return None
    bodies = chain.collision
    tip = np.ascontiguousarray(chain.T_last_tip[:3, 3])
    last = np.flatnonzero(bodies.links == chain.n_joints - 1)
    margin = np.array(
        [
            bodies.radii[b] - point_segment_distance(bodies.starts[b], bodies.ends[b], tip)
            for b in last
        ]
    )
    if not len(last) or margin.max() < 0:
        return None
    point = np.zeros(3)
    for k, (target, t) in enumerate(zip(targets, times, strict=True)):
        point[chain.position_rows] = target
        spheres = obstacles.at(float(t))
        gap = np.linalg.norm(spheres.centers - point, axis=1) - spheres.radii
        overlap = gap[None, :] < margin[:, None]
        if overlap.any():
            body, sphere = np.argwhere(overlap)[0]
            return k, int(last[body]), int(sphere)
    return None


def _search_arguments(
    problem: Problem,
    targets: FloatArray,
    times: FloatArray,
    accel: tuple[FloatArray, FloatArray, bool],
) -> tuple:  # type: ignore[type-arg]
    """`search_layers`'s arguments for the problem (its resolution from ``problem.params``),
    ``targets`` (shape (L, T, m)) and ``accel`` as it takes them."""
    chain, path, obstacles, params = problem.chain, problem.path, problem.obstacles, problem.params
    n, samples = chain.n_joints, params.global_samples
    scales = joint_scales(chain, params.joint_weights)
    max_step = joint_speeds(problem) * path.dt
    randoms = max(MIN_RANDOM_SEEDS, round(RANDOM_SHARE * samples))
    rng = np.random.default_rng(SEED)
    draws = (
        rng.standard_normal((len(targets), 2 * samples, n)),
        rng.random((len(targets), randoms, n)),
    )
    spread = min(SPREAD, 0.5 * float(np.min(max_step / scales)))
    spheres = obstacles.at(0.0)
    band = float(np.max(spheres.safety_radii - spheres.radii, initial=0.0))
    penalty = CLEARANCE_WEIGHT * (path.step / chain.reach) ** 2
    rotations = path.nominal_rotations() if path.has_orientation else np.zeros((len(targets), 3, 3))
    numbers = (
        int(samples),
        IK_TOLERANCE * float(path.tolerance),
        IK_TOLERANCE * float(path.angular_tolerance),
        IK_DAMPING * chain.reach,
        IK_LARGEST_ERROR * chain.reach,
        chain.reach,
        spread,
        SEPARATION * spread,
        band,
        penalty,
    )
    return (
        tuple(chain.arrays()),
        levers(chain),
        tuple(obstacles.motion_arrays()),
        spheres.radii,
        np.ascontiguousarray(targets[:, :, : len(chain.position_rows)]),
        np.ascontiguousarray(rotations),
        np.ascontiguousarray(times),
        np.array(problem.q0, dtype=float),
        (np.asarray(chain.lower), np.asarray(chain.upper), *_sampling_box(problem)),
        (scales, max_step),
        accel,
        draws,
        numbers,
        self_fields(problem),
    )


def self_fields(problem: Problem) -> SelfFields:
    """The problem's checked self-collision pairs as the kernels take them
    (`sidestep.robots.self_collision.SelfCollision.fields`), none where it checks none."""
    pairs = problem.self_collision
    return no_self_fields() if pairs is None else pairs.fields


def _first_layers(arguments: tuple) -> tuple:  # type: ignore[type-arg]
    """The same arguments cut to the first two layers (to compile the kernel on)."""
    cut = list(arguments)
    cut[4], cut[5], cut[6] = arguments[4][:2], arguments[5][:2], arguments[6][:2]
    cut[11] = tuple(draw[:2] for draw in arguments[11])
    return tuple(cut)


def _compile(problem: Problem, arguments: tuple) -> None:  # type: ignore[type-arg]
    """Compile (or load) every kernel of a plan on a tiny one."""
    search_layers(*_first_layers(arguments))
    chain, q0 = problem.chain, np.array(problem.q0, dtype=float)
    retime_chain(np.stack([q0, q0]), np.ones(chain.n_joints), q0, True, 2)
    motions = problem.obstacles.motion_arrays()
    first_blocked_row(
        tuple(chain.arrays()),
        levers(chain),
        (motions.times, motions.points, motions.first),
        problem.obstacles.at(0.0).radii,
        self_fields(problem),
        np.stack([q0, q0]),
        np.zeros(2),
    )


def joint_speeds(problem: Problem) -> FloatArray:
    """The joint speeds a global plan keeps to, shape (n,): the chain's speed limits, and
    `UNLIMITED_SPEED` for a joint without one."""
    chain, speed = problem.chain, problem.path.speed
    implied = UNLIMITED_SPEED * np.where(chain.joint_types == PRISMATIC, speed, speed / chain.reach)
    return np.where(np.isfinite(chain.velocity_limits), chain.velocity_limits, implied)


def _sampling_box(problem: Problem) -> tuple[FloatArray, FloatArray]:
    """Where random seeds are drawn, each shape (n,): the joint limits, or where a joint has
    none, a turn either side of q0 (revolute) or the chain's reach (prismatic)."""
    chain, q0 = problem.chain, np.asarray(problem.q0, dtype=float)
    half = np.where(chain.joint_types == PRISMATIC, chain.reach, np.pi)
    low = np.where(np.isfinite(chain.lower), chain.lower, q0 - half)
    high = np.where(np.isfinite(chain.upper), chain.upper, q0 + half)
    return low, high


def _cheapest_chain(found: LayerSearch) -> FloatArray:
    """The joint positions of the cheapest chain to the deepest layer, shape (depth, n)."""
    last = found.depth - 1
    row = int(np.argmin(found.cost[last, : found.counts[last]]))
    q = np.empty((found.depth, found.q.shape[2]))
    for k in range(last, -1, -1):
        q[k] = found.q[k, row]
        row = int(found.parent[k, row])
    return q


def _trajectory(
    problem: Problem,
    method: str,
    plan: tuple[LayerSearch, TimedRows],
    schedule: tuple[FloatArray, IntArray],
    diagnostics: Diagnostics,
    blocked: tuple[int, int, int] | None,
    started: float,
) -> Trajectory:
    """The timed chain as a `Trajectory` (``plan``: what the search found and its rows): row i
    at the nominal time of row i (``schedule``: the path points' times and the waypoints they
    pursue), its velocity the motion to row i + 1 over dt, the clearances and active pairs from
    sidestep's own diagnostics (`_rows`); ``limit_scale`` the share of a nominal step the row
    advances along the chain, ``limit_kind`` "acceleration" where it is below 1."""
    timed = plan[1]
    path = problem.path
    q = timed.q
    rows = q.shape[0]
    times, pursued = schedule
    t = times[0] + np.arange(rows, dtype=float) * path.dt
    qd = np.zeros_like(q)
    qd[:-1] = np.diff(q, axis=0) / path.dt
    tip, rotation, link_clearance, closest, active = _rows(problem, diagnostics, t, q, qd)
    waypoint_points = np.searchsorted(pursued, np.arange(1, path.n_waypoints + 1), "right") - 1
    scale = np.ones(rows)
    scale[:-1] = np.minimum(1.0, np.diff(timed.progress))
    slowed = scale < 1.0
    status, reason = _outcome(problem, plan, schedule, int(slowed.sum()), blocked)
    return Trajectory(
        method=method,
        status=status,
        reason=reason,
        waypoints_reached=int(np.sum(waypoint_points <= timed.progress[-1])),
        t=t,
        q=q,
        qd=qd,
        tip=tip,
        tip_rotation=rotation,
        link_clearance=link_clearance,
        closest_sphere=closest,
        priority=np.zeros(rows),
        n_active=active,
        tip_in_zone=np.zeros(rows, dtype=np.int64),
        target=pursued[np.ceil(timed.progress).astype(np.int64)],
        limit_scale=scale,
        limiting_joint=np.where(slowed, _hardest_joint(problem, q), -1),
        limit_kind=tuple("acceleration" if flag else "" for flag in slowed),
        wall_time_s=time.perf_counter() - started,
    )


def _rows(
    problem: Problem, diagnostics: Diagnostics, t: FloatArray, q: FloatArray, qd: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray, IntArray]:
    """At every row (``t`` shape (N,), ``q`` and ``qd`` shape (N, n)): the tip's position
    (N, m_p) and orientation (N, 3, 3), and sidestep's own diagnostics there (`Diagnostics`):
    per link the clearance and the closest obstacle (each (N, n)), and the pairs in a zone
    (N,)."""
    chain, obstacles = problem.chain, problem.obstacles
    rows, n = q.shape
    tip = np.empty((rows, len(chain.position_rows)))
    rotation = np.empty((rows, 3, 3))
    link_clearance = np.empty((rows, n))
    closest = np.empty((rows, n), dtype=np.int64)
    active = np.empty(rows, dtype=np.int64)
    for k in range(rows):
        rotations, origins, _ = joint_poses(chain.arrays(), q[k])
        tip[k], rotation[k] = origins[-1, chain.position_rows], rotations[-1]
        command = diagnostics.command(qd[k], q[k], obstacles.at(float(t[k])))
        link_clearance[k], closest[k], active[k] = (
            command.link_clearance,
            command.closest_sphere,
            command.n_active,
        )
    return tip, rotation, link_clearance, closest, active


def _outcome(
    problem: Problem,
    plan: tuple[LayerSearch, TimedRows],
    schedule: tuple[FloatArray, IntArray],
    slowed: int,
    blocked: tuple[int, int, int] | None,
) -> tuple[Status, str]:
    """How the global plan ended, and why in words (`_trajectory`'s arguments; ``slowed``: the
    rows slowed for the acceleration limits)."""
    found, timed = plan
    times, pursued = schedule
    samples = problem.params.global_samples
    if timed.why == STEP_LIMIT or (found.failure == FOUND and found.depth < len(pursued)):
        return "step_limit", f"step limit of {problem.max_steps} reached"
    if found.failure == FOUND and timed.complete:
        reason = f"reached all waypoints ({problem.path.n_waypoints})"
        reason += f" (global plan, {samples} samples per layer"
        reason += f", slowed on {slowed} steps)" if slowed else ")"
        return "reached", reason
    if found.failure == FOUND:
        return "no_plan", f"a chain was found ({samples} samples per layer), but {timed.why}"
    reason = (
        f"{NO_CHAIN} ({samples} samples per layer): path point "
        f"{found.depth} of {len(pursued) - 1} (t = {times[found.depth]:.6g} s) has "
        f"{_WHY[found.failure]} (of {found.tried} candidates: {found.solved} on the path "
        f"within the limits, {found.clear} clear"
    )
    if problem.self_collision is not None and len(problem.self_collision.pairs):
        reason += f", {found.apart} of them without self-collision"
    reason += ")"
    if blocked is not None:
        point, body, sphere = blocked
        reason = (
            f"{PROVABLY_INFEASIBLE}: at path point {point} (t = {times[point]:.6g} s) capsule "
            f"{body} of the last link meets sphere {sphere} whatever the posture; {reason}"
        )
    return "no_plan", reason


def _hardest_joint(problem: Problem, q: FloatArray) -> IntArray:
    """At every row of ``q`` (shape (N, n)), the joint whose velocity change from the motion
    before to the motion after is largest against its acceleration limit, shape (N,) (0 where
    the row has no motion before or after)."""
    limits = np.asarray(problem.chain.acceleration_limits, dtype=float)
    change = np.zeros_like(q)
    change[1:-1] = np.abs(np.diff(q, n=2, axis=0)) / limits
    return np.argmax(change, axis=1)
