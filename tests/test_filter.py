"""The safety filter (control/filter.py) against an independent QP solver (SciPy's SLSQP), its
optimality conditions, and what it does inside the law."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

from sidestep.control.filter import safety_filter

SWEEPS = 5000
TOLERANCE = 1e-13


def _problem(seed: int, n: int, m: int, p: int, soft: bool) -> tuple[np.ndarray, ...]:
    """A random filter problem that is feasible (a point inside the bounds meets every row)."""
    rng = np.random.default_rng(seed)
    u_ref = rng.normal(size=n)
    J = rng.normal(size=(m, n))
    rho = float(rng.uniform(0.0, 50.0))
    G = rng.normal(size=(p, n))
    feasible = rng.uniform(-0.5, 0.5, n)
    h = G @ feasible - rng.uniform(0.0, 0.3, p)
    delta = rng.uniform(0.01, 0.5, p) if soft else np.zeros(p)
    lo = np.where(rng.random(n) < 0.7, -1.0, -np.inf)
    hi = np.where(rng.random(n) < 0.7, 1.0, np.inf)
    return u_ref, J, rho, G, h, delta, lo, hi


def _slsqp(u_ref, J, rho, G, h, delta, lo, hi) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The same QP solved by SciPy's SLSQP, soft rows with explicit slack variables."""
    n = len(u_ref)
    soft = np.flatnonzero(delta > 0)
    H = np.eye(n) + rho * J.T @ J
    lift = np.zeros((len(h), len(soft)))
    lift[soft, np.arange(len(soft))] = 1.0

    def cost(x: np.ndarray) -> float:
        du = x[:n] - u_ref
        return 0.5 * du @ H @ du + 0.5 * float(np.sum(x[n:] ** 2 / delta[soft]))

    def gradient(x: np.ndarray) -> np.ndarray:
        return np.concatenate((H @ (x[:n] - u_ref), x[n:] / delta[soft]))

    bounds = [
        (a if np.isfinite(a) else None, b if np.isfinite(b) else None)
        for a, b in zip(lo, hi, strict=True)
    ] + [(0.0, None)] * len(soft)
    constraints = []
    if len(h):
        constraints.append(
            {
                "type": "ineq",
                "fun": lambda x: G @ x[:n] + lift @ x[n:] - h,
                "jac": lambda x: np.hstack((G, lift)),
            }
        )
    x0 = np.concatenate((np.clip(u_ref, lo, hi), np.zeros(len(soft))))
    result = minimize(
        cost,
        x0,
        jac=gradient,
        constraints=constraints,
        bounds=bounds,
        method="SLSQP",
        options={"ftol": 1e-12, "maxiter": 2000},
    )
    assert result.status in (0, 8), result.message  # 8: at the precision limit
    return np.asarray(result.x[:n])


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 9),
    m=st.integers(1, 3),
    p=st.integers(0, 8),
)
def test_filter_matches_an_independent_qp_solver(seed: int, n: int, m: int, p: int) -> None:
    """Soft rows, as the law uses them: the dual is then strictly concave (its Hessian's Schur
    complement on the bounds is diag(delta)), so the solution and its active set are unique.
    With hard rows dual ascent can crawl where rows are degenerate (more active rows than
    joints); the optimality test below covers hard rows where it converges."""
    args = _problem(seed, n, m, p, soft=True)
    u, _, _ = safety_filter(*args, SWEEPS, TOLERANCE)
    expected = _slsqp(*args)
    np.testing.assert_allclose(u, expected, atol=1e-4 * max(1.0, float(np.abs(expected).max())))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 9), p=st.integers(1, 8))
def test_filter_meets_its_optimality_conditions(seed: int, n: int, p: int) -> None:
    """KKT of the QP with soft rows (slack s = delta mu): rows met with their slack, bounds held,
    multipliers >= 0 and complementary, stationary."""
    u_ref, J, rho, G, h, delta, lo, hi = _problem(seed, n, 2, p, soft=True)
    u, mu, bound_mu = safety_filter(u_ref, J, rho, G, h, delta, lo, hi, SWEEPS, TOLERANCE)
    met = G @ u + delta * mu - h
    assert np.all(met >= -1e-7)
    assert np.all(u >= lo - 1e-9) and np.all(u <= hi + 1e-9)
    assert np.all(mu >= 0.0)
    np.testing.assert_allclose(mu * met, 0.0, atol=1e-7)
    H = np.eye(n) + rho * J.T @ J
    np.testing.assert_allclose(H @ (u - u_ref), G.T @ mu + bound_mu, atol=1e-7)
    assert np.all(bound_mu[u > lo + 1e-9] <= 1e-9) and np.all(bound_mu[u < hi - 1e-9] >= -1e-9)


def test_filter_leaves_a_velocity_that_meets_every_row_unchanged() -> None:
    u_ref = np.array([0.3, -0.2, 0.1])
    G = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    h = np.array([0.0, 0.1])
    u, mu, _ = safety_filter(
        u_ref, np.eye(3)[:2], 10.0, G, h, np.zeros(2), np.full(3, -1.0), np.full(3, 1.0), 50, 1e-12
    )
    np.testing.assert_array_equal(u, u_ref)
    np.testing.assert_array_equal(mu, 0.0)


def test_filter_prefers_the_null_space_to_the_tip() -> None:
    """A row the null space can meet (J = [1, 0]: the second joint moves no tip): with a large
    rho the change goes almost all into the second joint."""
    u_ref = np.array([0.0, 0.0])
    G = np.array([[1.0, 1.0]])
    u, _, _ = safety_filter(
        u_ref,
        np.array([[1.0, 0.0]]),
        1e4,
        G,
        np.array([0.5]),
        np.zeros(1),
        np.full(2, -np.inf),
        np.full(2, np.inf),
        100,
        1e-12,
    )
    np.testing.assert_allclose(G @ u, [0.5], atol=1e-9)
    assert abs(u[0]) < 1e-3 and u[1] > 0.49


def _pinched(seed: int, n: int, p: int) -> tuple[np.ndarray, ...]:
    """A filter problem as the law meets it when a link is pinched: rows that cannot all be met
    (pairs of opposite rows with floors summing above 0), slack penalties of the law's size
    (delta ~ (0.1 eps)^2), a stiff tip weight and a joint box."""
    rng = np.random.default_rng(seed)
    u_ref = rng.normal(size=n) * 0.3
    J = rng.normal(size=(3, n))
    rho = float(rng.uniform(10.0, 100.0))
    half = rng.normal(size=(p, n))
    G = np.vstack((half, -half + 0.1 * rng.normal(size=(p, n))))
    h = np.concatenate((rng.uniform(0.0, 0.05, p), rng.uniform(0.0, 0.05, p)))
    delta = np.full(2 * p, float(rng.uniform(1e-6, 1e-4)))
    lo = np.full(n, -0.8)
    hi = np.full(n, 0.8)
    return u_ref, J, rho, G, h, delta, lo, hi


def _daqp(u_ref, J, rho, G, h, delta, lo, hi) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The same QP by daqp (through qpsolvers), the slacks as variables."""
    import qpsolvers

    n, p = len(u_ref), len(h)
    H = np.eye(n) + rho * J.T @ J
    P = np.zeros((n + p, n + p))
    P[:n, :n] = H
    P[n:, n:] = np.diag(1.0 / delta)
    q = np.concatenate((-H @ u_ref, np.zeros(p)))
    rows = np.hstack((-G, -np.eye(p)))
    low = np.concatenate((lo, np.zeros(p)))
    high = np.concatenate((hi, np.full(p, np.inf)))
    x = qpsolvers.solve_qp(P, q, rows, -h, lb=low, ub=high, solver="daqp")
    assert x is not None
    return np.asarray(x[:n])


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 9), p=st.integers(2, 12))
def test_filter_is_exact_where_the_rows_cannot_all_be_met(seed: int, n: int, p: int) -> None:
    """With the law's sweep count (100) and slack penalties, rows that contradict each other:
    dual ascent is far from converged there (the multipliers must grow to violation / delta),
    and the answer must still be the QP's minimum (the dual active-set fallback)."""
    args = _pinched(seed, n, p)
    u, mu, _ = safety_filter(*args, 100, 1e-7)
    expected = _daqp(*args)
    np.testing.assert_allclose(u, expected, atol=1e-6)
    G, h, delta = args[3], args[4], args[5]
    np.testing.assert_allclose(mu, np.maximum(0.0, h - G @ u) / delta, rtol=1e-6, atol=1e-6)
