"""Forward kinematics and point Jacobians (numba kernels over `ChainArrays`).

All positions are in the base frame, in the chain's length unit; angles are radians.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray, IntArray
from sidestep.robots.chain import PRISMATIC, ChainArrays


@njit(cache=True)
def _place(
    R_out: FloatArray, p_out: FloatArray, R: FloatArray, p: FloatArray, T: FloatArray
) -> None:
    """Write the pose (R, p) * T into R_out (3, 3) and p_out (3,); T is homogeneous, (4, 4)."""
    for i in range(3):
        p_out[i] = p[i] + R[i, 0] * T[0, 3] + R[i, 1] * T[1, 3] + R[i, 2] * T[2, 3]
        for j in range(3):
            R_out[i, j] = R[i, 0] * T[0, j] + R[i, 1] * T[1, j] + R[i, 2] * T[2, j]


@njit(cache=True)
def _rotate_about(R: FloatArray, axis: FloatArray, angle: float) -> None:
    """R <- R Rot(axis, angle) in place (Rodrigues; ``axis`` a unit vector of R's frame)."""
    x, y, z = axis[0], axis[1], axis[2]
    c = np.cos(angle)
    s = np.sin(angle)
    v = 1.0 - c
    r00, r01, r02 = c + x * x * v, x * y * v - z * s, x * z * v + y * s
    r10, r11, r12 = y * x * v + z * s, c + y * y * v, y * z * v - x * s
    r20, r21, r22 = z * x * v - y * s, z * y * v + x * s, c + z * z * v
    for i in range(3):
        a, b, d = R[i, 0], R[i, 1], R[i, 2]
        R[i, 0] = a * r00 + b * r10 + d * r20
        R[i, 1] = a * r01 + b * r11 + d * r21
        R[i, 2] = a * r02 + b * r12 + d * r22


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
    joint_poses_into(chain, q, rotations, origins, axes)
    return rotations, origins, axes


@njit(cache=True)
def joint_poses_into(
    chain: ChainArrays, q: FloatArray, rotations: FloatArray, origins: FloatArray, axes: FloatArray
) -> None:
    """`joint_poses` written into ``rotations`` (n + 1, 3, 3), ``origins`` (n + 1, 3) and
    ``axes`` (n, 3), allocating nothing (n >= 1 joints)."""
    n = q.shape[0]
    # the base frame (identity, at the origin) waits in the tip's rows until the tip is placed
    for r in range(3):
        origins[n, r] = 0.0
        for c in range(3):
            rotations[n, r, c] = 1.0 if r == c else 0.0
    parent = n
    for i in range(n):
        _place(
            rotations[i], origins[i], rotations[parent], origins[parent], chain.T_parent_joint[i]
        )
        parent = i
        R = rotations[i]
        p = origins[i]
        axis = chain.joint_axes[i]
        for r in range(3):
            axes[i, r] = R[r, 0] * axis[0] + R[r, 1] * axis[1] + R[r, 2] * axis[2]
        if chain.joint_types[i] == PRISMATIC:
            for r in range(3):
                p[r] += axes[i, r] * q[i]
        else:
            _rotate_about(R, axis, q[i])
    _place(rotations[n], origins[n], rotations[n - 1], origins[n - 1], chain.T_last_tip)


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
    body_segments_into(chain, rotations, origins, starts, ends)
    return starts, ends


@njit(cache=True)
def body_segments_into(
    chain: ChainArrays,
    rotations: FloatArray,
    origins: FloatArray,
    starts: FloatArray,
    ends: FloatArray,
) -> None:
    """`body_segments` written into ``starts`` and ``ends``, shape (k, 3) each."""
    for b in range(chain.body_links.shape[0]):
        link = chain.body_links[b]
        R = rotations[link]
        a = chain.body_starts[b]
        e = chain.body_ends[b]
        for r in range(3):
            o = origins[link, r]
            starts[b, r] = o + R[r, 0] * a[0] + R[r, 1] * a[1] + R[r, 2] * a[2]
            ends[b, r] = o + R[r, 0] * e[0] + R[r, 1] * e[1] + R[r, 2] * e[2]


@njit(cache=True)
def _column(
    joint_types: IntArray, origins: FloatArray, axes: FloatArray, j: int, point: FloatArray
) -> tuple[float, float, float]:
    """Joint j's column of a point's Jacobian: ``axes[j] x (point - origins[j])`` for a revolute
    joint, ``axes[j]`` for a prismatic one (METHOD.md section 3)."""
    a0, a1, a2 = axes[j, 0], axes[j, 1], axes[j, 2]
    if joint_types[j] == PRISMATIC:
        return a0, a1, a2
    r0 = point[0] - origins[j, 0]
    r1 = point[1] - origins[j, 1]
    r2 = point[2] - origins[j, 2]
    return a1 * r2 - a2 * r1, a2 * r0 - a0 * r2, a0 * r1 - a1 * r0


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
        J[0, j], J[1, j], J[2, j] = _column(joint_types, origins, axes, j, point)
    return J


@njit(cache=True)
def distance_gradient(
    joint_types: IntArray,
    origins: FloatArray,
    axes: FloatArray,
    link: int,
    point: FloatArray,
    normal: FloatArray,
    out: FloatArray,
) -> None:
    """Write n^T J(point) into ``out``, shape (n,): the rate of a distance along the unit
    ``normal`` (3,) measured at a point fixed to ``link`` (eq 12's J_d, without forming J; the
    columns are `point_jacobian`'s)."""
    for j in range(axes.shape[0]):
        if j > link:
            out[j] = 0.0
            continue
        c0, c1, c2 = _column(joint_types, origins, axes, j, point)
        out[j] = normal[0] * c0 + normal[1] * c1 + normal[2] * c2


@njit(cache=True)
def tip_jacobian(chain: ChainArrays, origins: FloatArray, axes: FloatArray) -> FloatArray:
    """Task Jacobian of the tip, shape (m, n): the chain's task rows of the tip's 6-D Jacobian
    (linear velocity rows 0-2, then angular velocity rows 3-5, both in the base frame)."""
    n = axes.shape[0]
    m = chain.task_rows.shape[0]
    J = np.zeros((m, n))
    for j in range(n):
        column = _column(chain.joint_types, origins, axes, j, origins[n])  # linear, 3 rows
        for r in range(m):
            row = chain.task_rows[r]
            if row < 3:
                J[r, j] = column[row]
            elif chain.joint_types[j] != PRISMATIC:
                J[r, j] = axes[j, row - 3]
    return J


@njit(cache=True)
def scaled_tip_jacobian(
    chain: ChainArrays, origins: FloatArray, axes: FloatArray, scales: FloatArray
) -> FloatArray:
    """`tip_jacobian` in a joint metric, shape (m, n): column j times ``scales[j]``, the Jacobian
    of the tip in u = q / scales (`sidestep.control.law.LawParams.joint_scales`)."""
    J = tip_jacobian(chain, origins, axes)
    for r in range(J.shape[0]):
        for i in range(scales.shape[0]):
            J[r, i] *= scales[i]
    return J
