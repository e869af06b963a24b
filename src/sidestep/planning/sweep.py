"""Collision checks between two recorded steps (no tunnelling through a sphere within one step)."""

from __future__ import annotations

import weakref

import numpy as np
from numba import njit

from sidestep.geometry.distance import link_point_distances, segment_distance
from sidestep.geometry.obstacles import MotionArrays, Obstacles, spheres_at
from sidestep.robots.chain import PRISMATIC, Chain, ChainArrays, FloatArray, IntArray
from sidestep.robots.kinematics import body_segments, joint_poses

#: At most this many intermediate states are checked per step (and at least 1 / this of a step
#: is advanced each time).
MAX_SAMPLES = 256


def capsule_segments(chain: Chain, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """World end points of the chain's collision capsules at q, each shape (k, 3)."""
    arrays = chain.arrays()
    rotations, origins, _ = joint_poses(arrays, np.asarray(q, dtype=float))
    return body_segments(arrays, rotations, origins)


def clearances(chain: Chain, q: FloatArray, obstacles: Obstacles, t: float) -> FloatArray:
    """Clearance of every collision capsule to every sphere at q and time t, shape (k, s);
    capsule b is carried by link ``chain.collision.links[b]``."""
    spheres = obstacles.at(t)
    starts, ends = capsule_segments(chain, q)
    distances = link_point_distances(starts, ends, spheres.centers)
    return distances - spheres.radii[None, :] - chain.collision.radii[:, None]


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

    Conservative advancement along the step (q and the spheres moving linearly): from a state
    with clearance c, the next state checked is the one at which no point of the arm nor any
    sphere can have moved c / 2 (bounds: `displacement_bound` for the arm, the largest sphere
    displacement for the spheres). A step whose whole motion bound is below half its starting
    clearance is not sampled at all. At most `MAX_SAMPLES` states are checked, each advancing at
    least 1 / `MAX_SAMPLES` of the step, so a graze shallower than that resolution can be missed.
    The work is `sweep_step`'s (the compiled planning loop calls it directly).

    Args:
        clearance0: the smallest clearance at (q0, t0), > 0.
    """
    if not len(obstacles):
        return None
    offsets, reach = levers(chain)
    _, t_hit, q_hit = sweep_step(
        chain.arrays(),
        offsets,
        reach,
        obstacles.motion_arrays(),
        obstacles.at(t0).radii,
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
    see `displacement_bound`; the spheres' ``motions`` and ``radii``, at least one sphere).

    Returns:
        samples: how many intermediate states were checked (0: the step was not sampled).
        t: the first colliding instant found, NaN if none.
        q: the joint positions then (q1 if none).
    """
    s = radii.shape[0]
    centers0 = np.empty((s, 3))
    centers1 = np.empty((s, 3))
    velocities = np.empty((s, 3))
    spheres_at(motions.times, motions.points, motions.first, t0, centers0, velocities)
    spheres_at(motions.times, motions.points, motions.first, t1, centers1, velocities)
    largest = 0.0
    for j in range(s):
        moved = 0.0
        for r in range(3):
            moved += (centers1[j, r] - centers0[j, r]) ** 2
        largest = max(largest, np.sqrt(moved))
    motion = _displacement_bound(chain.joint_types, offsets, reach, q0, q1) + largest
    if motion < 0.5 * clearance0:
        return 0, np.nan, q1
    f, clearance = 0.0, clearance0
    q = np.empty_like(q0)
    for sample in range(MAX_SAMPLES):
        f = min(1.0, f + max(0.5 * clearance / motion, 1.0 / MAX_SAMPLES))
        t = (1 - f) * t0 + f * t1
        for i in range(q.shape[0]):
            q[i] = (1 - f) * q0[i] + f * q1[i]
        spheres_at(motions.times, motions.points, motions.first, t, centers0, velocities)
        clearance = min_clearance(chain, q, centers0, radii)
        if clearance < 0:
            return sample + 1, t, q
        if f >= 1.0:
            return sample + 1, np.nan, q1
    return MAX_SAMPLES, np.nan, q1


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
    total = 0.0
    for j in range(n):
        total += travel[j]
    return total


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
