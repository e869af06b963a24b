"""The safety filter: the least change of a joint velocity that meets every damper and limit.

GP-WADV (eq 20) adds each (capsule, sphere) pair's correction independently; where pairs, joint
limits and the path disagree, corrections made one row at a time deadlock, and scaling the whole
velocity stops the arm at the damper's distance. The filter solves the constraints together, as
one small strictly convex QP around the method's velocity ``u_ref`` (all in the law's scaled
joint coordinates u, see `sidestep.control.law`):

    min_u  1/2 |u - u_ref|^2 + 1/2 rho |J (u - u_ref)|^2 + sum_k 1/(2 delta_k) s_k^2
    s.t.   G_k u + s_k >= h_k        (velocity dampers, joint-limit dampers; slack s_k >= 0)
           lo_j <= u_j <= hi_j       (speed limits and position limits within one period)

The ``rho`` term makes a change of the tip's velocity dearer than a change in the null space, so
the filter moves links through the null space first and lets the tip give way (slow down, or
step off the path with bounded slack, as NEO's slack does) only where the null space cannot.
A row whose slack is penalised (``delta_k > 0``) can always be met approximately, so the QP is
always feasible: the boxes contain u = 0 whenever the joints are within their limits.

The solver is Hildreth's dual coordinate ascent (Hildreth 1957; Wright 2015, "Coordinate descent
algorithms", section 4): with H = I + rho J^T J, u = u_ref + H^-1 G^T mu, and each sweep updates
one multiplier at a time exactly, mu_k <- max(0, mu_k + (h_k - G_k u - delta_k mu_k) /
(G_k H^-1 G_k^T + delta_k)). It converges to the QP's unique solution (the dual is concave and
coordinate-wise exact); with a dozen variables and tens of rows a sweep costs a few hundred
flops, and it needs no allocation per sweep. Where rows are nearly parallel it converges slowly,
so its active set is then solved exactly (`_polish`). tests/test_filter.py checks it against an
independent QP solver (daqp through qpsolvers, or SciPy's SLSQP).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.robots.chain import FloatArray


@njit(cache=True)
def _cholesky_inverse(H: FloatArray) -> FloatArray:
    """H^-1 for a symmetric positive definite H, shape (n, n), by Cholesky factorisation."""
    n = H.shape[0]
    L = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            total = H[i, j]
            for k in range(j):
                total -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = np.sqrt(max(total, 1e-300))
            else:
                L[i, j] = total / L[j, j]
    inverse = np.zeros((n, n))
    column = np.empty(n)
    for c in range(n):
        for i in range(n):  # forward: L y = e_c
            total = 1.0 if i == c else 0.0
            for k in range(i):
                total -= L[i, k] * column[k]
            column[i] = total / L[i, i]
        for i in range(n - 1, -1, -1):  # back: L^T x = y
            total = column[i]
            for k in range(i + 1, n):
                total -= L[k, i] * column[k]
            column[i] = total / L[i, i]
        for i in range(n):
            inverse[i, c] = column[i]
    return inverse


@njit(cache=True)
def safety_filter(
    u_ref: FloatArray,
    J: FloatArray,
    rho: float,
    G: FloatArray,
    h: FloatArray,
    delta: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    max_sweeps: int,
    tolerance: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Solve the module docstring's QP.

    Args:
        u_ref: the velocity to change least, shape (n,).
        J: the task Jacobian in the same coordinates, shape (m, n).
        rho: weight of the tip's velocity change (1 / J's unit squared); 0 weighs only |u - u_ref|.
        G: constraint rows, shape (p, n); h: their floors, shape (p,).
        delta: each row's slack penalty 1 / (2 delta) s^2, shape (p,); 0 makes the row hard.
        lo, hi: bounds on u, shape (n,) (-inf / inf where none); lo <= hi.
        max_sweeps: at most this many sweeps over the rows and bounds.
        tolerance: a sweep that moves no residual by more than this (G's unit times u's) ends it.

    Returns:
        u: the filtered velocity, shape (n,).
        mu: the rows' multipliers, shape (p,) (> 0: the row binds).
        bound_mu: the bounds' multipliers, shape (n,), positive for a lower bound that binds,
            negative for an upper one.
    """
    n = u_ref.shape[0]
    p = G.shape[0]
    H = np.eye(n)
    for i in range(n):
        for j in range(n):
            total = 0.0
            for r in range(J.shape[0]):
                total += J[r, i] * J[r, j]
            H[i, j] += rho * total
    Hinv = _cholesky_inverse(H)
    M = np.zeros((p, n))  # rows of (H^-1 G^T)^T
    diag = np.empty(p)
    for k in range(p):
        for i in range(n):
            total = 0.0
            for j in range(n):
                total += Hinv[i, j] * G[k, j]
            M[k, i] = total
        total = 0.0
        for i in range(n):
            total += G[k, i] * M[k, i]
        diag[k] = total + delta[k]
    u = u_ref.copy()
    mu = np.zeros(p)
    mu_lo = np.zeros(n)
    mu_hi = np.zeros(n)
    for _ in range(max_sweeps):
        change = 0.0
        for k in range(p):
            if diag[k] <= 0.0:
                continue
            rate = 0.0
            for i in range(n):
                rate += G[k, i] * u[i]
            residual = h[k] - rate - delta[k] * mu[k]
            new = max(0.0, mu[k] + residual / diag[k])
            step = new - mu[k]
            if step != 0.0:
                for i in range(n):
                    u[i] += step * M[k, i]
                mu[k] = new
                change = max(change, abs(step) * diag[k])
        for j in range(n):
            # u_j >= lo_j: row e_j, column H^-1 e_j; u_j <= hi_j: row -e_j
            if np.isfinite(lo[j]):
                new = max(0.0, mu_lo[j] + (lo[j] - u[j]) / Hinv[j, j])
                step = new - mu_lo[j]
                if step != 0.0:
                    for i in range(n):
                        u[i] += step * Hinv[i, j]
                    mu_lo[j] = new
                    change = max(change, abs(step) * Hinv[j, j])
            if np.isfinite(hi[j]):
                new = max(0.0, mu_hi[j] + (u[j] - hi[j]) / Hinv[j, j])
                step = new - mu_hi[j]
                if step != 0.0:
                    for i in range(n):
                        u[i] -= step * Hinv[i, j]
                    mu_hi[j] = new
                    change = max(change, abs(step) * Hinv[j, j])
        if change <= tolerance:
            break
    u, mu, bound_mu = _polish(u_ref, H, G, h, delta, lo, hi, u, mu, mu_lo - mu_hi, tolerance)
    # the bounds are hard: where the sweeps stop short of them (a stiff H makes the dual ascent
    # slow: seen with rho 10^4 / reach^2, 2.4 times a joint's acceleration step), the nearest
    # velocity within them
    return np.minimum(np.maximum(u, lo), hi), mu, bound_mu


@njit(cache=True)
def _polish(
    u_ref: FloatArray,
    H: FloatArray,
    G: FloatArray,
    h: FloatArray,
    delta: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    u: FloatArray,
    mu: FloatArray,
    bound_mu: FloatArray,
    tolerance: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Hildreth's iterate made exact where it has found the active set (the polishing step of
    OSQP, Stellato et al. 2020): the rows and bounds whose multipliers are positive are solved as
    equalities from the KKT system

        [H  -A^T] [u ]   [H u_ref]
        [A   D  ] [mu] = [b      ],   D = diag(delta) of the rows (0 for bounds),

    and the result is kept if its multipliers are >= 0 and it meets every other row and bound;
    otherwise the iterate is returned as it is (dual ascent converges slowly where rows are
    nearly parallel, but it has usually found the active set long before)."""
    n = u.shape[0]
    p = G.shape[0]
    rows = np.empty(p + n, dtype=np.int64)  # k < p: row k; p + j: bound j
    count = 0
    for k in range(p):
        if mu[k] > 0.0:
            rows[count] = k
            count += 1
    for j in range(n):
        if bound_mu[j] != 0.0:
            rows[count] = p + j
            count += 1
    if count == 0:
        return u, mu, bound_mu
    size = n + count
    K = np.zeros((size, size))
    rhs = np.zeros(size)
    K[:n, :n] = H
    for i in range(n):
        for j in range(n):
            rhs[i] += H[i, j] * u_ref[j]
    for c in range(count):
        r = rows[c]
        if r < p:
            for i in range(n):
                K[n + c, i] = G[r, i]
                K[i, n + c] = -G[r, i]
            K[n + c, n + c] = delta[r]
            rhs[n + c] = h[r]
        else:
            j = r - p
            sign = 1.0 if bound_mu[j] > 0.0 else -1.0  # lower: u_j >= lo_j; upper: -u_j >= -hi_j
            K[n + c, j] = sign
            K[j, n + c] = -sign
            rhs[n + c] = sign * (lo[j] if sign > 0.0 else hi[j])
    solution = np.linalg.solve(K, rhs)
    if not np.all(np.isfinite(solution)):
        return u, mu, bound_mu
    polished = solution[:n].copy()
    new_mu = np.zeros(p)
    new_bound = np.zeros(n)
    for c in range(count):
        r = rows[c]
        if solution[n + c] < 0.0:
            return u, mu, bound_mu
        if r < p:
            new_mu[r] = solution[n + c]
        else:
            j = r - p
            new_bound[j] = solution[n + c] if bound_mu[j] > 0.0 else -solution[n + c]
    for k in range(p):
        rate = 0.0
        for i in range(n):
            rate += G[k, i] * polished[i]
        if rate + delta[k] * new_mu[k] < h[k] - tolerance:
            return u, mu, bound_mu
    for j in range(n):
        if polished[j] < lo[j] - tolerance or polished[j] > hi[j] + tolerance:
            return u, mu, bound_mu
    return polished, new_mu, new_bound
