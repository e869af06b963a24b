"""Secondary criteria of the gradient projection (numba kernel).

The gradient projection method (Liegeois 1977; the paper's section III-A) resolves the redundancy
as qd = J^+ xd + P grad H: the gradient of a criterion H(q), projected into the null space, moves
the arm without moving the tip. The paper names its secondary goals ("obstacles avoidance,
singularity and joint limits", Remark 2) without an H; `add_criteria` offers the two classical
ones, both off by default and used by the planner's restarts (`sidestep.planning.restart`):

* **manipulability**, H = log sqrt(det(J J^T)) (Yoshikawa 1985), in the law's joint metric: the
  arm keeps away from postures where the tip loses a direction. Its gradient is
  tr((J J^T)^-1 dJ/du_i J^T), dJ/du_i by central differences of the analytic Jacobian; J J^T is
  damped by the law's sigma0 so the gradient stays finite at a singularity, and the velocity it
  gives is capped at `CAP` (rad/s in the metric).
* **joint centring**, H = -1/2 sum ((q_i - mid_i) / half_i)^2 over the joints with both limits
  (Liegeois 1977): each joint is drawn toward the middle of its range at gain * (mid - q) / half.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray
from sidestep.robots.chain import ChainArrays
from sidestep.robots.kinematics import joint_poses, scaled_tip_jacobian

#: Central-difference step of the manipulability gradient, in the law's joint metric.
_STEP = 1e-6

#: The manipulability term's joint speed is capped at this, in the law's joint metric (rad/s
#: for a revolute joint): far below any arm's speed limits, so the criterion only leans.
CAP = 1.0


@njit(cache=True)
def _scaled_jacobian(chain: ChainArrays, q: FloatArray, scales: FloatArray) -> FloatArray:
    """The task Jacobian at q in the law's metric (columns times ``scales``), shape (m, n)."""
    _, origins, axes = joint_poses(chain, q)
    return scaled_tip_jacobian(chain, origins, axes, scales)


@njit(cache=True)
def manipulability_gradient(
    chain: ChainArrays, q: FloatArray, J: FloatArray, scales: FloatArray, damping: float
) -> FloatArray:
    """d/du of log sqrt(det(J J^T + damping^2 I)), shape (n,), u = q / scales.

    Args:
        chain: the chain's arrays (n joints, task dimension m).
        q: joint positions, shape (n,).
        J: the task Jacobian at q in the law's metric, shape (m, n).
        scales: the joint metric, shape (n,).
        damping: added to J J^T's diagonal as damping^2 (length unit), > 0 keeps it invertible.
    """
    m, n = J.shape
    A = J @ J.T
    for r in range(m):
        A[r, r] += damping * damping
    A_inv = np.linalg.inv(A)
    gradient = np.zeros(n)
    shifted = q.copy()
    for i in range(n):
        shifted[i] = q[i] + _STEP * scales[i]
        J_plus = _scaled_jacobian(chain, shifted, scales)
        shifted[i] = q[i] - _STEP * scales[i]
        J_minus = _scaled_jacobian(chain, shifted, scales)
        shifted[i] = q[i]
        # d log sqrt det A = 1/2 tr(A^-1 dA) with dA = dJ J^T + J dJ^T, so tr(A^-1 dJ J^T)
        total = 0.0
        for r in range(m):
            for c in range(m):
                dJ_Jt = 0.0
                for k in range(n):
                    dJ_Jt += (J_plus[c, k] - J_minus[c, k]) * J[r, k]
                total += A_inv[r, c] * dJ_Jt / (2.0 * _STEP)
        gradient[i] = total
    return gradient


@njit(cache=True)
def add_criteria(
    chain: ChainArrays,
    q: FloatArray,
    J: FloatArray,
    P: FloatArray,
    scales: FloatArray,
    manipulability_gain: float,
    centering_gain: float,
    damping: float,
    u: FloatArray,
) -> None:
    """Add the criteria's null-space velocity to ``u`` in place (module docstring).

    Args:
        chain, q, J, scales, damping: as `manipulability_gradient`'s.
        P: the null-space projector of J in the metric, shape (n, n).
        manipulability_gain: rad^2/s in the metric (0: off).
        centering_gain: 1/s (0: off).
        u: the joint velocity in the metric (u = qd / scales), shape (n,).
    """
    n = q.shape[0]
    secondary = np.zeros(n)
    if manipulability_gain > 0.0:
        gradient = manipulability_gradient(chain, q, J, scales, damping)
        speed = manipulability_gain * np.sqrt(np.sum(gradient * gradient))
        share = min(1.0, CAP / speed) if speed > 0.0 else 0.0
        for i in range(n):
            secondary[i] += share * manipulability_gain * gradient[i]
    if centering_gain > 0.0:
        for i in range(n):
            if np.isfinite(chain.lower[i]) and np.isfinite(chain.upper[i]):
                middle = 0.5 * (chain.lower[i] + chain.upper[i])
                half = 0.5 * (chain.upper[i] - chain.lower[i])
                secondary[i] += centering_gain * (middle - q[i]) / half / scales[i]
    for r in range(n):
        for i in range(n):
            u[r] += P[r, i] * secondary[i]
