"""Damped pseudo-inverse and null-space projector of a task Jacobian (numba kernel).

Near a kinematic singularity the plain inverse ``J^T (J J^T)^-1`` (eq 5) explodes; we use singular
value decomposition with *selective* damping (Nakamura & Hanafusa 1986; Chiaverini 1997): a singular
value sigma >= sigma0 is inverted exactly, a smaller one as ``sigma / (sigma^2 + eps^2)`` with
``eps^2 = (1 - (sigma / sigma0)^2) eps_max^2``, which is continuous at sigma0 and bounded at zero.

The projector ``I - V_r V_r^T`` spans the exact numerical null space (singular values above a
rank tolerance), so it stays idempotent and ``J P = 0`` even where the inverse is damped; a
structurally zero task row (an arm moving in a plane with a 3-D task) simply drops out.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.robots.chain import FloatArray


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
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    tol = max(m, n) * 2.220446049250313e-16 * max(s[0], 1.0)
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
