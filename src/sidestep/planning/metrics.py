"""Summary metrics of a planned trajectory (what `summary.json` holds)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from sidestep.geometry.self_pairs import least_self_clearance
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import clearances, first_collision_between
from sidestep.planning.trajectory import Trajectory

#: `AvoidanceParams` fields summary.json's ``parameters`` has never written; every other field
#: is written, a new one included. Taking one off this list changes every summary.json.
UNRECORDED_PARAMS = frozenset(
    {"directional_blend", "joint_weights", "recovery", "acceleration_limits"}
)


def joint_accelerations(trajectory: Trajectory, dt: float) -> np.ndarray:
    """Finite-difference joint accelerations between commanded velocities, shape (N - 2, n).

    Only changes between commanded velocities count: the start from rest and the stop at the end
    (the last row's zero velocity) are reported apart, by `start_stop_accelerations`.
    """
    commanded = trajectory.qd[:-1]
    if len(commanded) < 2:
        return np.zeros((0, trajectory.qd.shape[1]))
    return np.diff(commanded, axis=0) / dt


def joint_jerks(trajectory: Trajectory, dt: float) -> np.ndarray:
    """Finite-difference joint jerks of the commanded velocities, shape (N - 3, n) (as
    `joint_accelerations`, the start from rest and the stop at the end left out)."""
    commanded = trajectory.qd[:-1]
    if len(commanded) < 3:
        return np.zeros((0, trajectory.qd.shape[1]))
    return np.diff(commanded, n=2, axis=0) / np.float64(dt) ** 2  # inf, not OverflowError


def start_stop_accelerations(trajectory: Trajectory, dt: float) -> np.ndarray:
    """Accelerations of starting from rest and of stopping at the end, shape (2, n).

    A controller playing the trajectory back open-loop sees these unless it ramps in and out.
    """
    last_command = trajectory.qd[-2] if len(trajectory.qd) > 1 else trajectory.qd[0]
    return np.array([trajectory.qd[0], last_command]) / dt


#: A velocity counts as zero in `velocity_reversals` below this fraction of the run's peak.
REVERSAL_FLOOR = 1e-9


def velocity_reversals(trajectory: Trajectory) -> np.ndarray:
    """Which steps reverse the joint-velocity vector, shape (N,), bool.

    Step k reverses when qd_k · qd_{k-1} < 0: the whole vector turns by more than 90 degrees
    from one step to the next (the dot product of the raw joint velocities, each joint in its
    own unit, rad/s or length/s). Steps where either vector is about zero are no reversal: a
    vector counts as zero when its largest joint speed max_j |qd_j| is below `REVERSAL_FLOOR`
    times the run's peak joint speed (or is not finite). Row 0 (nothing before it) and the last
    row (the stop, qd = 0) never reverse.
    """
    qd = np.asarray(trajectory.qd, dtype=float)
    reversed_ = np.zeros(len(qd), dtype=bool)
    if len(qd) < 2:
        return reversed_
    size = np.abs(qd).max(axis=1)
    finite = np.isfinite(size)
    peak = float(size[finite].max()) if finite.any() else 0.0
    moving = finite & (size > REVERSAL_FLOOR * peak) & (size > 0)
    # each row scaled to its largest joint speed: the dot's sign is unchanged and cannot overflow
    unit = np.zeros_like(qd)
    unit[moving] = qd[moving] / size[moving, None]
    dots = np.einsum("ij,ij->i", unit[1:], unit[:-1])
    reversed_[1:] = moving[1:] & moving[:-1] & (dots < 0)
    return reversed_


#: A plan chatters when its joint velocity reverses at least this many steps in a row
#: (`chatter_report`).
CHATTER_STEPS = 3


def chatter_report(trajectory: Trajectory) -> tuple[int, int]:
    """``(chatter, reversals)``: the longest run of consecutive reversal steps and the number
    of reversal steps (see `velocity_reversals`). A velocity that flips every step for 5 steps
    has chatter 5; a single reversal, 1; none, 0."""
    reversed_ = velocity_reversals(trajectory)
    longest = run = 0
    for flag in reversed_:
        run = run + 1 if flag else 0
        longest = max(longest, run)
    return longest, int(np.count_nonzero(reversed_))


def interior_accel_ratio(
    trajectory: Trajectory, dt: float, acceleration_limits: np.ndarray
) -> float | None:
    """The largest |q̈_j| / a_j over the interior steps (`joint_accelerations`: the start from
    rest and the stop at the end left out), a_j the robot's acceleration scale
    (`Chain.acceleration_limits`); joints with a_j = inf are left out. None when every a_j is
    inf; 0 when the plan has no interior acceleration."""
    limits = np.asarray(acceleration_limits, dtype=float)
    known = np.isfinite(limits)
    if not known.any():
        return None
    accel = joint_accelerations(trajectory, dt)
    if not accel.size:
        return 0.0
    return float((np.abs(accel[:, known]) / limits[known]).max())


def _finite_or_none(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def _json_safe(value: Any) -> Any:
    """``value`` with every non-finite float (nested in dicts and lists) replaced by None."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    if isinstance(value, float):
        return _finite_or_none(value)
    return value


def joint_limit_report(problem: Problem, trajectory: Trajectory) -> dict[str, Any]:
    """How the joint limits shaped the plan, for the summary.

    Keys: ``steps_scaled`` (steps whose velocity was scaled down so no joint passed a limit),
    ``min_scale``, ``events`` (per joint and kind of limit that set a scale: the joint's name,
    ``"position"`` or ``"velocity"``, the number of steps and the first time), and
    ``max_violation`` (how far any recorded joint position is outside its limits: 0 when they
    all held; speeds are within their limits by construction of the scaling).
    """
    chain = problem.chain
    scaled = trajectory.limit_scale < 1.0
    events: dict[tuple[int, str], list[float]] = {}
    for k in np.flatnonzero(scaled):
        key = (int(trajectory.limiting_joint[k]), trajectory.limit_kind[k])
        events.setdefault(key, []).append(float(trajectory.t[k]))
    violation = np.maximum(chain.lower - trajectory.q, trajectory.q - chain.upper)
    return {
        "steps_scaled": int(np.count_nonzero(scaled)),
        "min_scale": float(trajectory.limit_scale.min()),
        "events": [
            {"joint": chain.joint_names[j], "limit": kind, "steps": len(times), "first_t": times[0]}
            for (j, kind), times in sorted(events.items())
        ],
        "max_violation": float(max(0.0, violation.max())),
    }


def hold_report(problem: Problem, trajectory: Trajectory) -> dict[str, Any] | None:
    """After a plan that reached its last waypoint while spheres still move: whether the arm,
    holding its final pose, stays clear of them until the last one stops (swept with
    `sidestep.planning.sweep.first_collision_between`, q held fixed).

    Returns:
        None for a plan that did not reach; else ``moving_until`` (when the last sphere stops,
        s; None if none moves after the arrival), ``clear`` and ``hit_at`` (the first instant a
        sphere meets the held arm, s; None if none does).
    """
    if not trajectory.reached:
        return None
    arrival = float(trajectory.t[-1])
    obstacles = problem.obstacles
    until = float(
        max(
            np.max(obstacles.motion_ends(), initial=-np.inf),
            np.max(obstacles.shape_motion_ends(), initial=-np.inf),
            np.max(obstacles.cloud_motion_ends(), initial=-np.inf),
        )
    )
    if not until > arrival:
        return {"moving_until": None, "clear": True, "hit_at": None}
    q = trajectory.q[-1]
    chain, obstacles = problem.chain, problem.obstacles
    start = float(clearances(chain, q, obstacles, arrival).min())
    hit = first_collision_between(chain, obstacles, q, q, arrival, until, start)
    return {"moving_until": until, "clear": hit is None, "hit_at": None if hit is None else hit[0]}


def clearance_by_kind(problem: Problem, trajectory: Trajectory) -> dict[str, float]:
    """The least clearance of the arm to each kind of obstacle over the recorded states:
    ``{"sphere": ..., "box": ..., "plane": ..., "cloud": ...}`` for the kinds the problem has,
    and ``"self"``, the least clearance of the arm's checked capsule pairs, where the problem
    checks self-collision (`self_clearance`)."""
    least = _obstacle_clearance_by_kind(problem, trajectory)
    if problem.self_collision is not None and len(problem.self_collision.pairs):
        least["self"] = self_clearance(problem, trajectory)
    return least


def self_clearance(problem: Problem, trajectory: Trajectory) -> float:
    """The least clearance of the problem's checked self-collision pairs over the recorded
    states (inf with none)."""
    pairs = problem.self_collision
    if pairs is None:
        return float("inf")
    arrays = problem.chain.arrays()
    return min(
        (
            float(least_self_clearance(arrays, np.ascontiguousarray(q), pairs.fields)[0])
            for q in trajectory.q
        ),
        default=float("inf"),
    )


def _obstacle_clearance_by_kind(problem: Problem, trajectory: Trajectory) -> dict[str, float]:
    """`clearance_by_kind` of the obstacles: without shapes or clouds the trajectory's own least
    clearance; with them every row measured again (`sidestep.planning.sweep.clearances`)."""
    obstacles = problem.obstacles
    if not (obstacles.shapes or obstacles.clouds):
        return {"sphere": float(trajectory.link_clearance.min())} if len(obstacles) else {}
    kinds = (
        ["sphere"] * len(obstacles.spheres)
        + [shape.kind for shape in obstacles.shapes]
        + ["cloud"] * len(obstacles.clouds)
    )
    columns = {kind: [k for k, name in enumerate(kinds) if name == kind] for kind in kinds}
    least = dict.fromkeys(columns, np.inf)
    for t, q in zip(trajectory.t, trajectory.q, strict=True):
        table = clearances(problem.chain, q, obstacles, float(t))
        for kind, where in columns.items():
            least[kind] = min(least[kind], float(table[:, where].min()))
    return least


def summarize(problem: Problem, trajectory: Trajectory) -> dict[str, Any]:
    """The plan's summary as a JSON-ready dict.

    Keys: scenario, description, method, status, reason, reached, steps, dt, duration,
    min_clearance, min_clearance_link (1-based), min_clearance_step, min_clearance_by_kind
    (`clearance_by_kind`), max_joint_speed,
    max_joint_speed_per_joint, max_joint_accel, max_interior_accel_ratio (the peak interior
    acceleration against the robot's acceleration limits, `interior_accel_ratio`; None when
    they are unknown), start_stop_joint_accel, max_joint_jerk, chatter and reversals (the
    longest run of consecutive sign reversals of the joint-velocity vector and their number,
    `chatter_report`), max_path_deviation, rms_path_deviation, waypoints_reached,
    waypoints_total, steps_in_zone (steps begun with some capsule inside some sphere's safety
    zone), time_in_zone (their duration, s), steps_tip_in_zone, joint_limits (see
    `joint_limit_report`), wall_time_s, wall_time_per_step_s, segments (each part's method and
    first step, `Trajectory.segments`: empty for a plan of one method), restart (the criterion
    of the restart from the first step that made the plan, `Trajectory.restart`, or None),
    after_arrival (see
    `hold_report`), and the robot (with its
    acceleration_limits, None where unknown) and method parameters. Speeds are in each joint's
    unit per second (rad/s or length/s).
    Values that are not finite (a diverged plan; a time step so long that dt^2 overflows) are
    written as None.
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return _summary(problem, trajectory)


def _summary(problem: Problem, trajectory: Trajectory) -> dict[str, Any]:
    """`summarize`'s mapping, in summary.json's key order: what ran, clearance, joint motion,
    path following and zones, limits and timing, the robot and the parameters."""
    return _json_safe(
        {
            "scenario": problem.name,
            "description": problem.description,
            "method": trajectory.method,
            "status": trajectory.status,
            "reason": trajectory.reason,
            "reached": trajectory.reached,
            "steps": trajectory.steps,
            "dt": problem.path.dt,
            "duration": float(trajectory.t[-1]),
            **_clearance_entries(problem, trajectory),
            **_motion_entries(problem, trajectory),
            **_tracking_entries(problem, trajectory),
            "joint_limits": joint_limit_report(problem, trajectory),
            "wall_time_s": trajectory.wall_time_s,
            "wall_time_per_step_s": trajectory.wall_time_s / max(1, trajectory.steps),
            "after_arrival": hold_report(problem, trajectory),
            "segments": [
                {"method": method, "first_step": first} for method, first in trajectory.segments
            ],
            "restart": trajectory.restart or None,
            "robot": _robot_entry(problem),
            "parameters": _parameters_entry(problem),
        }
    )


def _clearance_entries(problem: Problem, trajectory: Trajectory) -> dict[str, Any]:
    """The smallest link clearance (length unit), the link (1-based) and step where it is, and
    the smallest per kind of obstacle."""
    clearance = trajectory.link_clearance
    step, link = (int(i) for i in np.unravel_index(int(np.argmin(clearance)), clearance.shape))
    min_clearance = float(clearance[step, link])
    return {
        "min_clearance": min_clearance,
        "min_clearance_link": int(link) + 1 if np.isfinite(min_clearance) else None,
        "min_clearance_step": int(step) if np.isfinite(min_clearance) else None,
        "min_clearance_by_kind": clearance_by_kind(problem, trajectory),
    }


def _motion_entries(problem: Problem, trajectory: Trajectory) -> dict[str, Any]:
    """Peak joint speeds (overall and per joint), accelerations and jerk (joint unit / s^k),
    and the chatter of the joint velocities (`chatter_report`)."""
    dt = problem.path.dt
    speed = np.abs(trajectory.qd).max(axis=0)
    accel = joint_accelerations(trajectory, dt)
    jerk = joint_jerks(trajectory, dt)
    chatter, reversals = chatter_report(trajectory)
    return {
        "max_joint_speed": float(speed.max()),
        "max_joint_speed_per_joint": [float(v) for v in speed],
        "max_joint_accel": float(np.abs(accel).max()) if accel.size else 0.0,
        "max_interior_accel_ratio": interior_accel_ratio(
            trajectory, dt, problem.chain.acceleration_limits
        ),
        "start_stop_joint_accel": float(np.abs(start_stop_accelerations(trajectory, dt)).max()),
        "max_joint_jerk": float(np.abs(jerk).max()) if jerk.size else 0.0,
        "chatter": chatter,
        "reversals": reversals,
    }


def _tracking_entries(problem: Problem, trajectory: Trajectory) -> dict[str, Any]:
    """How the tip followed the path (largest and RMS deviation, length unit; waypoints reached)
    and how long the arm spent in safety zones (steps and s)."""
    # a step begins at every row but the last; the last step may end early at a contact
    in_zone = trajectory.n_active[:-1] > 0
    deviation = problem.path.deviation(trajectory.tip)
    return {
        "max_path_deviation": float(deviation.max()),
        "rms_path_deviation": float(np.sqrt(np.mean(deviation**2))),
        "waypoints_reached": trajectory.waypoints_reached,
        "waypoints_total": problem.path.n_waypoints,
        "steps_in_zone": int(np.count_nonzero(in_zone)),
        "time_in_zone": float(np.diff(trajectory.t)[in_zone].sum()),
        "steps_tip_in_zone": int(np.count_nonzero(trajectory.tip_in_zone)),
    }


def _robot_entry(problem: Problem) -> dict[str, Any]:
    """The chain: name, joint names, task dimension, limits and collision capsules."""
    chain = problem.chain
    return {
        "name": chain.name,
        "joints": list(chain.joint_names),
        "task_dim": chain.task_dim,
        "lower": [float(v) for v in chain.lower],
        "upper": [float(v) for v in chain.upper],
        "velocity_limits": [float(v) for v in chain.velocity_limits],
        "acceleration_limits": [float(v) for v in chain.acceleration_limits],
        "length_unit": chain.length_unit,
        "capsules": _capsules(problem),
    }


def _parameters_entry(problem: Problem) -> dict[str, Any]:
    """The method parameters (every `AvoidanceParams` field but `UNRECORDED_PARAMS`, in its
    order) and the path's step, speed and tolerance."""
    params = problem.params
    return {
        **{
            field.name: getattr(params, field.name)
            for field in dataclasses.fields(params)
            if field.name not in UNRECORDED_PARAMS
        },
        "step": problem.path.step,
        "speed": problem.path.speed,
        "tolerance": problem.path.tolerance,
    }


def _capsules(problem: Problem) -> list[dict[str, Any]]:
    """The collision capsules the plan was checked with (fitted to a URDF's meshes, its spheres,
    cylinders and boxes, or the default segments), each with the joint that moves it, its radius
    and its segment's length (the chain's length unit)."""
    bodies = problem.chain.collision
    names = problem.chain.joint_names
    return [
        {
            "moved_by": names[int(link)],
            "radius": float(radius),
            "length": float(np.linalg.norm(end - start)),
        }
        for link, start, end, radius in zip(
            bodies.links, bodies.starts, bodies.ends, bodies.radii, strict=True
        )
    ]
