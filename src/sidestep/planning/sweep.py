"""Collision checks between two recorded steps (no tunnelling through a sphere within one step)."""

from __future__ import annotations

import weakref

import numpy as np

from sidestep.geometry.distance import link_point_distances
from sidestep.geometry.obstacles import Obstacles
from sidestep.robots.chain import PRISMATIC, Chain, FloatArray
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

    Args:
        clearance0: the smallest clearance at (q0, t0), > 0.
    """
    if not len(obstacles):
        return None
    centers0, centers1 = obstacles.at(t0).centers, obstacles.at(t1).centers
    motion = displacement_bound(chain, q0, q1) + float(
        np.linalg.norm(centers1 - centers0, axis=1).max()
    )
    if motion < 0.5 * clearance0:
        return None
    f, clearance = 0.0, clearance0
    for _ in range(MAX_SAMPLES):
        f = min(1.0, f + max(0.5 * clearance / motion, 1.0 / MAX_SAMPLES))
        t = (1 - f) * t0 + f * t1
        q = (1 - f) * q0 + f * q1
        clearance = float(clearances(chain, q, obstacles, t).min())
        if clearance < 0:
            return float(t), q
        if f >= 1.0:
            break
    return None


def displacement_bound(chain: Chain, q0: FloatArray, q1: FloatArray) -> float:
    """Upper bound on how far any point of the arm travels while q moves linearly from q0 to q1.

    A point's speed is at most sum_j |qd_j| r_j, with r_j its distance from a revolute joint j
    (at most the lengths of the fixed offsets beyond j plus the extension of prismatic joints
    beyond j, plus the farthest capsule end or the tip from its link's frame) and r_j = 1 for a
    prismatic joint; integrated over the step with |dq_j| fixed.
    """
    dq = np.abs(np.asarray(q1) - np.asarray(q0))
    prismatic = chain.joint_types == PRISMATIC
    extension = np.where(prismatic, np.maximum(np.abs(q0), np.abs(q1)), 0.0)
    # reach beyond joint j: the fixed offsets and slides of the joints after it, then the tip
    offsets, reach = _levers(chain)
    beyond = np.cumsum((offsets + extension)[::-1])[::-1]
    levers = np.append(beyond[1:], 0.0) + reach
    return float(np.sum(np.where(prismatic, dq, dq * levers)))


#: Per chain (dropped with it): the fixed offsets' lengths, shape (n,), and the tip's reach.
_LEVERS: weakref.WeakKeyDictionary[Chain, tuple[FloatArray, float]] = weakref.WeakKeyDictionary()


def _levers(chain: Chain) -> tuple[FloatArray, float]:
    """Length of each joint's fixed offset from the previous frame, shape (n,), and the farthest
    a capsule end or the tip lies from the origin of the link carrying it."""
    if chain not in _LEVERS:
        bodies = chain.collision
        reach = max(
            np.linalg.norm(chain.T_last_tip[:3, 3]),
            np.linalg.norm(bodies.starts, axis=1).max(initial=0.0),
            np.linalg.norm(bodies.ends, axis=1).max(initial=0.0),
        )
        _LEVERS[chain] = (np.linalg.norm(chain.T_parent_joint[:, :3, 3], axis=1), float(reach))
    return _LEVERS[chain]
