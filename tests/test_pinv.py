"""Damped pseudo-inverse and null-space projector (control/pinv.py)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import ortho_group

from sidestep.control.pinv import _jacobi_svd, pinv_and_projector
from sidestep.robots import sliding
from sidestep.robots.kinematics import joint_frames, tip_jacobian

FAST = settings(max_examples=60, deadline=None)


@st.composite
def jacobians(draw: st.DrawFn, s_min: float = 0.05, s_max: float = 20.0) -> np.ndarray:
    """A full-rank m x n matrix U diag(s) V^T with singular values in [s_min, s_max]."""
    m = draw(st.sampled_from([2, 3]))
    n = draw(st.integers(max(m, 3), 9))
    seed = draw(st.integers(0, 2**32 - 1))
    s = np.array(draw(st.lists(st.floats(s_min, s_max), min_size=m, max_size=m)))
    return _with_singular_values(m, n, s, seed)


def _with_singular_values(m: int, n: int, s: np.ndarray, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    U = ortho_group.rvs(m, random_state=rng) if m > 1 else np.ones((1, 1))
    V = ortho_group.rvs(n, random_state=rng)
    return U @ np.diag(s) @ V[:m]


def _gain(sigma: float, sigma0: float, eps: float) -> float:
    """The damped gain of the module docstring, written out independently."""
    if sigma >= sigma0:
        return 1.0 / sigma
    eps_sq = (1.0 - (sigma / sigma0) ** 2) * eps**2
    return sigma / (sigma**2 + eps_sq)


def _check_projector(J: np.ndarray, P: np.ndarray, rank: int) -> None:
    n = J.shape[1]
    assert P.shape == (n, n)
    np.testing.assert_allclose(P, P.T, atol=1e-12)
    np.testing.assert_allclose(P @ P, P, atol=1e-10)
    np.testing.assert_allclose(J @ P, 0.0, atol=1e-10 * max(1.0, np.abs(J).max()))
    assert np.linalg.matrix_rank(P, tol=1e-8) == n - rank
    np.testing.assert_allclose(np.trace(P), n - rank, atol=1e-9)


@FAST
@given(J=jacobians())
def test_undamped_is_moore_penrose(J: np.ndarray) -> None:
    m, n = J.shape
    J_pinv, P = pinv_and_projector(J, 0.0, 0.0)
    assert J_pinv.shape == (n, m)
    expected = np.linalg.pinv(J)
    np.testing.assert_allclose(J_pinv, expected, atol=1e-10 * max(1.0, np.abs(expected).max()))
    np.testing.assert_allclose(J @ J_pinv, np.eye(m), atol=1e-10)
    _check_projector(J, P, m)
    np.testing.assert_allclose(P, np.eye(n) - expected @ J, atol=1e-10)


@FAST
@given(J=jacobians(s_min=0.5), ratio=st.floats(0.01, 1.0), eps=st.floats(0.0, 2.0))
def test_exact_inverse_when_every_singular_value_is_above_sigma0(
    J: np.ndarray, ratio: float, eps: float
) -> None:
    sigma0 = ratio * np.linalg.svd(J, compute_uv=False).min()
    J_pinv, P = pinv_and_projector(J, sigma0, eps)
    np.testing.assert_allclose(J_pinv, np.linalg.pinv(J), atol=1e-10)
    _check_projector(J, P, J.shape[0])


@FAST
@given(
    m=st.sampled_from([2, 3]),
    n=st.integers(3, 9),
    seed=st.integers(0, 2**32 - 1),
    tiny=st.floats(1e-12, 1e-4),
    sigma0=st.floats(0.01, 1.0),
    eps_factor=st.floats(0.05, 3.0),
)
def test_damped_near_singular(
    m: int, n: int, seed: int, tiny: float, sigma0: float, eps_factor: float
) -> None:
    n = max(n, m)
    eps = eps_factor * sigma0
    s = np.array([*[5.0, 2.0, 1.0][: m - 1], tiny])
    J = _with_singular_values(m, n, s, seed)
    J_pinv, P = pinv_and_projector(J, sigma0, eps)
    assert np.all(np.isfinite(J_pinv))
    # the singular values of J^+ are the damped gains of J's singular values; J in floating
    # point knows its singular values only to about n eps |J| (Weyl), and below sigma0 the gain
    # is about sigma / eps^2, so that is the absolute resolution of the comparison
    gains = sorted(_gain(v, sigma0, eps) for v in np.linalg.svd(J, compute_uv=False))
    resolution = 10 * n * np.finfo(float).eps * s.max() / eps**2
    np.testing.assert_allclose(
        sorted(np.linalg.svd(J_pinv, compute_uv=False)), gains, rtol=1e-6, atol=resolution
    )
    # bounded, whatever the tiny singular value: sup over sigma of the gain
    if eps < sigma0 / np.sqrt(2.0):
        bound = 1.0 / (2.0 * eps * np.sqrt(1.0 - (eps / sigma0) ** 2))
    else:
        bound = 1.0 / sigma0
    assert np.linalg.norm(J_pinv, 2) <= bound * (1 + 1e-9)
    # the projector stays the exact one of the full-rank J (the tiny direction is not null)
    _check_projector(J, P, m)


def test_damped_bound_with_the_packages_choice_sigma0_equals_eps() -> None:
    """gp-wadv uses sigma0 = eps: the gain is sigma / eps^2 below sigma0, at most 1 / eps."""
    eps = 0.14
    J = _with_singular_values(2, 7, np.array([3.0, 1e-9]), 3)
    J_pinv, _ = pinv_and_projector(J, eps, eps)
    s = np.linalg.svd(J_pinv, compute_uv=False)
    np.testing.assert_allclose(s, [1.0 / 3.0, 1e-9 / eps**2], rtol=1e-6)
    assert np.linalg.norm(np.linalg.pinv(J), 2) > 1e8  # what the undamped inverse would do


@FAST
@given(
    m=st.sampled_from([2, 3]),
    n=st.integers(3, 9),
    seed=st.integers(0, 2**32 - 1),
    sigma0=st.floats(0.01, 2.0),
    eps_factor=st.floats(0.05, 3.0),
)
def test_damped_gain_is_continuous_at_sigma0(
    m: int, n: int, seed: int, sigma0: float, eps_factor: float
) -> None:
    n = max(n, m)
    eps = eps_factor * sigma0
    delta = 1e-7
    big = [10.0, 5.0][: m - 1]
    below = _with_singular_values(m, n, np.array([*big, sigma0 * (1 - delta)]), seed)
    above = _with_singular_values(m, n, np.array([*big, sigma0 * (1 + delta)]), seed)
    at = _with_singular_values(m, n, np.array([*big, sigma0]), seed)
    pinv_below, _ = pinv_and_projector(below, sigma0, eps)
    pinv_above, _ = pinv_and_projector(above, sigma0, eps)
    pinv_at, _ = pinv_and_projector(at, sigma0, eps)
    scale = 1.0 / sigma0
    # a jump at sigma0 would be of order 1 / sigma0; continuity leaves O(delta / sigma0)
    np.testing.assert_allclose(pinv_below, pinv_above, atol=1e-5 * scale)
    np.testing.assert_allclose(pinv_at, np.linalg.pinv(at), atol=1e-5 * scale)


@FAST
@given(
    n=st.integers(3, 9),
    seed=st.integers(0, 2**32 - 1),
    zero_row=st.sampled_from([0, 1, 2]),
    sigma0=st.sampled_from([0.0, 0.01, 0.5]),
)
def test_zero_task_row(n: int, seed: int, zero_row: int, sigma0: float) -> None:
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(3, n))
    J[zero_row] = 0.0
    J_pinv, P = pinv_and_projector(J, sigma0, sigma0)
    assert np.all(np.isfinite(J_pinv))
    _check_projector(J, P, 2)
    np.testing.assert_allclose(J_pinv[:, zero_row], 0.0, atol=1e-12)
    if np.linalg.svd(J, compute_uv=False)[1] >= sigma0:
        np.testing.assert_allclose(J @ J_pinv @ J, J, atol=1e-10 * np.abs(J).max())
        np.testing.assert_allclose(J_pinv, np.linalg.pinv(J), atol=1e-9)


def test_sliding_arm_task_jacobian_drops_its_y_row() -> None:
    chain = sliding()
    arr = chain.arrays()
    rng = np.random.default_rng(5)
    eps = 0.02 * chain.reach
    for _ in range(50):
        q = np.concatenate([rng.uniform(-100, 100, 1), rng.uniform(-np.pi, np.pi, 6)])
        J = tip_jacobian(arr, *joint_frames(arr, q))
        assert np.all(J[1] == 0.0)
        J_pinv, P = pinv_and_projector(J, eps, eps)
        _check_projector(J, P, 2)
        assert np.all(np.isfinite(J_pinv))
        if np.linalg.svd(J, compute_uv=False)[1] >= eps:
            np.testing.assert_allclose(J @ J_pinv @ J, J, atol=1e-9 * np.abs(J).max())


@FAST
@given(
    m=st.integers(1, 6),
    n=st.integers(6, 12),
    rank_drop=st.integers(0, 2),
    seed=st.integers(0, 2**32 - 1),
)
def test_jacobi_svd_matches_lapack(m: int, n: int, rank_drop: int, seed: int) -> None:
    """The one-sided Jacobi SVD: orthogonal factors, J rebuilt to rounding, LAPACK's values,
    also for rank-deficient J (zero rows of V for the zero singular values)."""
    rng = np.random.default_rng(seed)
    rank = max(0, m - rank_drop)
    J = rng.normal(size=(m, rank)) @ rng.normal(size=(rank, n)) if rank else np.zeros((m, n))
    U, s, V = _jacobi_svd(J)
    scale = max(1.0, float(np.abs(J).max()))
    np.testing.assert_allclose(U.T @ U, np.eye(m), atol=1e-12)
    np.testing.assert_allclose((U * s) @ V, J, atol=1e-12 * scale)
    big = s > 1e-9 * scale
    np.testing.assert_allclose(V[big] @ V[big].T, np.eye(int(big.sum())), atol=1e-12)
    np.testing.assert_allclose(
        np.sort(s), np.sort(np.linalg.svd(J, compute_uv=False)), atol=1e-12 * scale
    )
