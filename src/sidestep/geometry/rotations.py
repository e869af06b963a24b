"""Unit quaternions as numba kernels: the orientation maths of a full-pose path.

A quaternion is a plain 4-tuple of floats (x, y, z, w), SciPy's order, so the kernels allocate
nothing; it stands for the rotation matrix `to_matrix` writes. Rotation vectors are 3-tuples
(axis times angle, rad). `slerp` interpolates as SciPy's ``Slerp`` does between two rotations (the
shorter way round); tests/test_rotations.py checks every kernel against
``scipy.spatial.transform.Rotation``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray

Quaternion = tuple[float, float, float, float]
RotationVector = tuple[float, float, float]

#: Below this angle (rad) the rotation vector's scale factors are their Taylor series: the closed
#: forms divide by a vanishing sine.
SMALL_ANGLE = 1e-3


@njit(cache=True)
def from_matrix(R: FloatArray) -> Quaternion:
    """The unit quaternion of a rotation matrix R (3, 3), from its largest component (of
    w, x, y, z), so that no small number is divided by (Shepperd's method)."""
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    if trace >= R[0, 0] and trace >= R[1, 1] and trace >= R[2, 2]:
        x, y, z, w = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1], 1.0 + trace
    elif R[0, 0] >= R[1, 1] and R[0, 0] >= R[2, 2]:
        x = 1.0 - trace + 2.0 * R[0, 0]
        y, z, w = R[1, 0] + R[0, 1], R[2, 0] + R[0, 2], R[2, 1] - R[1, 2]
    elif R[1, 1] >= R[2, 2]:
        y = 1.0 - trace + 2.0 * R[1, 1]
        x, z, w = R[1, 0] + R[0, 1], R[2, 1] + R[1, 2], R[0, 2] - R[2, 0]
    else:
        z = 1.0 - trace + 2.0 * R[2, 2]
        x, y, w = R[2, 0] + R[0, 2], R[2, 1] + R[1, 2], R[1, 0] - R[0, 1]
    norm = np.sqrt(x * x + y * y + z * z + w * w)
    return x / norm, y / norm, z / norm, w / norm


@njit(cache=True)
def to_matrix(a: Quaternion, out: FloatArray) -> None:
    """Write the rotation matrix of the unit quaternion ``a`` into ``out`` (3, 3)."""
    x, y, z, w = a
    out[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    out[0, 1] = 2.0 * (x * y - z * w)
    out[0, 2] = 2.0 * (x * z + y * w)
    out[1, 0] = 2.0 * (x * y + z * w)
    out[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    out[1, 2] = 2.0 * (y * z - x * w)
    out[2, 0] = 2.0 * (x * z - y * w)
    out[2, 1] = 2.0 * (y * z + x * w)
    out[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True)
def multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """The Hamilton product a b: the rotation b, then a (as matrices, R_a R_b)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


@njit(cache=True)
def conjugate(a: Quaternion) -> Quaternion:
    """The inverse rotation of the unit quaternion ``a`` (R_a transposed)."""
    return -a[0], -a[1], -a[2], a[3]


@njit(cache=True)
def angle(a: Quaternion) -> float:
    """The rotation angle of the unit quaternion ``a``, rad, in [0, pi]."""
    return float(2.0 * np.arctan2(np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), abs(a[3])))


@njit(cache=True)
def rotation_vector(a: Quaternion) -> RotationVector:
    """The rotation vector (axis times angle, the angle in [0, pi]) of the unit quaternion
    ``a``: the logarithm of the rotation, the shorter way round."""
    x, y, z, w = a
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    turn = 2.0 * np.arctan2(np.sqrt(x * x + y * y + z * z), w)
    if turn <= SMALL_ANGLE:  # angle / sin(angle / 2), its series
        squared = turn * turn
        scale = 2.0 + squared / 12.0 + 7.0 * squared * squared / 2880.0
    else:
        scale = turn / np.sin(0.5 * turn)
    return scale * x, scale * y, scale * z


@njit(cache=True)
def from_rotation_vector(v: RotationVector) -> Quaternion:
    """The unit quaternion of the rotation vector ``v`` (axis times angle, rad): the
    exponential, inverse of `rotation_vector`."""
    turn = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if turn <= SMALL_ANGLE:  # sin(angle / 2) / angle, its series
        squared = turn * turn
        scale = 0.5 - squared / 48.0 + squared * squared / 3840.0
    else:
        scale = np.sin(0.5 * turn) / turn
    return scale * v[0], scale * v[1], scale * v[2], float(np.cos(0.5 * turn))


@njit(cache=True)
def slerp(a: Quaternion, b: Quaternion, fraction: float) -> Quaternion:
    """The rotation ``fraction`` (in [0, 1]) of the way from ``a`` to ``b`` at a constant rate
    about one axis, the shorter way round: a exp(fraction log(a⁻¹ b))."""
    x, y, z = rotation_vector(multiply(conjugate(a), b))
    return multiply(a, from_rotation_vector((fraction * x, fraction * y, fraction * z)))


@njit(cache=True)
def row(quaternions: FloatArray, i: int) -> Quaternion:
    """Row ``i`` of an array of quaternions (shape (k, 4)) as a `Quaternion`."""
    return quaternions[i, 0], quaternions[i, 1], quaternions[i, 2], quaternions[i, 3]


def quaternions_of(rotations: FloatArray) -> FloatArray:
    """The unit quaternions (x, y, z, w) of rotation matrices (shape (k, 3, 3)), shape (k, 4),
    read-only."""
    out = np.empty((len(rotations), 4))
    for i, R in enumerate(np.asarray(rotations, dtype=np.float64)):
        out[i] = from_matrix(np.ascontiguousarray(R))
    out.setflags(write=False)
    return out
