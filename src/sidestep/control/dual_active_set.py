"""An exact solver for small dense strictly convex QPs: the dual active-set method of Goldfarb and
Idnani (1983, "A numerically stable dual method for solving strictly convex quadratic programs",
Math. Programming 27), the method of quadprog and of many MPC codes.

    min_x  1/2 (x - x0)^T P (x - x0)    s.t.   C x >= b,        P = (J0 J0^T)^-1

It starts from the unconstrained minimum x0 and adds one violated constraint at a time, keeping
the multipliers of the active set >= 0 (dual feasibility) and dropping a constraint whose
multiplier would turn negative; every step raises the dual objective, so no active set repeats and
it ends in finitely many steps at the exact minimum (or proves the constraints infeasible). The
active set's normals are held factorised as J^T N = [R; 0] (J = J0 Q, Q orthogonal, R upper
triangular), updated by Givens rotations when a constraint enters or leaves: O(dim^2) a change.

Used by the safety filter (`sidestep.control.filter`) where dual coordinate ascent has not found
the optimum; tests/test_dual_active_set.py checks it against daqp and SciPy.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray

#: `dual_active_set`'s status: the minimum found; the constraints infeasible; out of iterations.
SOLVED, INFEASIBLE, ITERATION_LIMIT = 0, 1, 2


@njit(cache=True)
def _rotation(a: float, b: float) -> tuple[float, float]:
    """(c, s) of the Givens rotation taking (a, b) to (hypot(a, b), 0)."""
    size = np.hypot(a, b)
    if size == 0.0:
        return 1.0, 0.0
    return a / size, b / size


@njit(cache=True)
def _rotate_columns(J: FloatArray, i: int, j: int, c: float, s: float) -> None:
    """Columns i, j of J (in place) <- (c J_i + s J_j, -s J_i + c J_j)."""
    for row in range(J.shape[0]):
        a, b = J[row, i], J[row, j]
        J[row, i] = c * a + s * b
        J[row, j] = -s * a + c * b


@njit(cache=True)
def _add_constraint(J: FloatArray, R: FloatArray, d: FloatArray, q: int) -> None:
    """Make the constraint with d = J^T n the (q+1)-th active one: rotate d[q:] onto d[q] (the
    same rotations applied to J's columns) and store d[:q+1] as R's column q."""
    for i in range(J.shape[0] - 1, q, -1):
        c, s = _rotation(d[i - 1], d[i])
        if s != 0.0:
            d[i - 1] = c * d[i - 1] + s * d[i]
            d[i] = 0.0
            _rotate_columns(J, i - 1, i, c, s)
    for i in range(q + 1):
        R[i, q] = d[i]


@njit(cache=True)
def _drop_constraint(
    J: FloatArray, R: FloatArray, active: np.ndarray, multipliers: FloatArray, k: int, q: int
) -> None:
    """Remove the k-th of the q active constraints: delete R's column k and restore R to upper
    triangular by rotations of its rows (the same rotations applied to J's columns)."""
    for column in range(k, q - 1):
        active[column] = active[column + 1]
        multipliers[column] = multipliers[column + 1]
        for row in range(q):
            R[row, column] = R[row, column + 1]
    for row in range(q):
        R[row, q - 1] = 0.0
    for j in range(k, q - 1):
        c, s = _rotation(R[j, j], R[j + 1, j])
        if s != 0.0:
            for column in range(j, q - 1):
                a, b = R[j, column], R[j + 1, column]
                R[j, column] = c * a + s * b
                R[j + 1, column] = -s * a + c * b
            R[j + 1, j] = 0.0
            _rotate_columns(J, j, j + 1, c, s)


@njit(cache=True)
def _violation(C: FloatArray, b: FloatArray, scale: FloatArray, x: FloatArray, i: int) -> float:
    """(C_i x - b_i) / |C_i|: constraint i's signed distance from its boundary (< 0: violated)."""
    total = -b[i]
    for j in range(x.shape[0]):
        total += C[i, j] * x[j]
    return total / scale[i]


# the method's two nested loops (choose a violated constraint; step until it is added)
# long: Goldfarb and Idnani's steps 1-3 read as the paper's only whole
@njit(cache=True)
def dual_active_set(
    J0: FloatArray,
    x0: FloatArray,
    C: FloatArray,
    b: FloatArray,
    max_changes: int,
    tolerance: float,
) -> tuple[FloatArray, FloatArray, int]:
    """Solve the module docstring's QP.

    Args:
        J0: a factor of the inverse Hessian, P^-1 = J0 J0^T, shape (dim, dim) (L^-T for a
            Cholesky factor P = L L^T).
        x0: the unconstrained minimum, shape (dim,).
        C: the constraints' normals, shape (m, dim); b: their floors, shape (m,). Rows of zeros
            are allowed (met if b_i <= 0).
        max_changes: at most this many changes of the active set (entries and exits).
        tolerance: a constraint violated by at most this (distance in x's units: the row
            normalised) counts as met.

    Returns:
        x: the minimum, shape (dim,) (the last iterate if not SOLVED).
        multipliers: each constraint's multiplier, shape (m,), >= 0, positive only for active
            ones: P (x - x0) = C^T multipliers at the minimum.
        status: `SOLVED`, `INFEASIBLE` or `ITERATION_LIMIT`.
    """
    dim = x0.shape[0]
    m = C.shape[0]
    scale = np.empty(m)
    for i in range(m):
        total = 0.0
        for j in range(dim):
            total += C[i, j] * C[i, j]
        scale[i] = np.sqrt(total) if total > 0.0 else 1.0
    J = J0.copy()
    R = np.zeros((dim, dim))
    active = np.empty(dim, dtype=np.int64)
    is_active = np.zeros(m, dtype=np.bool_)
    lam = np.zeros(dim + 1)  # the active multipliers, then the entering one's
    x = x0.copy()
    d = np.empty(dim)
    z = np.empty(dim)
    r = np.empty(dim)
    q = 0
    changes = 0
    status = ITERATION_LIMIT
    while changes <= max_changes:
        entering, worst = -1, -tolerance
        for i in range(m):
            if not is_active[i]:
                gap = _violation(C, b, scale, x, i)
                if gap < worst:
                    entering, worst = i, gap
        if entering < 0:
            status = SOLVED
            break
        lam_entering = 0.0
        added = False
        while not added and changes <= max_changes:
            for j in range(dim):  # d = J^T n
                total = 0.0
                for i in range(dim):
                    total += J[i, j] * C[entering, i]
                d[j] = total
            for i in range(dim):  # z = J2 d2: the primal step, along the active set
                total = 0.0
                for j in range(q, dim):
                    total += J[i, j] * d[j]
                z[i] = total
            for j in range(q - 1, -1, -1):  # r = R^-1 d1: the active multipliers' step
                total = d[j]
                for k in range(j + 1, q):
                    total -= R[j, k] * r[k]
                r[j] = total / R[j, j]
            partial, leaving = np.inf, -1  # the longest step that keeps every multiplier >= 0
            for j in range(q):
                if r[j] > 0.0 and lam[j] / r[j] < partial:
                    partial, leaving = lam[j] / r[j], j
            curvature, size = 0.0, 0.0
            for i in range(dim):
                curvature += z[i] * C[entering, i]
                size += d[i] * d[i]
            full = np.inf  # the step that meets the entering constraint (none if its normal
            if curvature > 1e-12 * size:  # lies in the active ones' span)
                full = -_violation(C, b, scale, x, entering) * scale[entering] / curvature
            step = min(partial, full)
            if step == np.inf:
                status = INFEASIBLE
                break
            for j in range(q):
                lam[j] -= step * r[j]
            lam_entering += step
            if full < np.inf:
                for i in range(dim):
                    x[i] += step * z[i]
            changes += 1
            if full <= partial:
                _add_constraint(J, R, d, q)
                active[q] = entering
                lam[q] = lam_entering
                is_active[entering] = True
                q += 1
                added = True
            else:
                is_active[active[leaving]] = False
                _drop_constraint(J, R, active, lam, leaving, q)
                q -= 1
        if status == INFEASIBLE:
            break
    multipliers = np.zeros(m)
    for j in range(q):
        multipliers[active[j]] = max(lam[j], 0.0)
    return x, multipliers, status
