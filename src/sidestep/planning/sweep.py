"""Collision checks between two recorded steps (no tunnelling through a sphere within one step)."""

from __future__ import annotations

import weakref

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray, IntArray
from sidestep.geometry.cloud import GridFields, cloud_references, segment_cloud
from sidestep.geometry.distance import link_point_distances, segment_distance
from sidestep.geometry.obstacles import (
    MotionArrays,
    Obstacles,
    last_time_at_or_before,
    motion_position,
    spheres_at,
)
from sidestep.geometry.shape_distance import segment_shape
from sidestep.robots.chain import PRISMATIC, Chain, ChainArrays
from sidestep.robots.kinematics import body_segments, joint_poses

#: At most this many states of a step are checked by conservative advancement; a step that
#: needs more (a pass closer than about 1 / 500 of the step's motion bound, or a flung arm whose
#: bound is loose) is scanned on at `SCAN_SAMPLES` evenly spaced states, and counts as a contact
#: where the advancement stopped if none of them collides.
MAX_SAMPLES = 1024

#: States of the scan that ends a step not certified within `MAX_SAMPLES`.
SCAN_SAMPLES = 256

#: Each state checked advances at least this share of the arm's size (the sum of its levers),
#: so a penetration shallower than that can be missed; it is about 1e-6 mm on a 1 m arm.
CONTACT = 1e-9


def capsule_segments(chain: Chain, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """World end points of the chain's collision capsules at q, each shape (k, 3)."""
    arrays = chain.arrays()
    rotations, origins, _ = joint_poses(arrays, np.asarray(q, dtype=float))
    return body_segments(arrays, rotations, origins)


def clearances(chain: Chain, q: FloatArray, obstacles: Obstacles, t: float) -> FloatArray:
    """Clearance of every collision capsule to every obstacle at q and time t, shape
    (k, s + S + C): the spheres' columns, then the shapes' (`Obstacles.shapes`), then the
    clouds' (`Obstacles.clouds`, exact through their grids); capsule b is carried by link
    ``chain.collision.links[b]``."""
    spheres = obstacles.at(t)
    starts, ends = capsule_segments(chain, q)
    distances = link_point_distances(starts, ends, spheres.centers)
    if not (obstacles.shapes or obstacles.clouds):
        return distances - spheres.radii[None, :] - chain.collision.radii[:, None]
    columns = [distances - spheres.radii[None, :]]
    if obstacles.shapes:
        columns.append(_shape_columns(obstacles, starts, ends, t))
    if obstacles.clouds:
        clouds = obstacles.clouds_at(t)
        columns.append(cloud_distances(starts, ends, clouds.grid.as_tuple(), clouds.offsets))
    return np.hstack(columns) - chain.collision.radii[:, None]


def _shape_columns(
    obstacles: Obstacles, starts: FloatArray, ends: FloatArray, t: float
) -> FloatArray:
    """`shape_distances` of the segments to the obstacles' shapes at time t, shape (k, S)."""
    shapes = obstacles.shapes_at(t)
    return shape_distances(
        starts, ends, shapes.kinds, shapes.centers, shapes.rotations, shapes.half_extents
    )


@njit(cache=True)
def cloud_distances(
    starts: FloatArray, ends: FloatArray, grid: GridFields, offsets: FloatArray
) -> FloatArray:
    """Distance of every segment (starts, ends: each (k, 3)) to every point cloud's balls
    (``grid``: their `sidestep.geometry.cloud.CloudGrid` fields, ``offsets`` (C, 3)), shape
    (k, C), each the exact nearest through the grid (inf for an empty cloud)."""
    count = offsets.shape[0]
    out = np.empty((starts.shape[0], count))
    on_cloud = np.empty(3)
    for b in range(starts.shape[0]):
        for c in range(count):
            out[b, c] = segment_cloud(grid, c, starts[b], ends[b], offsets[c], np.inf, on_cloud)[0]
    return out


@njit(cache=True)
def cloud_clearance(
    chain: ChainArrays, q: FloatArray, grid: GridFields, offsets: FloatArray, cap: float
) -> float:
    """The smallest clearance of any collision capsule to any point cloud at q, or ``cap``
    (>= 0) if none is smaller: only points within ``cap`` of a capsule are looked for."""
    rotations, origins, _ = joint_poses(chain, q)
    starts, ends = body_segments(chain, rotations, origins)
    least = cap
    on_cloud = np.empty(3)
    for b in range(starts.shape[0]):
        radius = chain.body_radii[b]
        for c in range(offsets.shape[0]):
            limit = least + radius
            d = segment_cloud(grid, c, starts[b], ends[b], offsets[c], limit, on_cloud)[0]
            if d < limit:
                least = d - radius
    return least


@njit(cache=True)
def shape_distances(
    starts: FloatArray,
    ends: FloatArray,
    kinds: IntArray,
    centers: FloatArray,
    rotations: FloatArray,
    half_extents: FloatArray,
) -> FloatArray:
    """Distance of every segment (starts, ends: each (k, 3)) to every shape
    (`sidestep.geometry.shapes.ShapeArrays`' fields, S shapes), shape (k, S)."""
    out = np.empty((starts.shape[0], kinds.shape[0]))
    on_shape = np.empty(3)
    for b in range(starts.shape[0]):
        for j in range(kinds.shape[0]):
            out[b, j] = segment_shape(
                kinds[j], starts[b], ends[b], centers[j], rotations[j], half_extents[j], on_shape
            )[0]
    return out


#: What `sweep_obstacles` takes of the obstacles: the spheres' `MotionArrays` and radii, the
#: shapes' `MotionArrays` and geometry (their kinds, rotations and half extents), and the
#: clouds' `MotionArrays`, each motion's first point (C, 3) and their grids' fields.
SweptObstacles = tuple[
    MotionArrays,
    FloatArray,
    MotionArrays,
    tuple[IntArray, FloatArray, FloatArray],
    tuple[MotionArrays, FloatArray, GridFields],
]


def swept_obstacles(obstacles: Obstacles) -> SweptObstacles:
    """The obstacles as `sweep_obstacles` takes them (`SweptObstacles`)."""
    shapes = obstacles.shape_geometry()
    clouds = obstacles.cloud_motion_arrays()
    return (
        obstacles.motion_arrays(),
        obstacles.at(0.0).radii,
        obstacles.shape_motion_arrays(),
        (shapes.kinds, shapes.rotations, shapes.half_extents),
        (clouds, cloud_references(clouds), obstacles.cloud_grid().as_tuple()),
    )


def first_collision_between(
    chain: Chain,
    obstacles: Obstacles,
    q0: FloatArray,
    q1: FloatArray,
    t0: float,
    t1: float,
    clearance0: float,
) -> tuple[float, FloatArray] | None:
    """Time and joint positions of the first collision on the step (q0, t0) -> (q1, t1), or None.

    Conservative advancement along the step (q moving linearly, each sphere along its
    piecewise-linear path): from a state with clearance c, the next state checked is the one at
    which no point of the arm nor any sphere can have moved c / 2, bounded by the arm's speed
    (`displacement_bound` over the step) plus the largest sphere speed on the current piece of
    the motions, and never past the next vertex of any motion inside the step (so a sphere that
    crosses the arm and stops within the step, or turns, is followed along its whole path). A
    step whose whole motion bound (the arm's plus the longest sphere path within the step) is
    below half its starting clearance is not sampled at all. Every advance covers at least
    `CONTACT` times the arm's size, so a penetration shallower than that can be missed. A step
    that needs more than `MAX_SAMPLES` states is scanned on to its end (`SCAN_SAMPLES` states);
    the first colliding one is the answer, else the state where the advancement stopped counts
    as a contact (never a step passed as clear without proof). The work is `sweep_step`'s (the
    compiled planning loop calls it directly).

    Args:
        clearance0: the smallest clearance at (q0, t0), > 0 (the law's, which sees a cloud
            only near the arm: the clouds' own is measured here and the least one used).
    """
    if not len(obstacles):
        return None
    if obstacles.clouds:
        clouds = obstacles.clouds_at(t0)
        q_start = np.ascontiguousarray(q0, dtype=np.float64)
        cap = max(float(clearance0), 0.0)
        grid = clouds.grid.as_tuple()
        clearance0 = min(
            clearance0, cloud_clearance(chain.arrays(), q_start, grid, clouds.offsets, cap)
        )
    offsets, reach = levers(chain)
    _, t_hit, q_hit = sweep_obstacles(
        chain.arrays(),
        offsets,
        reach,
        swept_obstacles(obstacles),
        np.ascontiguousarray(q0, dtype=np.float64),
        np.ascontiguousarray(q1, dtype=np.float64),
        float(t0),
        float(t1),
        float(clearance0),
    )
    if np.isnan(t_hit):
        return None
    return t_hit, q_hit


@njit(cache=True)
def min_clearance(
    chain: ChainArrays, q: FloatArray, centers: FloatArray, radii: FloatArray
) -> float:
    """The smallest clearance of any collision capsule to any sphere at q (inf if none)."""
    rotations, origins, _ = joint_poses(chain, q)
    starts, ends = body_segments(chain, rotations, origins)
    least = np.inf
    for b in range(starts.shape[0]):
        for j in range(centers.shape[0]):
            d = segment_distance(starts[b], ends[b], centers[j])[1]
            least = min(least, d - radii[j] - chain.body_radii[b])
    return least


@njit(cache=True)
def obstacle_clearance(
    chain: ChainArrays,
    q: FloatArray,
    centers: FloatArray,
    radii: FloatArray,
    shape_centers: FloatArray,
    geometry: tuple[IntArray, FloatArray, FloatArray],
    near: IntArray,
) -> float:
    """`min_clearance` to the spheres and to the shapes ``near`` (indices; ``shape_centers``
    (S, 3) and ``geometry``: the shapes' kinds, rotations and half extents) at q (inf if
    none)."""
    least = min_clearance(chain, q, centers, radii)
    kinds, rotations, halves = geometry
    if near.shape[0] == 0:
        return least
    rotations_q, origins, _ = joint_poses(chain, q)
    starts, ends = body_segments(chain, rotations_q, origins)
    on_shape = np.empty(3)
    for b in range(starts.shape[0]):
        for k in near:
            d = segment_shape(
                kinds[k], starts[b], ends[b], shape_centers[k], rotations[k], halves[k], on_shape
            )[0]
            least = min(least, d - chain.body_radii[b])
    return least


@njit(cache=True)
def _path_length(times: FloatArray, points: FloatArray, t0: float, t1: float) -> float:
    """How far a sphere moving through ``points`` at ``times`` (`motion_position`) travels
    between t0 and t1: the sum of its straight pieces between every vertex inside the span."""
    here = np.empty(3)
    there = np.empty(3)
    motion_position(times, points, t0, here)
    length = 0.0
    for k in range(times.shape[0] + 1):
        t = times[k] if k < times.shape[0] else t1
        if t <= t0:
            continue
        t = min(t, t1)
        motion_position(times, points, t, there)
        length += np.sqrt(np.sum((there - here) ** 2))
        here[:] = there
        if t >= t1:
            break
    return length


@njit(cache=True)
def _sphere_speed(motions: MotionArrays, t: float, t_end: float) -> tuple[float, float]:
    """The largest speed of any sphere from t on, and until when it holds: the first vertex
    time of any motion after t (at most ``t_end``). On that span every sphere moves in a
    straight line at constant speed."""
    times, points, first = motions.times, motions.points, motions.first
    fastest, until = 0.0, t_end
    for j in range(first.shape[0] - 1):
        a, b = first[j], first[j + 1]
        k = last_time_at_or_before(times[a:b], t)
        if k + 1 < b - a:  # a vertex still ahead: the sphere rests or moves until it
            until = min(until, times[a + k + 1])
            if k >= 0:
                moved = np.sqrt(np.sum((points[a + k + 1] - points[a + k]) ** 2))
                fastest = max(fastest, moved / (times[a + k + 1] - times[a + k]))
    return fastest, until


@njit(cache=True)
def sweep_step(
    chain: ChainArrays,
    offsets: FloatArray,
    reach: float,
    motions: MotionArrays,
    radii: FloatArray,
    q0: FloatArray,
    q1: FloatArray,
    t0: float,
    t1: float,
    clearance0: float,
) -> tuple[int, float, FloatArray]:
    """`first_collision_between` over arrays (``offsets`` and ``reach`` from the chain's levers,
    see `displacement_bound`; the spheres' ``motions`` and ``radii``, at least one sphere):
    `sweep_obstacles` without shapes.

    Returns:
        samples: how many intermediate states were checked (0: the step was not sampled).
        t: the first colliding instant found, NaN if none.
        q: the joint positions then (q1 if none).
    """
    no_shapes = MotionArrays(np.empty(0), np.empty((0, 3)), np.zeros(1, dtype=np.int64))
    geometry = (np.empty(0, dtype=np.int64), np.empty((0, 3, 3)), np.empty((0, 3)))
    no_grid = (
        np.empty((0, 3)),
        np.zeros(1, dtype=np.int64),
        np.empty(0, dtype=np.int64),
        np.zeros(1, dtype=np.int64),
        np.empty((0, 3)),
        np.empty(0),
        np.empty((0, 3), dtype=np.int64),
        np.empty(0),
        np.empty(0, dtype=np.uint8),
        np.empty(0, dtype=np.int64),
        np.empty(0, dtype=np.int64),
        np.empty(0, dtype=np.int64),
    )
    no_clouds = (no_shapes, np.empty((0, 3)), no_grid)
    return sweep_obstacles(
        chain,
        offsets,
        reach,
        (motions, radii, no_shapes, geometry, no_clouds),
        q0,
        q1,
        t0,
        t1,
        clearance0,
    )


@njit(cache=True)
def _longest_path(motions: MotionArrays, t0: float, t1: float) -> float:
    """The farthest any of the motions travels along its path between t0 and t1."""
    longest = 0.0
    for j in range(motions.first.shape[0] - 1):
        a, b = motions.first[j], motions.first[j + 1]
        longest = max(longest, _path_length(motions.times[a:b], motions.points[a:b], t0, t1))
    return longest


@njit(cache=True)
def _obstacle_speed(
    motions: MotionArrays,
    shape_motions: MotionArrays,
    cloud_motions: MotionArrays,
    t: float,
    t_end: float,
) -> tuple[float, float]:
    """`_sphere_speed` over the spheres, the shapes and the clouds at once: the largest speed of
    any from t on, and until when it holds."""
    fastest, until = _sphere_speed(motions, t, t_end)
    if shape_motions.first.shape[0] > 1:
        speed, end = _sphere_speed(shape_motions, t, t_end)
        fastest, until = max(fastest, speed), min(until, end)
    if cloud_motions.first.shape[0] > 1:
        speed, end = _sphere_speed(cloud_motions, t, t_end)
        fastest, until = max(fastest, speed), min(until, end)
    return fastest, until


@njit(cache=True)
def sweep_obstacles(
    chain: ChainArrays,
    offsets: FloatArray,
    reach: float,
    obstacles: SweptObstacles,
    q0: FloatArray,
    q1: FloatArray,
    t0: float,
    t1: float,
    clearance0: float,
) -> tuple[int, float, FloatArray]:
    """`sweep_step` over the spheres, the shapes and the point clouds (``obstacles``,
    `SweptObstacles`; a shape moves without turning, so no point of it moves faster than its
    centre; each cloud's clearance is its nearest point's through the grid, looked for within
    twice the step's motion bound: a lower bound of the clearance where none is nearer).
    ``clearance0`` must not exceed the true clearance at (q0, t0). Returns as `sweep_step`."""
    motions, radii, shape_motions, geometry, clouds = obstacles
    s = radii.shape[0]
    n_shapes = geometry[0].shape[0]
    cloud_motions, references, grid = clouds
    n_clouds = references.shape[0]
    # where every obstacle is at a sample: the spheres' centres and velocities, the shapes',
    # the clouds' offsets and velocities
    buffers = (
        np.empty((s, 3)),
        np.empty((s, 3)),
        np.empty((n_shapes, 3)),
        np.empty((n_shapes, 3)),
        np.empty((n_clouds, 3)),
        np.empty((n_clouds, 3)),
    )
    # the farthest any obstacle travels along its path within the step
    longest = max(_longest_path(motions, t0, t1), _longest_path(shape_motions, t0, t1))
    if n_clouds > 0:
        longest = max(longest, _longest_path(cloud_motions, t0, t1))
    arm = _displacement_bound(chain.joint_types, offsets, reach, q0, q1)
    if arm + longest < 0.5 * clearance0:
        return 0, np.nan, q1
    near = _near_shapes(chain, q0, t0, t1, arm, shape_motions, geometry)
    cap = 2.0 * (arm + longest)
    scene = (motions, radii, shape_motions, geometry, near, (cloud_motions, references, grid, cap))
    arm_speed = arm / (t1 - t0)
    contact = CONTACT * (reach + np.sum(offsets))
    t, clearance = t0, clearance0
    q = np.empty_like(q0)
    for sample in range(MAX_SAMPLES):
        sphere_speed, until = _obstacle_speed(motions, shape_motions, cloud_motions, t, t1)
        speed = arm_speed + sphere_speed
        advance = max(0.5 * clearance, contact) / speed if speed > 0 else np.inf
        t = min(t + advance, until)
        f = (t - t0) / (t1 - t0)
        for i in range(q.shape[0]):
            q[i] = q1[i] if t >= t1 else (1 - f) * q0[i] + f * q1[i]
        clearance = _clearance_at(chain, q, t, scene, buffers)
        if clearance < 0:
            return sample + 1, t, q
        if t >= t1:
            return sample + 1, np.nan, q1
    # not certified to the end: the rest of the step at evenly spaced states, then the state
    # where the advancement stopped counts as a contact if none of them collides
    stopped, q_stopped = t, q.copy()
    for k in range(1, SCAN_SAMPLES + 1):
        f = (stopped - t0) / (t1 - t0) + k * (1.0 - (stopped - t0) / (t1 - t0)) / SCAN_SAMPLES
        t = (1 - f) * t0 + f * t1
        for i in range(q.shape[0]):
            q[i] = (1 - f) * q0[i] + f * q1[i]
        if _clearance_at(chain, q, t, scene, buffers) < 0:
            return MAX_SAMPLES + k, t, q
    return MAX_SAMPLES + SCAN_SAMPLES, stopped, q_stopped


@njit(cache=True)
def _clearance_at(
    chain: ChainArrays,
    q: FloatArray,
    t: float,
    scene: tuple[
        MotionArrays,
        FloatArray,
        MotionArrays,
        tuple[IntArray, FloatArray, FloatArray],
        IntArray,
        tuple[MotionArrays, FloatArray, GridFields, float],
    ],
    buffers: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
) -> float:
    """The least clearance at (q, t) to the spheres, the shapes ``near`` and the clouds
    (``scene``: the spheres' motions and radii, the shapes' motions, geometry and the indices of
    those near, the clouds' motions, first points, grids and the cap of `cloud_clearance`), the
    obstacles first moved to time t into ``buffers`` (the spheres' centres and velocities, the
    shapes', the clouds' offsets and velocities)."""
    motions, radii, shape_motions, geometry, near, clouds = scene
    centers, velocities, shape_centers, shape_velocities, cloud_offsets, cloud_velocities = buffers
    spheres_at(motions.times, motions.points, motions.first, t, centers, velocities)
    if near.shape[0] == 0:
        least = min_clearance(chain, q, centers, radii)
    else:
        times, points, first = shape_motions
        spheres_at(times, points, first, t, shape_centers, shape_velocities)
        least = obstacle_clearance(chain, q, centers, radii, shape_centers, geometry, near)
    cloud_motions, references, grid, cap = clouds
    if references.shape[0] == 0:
        return least
    times, points, first = cloud_motions
    spheres_at(times, points, first, t, cloud_offsets, cloud_velocities)
    for c in range(references.shape[0]):
        for r in range(3):
            cloud_offsets[c, r] -= references[c, r]
    return min(least, cloud_clearance(chain, q, grid, cloud_offsets, max(min(least, cap), 0.0)))


@njit(cache=True)
def _near_shapes(
    chain: ChainArrays,
    q0: FloatArray,
    t0: float,
    t1: float,
    arm: float,
    shape_motions: MotionArrays,
    geometry: tuple[IntArray, FloatArray, FloatArray],
) -> IntArray:
    """The shapes that can touch the arm on the step (the sweep's broad phase, as
    `nearby_spheres`): those whose clearance at (q0, t0) is at most the arm's displacement bound
    ``arm`` plus the length of the shape's own path within the step; indices, shape (S',)."""
    kinds, rotations, halves = geometry
    n_shapes = kinds.shape[0]
    if n_shapes == 0:
        return np.empty(0, dtype=np.int64)
    times, points, first = shape_motions
    centers = np.empty((n_shapes, 3))
    velocities = np.empty((n_shapes, 3))
    spheres_at(times, points, first, t0, centers, velocities)
    rotations_q, origins, _ = joint_poses(chain, q0)
    starts, ends = body_segments(chain, rotations_q, origins)
    on_shape = np.empty(3)
    keep = np.empty(n_shapes, dtype=np.int64)
    count = 0
    for k in range(n_shapes):
        travel = _path_length(
            times[first[k] : first[k + 1]], points[first[k] : first[k + 1]], t0, t1
        )
        for b in range(starts.shape[0]):
            d = segment_shape(
                kinds[k], starts[b], ends[b], centers[k], rotations[k], halves[k], on_shape
            )[0]
            if d - chain.body_radii[b] <= arm + travel:
                keep[count] = k
                count += 1
                break
    return keep[:count]


@njit(cache=True)
def nearby_spheres(
    chain: ChainArrays,
    offsets: FloatArray,
    reach: float,
    motions: MotionArrays,
    radii: FloatArray,
    q0: FloatArray,
    q1: FloatArray,
    t0: float,
    t1: float,
) -> tuple[MotionArrays, FloatArray, float]:
    """The spheres that can touch the arm on the step (q0, t0) -> (q1, t1) (the sweep's broad
    phase): those whose clearance at the start is at most the arm's `displacement_bound` plus
    the length of the sphere's own path within the step; no other can close the gap.

    Returns:
        motions, radii: those spheres' (`MotionArrays`, shape (s',)), to give `sweep_step`.
        clearance: the smallest of their clearances at the start (inf if none).
    """
    rotations, origins, _ = joint_poses(chain, q0)
    starts, ends = body_segments(chain, rotations, origins)
    arm = _displacement_bound(chain.joint_types, offsets, reach, q0, q1)
    s = radii.shape[0]
    center = np.empty(3)
    keep = np.zeros(s, dtype=np.bool_)
    least = np.full(s, np.inf)
    rows = 0
    for j in range(s):
        a, b = motions.first[j], motions.first[j + 1]
        motion_position(motions.times[a:b], motions.points[a:b], t0, center)
        for k in range(starts.shape[0]):
            d = segment_distance(starts[k], ends[k], center)[1]
            least[j] = min(least[j], d - radii[j] - chain.body_radii[k])
        travel = _path_length(motions.times[a:b], motions.points[a:b], t0, t1)
        keep[j] = least[j] <= arm + travel
        rows += (b - a) if keep[j] else 0
    count = int(keep.sum())
    times = np.empty(rows)
    points = np.empty((rows, 3))
    first = np.zeros(count + 1, dtype=np.int64)
    kept_radii = np.empty(count)
    clearance = np.inf
    i = 0
    for j in range(s):
        if keep[j]:
            a, b = motions.first[j], motions.first[j + 1]
            first[i + 1] = first[i] + b - a
            times[first[i] : first[i + 1]] = motions.times[a:b]
            points[first[i] : first[i + 1]] = motions.points[a:b]
            kept_radii[i] = radii[j]
            clearance = min(clearance, least[j])
            i += 1
    return MotionArrays(times, points, first), kept_radii, clearance


def displacement_bound(chain: Chain, q0: FloatArray, q1: FloatArray) -> float:
    """Upper bound on how far any point of the arm travels while q moves linearly from q0 to q1.

    A point's speed is at most sum_j |qd_j| r_j, with r_j its distance from a revolute joint j
    (at most the lengths of the fixed offsets beyond j plus the extension of prismatic joints
    beyond j, plus the farthest capsule end or the tip from its link's frame) and r_j = 1 for a
    prismatic joint; integrated over the step with |dq_j| fixed.
    """
    offsets, reach = levers(chain)
    return _displacement_bound(
        chain.joint_types,
        offsets,
        reach,
        np.ascontiguousarray(q0, dtype=np.float64),
        np.ascontiguousarray(q1, dtype=np.float64),
    )


@njit(cache=True)
def _displacement_bound(
    joint_types: IntArray, offsets: FloatArray, reach: float, q0: FloatArray, q1: FloatArray
) -> float:
    """`displacement_bound` over the chain's joint types and `levers`."""
    travel = joint_travel(joint_types, offsets, reach, q0, q1)
    total = 0.0
    for j in range(travel.shape[0]):
        total += travel[j]
    return total


@njit(cache=True)
def joint_travel(
    joint_types: IntArray, offsets: FloatArray, reach: float, q0: FloatArray, q1: FloatArray
) -> FloatArray:
    """Each joint's share of `displacement_bound`, shape (n,): how far joint j's motion alone
    can carry any point beyond it (|dq_j| times its lever, or |dq_j| for a prismatic joint)."""
    n = q0.shape[0]
    travel = np.empty(n)
    beyond = 0.0  # fixed offsets and prismatic extensions of the joints after j
    for j in range(n - 1, -1, -1):
        dq = abs(q1[j] - q0[j])
        if joint_types[j] == PRISMATIC:
            travel[j] = dq
            extension = max(abs(q0[j]), abs(q1[j]))
        else:
            travel[j] = dq * (beyond + reach)
            extension = 0.0
        beyond += offsets[j] + extension
    return travel


#: Per chain (dropped with it): the fixed offsets' lengths, shape (n,), and the tip's reach.
_LEVERS: weakref.WeakKeyDictionary[Chain, tuple[FloatArray, float]] = weakref.WeakKeyDictionary()


def levers(chain: Chain) -> tuple[FloatArray, float]:
    """The chain's levers for `displacement_bound` (built once per chain): the length of each
    joint's fixed offset from the previous frame, shape (n,), and the farthest a capsule end or
    the tip lies from the origin of the link carrying it."""
    if chain not in _LEVERS:
        bodies = chain.collision
        reach = max(
            np.linalg.norm(chain.T_last_tip[:3, 3]),
            np.linalg.norm(bodies.starts, axis=1).max(initial=0.0),
            np.linalg.norm(bodies.ends, axis=1).max(initial=0.0),
        )
        offsets = np.linalg.norm(chain.T_parent_joint[:, :3, 3], axis=1)
        offsets.setflags(write=False)
        _LEVERS[chain] = (offsets, float(reach))
    return _LEVERS[chain]
