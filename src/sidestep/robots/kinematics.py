"""Forward kinematics and point Jacobians (numba kernels over `ChainArrays`).

All positions are in the base frame, in the chain's length unit; angles are radians.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.robots.chain import PRISMATIC, ChainArrays, FloatArray, IntArray


@njit(cache=True)
def _axis_rotation(axis: FloatArray, angle: float) -> FloatArray:
    """Rotation matrix, shape (3, 3), of ``angle`` rad about the unit ``axis`` (Rodrigues)."""
    x, y, z = axis[0], axis[1], axis[2]
    c = np.cos(angle)
    s = np.sin(angle)
    v = 1.0 - c
    R = np.empty((3, 3))
    R[0, 0] = c + x * x * v
    R[0, 1] = x * y * v - z * s
    R[0, 2] = x * z * v + y * s
    R[1, 0] = y * x * v + z * s
    R[1, 1] = c + y * y * v
    R[1, 2] = y * z * v - x * s
    R[2, 0] = z * x * v - y * s
    R[2, 1] = z * y * v + x * s
    R[2, 2] = c + z * z * v
    return R


@njit(cache=True)
def _apply(R: FloatArray, p: FloatArray, T: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Compose the pose (R, p) with the homogeneous transform T, shape (4, 4): (R, p) * T."""
    R_new = np.empty((3, 3))
    p_new = np.empty(3)
    for i in range(3):
        p_new[i] = p[i]
        for j in range(3):
            R_new[i, j] = R[i, 0] * T[0, j] + R[i, 1] * T[1, j] + R[i, 2] * T[2, j]
            p_new[i] += R[i, j] * T[j, 3]
    return R_new, p_new


@njit(cache=True)
def joint_poses(chain: ChainArrays, q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """World pose of every moved joint frame (the frame that carries link i), and the tip.

    Args:
        chain: the chain's arrays.
        q: joint positions, shape (n,).

    Returns:
        rotations: shape (n + 1, 3, 3); row i < n is joint i's frame after its own motion, row n
            the tip frame.
        origins: shape (n + 1, 3), the same frames' origins (for a prismatic joint the link it
            carries slides with it, as in URDF).
        axes: shape (n, 3); joint i's unit axis in the base frame.
    """
    n = q.shape[0]
    rotations = np.empty((n + 1, 3, 3))
    origins = np.empty((n + 1, 3))
    axes = np.empty((n, 3))
    R = np.eye(3)
    p = np.zeros(3)
    for i in range(n):
        R, p = _apply(R, p, chain.T_parent_joint[i])
        axis = chain.joint_axes[i]
        axes[i] = R @ axis
        if chain.joint_types[i] == PRISMATIC:
            p = p + axes[i] * q[i]
        else:
            R = R @ _axis_rotation(axis, q[i])
        rotations[i] = R
        origins[i] = p
    R, p = _apply(R, p, chain.T_last_tip)
    rotations[n] = R
    origins[n] = p
    return rotations, origins, axes


@njit(cache=True)
def joint_frames(chain: ChainArrays, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Joint origins, shape (n + 1, 3) (row n the tip), and world joint axes, shape (n, 3); see
    `joint_poses`."""
    _, origins, axes = joint_poses(chain, q)
    return origins, axes


@njit(cache=True)
def body_segments(
    chain: ChainArrays, rotations: FloatArray, origins: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """World end points of every collision capsule, each shape (k, 3), from `joint_poses`."""
    k = chain.body_links.shape[0]
    starts = np.empty((k, 3))
    ends = np.empty((k, 3))
    for b in range(k):
        link = chain.body_links[b]
        R = rotations[link]
        starts[b] = origins[link] + R @ chain.body_starts[b]
        ends[b] = origins[link] + R @ chain.body_ends[b]
    return starts, ends


@njit(cache=True)
def point_jacobian(
    joint_types: IntArray, origins: FloatArray, axes: FloatArray, link: int, point: FloatArray
) -> FloatArray:
    """Jacobian of a point fixed to a link, shape (3, n).

    Column j <= link is ``axes[j] x (point - origins[j])`` for a revolute joint and ``axes[j]``
    for a prismatic one; columns of joints beyond the link are zero (METHOD.md section 3).

    Args:
        joint_types: shape (n,).
        origins, axes: from `joint_frames`.
        link: index of the link carrying the point.
        point: the point in the base frame, shape (3,).
    """
    n = axes.shape[0]
    J = np.zeros((3, n))
    for j in range(link + 1):
        a = axes[j]
        if joint_types[j] == PRISMATIC:
            J[0, j] = a[0]
            J[1, j] = a[1]
            J[2, j] = a[2]
        else:
            r0 = point[0] - origins[j, 0]
            r1 = point[1] - origins[j, 1]
            r2 = point[2] - origins[j, 2]
            J[0, j] = a[1] * r2 - a[2] * r1
            J[1, j] = a[2] * r0 - a[0] * r2
            J[2, j] = a[0] * r1 - a[1] * r0
    return J


@njit(cache=True)
def tip_jacobian(chain: ChainArrays, origins: FloatArray, axes: FloatArray) -> FloatArray:
    """Task Jacobian of the tip, shape (m, n): the chain's task rows of the tip's 6-D Jacobian
    (linear velocity rows 0-2, then angular velocity rows 3-5, both in the base frame)."""
    n = axes.shape[0]
    J3 = point_jacobian(chain.joint_types, origins, axes, n - 1, origins[n])
    m = chain.task_rows.shape[0]
    J = np.zeros((m, n))
    for r in range(m):
        row = chain.task_rows[r]
        if row < 3:
            J[r] = J3[row]
        else:
            for j in range(n):
                if chain.joint_types[j] != PRISMATIC:
                    J[r, j] = axes[j, row - 3]
    return J
