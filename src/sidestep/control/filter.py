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
so its active set is then solved exactly (`_polish`); where that active set is not the
optimum's (rows that cannot all be met, where the multipliers must grow to violation / delta),
the QP is solved exactly by the dual active-set method (`sidestep.control.dual_active_set`).
tests/test_filter.py checks it against independent QP solvers (daqp through qpsolvers, and
SciPy's SLSQP).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray
from sidestep.control.dual_active_set import SOLVED, dual_active_set


class FilterQP(NamedTuple):
    """One filter problem (the module docstring's QP) as its phases take it.

    Fields:
        u_ref: the velocity to change least, shape (n,).
        H: the Hessian I + rho J^T J, shape (n, n).
        G: constraint rows, shape (p, n); h: their floors, shape (p,).
        delta: each row's slack penalty, shape (p,) (0: a hard row).
        lo, hi: bounds on u, shape (n,).
    """

    u_ref: FloatArray
    H: FloatArray
    G: FloatArray
    h: FloatArray
    delta: FloatArray
    lo: FloatArray
    hi: FloatArray


@njit(cache=True)
def _cholesky(H: FloatArray) -> FloatArray:
    """The lower triangular L with H = L L^T, for a symmetric positive definite H, shape (n, n)."""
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
    return L


@njit(cache=True)
def _cholesky_inverse(H: FloatArray) -> FloatArray:
    """H^-1 for a symmetric positive definite H, shape (n, n), by Cholesky factorisation."""
    n = H.shape[0]
    L = _cholesky(H)
    inverse = np.zeros((n, n))
    for c in range(n):  # column c, solved in place
        for i in range(n):  # forward: L y = e_c
            total = 1.0 if i == c else 0.0
            for k in range(i):
                total -= L[i, k] * inverse[k, c]
            inverse[i, c] = total / L[i, i]
        for i in range(n - 1, -1, -1):  # back: L^T x = y
            total = inverse[i, c]
            for k in range(i + 1, n):
                total -= L[k, i] * inverse[k, c]
            inverse[i, c] = total / L[i, i]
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
    H = _tip_weighted_metric(J, rho)
    qp = FilterQP(u_ref, H, G, h, delta, lo, hi)
    u, mu, bound_mu = _dual_ascent(qp, max_sweeps, tolerance)
    u, mu, bound_mu, exact = _polish(qp, u, mu, bound_mu, tolerance)
    if not exact:
        solved, x, row_mu, solved_bound_mu = _solve_exactly(qp, tolerance)
        if solved:
            u, mu, bound_mu = x, row_mu, solved_bound_mu
    # the bounds are hard: where the sweeps stop short of them (a stiff H makes the dual ascent
    # slow: seen with rho 10^4 / reach^2, 2.4 times a joint's acceleration step), the nearest
    # velocity within them (u is the solvers' own array: clipped in place)
    for i in range(u.shape[0]):
        u[i] = np.minimum(np.maximum(u[i], lo[i]), hi[i])
    return u, mu, bound_mu


@njit(cache=True)
def _tip_weighted_metric(J: FloatArray, rho: float) -> FloatArray:
    """H = I + rho J^T J, shape (n, n): the QP's Hessian, for J of shape (m, n)."""
    n = J.shape[1]
    H = np.eye(n)
    for i in range(n):
        for j in range(n):
            total = 0.0
            for r in range(J.shape[0]):
                total += J[r, i] * J[r, j]
            H[i, j] += rho * total
    return H


@njit(cache=True)
def _dual_ascent(
    qp: FilterQP,
    max_sweeps: int,
    tolerance: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Hildreth's sweeps (the module docstring) on ``qp`` from mu = 0. Returns the iterate u
    (n,), the rows' multipliers (p,) and the bounds' (n,) (positive: a lower bound, negative: an
    upper one)."""
    u_ref, H, G, h, delta, lo, hi = qp
    n = u_ref.shape[0]
    p = G.shape[0]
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
    for j in range(n):
        mu_lo[j] -= mu_hi[j]  # the bounds' multipliers, signed
    return u, mu, mu_lo


@njit(cache=True)
def _polish(
    qp: FilterQP,
    u: FloatArray,
    mu: FloatArray,
    bound_mu: FloatArray,
    tolerance: float,
) -> tuple[FloatArray, FloatArray, FloatArray, bool]:
    """Hildreth's iterate made exact where it has found the active set (the polishing step of
    OSQP, Stellato et al. 2020): the rows and bounds whose multipliers are positive are solved as
    equalities (`_active_set_kkt`), and the result is kept if its multipliers are >= 0 and it
    meets every other row and bound (the QP's optimality conditions: the last value returned is
    True); otherwise the iterate is returned as it is, with False (dual ascent converges slowly
    where rows are nearly parallel or cannot all be met, but it has usually found the active set
    long before)."""
    G, h, delta, lo, hi = qp.G, qp.h, qp.delta, qp.lo, qp.hi
    n = u.shape[0]
    p = G.shape[0]
    if not _anything_binds(mu, bound_mu):  # u is u_ref, which meets every row (else a mu grew)
        return u, mu, bound_mu, True
    K, rhs, rows = _active_set_kkt(qp, mu, bound_mu)
    solution = np.linalg.solve(K, rhs)
    for value in solution:
        if not np.isfinite(value):
            return u, mu, bound_mu, False
    polished = solution[:n].astype(np.float64)
    new_mu = np.zeros(p)
    new_bound = np.zeros(n)
    for c in range(rows.shape[0]):
        r = rows[c]
        if solution[n + c] < 0.0:
            return u, mu, bound_mu, False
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
            return u, mu, bound_mu, False
    for j in range(n):
        if polished[j] < lo[j] - tolerance or polished[j] > hi[j] + tolerance:
            return u, mu, bound_mu, False
    return polished, new_mu, new_bound, True


@njit(cache=True)
def _anything_binds(mu: FloatArray, bound_mu: FloatArray) -> bool:
    """Whether a row (mu > 0, shape (p,)) or a bound (bound_mu != 0, shape (n,)) is active."""
    for k in range(mu.shape[0]):
        if mu[k] > 0.0:
            return True
    binds = False
    for j in range(bound_mu.shape[0]):
        binds = binds or bound_mu[j] != 0.0
    return binds


@njit(cache=True)
def _active_set_kkt(
    qp: FilterQP,
    mu: FloatArray,
    bound_mu: FloatArray,
) -> tuple[FloatArray, FloatArray, np.ndarray]:
    """The optimality conditions of `safety_filter`'s QP with the rows (mu > 0) and bounds
    (bound_mu != 0) of an active set met as equalities:

        [H  -A^T] [u ]   [H u_ref]
        [A   D  ] [mu] = [b      ],   D = diag(delta) of the rows (0 for bounds).

    Returns K (n + a, n + a), the right side (n + a,) and the a active entries (k < p: row k;
    p + j: joint j's bound, the lower one if bound_mu[j] > 0)."""
    u_ref, H, G, h, delta, lo, hi = qp
    n = u_ref.shape[0]
    p = G.shape[0]
    rows = np.empty(p + n, dtype=np.int64)
    count = 0
    for k in range(p):
        if mu[k] > 0.0:
            rows[count] = k
            count += 1
    for j in range(n):
        if bound_mu[j] != 0.0:
            rows[count] = p + j
            count += 1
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
    return K, rhs, rows[:count]


@njit(cache=True)
def _solve_exactly(
    qp: FilterQP,
    tolerance: float,
) -> tuple[bool, FloatArray, FloatArray, FloatArray]:
    """`safety_filter`'s QP solved exactly by the dual active-set method
    (`sidestep.control.dual_active_set`), each soft row's slack a variable of its own:
    x = (u, s), Hessian blockdiag(H, diag(1 / delta)), constraints G_k u + s_k >= h_k and the
    bounds (no s_k >= 0: stationarity in s_k gives s_k = delta_k mu_k, so it always holds).
    Returns (solved, u (n,), the rows' multipliers (p,), the bounds' (n,), signed as
    `safety_filter`'s); not solved only where the bounds are empty (lo_j > hi_j) or hard rows
    contradict each other."""
    u_ref, H, G, h, delta, lo, hi = qp
    n = u_ref.shape[0]
    p = G.shape[0]
    soft = np.flatnonzero(delta > 0.0)
    dim = n + soft.shape[0]
    J0 = np.zeros((dim, dim))  # P^-1 = J0 J0^T: (L^-T of H) beside diag(sqrt(delta))
    J0[:n, :n] = np.linalg.inv(_cholesky(H)).T
    x0 = np.zeros(dim)
    x0[:n] = u_ref
    bounded = np.flatnonzero(np.isfinite(lo))
    capped = np.flatnonzero(np.isfinite(hi))
    m = p + bounded.shape[0] + capped.shape[0]
    C = np.zeros((m, dim))
    b = np.zeros(m)
    C[:p, :n] = G
    b[:p] = h
    for c in range(soft.shape[0]):
        J0[n + c, n + c] = np.sqrt(delta[soft[c]])
        C[soft[c], n + c] = 1.0  # the row's slack
    row = p
    for j in bounded:
        C[row, j] = 1.0
        b[row] = lo[j]
        row += 1
    for j in capped:
        C[row, j] = -1.0
        b[row] = -hi[j]
        row += 1
    x, lam, status = dual_active_set(J0, x0, C, b, 4 * m + 10, tolerance)
    bound_mu = np.zeros(n)
    row = p
    for j in bounded:
        bound_mu[j] += lam[row]
        row += 1
    for j in capped:
        bound_mu[j] -= lam[row]
        row += 1
    return status == SOLVED, x[:n].copy(), lam[:p].copy(), bound_mu
