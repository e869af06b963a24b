"""The dual active-set QP solver (control/dual_active_set.py) against daqp (through qpsolvers),
its optimality conditions, and its report of infeasible constraints."""

from __future__ import annotations

import numpy as np
import qpsolvers
from hypothesis import given, settings
from hypothesis import strategies as st

from sidestep.control.dual_active_set import INFEASIBLE, SOLVED, dual_active_set


def _problem(seed: int, dim: int, m: int) -> tuple[np.ndarray, ...]:
    """A random strictly convex QP with a strictly feasible point, some rows repeated or
    nearly parallel (degenerate active sets) and some nearly singular directions in P."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(dim, dim))
    P = A @ A.T + np.diag(rng.uniform(1e-3, 1.0, dim)) * 10.0 ** rng.uniform(-2, 2)
    x0 = rng.normal(size=dim) * 2.0
    C = rng.normal(size=(m, dim))
    if m >= 2:
        C[-1] = C[0] * rng.uniform(0.5, 2.0) + 1e-9 * rng.normal(size=dim)
    inside = rng.normal(size=dim) * 0.3
    b = C @ inside - rng.uniform(0.0, 0.5, m)
    return P, x0, C, b


def _factor(P: np.ndarray) -> np.ndarray:
    """J0 = L^-T for P = L L^T."""
    return np.linalg.inv(np.linalg.cholesky(P)).T


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), dim=st.integers(1, 12), m=st.integers(0, 30))
def test_matches_daqp_and_meets_the_optimality_conditions(seed: int, dim: int, m: int) -> None:
    P, x0, C, b = _problem(seed, dim, m)
    x, lam, status = dual_active_set(_factor(P), x0, C, b, 500, 1e-12)
    assert status == SOLVED
    expected = qpsolvers.solve_qp(P, -P @ x0, -C, -b, solver="daqp")
    assert expected is not None
    np.testing.assert_allclose(x, expected, atol=1e-7 * (1 + np.abs(expected).max()))
    assert np.all(C @ x >= b - 1e-9 * (1 + np.abs(b)))  # primal feasible
    assert np.all(lam >= 0.0)  # dual feasible
    np.testing.assert_allclose(P @ (x - x0), C.T @ lam, atol=1e-7 * (1 + np.abs(P @ x0).max()))
    np.testing.assert_allclose(lam * (C @ x - b), 0.0, atol=1e-7)  # complementary


def test_unconstrained_minimum_when_nothing_binds() -> None:
    P = np.diag([1.0, 4.0])
    x, lam, status = dual_active_set(
        _factor(P), np.array([1.0, 2.0]), np.eye(2), np.zeros(2), 10, 1e-12
    )
    assert status == SOLVED
    np.testing.assert_array_equal(x, [1.0, 2.0])
    np.testing.assert_array_equal(lam, [0.0, 0.0])


def test_one_constraint_by_hand() -> None:
    """min 1/2 |x|^2 s.t. x_0 + x_1 >= 2: x = (1, 1), multiplier 1."""
    x, lam, status = dual_active_set(
        np.eye(2), np.zeros(2), np.ones((1, 2)), np.array([2.0]), 10, 1e-12
    )
    assert status == SOLVED
    np.testing.assert_allclose(x, [1.0, 1.0])
    np.testing.assert_allclose(lam, [1.0])


def test_infeasible_constraints_are_reported() -> None:
    """x >= 1 and -x >= 0 cannot both hold."""
    C = np.array([[1.0], [-1.0]])
    _, _, status = dual_active_set(np.eye(1), np.zeros(1), C, np.array([1.0, 0.0]), 10, 1e-12)
    assert status == INFEASIBLE
