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
def joint_frames(chain: ChainArrays, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Joint origins and world joint axes.

    Args:
        chain: the chain's arrays.
        q: joint positions, shape (n,).

    Returns:
        origins: shape (n + 1, 3); row i < n is the origin of joint i's frame after its own
            motion (for a prismatic joint the link it carries slides with it, as in URDF), row n
            is the tip.
        axes: shape (n, 3); joint i's unit axis in the base frame.
    """
    n = q.shape[0]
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
        origins[i] = p
    R, p = _apply(R, p, chain.T_last_tip)
    origins[n] = p
    return origins, axes


@njit(cache=True)
def link_ends(
    joint_types: IntArray, origins: FloatArray, axes: FloatArray, q: FloatArray
) -> FloatArray:
    """End of every link segment, shape (n, 3); link i runs from ``origins[i]`` to ``ends[i]``.

    A link rides rigidly with its joint's frame, so it ends where the next joint sits *before*
    that joint's own motion: for a revolute joint that is its origin, for a prismatic one its
    origin less the slide (the travel between the two is the slide itself, not a link). The last
    link ends at the tip.
    """
    n = axes.shape[0]
    ends = np.empty((n, 3))
    for i in range(n - 1):
        ends[i] = origins[i + 1]
        if joint_types[i + 1] == PRISMATIC:
            ends[i] = ends[i] - axes[i + 1] * q[i + 1]
    ends[n - 1] = origins[n]
    return ends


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
    """Task Jacobian of the tip position, shape (m, n): the chain's task rows of the 3-D one."""
    n = axes.shape[0]
    J3 = point_jacobian(chain.joint_types, origins, axes, n - 1, origins[n])
    m = chain.task_rows.shape[0]
    J = np.empty((m, n))
    for r in range(m):
        J[r] = J3[chain.task_rows[r]]
    return J
