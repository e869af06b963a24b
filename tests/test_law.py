"""The GP-WADV velocity law (control/law.py) and its method registry (control/methods.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from conftest import mixed_chain, reference_fk, reference_segments
from sidestep.control.law import (
    LawParams,
    SphereArrays,
    escape_gain,
    initial_law_state,
    joint_velocity,
    no_self_dampers,
    priority,
)
from sidestep.control.methods import METHODS, AvoidanceParams, Controller
from sidestep.control.pinv import pinv_and_projector
from sidestep.control.unfold import UNSERVED
from sidestep.geometry.distance import point_segment_distance, segment_parameter
from sidestep.planning.sweep import capsule_segments
from sidestep.robots import PRISMATIC, Chain, planar, sliding
from sidestep.robots.kinematics import joint_frames, point_jacobian, tip_jacobian

PLANAR = planar([1.0] * 7, link_radius=0.05)
SLIDING = sliding(link_radius=5.0)
# (chain, scenario parameters, typical obstacle radius)
# The velocity damper is off here: these tests check eq 20's own structure; the damper has its own.
SETUPS = {
    "planar": (PLANAR, AvoidanceParams(0.7, 0.3, 0.5, damper=False), 0.5),
    "sliding": (SLIDING, AvoidanceParams(40.0, 30.0, 0.5, damper=False), 20.0),
}
AVOIDING = ["gp-wadv", "paper-literal"]
FAST = settings(max_examples=30, deadline=None)


def _jacobian(chain: Chain, q: np.ndarray) -> np.ndarray:
    arr = chain.arrays()
    return tip_jacobian(arr, *joint_frames(arr, q))


def _random_q(chain: Chain, rng: np.random.Generator) -> np.ndarray:
    q = rng.uniform(-1.5, 1.5, chain.n_joints)
    if chain.joint_types[0] == 1:  # the sliding rail
        q[0] = rng.uniform(-100.0, 100.0)
    return q


def _random_spheres(
    chain: Chain,
    q: np.ndarray,
    rng: np.random.Generator,
    p: AvoidanceParams,
    radius: float,
    k: int,
    reach: tuple[float, float] = (0.2, 1.5),
) -> SphereArrays:
    """k spheres at reach * d_m from random points of the arm (in its plane if planar)."""
    starts, ends = reference_segments(chain, q)
    centers = np.zeros((k, 3))
    for j in range(k):
        i = rng.integers(chain.n_joints)
        x = starts[i] + rng.uniform() * (ends[i] - starts[i])
        offset = rng.normal(size=3)
        if chain.task_dim == 2:
            offset[2] = 0.0
        centers[j] = x + rng.uniform(*reach) * p.safety_radius * offset / np.linalg.norm(offset)
    velocities = rng.normal(size=(k, 3)) * p.escape_speed
    if chain.task_dim == 2:
        velocities[:, 2] = 0.0
    return SphereArrays(
        centers,
        velocities,
        rng.uniform(0.3, 1.0, k) * radius,
        np.full(k, p.safety_radius),
        np.full(k, p.full_priority_radius),
    )


def _reference_pairs(
    chain: Chain,
    q: np.ndarray,
    spheres: SphereArrays,
    by_contact: bool,
    path_qd: np.ndarray | None = None,
    escape_speed: float = 1.0,
) -> tuple[np.ndarray, int, float]:
    """Independent eq 1-2, 17, 19: per-link clearance, number of active pairs, Lambda.

    With ``path_qd`` (the path's joint velocity, shape (n,)), the directional blend: each pair's
    w lambda counts in proportion to clip(closing / v0, 0, 1), the closing speed of its closest
    point under ``path_qd`` taken by central differences of the reference kinematics.
    """
    starts, ends = reference_segments(chain, q)
    h = 1e-6
    if path_qd is not None:
        ahead = reference_segments(chain, q + h * path_qd)
        behind = reference_segments(chain, q - h * path_qd)
    n = chain.n_joints
    clearance = np.full(n, np.inf)
    active = []
    for i in range(n):
        a, b = starts[i], ends[i]
        r_l = chain.link_radii[i]
        for j, c in enumerate(spheres.centers):
            ab = b - a
            t = np.clip(np.dot(c - a, ab) / np.dot(ab, ab), 0, 1) if np.dot(ab, ab) > 0 else 0.0
            d = np.linalg.norm(a + t * ab - c)
            clearance[i] = min(clearance[i], d - spheres.radii[j] - r_l)
            d_safe = spheres.safety_radii[j] + r_l
            d_full = spheres.full_priority_radii[j]
            d_full = (max(d_full, spheres.radii[j]) if by_contact else d_full) + r_l
            if 0 < d < d_safe:
                if d <= d_full:
                    lam = 1.0
                else:
                    lam = 1 - 0.5 * (1 - np.cos(np.pi * (d - d_full) / (d_safe - d_full)))
                if path_qd is not None:
                    x_ahead = ahead[0][i] + t * (ahead[1][i] - ahead[0][i])
                    x_behind = behind[0][i] + t * (behind[1][i] - behind[0][i])
                    normal = (a + t * ab - c) / d
                    closing = -normal @ (x_ahead - x_behind) / (2 * h)
                    lam *= float(np.clip(closing / escape_speed, 0.0, 1.0))
                active.append((d_safe - d, lam))
    if not active:
        return clearance, 0, 0.0
    depth = np.array([a for a, _ in active])
    lams = np.array([lam for _, lam in active])
    return clearance, len(active), float(np.sum(depth / depth.sum() * lams))


def _tip_outside_zones(chain: Chain, q: np.ndarray, spheres: SphereArrays) -> bool:
    tip = reference_fk(chain, q)[1][-1]
    d = np.linalg.norm(spheres.centers - tip, axis=1)
    return bool(np.all(d >= spheres.safety_radii + chain.link_radii[-1]))


# --- eq 14 and eq 17 -----------------------------------------------------------------------------


@settings(max_examples=100, deadline=None)
@given(
    d_i=st.floats(0.0, 5.0),
    width=st.floats(0.01, 5.0),
    u=st.floats(0.0, 1.0),
    v=st.floats(0.0, 1.0),
)
def test_priority_is_eq_17(d_i: float, width: float, u: float, v: float) -> None:
    d_m = d_i + width
    assert priority(d_i, d_i, d_m) == 1.0
    assert priority(d_m, d_i, d_m) == 0.0
    assert priority(0.5 * d_i, d_i, d_m) == 1.0
    assert priority(d_m + width, d_i, d_m) == 0.0
    np.testing.assert_allclose(priority(d_i + 0.5 * width, d_i, d_m), 0.5, atol=1e-12)
    d = d_i + u * width
    expected = 1 - 0.5 * (1 - np.cos(np.pi * (d - d_i) / (d_m - d_i)))
    np.testing.assert_allclose(priority(d, d_i, d_m), expected, atol=1e-12)
    assert 0.0 <= priority(d, d_i, d_m) <= 1.0
    # monotone non-increasing in d
    lo, hi = sorted((d_i - width + u * 3 * width, d_i - width + v * 3 * width))
    assert priority(lo, d_i, d_m) >= priority(hi, d_i, d_m)


def test_priority_falls_strictly_inside_the_band() -> None:
    d = np.linspace(1.0, 1.5, 101)
    lam = np.array([priority(x, 1.0, 1.5) for x in d])
    assert np.all(np.diff(lam[:-1]) < 0) and lam[0] == 1.0 and lam[-1] == 0.0


@settings(max_examples=100, deadline=None)
@given(d_m=st.floats(0.01, 100.0), u=st.floats(1e-3, 2.0))
def test_escape_gain_is_eq_14(d_m: float, u: float) -> None:
    d = u * d_m
    if d < d_m:
        np.testing.assert_allclose(escape_gain(d, d_m), (d_m / d) ** 2 - 1, rtol=1e-12)
        assert escape_gain(d, d_m) > 0
    else:
        assert escape_gain(d, d_m) == 0.0
    assert escape_gain(d_m, d_m) == 0.0
    np.testing.assert_allclose(escape_gain(d_m * (1 - 1e-9), d_m), 0.0, atol=1e-8)


# --- no obstacles in reach: plain pseudo-inverse -------------------------------------------------


@pytest.mark.parametrize("setup", list(SETUPS))
@pytest.mark.parametrize("method", [name for name, m in METHODS.items() if m.configure is not None])
@FAST
@given(seed=st.integers(0, 2**32 - 1))
def test_without_active_spheres_qd_is_the_pseudo_inverse(
    setup: str, method: str, seed: int
) -> None:
    chain, params, radius = SETUPS[setup]
    controller = Controller(chain, params, method)
    law = controller._law
    rng = np.random.default_rng(seed)
    q = _random_q(chain, rng)
    xd = rng.normal(size=chain.task_dim)
    if chain.task_dim == 3:
        xd[1] = 0.0  # the sliding arm moves in x-z
    # the law's joint metric: J+ = S (J S)+ with S = diag(joint scales) (METHOD.md section 7)
    scales = law.joint_scales
    J = _jacobian(chain, q) * scales
    J_pinv, _ = pinv_and_projector(J, law.sigma0, law.eps_j)
    if law.sigma0 == 0.0:
        np.testing.assert_allclose(
            J_pinv, np.linalg.pinv(J), atol=1e-9 * max(1, np.abs(J_pinv).max())
        )
    expected = scales * (J_pinv @ xd)

    none = controller.evaluate(q, xd, controller.spheres([]))
    np.testing.assert_allclose(none.qd, expected, atol=1e-12 * max(1, np.abs(expected).max()))
    assert none.n_active == 0 and none.priority == 0.0 and not none.tip_in_zone
    assert np.all(np.isinf(none.link_clearance)) and np.all(none.closest_sphere == -1)

    # spheres outside every safety zone (placed from the arm's points, rejected if too near)
    spheres = _random_spheres(chain, q, rng, params, radius, 4, reach=(1.2, 3.0))
    keep = [
        j
        for j in range(4)
        if np.min(_reference_pairs(chain, q, _one(spheres, j), False)[0] + _one(spheres, j).radii)
        >= params.safety_radius + 1e-9
    ]
    far = SphereArrays(*(np.asarray(f)[keep] for f in spheres))
    out = controller.evaluate(q, xd, far)
    assert out.n_active == 0 and out.priority == 0.0 and not out.tip_in_zone
    np.testing.assert_allclose(out.qd, expected, atol=1e-12 * max(1, np.abs(expected).max()))


def _one(spheres: SphereArrays, j: int) -> SphereArrays:
    return SphereArrays(*(np.asarray(f)[j : j + 1] for f in spheres))


# --- the avoidance term lives in the null space ------------------------------------------------


@pytest.mark.parametrize("setup", list(SETUPS))
@pytest.mark.parametrize("method", AVOIDING)
@FAST
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 4))
def test_avoidance_never_moves_the_tip(setup: str, method: str, seed: int, k: int) -> None:
    chain, params, radius = SETUPS[setup]
    controller = Controller(chain, params, method)
    law = controller._law
    rng = np.random.default_rng(seed)
    q = _random_q(chain, rng)
    spheres = _random_spheres(chain, q, rng, params, radius, k)
    assume(_tip_outside_zones(chain, q, spheres))
    xd = rng.normal(size=chain.task_dim)
    out = controller.evaluate(q, xd, spheres)
    assert not out.tip_in_zone
    J = _jacobian(chain, q)
    J_pinv, _ = pinv_and_projector(J, law.sigma0, law.eps_j)
    scale = max(1.0, np.linalg.norm(out.qd) * np.abs(J).max())
    primary = J_pinv @ ((1.0 - out.priority) * xd)
    np.testing.assert_allclose(J @ out.qd, J @ primary, atol=1e-9 * scale)
    if np.linalg.svd(J, compute_uv=False).min() >= law.sigma0:
        tip_velocity = (1.0 - out.priority) * xd
        if chain.task_dim == 3:
            tip_velocity[1] = 0.0  # the sliding arm cannot move its tip along y
        np.testing.assert_allclose(J @ out.qd, tip_velocity, atol=1e-9 * scale)


# --- J_d = n0^T J0(x0) is the rate of change of the link's distance (eq 12) ------------------


def _jd_and_distance_gradient(
    chain: Chain, q: np.ndarray, link: int, center: np.ndarray, h: float = 1e-6
) -> tuple[np.ndarray, np.ndarray, float]:
    """J_d as the law forms it, d(d_link)/dq by central differences, and the closest parameter."""
    arr = chain.arrays()
    origins, axes = joint_frames(arr, q)
    end = capsule_segments(chain, q)[1][link]
    t = segment_parameter(origins[link], end, center)
    x0 = origins[link] + t * (end - origins[link])
    n0 = (x0 - center) / np.linalg.norm(x0 - center)
    J_d = n0 @ point_jacobian(arr.joint_types, origins, axes, link, x0)
    grad = np.empty(chain.n_joints)
    for j in range(chain.n_joints):
        dq = np.zeros(chain.n_joints)
        dq[j] = h
        plus = reference_segments(chain, q + dq)
        minus = reference_segments(chain, q - dq)
        grad[j] = (
            point_segment_distance(plus[0][link], plus[1][link], center)
            - point_segment_distance(minus[0][link], minus[1][link], center)
        ) / (2 * h)
    return J_d, grad, t


GRADIENT_CHAINS = {"planar7": PLANAR, "sliding": SLIDING, "mixed-1": mixed_chain(1)}


@pytest.mark.parametrize("name", list(GRADIENT_CHAINS))
@FAST
@given(seed=st.integers(0, 2**32 - 1))
def test_jd_is_the_distance_gradient(name: str, seed: int) -> None:
    """J_d = n0^T J0(x0) is the gradient of the link-centre distance, every column."""
    chain = GRADIENT_CHAINS[name]
    rng = np.random.default_rng(seed)
    q = _random_q(chain, rng)
    link = int(rng.integers(chain.n_joints))
    _, origins, _ = reference_fk(chain, q)
    x = origins[link] + rng.uniform() * (origins[link + 1] - origins[link])
    offset = rng.normal(size=3)
    if chain.task_dim == 2:
        offset[2] = 0.0
    center = x + 0.1 * max(1.0, 0.1 * chain.reach) * offset
    J_d, grad, _ = _jd_and_distance_gradient(chain, q, link, center)
    np.testing.assert_allclose(J_d, grad, atol=1e-5 * max(1.0, chain.reach))


@pytest.mark.parametrize(
    ("chain", "q", "link", "center"),
    [
        # sliding arm, carriage at x = 50: its zero-length first link rides with the carriage
        (SLIDING, np.array([50, -2.82, 0.3, 0.8, 0.8, 0.8, 0.8]), 0, np.array([-30.0, 0, 0])),
        # a mixed chain whose prismatic link is not along its axis
        (mixed_chain(1), np.zeros(6), 0, None),
    ],
    ids=["sliding-rail-base", "mixed-1"],
)
def test_jd_prismatic_own_link_is_the_distance_gradient(
    chain: Chain, q: np.ndarray, link: int, center: np.ndarray | None
) -> None:
    """A prismatic joint carries its whole link, so J_d is exact on that link too."""
    assert chain.joint_types[link] == PRISMATIC
    if center is None:
        _, origins, _ = reference_fk(chain, q)
        center = origins[link] + 0.5 * (origins[link + 1] - origins[link]) + [0.1, 0.2, -0.1]
    J_d, grad, _ = _jd_and_distance_gradient(chain, q, link, center)
    np.testing.assert_allclose(J_d, grad, atol=1e-5 * max(1.0, chain.reach))


# --- the closest point's escape velocity -------------------------------------------------------


NO_WAYPOINT = np.full(3, np.nan)


def _law(method: str = "gp-wadv", **fields: object) -> LawParams:
    """A method's configuration (planar arm, control period 0: no look-ahead), fields replaced."""
    return Controller(PLANAR, SETUPS["planar"][1], method)._law._replace(**fields)


def _single_pair_params(literal: bool, compensate: bool, sigma0: float) -> LawParams:
    return _law(
        escape_speed=0.5,
        nullspace_gain=6.0,
        literal_gain=literal,
        sigma0=sigma0,
        eps_j=sigma0,
        eps_a=0.0,
        compensate_actual=compensate,
        ee_deviation=True,
        feedforward=True,
        priority_by_contact=False,
        directional_blend=False,
    )


@pytest.mark.parametrize(
    ("literal", "compensate"), [(False, True), (False, False), (True, False), (True, True)]
)
@pytest.mark.parametrize("sigma0", [0.0, 0.14])
@settings(max_examples=40, deadline=None)
@given(
    q=st.lists(st.floats(-1.2, 1.2), min_size=7, max_size=7),
    link=st.integers(0, 5),
    t=st.floats(0.15, 0.85),
    depth=st.floats(0.02, 0.999),
    side=st.sampled_from([-1.0, 1.0]),
    velocity=st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
    xd=st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
)
def test_single_pair_closest_point_velocity(
    literal: bool,
    compensate: bool,
    sigma0: float,
    q: list[float],
    link: int,
    t: float,
    depth: float,
    side: float,
    velocity: tuple[float, float],
    xd: tuple[float, float],
) -> None:
    """One pair, eps_a = 0: n0^T J0 qd = J_d qd_p + (w lambda / g) (xd0 - J_d qd_ref).

    With P symmetric and idempotent, J_d a^T = a a^T / g for a = g J_d P, so the avoidance term
    moves the closest point along n0 by exactly (w lambda / g) times the residual; g = k for the
    literal form, 1 for the derived one. In the derived, compensated form this is
    J_d qd = w lambda xd0 + (1 - w lambda) J_d qd_p.
    """
    chain = planar([1.0] * 7, link_radius=0.05)
    arr = chain.arrays()
    q_arr = np.array(q)
    xd_ee = np.array(xd)
    d_safe, d_full, r_l = 0.4, 0.2, 0.05
    origins, axes = joint_frames(arr, q_arr)
    x0 = origins[link] + t * (origins[link + 1] - origins[link])
    u = (origins[link + 1] - origins[link]) / np.linalg.norm(origins[link + 1] - origins[link])
    perp = np.array([-u[1], u[0], 0.0])
    d = depth * (d_safe + r_l)
    center = x0 + side * d * perp
    v = np.array([*velocity, 0.0])
    spheres = SphereArrays(
        center[None], v[None], np.array([0.1]), np.array([d_safe]), np.array([d_full])
    )
    params = _single_pair_params(literal, compensate, sigma0)
    qd, clearance, closest, Lambda, n_active, tip_in_zone, *_ = joint_velocity(
        arr,
        q_arr,
        xd_ee,
        spheres,
        params,
        initial_law_state(len(q_arr)),
        np.zeros(len(q_arr)),
        NO_WAYPOINT,
        no_self_dampers(len(q_arr)),
    )
    assume(n_active == 1)
    assert not tip_in_zone
    assert closest[link] == 0
    np.testing.assert_allclose(clearance[link], d - 0.1 - r_l, atol=1e-12)

    J = tip_jacobian(arr, origins, axes)
    J_pinv, P = pinv_and_projector(J, sigma0, sigma0)
    n0 = (x0 - center) / d
    J_d = n0 @ point_jacobian(arr.joint_types, origins, axes, link, x0)
    assume(np.linalg.norm(J_d @ P) > 1e-2)  # away from the algorithmic singularity (eps_a = 0)

    lam = priority(d, d_full + r_l, d_safe + r_l)
    np.testing.assert_allclose(Lambda, lam, atol=1e-12)
    xd0 = ((d_safe + r_l) / d) ** 2 - 1
    xd0 = xd0 * 0.5 + max(0.0, float(n0 @ v))  # alpha v0 plus the approach speed (feedforward)
    qd_p = J_pinv @ ((1 - lam) * xd_ee)
    # where the damped inverse leaves the command unserved (a stretched arm aimed along itself) a
    # fold joins the primary (`add_unfolding`, tests/test_unfold.py): not this test's subject
    unserved = np.linalg.norm((1 - lam) * xd_ee - J @ qd_p)
    assume(sigma0 == 0.0 or unserved <= 0.5 * UNSERVED * np.linalg.norm((1 - lam) * xd_ee))
    qd_ref = qd_p if compensate else J_pinv @ xd_ee
    g = 6.0 if literal else 1.0
    expected = J_d @ qd_p + lam / g * (xd0 - J_d @ qd_ref)
    scale = max(1.0, np.linalg.norm(qd))
    np.testing.assert_allclose(J_d @ qd, expected, atol=1e-9 * scale)
    if compensate and not literal:
        np.testing.assert_allclose(
            J_d @ qd, lam * xd0 + (1 - lam) * (J_d @ qd_p), atol=1e-9 * scale
        )
    # and the tip still follows (1 - lambda) xd through the (possibly damped) inverse
    np.testing.assert_allclose(J @ qd, J @ qd_p, atol=1e-9 * scale)


@pytest.mark.parametrize("setup", list(SETUPS))
@FAST
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 4), sigma0=st.sampled_from([0.0, 0.02]))
def test_literal_gain_scales_the_avoidance_term_by_one_over_k(
    setup: str, seed: int, k: int, sigma0: float
) -> None:
    chain, params, radius = SETUPS[setup]
    arr = chain.arrays()
    rng = np.random.default_rng(seed)
    q = _random_q(chain, rng)
    spheres = _random_spheres(chain, q, rng, params, radius, k)
    xd = rng.normal(size=chain.task_dim)
    s0 = sigma0 * chain.reach
    base = _law(
        escape_speed=0.5,
        nullspace_gain=6.0,
        literal_gain=False,
        sigma0=s0,
        eps_j=s0,
        eps_a=0.0,
        compensate_actual=False,
        ee_deviation=False,
        feedforward=True,
        priority_by_contact=True,
    )
    axis = initial_law_state(len(q))
    none = np.zeros(len(q))
    no_self = no_self_dampers(len(q))
    derived = joint_velocity(arr, q, xd, spheres, base, axis, none, NO_WAYPOINT, no_self)
    literal = joint_velocity(
        arr, q, xd, spheres, base._replace(literal_gain=True), axis, none, NO_WAYPOINT, no_self
    )
    assume(derived[4] >= 1)
    assert derived[3] == literal[3] and derived[4] == literal[4]
    J = _jacobian(chain, q)
    J_pinv, _ = pinv_and_projector(J, s0, s0)
    primary = J_pinv @ ((1 - derived[3]) * xd)
    term_derived = derived[0] - primary
    term_literal = literal[0] - primary
    scale = max(1.0, np.linalg.norm(term_derived))
    np.testing.assert_allclose(6.0 * term_literal, term_derived, atol=1e-9 * scale)


# --- the pinv method, Lambda and clearances ------------------------------------------------------


@pytest.mark.parametrize("setup", list(SETUPS))
@FAST
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 4))
def test_pinv_method_ignores_obstacles(setup: str, seed: int, k: int) -> None:
    chain, params, radius = SETUPS[setup]
    controller = Controller(chain, params, "pinv")
    rng = np.random.default_rng(seed)
    q = _random_q(chain, rng)
    # spheres right on the arm: every one collides
    spheres = _random_spheres(chain, q, rng, params, radius, k)
    _, origins, _ = reference_fk(chain, q)
    spheres = spheres._replace(centers=origins[rng.integers(0, chain.n_joints + 1, k)] + 1e-3)
    xd = rng.normal(size=chain.task_dim)
    out = controller.evaluate(q, xd, spheres)
    empty = controller.evaluate(q, xd, controller.spheres([]))
    np.testing.assert_array_equal(out.qd, empty.qd)
    assert out.priority == 0.0 and not out.tip_in_zone
    # the pairs in a zone and the collision are still reported
    assert out.n_active > 0
    assert out.link_clearance.min() < 0.0


@pytest.mark.parametrize("setup", list(SETUPS))
@pytest.mark.parametrize("method", AVOIDING)
@FAST
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 6))
def test_priority_and_clearance_match_a_brute_force_reference(
    setup: str, method: str, seed: int, k: int
) -> None:
    chain, params, radius = SETUPS[setup]
    controller = Controller(chain, params, method)
    rng = np.random.default_rng(seed)
    q = _random_q(chain, rng)
    spheres = _random_spheres(chain, q, rng, params, radius, k)
    xd = rng.normal(size=chain.task_dim)
    out = controller.evaluate(q, xd, spheres)
    law = controller._law
    path_qd = None
    if law.directional_blend:  # the path's joint velocity, in the law's metric
        scales = law.joint_scales
        J_pinv, _ = pinv_and_projector(_jacobian(chain, q) * scales, law.sigma0, law.eps_j)
        path_qd = scales * (J_pinv @ xd)
    clearance, n_active, Lambda = _reference_pairs(
        chain, q, spheres, law.priority_by_contact, path_qd, law.escape_speed
    )
    assert 0.0 <= out.priority <= 1.0 + 1e-12
    assert out.n_active == n_active
    # central differences of the closing speed (directional blend) are good to about 1e-8
    np.testing.assert_allclose(out.priority, Lambda, atol=1e-12 if path_qd is None else 1e-6)
    scale = max(1.0, chain.reach)
    np.testing.assert_allclose(out.link_clearance, clearance, atol=1e-9 * scale)
    # closest sphere: the one of least clearance
    for i, j in enumerate(out.closest_sphere):
        single = _reference_pairs(chain, q, _one(spheres, int(j)), False)[0][i]
        np.testing.assert_allclose(single, clearance[i], atol=1e-9 * scale)
    assert np.all(np.isfinite(out.qd))


def test_controller_spheres_rows() -> None:
    controller = Controller(PLANAR, SETUPS["planar"][1])
    s = controller.spheres([[2.0, 2.0, 1.0], [4.5, 0.0, 0.5]], velocities=[[0.1, -0.2], [0, 0]])
    np.testing.assert_array_equal(s.centers, [[2, 2, 0], [4.5, 0, 0]])
    np.testing.assert_array_equal(s.velocities, [[0.1, -0.2, 0], [0, 0, 0]])
    np.testing.assert_array_equal(s.radii, [1.0, 0.5])
    np.testing.assert_array_equal(s.safety_radii, [0.7, 0.7])
    np.testing.assert_array_equal(s.full_priority_radii, [0.3, 0.3])
    with pytest.raises(ValueError):
        controller.spheres([[1.0, 2.0, 3.0, 4.0]])


@pytest.mark.parametrize(
    "fields",
    [
        {"escape_speed": -0.5},
        {"safety_radius": float("nan")},
        {"full_priority_radius": 2.0},
        {"damping": 0.0},
        {"lookahead_steps": -1.0},
        {"nullspace_form": "sideways"},
    ],
)
def test_avoidance_params_reject_nonsense(fields: dict[str, object]) -> None:
    values: dict[str, object] = {
        "safety_radius": 1.5,
        "full_priority_radius": 1.0,
        "escape_speed": 0.5,
    } | fields
    with pytest.raises(ValueError, match="AvoidanceParams"):
        AvoidanceParams(**values)  # type: ignore[arg-type]


def test_head_on_at_a_stretched_arm_stays_finite() -> None:
    """Tip aimed straight at a sphere beside a fully stretched arm: no way round to choose.

    Every column of the tip Jacobian is then parallel to the zone normal; the slide falls back to
    a task-space perpendicular instead of dividing by zero.
    """
    chain = planar([1.0, 1.0, 1.0])
    controller = Controller(chain, AvoidanceParams(0.6, 0.3, 0.5))  # the tip is 0.5 away
    spheres = controller.spheres([[3.0, 0.5, 0.2]])
    out = controller.evaluate(np.zeros(3), np.array([0.0, 0.5]), spheres)
    assert out.tip_in_zone
    assert np.all(np.isfinite(out.qd))
