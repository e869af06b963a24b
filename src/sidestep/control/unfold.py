"""Out of a singularity the commanded tip velocity points along (numba kernel).

At a kinematic singularity (an arm stretched straight) the task Jacobian loses a direction. The
damped inverse (`sidestep.control.pinv`) then gives no joint motion for the part of the command
along it, so a plan that starts stretched toward a goal further in along the arm never moves.
That motion exists at second order: folding the arm through the null space moves the tip along
the lost direction by 1/2 v^T H v, H the Hessian of the tip's coordinate along the unserved
command.

`add_unfolding` finds the null-space direction v that moves the tip furthest toward the unserved
part r of the command (the top eigenvector of P H P, H by central differences of the analytic
Jacobian) and moves along it at |r| / ||J||_F (the joint speed that moves the tip at |r| where the
arm is well conditioned). Nothing happens where the damped inverse serves the command (r under
`UNSERVED` of it), or where no fold brings the tip closer (a goal beyond a stretched arm's reach).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray
from sidestep.geometry.vectors import sum_squares
from sidestep.robots.chain import ChainArrays
from sidestep.robots.kinematics import joint_poses, tip_jacobian

#: The share of the command the damped inverse may leave unserved before the arm folds.
UNSERVED = 0.05

#: Central-difference step of the Hessian, in the law's joint metric (u = q / joint_scales).
_STEP = 1e-5


@njit(cache=True)
def _gradient_along(
    chain: ChainArrays, q: FloatArray, scales: FloatArray, direction: FloatArray
) -> FloatArray:
    """d (direction . tip) / du at q, shape (n,): the scaled Jacobian's rows along direction."""
    _, origins, axes = joint_poses(chain, q)
    J = tip_jacobian(chain, origins, axes)
    n = q.shape[0]
    out = np.zeros(n)
    for i in range(n):
        for r in range(J.shape[0]):
            out[i] += direction[r] * J[r, i]
        out[i] *= scales[i]
    return out


@njit(cache=True)
def _residual(J: FloatArray, u: FloatArray, xd: FloatArray, r: int) -> float:
    """Row r of the command left unserved, (xd - J u)[r], in xd's unit (J (m, n), u (n,))."""
    total = xd[r]
    for i in range(u.shape[0]):
        total -= J[r, i] * u[i]
    return total


@njit(cache=True)
def add_unfolding(
    chain: ChainArrays,
    q: FloatArray,
    J: FloatArray,
    P: FloatArray,
    xd: FloatArray,
    scales: FloatArray,
    u: FloatArray,
) -> None:
    """Add the null-space fold that serves the part of ``xd`` the inverse left unserved.

    Args:
        chain: the chain's arrays (n joints, task dimension m).
        q: joint positions, shape (n,).
        J: the task Jacobian in the law's metric (columns times ``scales``), shape (m, n).
        P: its null-space projector, shape (n, n).
        xd: the commanded tip velocity, shape (m,).
        scales: the joint metric, shape (n,).
        u: the joint velocity in the metric (u = qd / scales) from the damped inverse, shape (n,);
            the fold is added in place.
    """
    m, n = J.shape
    unserved = 0.0
    for r in range(m):
        part = _residual(J, u, xd, r)
        unserved += part * part
    unserved = np.sqrt(unserved)
    excess = unserved - UNSERVED * np.sqrt(sum_squares(xd))
    norm_J = np.sqrt(sum_squares(J))
    if excess <= 0.0 or norm_J <= 0.0:
        return  # served, or no joint moves the tip: nothing to fold toward
    residual = np.empty(m)
    for r in range(m):
        residual[r] = _residual(J, u, xd, r)
    direction = residual / unserved
    # H[:, i]: the change of d(direction . tip)/du along u_i, by central differences.
    H = np.empty((n, n))
    shifted = q.copy()
    for i in range(n):
        shifted[i] = q[i] + _STEP * scales[i]
        ahead = _gradient_along(chain, shifted, scales, direction)
        shifted[i] = q[i] - _STEP * scales[i]
        behind = _gradient_along(chain, shifted, scales, direction)
        shifted[i] = q[i]
        H[:, i] = (ahead - behind) / (2.0 * _STEP)
    M = P @ (0.5 * (H + H.T)) @ P
    values, vectors = np.linalg.eigh(M)
    if values[n - 1] <= 1e-6 * norm_J:
        return
    fold = vectors[:, n - 1].copy()
    first_order = 0.0
    for r in range(m):
        first_order += residual[r] * np.sum(J[r] * fold)
    if first_order < 0.0:
        fold = -fold
    speed = excess / norm_J
    for i in range(n):
        u[i] += speed * fold[i]
