"""Collision checks between two recorded steps (no tunnelling through a sphere within one step)."""

from __future__ import annotations

import numpy as np

from sidestep.geometry.distance import link_point_distances
from sidestep.geometry.obstacles import Obstacles
from sidestep.robots.chain import Chain, FloatArray
from sidestep.robots.kinematics import joint_frames, link_ends

#: At most this many intermediate states are checked per step (and at least 1 / this of a step
#: is advanced each time).
MAX_SAMPLES = 256


def _segments(chain: Chain, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    arrays = chain.arrays()
    origins, axes = joint_frames(arrays, q)
    return origins[:-1], link_ends(arrays.joint_types, origins, axes, q)


def clearances(chain: Chain, q: FloatArray, obstacles: Obstacles, t: float) -> FloatArray:
    """Clearance of every link to every sphere at q and time t, shape (n, s)."""
    spheres = obstacles.at(t)
    starts, ends = _segments(chain, q)
    distances = link_point_distances(starts, ends, spheres.centers)
    return distances - spheres.radii[None, :] - chain.link_radii[:, None]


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
    with clearance c, the next state checked is the one at which no link end nor sphere can have
    moved more than c / 2 (the bound is the largest link-end displacement plus the largest sphere
    displacement over the step, taken as uniform along it). A step that moves less than its
    starting clearance is not sampled at all.

    Args:
        clearance0: the smallest clearance at (q0, t0), > 0.
    """
    if not len(obstacles):
        return None
    starts0, ends0 = _segments(chain, q0)
    starts1, ends1 = _segments(chain, q1)
    arm_motion = float(
        max(
            np.linalg.norm(starts1 - starts0, axis=1).max(),
            np.linalg.norm(ends1 - ends0, axis=1).max(),
        )
    )
    centers0, centers1 = obstacles.at(t0).centers, obstacles.at(t1).centers
    motion = arm_motion + float(np.linalg.norm(centers1 - centers0, axis=1).max())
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
