"""Damped pseudo-inverse and null-space projector of a task Jacobian (numba kernel).

Near a kinematic singularity the plain inverse ``J^T (J J^T)^-1`` (eq 5) explodes; we use singular
value decomposition (one-sided Jacobi, `_jacobi_svd`) with *selective* damping (Nakamura &
Hanafusa 1986; Chiaverini 1997): a singular value sigma >= sigma0 is inverted exactly, a smaller
one as ``sigma / (sigma^2 + eps^2)`` with ``eps^2 = (1 - (sigma / sigma0)^2) eps_max^2``, which is
continuous at sigma0 and bounded at zero.

The projector ``I - V_r V_r^T`` spans the exact numerical null space (singular values above a
rank tolerance), so it stays idempotent and ``J P = 0`` even where the inverse is damped; a
structurally zero task row (an arm moving in a plane with a 3-D task) simply drops out.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray

#: One-sided Jacobi stops when every column pair's cosine is below this (about 4 ulp).
_ORTHOGONAL = 1e-15

#: One-sided Jacobi gives up after this many sweeps (it converges quadratically, in 5-10).
_MAX_SWEEPS = 60


@njit(cache=True)
def _jacobi_svd(J: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Thin SVD of a wide J, shape (m, n), m <= n, by one-sided Jacobi (Hestenes 1958) on J^T.

    Plane rotations orthogonalise the columns of B = J^T W; then B's column norms are the
    singular values, W (m, m) the left singular vectors and B's normalised columns the right
    ones. For the few rows of a task Jacobian this is a few hundred flops and accurate to
    rounding, where LAPACK's call and workspace cost several microseconds.

    Returns:
        U: shape (m, m), left singular vectors as columns (unsorted).
        s: shape (m,), singular values (unsorted, >= 0).
        V: shape (m, n), right singular vectors as rows (zero rows for zero singular values).
    """
    m, n = J.shape
    B = np.empty((m, n))  # rows: the columns of J^T W
    for i in range(m):
        for j in range(n):
            B[i, j] = J[i, j]
    W = np.eye(m)
    for _ in range(_MAX_SWEEPS):
        rotated = False
        for a in range(m - 1):
            for b in range(a + 1, m):
                alpha = 0.0
                beta = 0.0
                gamma = 0.0
                for j in range(n):
                    alpha += B[a, j] * B[a, j]
                    beta += B[b, j] * B[b, j]
                    gamma += B[a, j] * B[b, j]
                if gamma == 0.0 or abs(gamma) <= _ORTHOGONAL * np.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = np.sign(zeta) / (abs(zeta) + np.sqrt(1.0 + zeta * zeta)) if zeta else 1.0
                c = 1.0 / np.sqrt(1.0 + t * t)
                s = c * t
                for j in range(n):
                    x, y = B[a, j], B[b, j]
                    B[a, j] = c * x - s * y
                    B[b, j] = s * x + c * y
                for i in range(m):
                    x, y = W[i, a], W[i, b]
                    W[i, a] = c * x - s * y
                    W[i, b] = s * x + c * y
        if not rotated:
            break
    sigma = np.empty(m)
    for i in range(m):
        total = 0.0
        for j in range(n):
            total += B[i, j] * B[i, j]
        sigma[i] = np.sqrt(total)
        if sigma[i] > 0.0:
            for j in range(n):
                B[i, j] /= sigma[i]
    return W, sigma, B


@njit(cache=True)
def pinv_and_projector(
    J: FloatArray, sigma0: float, eps_max: float
) -> tuple[FloatArray, FloatArray]:
    """Damped pseudo-inverse and null-space projector.

    Args:
        J: Jacobian, shape (m, n), m <= n.
        sigma0: singular values below this are damped (same unit as J); 0 disables damping,
            giving the Moore-Penrose inverse.
        eps_max: damping at sigma = 0 (same unit as J).

    Returns:
        J_pinv: shape (n, m).
        P: null-space projector ``I - J^+ J`` (undamped), shape (n, n).
    """
    m, n = J.shape
    U, s, Vt = _jacobi_svd(J)
    tol = max(m, n) * 2.220446049250313e-16 * max(s.max() if m else 0.0, 1.0)
    J_pinv = np.zeros((n, m))
    P = np.eye(n)
    for k in range(s.shape[0]):
        sigma = s[k]
        if sigma <= tol:
            continue
        if sigma >= sigma0:
            gain = 1.0 / sigma
        else:
            ratio = sigma / sigma0
            gain = sigma / (sigma * sigma + (1.0 - ratio * ratio) * eps_max * eps_max)
        for i in range(n):
            for j in range(m):
                J_pinv[i, j] += gain * Vt[k, i] * U[j, k]
            for j in range(n):
                P[i, j] -= Vt[k, i] * Vt[k, j]
    return J_pinv, P
