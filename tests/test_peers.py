"""The peer adapters (sidestep/peers): NEO on roboticstoolbox-python and mink on MuJoCo, built
from sidestep's chains, against sidestep's own kinematics and geometry.

Skipped peer by peer when its libraries are missing.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

import numpy as np
import pytest

from conftest import mixed_chain, random_q
from sidestep import AvoidanceParams
from sidestep.control.methods import Controller
from sidestep.geometry.distance import link_point_distances, segment_distance
from sidestep.geometry.obstacles import SphereArrays
from sidestep.peers.common import STOP_FRACTION, no_spheres
from sidestep.planning.planner import plan
from sidestep.planning.problem import tip_pose
from sidestep.robots import POSE_ROWS, Chain, Rail, panda, planar, sliding
from sidestep.robots.kinematics import body_segments, joint_poses, point_jacobian, tip_jacobian
from sidestep.scenario import load_scenario

CHAINS = {
    "planar7": planar([1.0] * 7),
    "sliding": sliding(),
    "panda": panda(),
    "panda-rail": panda(rail=Rail((1.0, 0.0, 0.0), (-0.5, 1.0), 0.5)),
    "panda-pose": panda().with_task(POSE_ROWS),
    "mixed": mixed_chain(1),  # random axes and fixed rotations, revolute and prismatic
}
CHAIN_IDS = list(CHAINS)
KINEMATICS_TOL = 1e-9
PANDA_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def neo() -> ModuleType:
    return pytest.importorskip("sidestep.peers.neo")


@pytest.fixture(scope="module")
def mink_peer() -> ModuleType:
    return pytest.importorskip("sidestep.peers.mink")


def params_for(chain: Chain) -> AvoidanceParams:
    """Zones scaled to the chain (the peers read them from the spheres)."""
    reach = chain.reach
    return AvoidanceParams(0.2 * reach, 0.1 * reach, 0.05 * reach)


def sidestep_tip(chain: Chain, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The tip's position (3,), rotation (3, 3) and 6 x n Jacobian by sidestep's kernels."""
    _, origins, axes = joint_poses(chain.arrays(), q)
    position, rotation = tip_pose(chain, q)
    np.testing.assert_array_equal(position, origins[-1, chain.position_rows])
    J = tip_jacobian(chain.with_task(POSE_ROWS).arrays(), origins, axes)
    return origins[-1], rotation, J


def spheres_near(chain: Chain, q: np.ndarray, rng: np.random.Generator, s: int) -> SphereArrays:
    """s spheres round random points of the arm's capsules, some within their zones."""
    reach = chain.reach
    rotations, origins = joint_poses(chain.arrays(), q)[:2]
    starts, ends = body_segments(chain.arrays(), rotations, origins)
    b = rng.integers(0, len(starts), s)
    t = rng.uniform(0.0, 1.0, (s, 1))
    centers = starts[b] + t * (ends[b] - starts[b]) + rng.normal(size=(s, 3)) * 0.15 * reach
    if chain.name.startswith("planar"):
        centers[:, 2] = 0.0
    radii = rng.uniform(0.02, 0.05, s) * reach
    return SphereArrays(centers, np.zeros((s, 3)), radii, radii + 0.1 * reach, radii + 0.05 * reach)


def surface_distances(chain: Chain, q: np.ndarray, spheres: SphereArrays) -> np.ndarray:
    """sidestep's surface distance d - r - r_c of every capsule to every sphere, shape (k, s)."""
    rotations, origins, _ = joint_poses(chain.arrays(), q)
    starts, ends = body_segments(chain.arrays(), rotations, origins)
    distances = link_point_distances(starts, ends, spheres.centers)
    return distances - chain.collision.radii[:, None] - spheres.radii[None, :]


# --- 1. the peer models are sidestep's chains -----------------------------------------------


@pytest.mark.parametrize("name", CHAIN_IDS)
def test_rtb_robot_equals_chain(neo: ModuleType, name: str) -> None:
    chain = CHAINS[name]
    controller = neo.NeoController(chain, params_for(chain), 0.01)
    robot, tip = controller.robot, controller.robot.links[-1]
    assert robot.n == chain.n_joints
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = random_q(chain, rng)
        position, rotation, J = sidestep_tip(chain, q)
        T = robot.fkine(q, end=tip).A
        scale = max(1.0, chain.reach)
        np.testing.assert_allclose(T[:3, 3], position, rtol=0, atol=KINEMATICS_TOL * scale)
        np.testing.assert_allclose(T[:3, :3], rotation, rtol=0, atol=KINEMATICS_TOL)
        np.testing.assert_allclose(robot.jacob0(q, end=tip), J, rtol=0, atol=KINEMATICS_TOL * scale)


@pytest.mark.parametrize("name", CHAIN_IDS)
def test_mujoco_model_equals_chain(mink_peer: ModuleType, name: str) -> None:
    import mujoco

    chain = CHAINS[name]
    controller = mink_peer.MinkController(chain, params_for(chain), 0.01)
    rng = np.random.default_rng(12)
    for _ in range(5):
        q = random_q(chain, rng)
        position, rotation, J = sidestep_tip(chain, q)
        scene = controller.update(q, no_spheres())
        model, data = scene.model, scene.configuration.data
        site = model.site(mink_peer.TIP_SITE).id
        jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        scale = max(1.0, chain.reach)
        np.testing.assert_allclose(
            data.site_xpos[site], position, rtol=0, atol=KINEMATICS_TOL * scale
        )
        np.testing.assert_allclose(
            data.site_xmat[site].reshape(3, 3), rotation, rtol=0, atol=KINEMATICS_TOL
        )
        np.testing.assert_allclose(np.r_[jacp, jacr], J, rtol=0, atol=KINEMATICS_TOL * scale)


# --- 2. the same geometry ---------------------------------------------------------------------


def _per_link(chain: Chain, distances: np.ndarray) -> np.ndarray:
    """Per link, the least of its capsules' distances (k, s) -> (n,)."""
    out = np.full(chain.n_joints, np.inf)
    np.minimum.at(out, chain.collision.links, distances.min(axis=1))
    return out


def _check_distances(chain: Chain, q: np.ndarray, spheres: SphereArrays, peer: np.ndarray) -> None:
    """The peer's (capsule, sphere) distances equal sidestep's, pair by pair and per link."""
    reference = Controller(chain, params_for(chain), "pinv").evaluate(
        q, np.zeros(chain.task_dim), spheres
    )
    tol = KINEMATICS_TOL * max(1.0, chain.reach)
    np.testing.assert_allclose(peer, surface_distances(chain, q, spheres), rtol=0, atol=tol)
    np.testing.assert_allclose(_per_link(chain, peer), reference.link_clearance, rtol=0, atol=tol)


@pytest.mark.parametrize("name", CHAIN_IDS)
def test_rtb_capsule_distances_equal_sidestep(neo: ModuleType, name: str) -> None:
    chain = CHAINS[name]
    controller = neo.NeoController(chain, params_for(chain), 0.01)
    rng = np.random.default_rng(21)
    for _ in range(3):
        q = random_q(chain, rng)
        spheres = spheres_near(chain, q, rng, 6)
        obstacles = controller.update(q, spheres)
        peer = np.array(
            [
                [shape.closest_point(o, np.inf)[0] for o in obstacles]
                for shape in controller.capsules
            ]
        )
        _check_distances(chain, q, spheres, peer)
        command = controller.evaluate(q, np.zeros(chain.task_dim), spheres)
        influence = spheres.safety_radii - spheres.radii
        assert command.n_active == np.count_nonzero(peer < influence)


def test_rtb_obstacles_follow_the_spheres(neo: ModuleType) -> None:
    """Moved spheres (same radii) are moved, not rebuilt; new radii rebuild them."""
    chain = CHAINS["panda"]
    controller = neo.NeoController(chain, params_for(chain), 0.01)
    spheres = spheres_near(chain, PANDA_READY, np.random.default_rng(4), 4)
    first = controller.update(PANDA_READY, spheres)
    for moved in (
        spheres._replace(centers=spheres.centers + 0.03),
        spheres._replace(radii=spheres.radii * 1.5),
    ):
        obstacles = controller.update(PANDA_READY, moved)
        assert (obstacles is first) == np.array_equal(moved.radii, spheres.radii)
        peer = np.array(
            [
                [shape.closest_point(o, np.inf)[0] for o in obstacles]
                for shape in controller.capsules
            ]
        )
        _check_distances(chain, PANDA_READY, moved, peer)


@pytest.mark.parametrize("name", CHAIN_IDS)
def test_mujoco_capsule_distances_equal_sidestep(mink_peer: ModuleType, name: str) -> None:
    import mujoco

    chain = CHAINS[name]
    controller = mink_peer.MinkController(chain, params_for(chain), 0.01)
    rng = np.random.default_rng(22)
    fromto = np.empty(6)
    for _ in range(3):
        q = random_q(chain, rng)
        spheres = spheres_near(chain, q, rng, 6)
        scene = controller.update(q, spheres)
        model, data = scene.model, scene.configuration.data
        peer = np.array(
            [
                [
                    mujoco.mj_geomDistance(model, data, a, b, 1e3 * chain.reach, fromto)
                    for b in scene.spheres
                ]
                for a in scene.capsules
            ]
        )
        _check_distances(chain, q, spheres, peer)
        # no pair dropped, the first link's included (the spheres are on mocap bodies)
        pairs = {pair for limit in scene.collision for pair in limit.geom_id_pairs}
        assert len(pairs) == len(scene.capsules) * len(scene.spheres)
        command = controller.evaluate(q, np.zeros(chain.task_dim), spheres)
        influence = spheres.safety_radii - spheres.radii
        assert command.n_active == np.count_nonzero(peer < influence)


def test_mujoco_scene_follows_the_spheres(mink_peer: ModuleType) -> None:
    """New radii rebuild the obstacle geoms; new centres only move the mocap bodies."""
    chain = CHAINS["planar7"]
    controller = mink_peer.MinkController(chain, params_for(chain), 0.2)
    q = np.full(7, 0.1)
    spheres = spheres_near(chain, q, np.random.default_rng(3), 3)
    scene = controller.update(q, spheres)
    moved = spheres._replace(centers=spheres.centers + 0.1)
    assert controller.update(q, moved) is scene
    np.testing.assert_array_equal(scene.configuration.data.geom_xpos[scene.spheres], moved.centers)
    bigger = moved._replace(radii=moved.radii * 1.5)
    rebuilt = controller.update(q, bigger)
    assert rebuilt is not scene
    np.testing.assert_array_equal(rebuilt.model.geom_size[rebuilt.spheres, 0], bigger.radii)


# --- 3. obstacle-free, the command is followed -------------------------------------------------


def _free_case(chain: Chain, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q off the limits, a reachable command (5% of the reach per s; 0.1 rad/s turning) and the
    task Jacobian (m, n)."""
    rng = np.random.default_rng(seed)
    q = random_q(chain, rng)
    q = np.clip(q, chain.lower + 0.3, chain.upper - 0.3)
    xd = rng.normal(size=chain.task_dim)
    p = len(chain.position_rows)
    xd[:p] *= 0.05 * chain.reach / np.linalg.norm(xd[:p])
    if chain.has_orientation:
        xd[p:] *= 0.1 / np.linalg.norm(xd[p:])
    if chain.name.startswith("sliding"):
        xd[1] = 0.0  # the sliding arm moves in x-z
    _, origins, axes = joint_poses(chain.arrays(), q)
    return q, xd, tip_jacobian(chain.arrays(), origins, axes)


@pytest.mark.parametrize("name", CHAIN_IDS)
def test_mink_follows_the_command(mink_peer: ModuleType, name: str) -> None:
    """mink's QP solution is J qd = xd_ee exactly (the target is the twist's screw motion, which
    mink's log error maps back to the twist). daqp solves it to eps / damping relative (mink's
    Hessian J^T J + damping I is singular but for the damping): ~2e-4 at mink's default 1e-12;
    at 1e-11 reach^2 the damping's bias, ~1e-9, is left."""
    import mink

    chain = CHAINS[name]
    q, xd, J = _free_case(chain, 31)
    speed = np.linalg.norm(xd)
    for period in (0.01, 0.2):
        controller = mink_peer.MinkController(chain, params_for(chain), period)
        qd = controller.evaluate(q, xd, no_spheres()).qd
        problem = mink.build_ik(
            controller.scene.configuration, [controller.task], period, limits=[]
        )
        exact = np.linalg.lstsq(problem.P, -problem.q, rcond=None)[0] / period
        assert np.linalg.norm(J @ exact - xd) <= 1e-8 * speed
        assert np.linalg.norm(J @ qd - xd) <= 1e-3 * speed
        damped = mink_peer.MinkController(
            chain, params_for(chain), period, damping=1e-11 * chain.reach**2
        )
        qd = damped.evaluate(q, xd, no_spheres()).qd
        assert np.linalg.norm(J @ qd - xd) <= 1e-7 * speed


@pytest.mark.parametrize("name", CHAIN_IDS)
def test_neo_solves_its_qp(neo: ModuleType, name: str) -> None:
    """NEO's equality J qd + slack = xd_ee holds; without the manipulability gradient qd is the
    closed-form optimum W^-1 J^T (J W^-1 J^T + L^-1)^-1 xd_ee of its weights (W, L), so the tip
    velocity is xd_ee less a slack of about (w_q / w_s) / sigma^2 relative."""
    chain = CHAINS[name]
    q, xd, J = _free_case(chain, 32)
    speed = np.linalg.norm(xd)
    controller = neo.NeoController(chain, params_for(chain), 0.01)
    qd = controller.evaluate(q, xd, no_spheres()).qd
    np.testing.assert_allclose(J @ qd + controller.slack, xd, rtol=0, atol=1e-9 * speed)
    plain = neo.NeoController(chain, params_for(chain), 0.01, manipulability=False)
    qd = plain.evaluate(q, xd, no_spheres()).qd
    n = chain.n_joints
    W_inv = 1.0 / np.diag(plain._P)[:n]
    L_inv = 1.0 / np.diag(plain._P)[n:]
    mu = np.linalg.solve(J @ (W_inv[:, None] * J.T) + np.diag(L_inv), xd)
    optimum = W_inv * (J.T @ mu)
    np.testing.assert_allclose(qd, optimum, rtol=0, atol=1e-6 * np.abs(optimum).max())
    np.testing.assert_allclose(J @ qd + plain.slack, xd, rtol=0, atol=1e-9 * speed)


# --- 4. avoidance acts --------------------------------------------------------------------------


def _approach(chain: Chain, q: np.ndarray, link: int, gap: float, band: float) -> SphereArrays:
    """One sphere beside the middle of ``link``'s capsule at surface distance ``gap``, zone band
    ``band`` (in the x-y plane for a planar arm)."""
    rotations, origins = joint_poses(chain.arrays(), q)[:2]
    starts, ends = body_segments(chain.arrays(), rotations, origins)
    b = int(np.flatnonzero(chain.collision.links == link)[0])
    axis = ends[b] - starts[b]
    side = np.cross(axis, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    radius = 0.1 * chain.reach
    center = 0.5 * (starts[b] + ends[b]) + side * (radius + chain.collision.radii[b] + gap)
    return SphereArrays(
        center[None],
        np.zeros((1, 3)),
        np.array([radius]),
        np.array([radius + band]),
        np.array([radius + 0.5 * band]),
    )


def _closing_speed(chain: Chain, q: np.ndarray, qd: np.ndarray, spheres: SphereArrays) -> float:
    """-J_d qd of the closest capsule of the spheres' pair (sidestep's J_d = n0^T J0(x0), n0
    from the centre to the link): the speed at which the surfaces approach."""
    rotations, origins, axes = joint_poses(chain.arrays(), q)
    starts, ends = body_segments(chain.arrays(), rotations, origins)
    c = spheres.centers[0]
    b = int(np.argmin(surface_distances(chain, q, spheres)[:, 0]))
    t, d = segment_distance(starts[b], ends[b], c)
    x0 = starts[b] + t * (ends[b] - starts[b])
    J0 = point_jacobian(chain.joint_types, origins, axes, int(chain.collision.links[b]), x0)
    return float(-((x0 - c) / d) @ J0 @ qd)


#: The planar arm at the paper's case-1 start, a sphere beside link 3, the tip pushed toward it.
AVOID_CHAIN = planar([1.0] * 7, link_radius=0.05)
AVOID_Q = np.full(7, 0.1)
AVOID_PERIOD = 0.2
AVOID_BAND = 0.5


def _avoid_case(gap: float) -> tuple[SphereArrays, np.ndarray, float]:
    """The sphere, the command and the gap (surface distance) it starts at."""
    spheres = _approach(AVOID_CHAIN, AVOID_Q, 2, gap, AVOID_BAND)
    _, origins, axes = joint_poses(AVOID_CHAIN.arrays(), AVOID_Q)
    J = tip_jacobian(AVOID_CHAIN.arrays(), origins, axes)
    # the tip moved along the line from link 3's end to the sphere swings link 3 toward it
    toward = spheres.centers[0, :2] - origins[3, :2]
    return spheres, J @ (np.linalg.pinv(J) @ toward), gap


def _check_bound(controller: Any, bound: float, xd: np.ndarray, spheres: SphereArrays) -> None:
    """The command drives the link in faster than ``bound`` without the sphere, not with it."""
    free = controller.evaluate(AVOID_Q, xd, no_spheres()).qd
    assert _closing_speed(AVOID_CHAIN, AVOID_Q, free, spheres) > 2.0 * bound  # it drives in
    qd = controller.evaluate(AVOID_Q, xd, spheres).qd
    assert np.all(np.isfinite(qd))
    assert _closing_speed(AVOID_CHAIN, AVOID_Q, qd, spheres) <= bound * (1 + 1e-6) + 1e-9


def test_neo_damper_bounds_the_closing_speed(neo: ModuleType) -> None:
    """NEO's bound xi (d - ds) / (di - ds), xi = (di - ds) / T (T = 0.14 s, at least 2 periods),
    a sphere just inside the influence distance."""
    spheres, xd, gap = _avoid_case(0.9 * AVOID_BAND)
    stop = STOP_FRACTION * AVOID_BAND
    controller = neo.NeoController(AVOID_CHAIN, params_for(AVOID_CHAIN), AVOID_PERIOD)
    bound = (gap - stop) / max(neo.COLLISION_DAMPER_TIME, 2 * AVOID_PERIOD)
    _check_bound(controller, bound, 5.0 * xd, spheres)


@pytest.mark.parametrize(("bound_kind", "fraction"), [("per-step", 0.9), ("mink", 0.052)])
def test_mink_limit_bounds_the_closing_speed(
    mink_peer: ModuleType, bound_kind: str, fraction: float
) -> None:
    """mink's bound gain (d - d_min) / dt on dq = qd dt; "per-step" sets gain = 0.85 dt. mink's
    own bound is 1/dt looser: it binds only this close to d_min (here 0.2% of the band)."""
    spheres, xd, gap = _avoid_case(fraction * AVOID_BAND)
    stop = STOP_FRACTION * AVOID_BAND
    controller = mink_peer.MinkController(
        AVOID_CHAIN, params_for(AVOID_CHAIN), AVOID_PERIOD, bound=bound_kind
    )
    gain = mink_peer.COLLISION_GAIN * (AVOID_PERIOD if bound_kind == "per-step" else 1.0)
    bound = gain * (gap - stop) / AVOID_PERIOD**2
    _check_bound(controller, bound, 5.0 * xd, spheres)


def test_neo_rows_are_the_distance_rate_and_rtbs_are_not(neo: ModuleType) -> None:
    """The default collision row is -dd/dq (finite differences of coal's distance); rtb's
    ``link_collision_damper`` row (jacobe of the shape's origin, in the shape's frame, against a
    world normal) is not. If rtb fixes it, the second assertion fails: reconsider the default."""
    chain = CHAINS["panda"]
    controller = neo.NeoController(chain, params_for(chain), 0.01)
    center = np.array([[0.05, 0.0, 0.87]])
    r = np.array([0.05])
    spheres = SphereArrays(center, np.zeros((1, 3)), r, r + 0.2, r + 0.1)
    influence = spheres.safety_radii - spheres.radii
    stop, gains = STOP_FRACTION * influence, np.ones(1)

    def rows(kind: str, q: np.ndarray) -> np.ndarray:
        obstacles = controller.update(q, spheres)
        if kind == "rtb":
            out = controller._rtb_collision_rows(q, obstacles, influence, stop, gains)[0]
        else:
            out = controller._collision_rows(q, spheres, obstacles, influence, stop, gains)[0]
        return np.vstack(out)

    def distances(q: np.ndarray) -> np.ndarray:
        obstacles = controller.update(q, spheres)
        d = [shape.closest_point(obstacles[0], influence[0])[0] for shape in controller.capsules]
        return np.array([v for v in d if v is not None])

    h = 1e-7
    base = distances(PANDA_READY)
    rate = np.array([(distances(PANDA_READY + h * e) - base) / h for e in np.eye(chain.n_joints)]).T
    assert rate.shape[0] >= 3
    np.testing.assert_allclose(rows("closest-point", PANDA_READY), -rate, rtol=0, atol=1e-5)
    assert np.abs(rows("rtb", PANDA_READY) + rate).max() > 1e-2


# --- 5. failures and whole plans ----------------------------------------------------------------


def test_infeasible_steps_return_nan(neo: ModuleType, mink_peer: ModuleType) -> None:
    """A failed solve is a NaN velocity with the geometry diagnostics, never an exception."""
    chain = CHAINS["panda"]
    far = neo.NeoController(chain, params_for(chain), 0.01).evaluate(
        PANDA_READY, np.array([1e3, 0.0, 0.0]), no_spheres()
    )
    assert np.all(np.isnan(far.qd))
    beyond = PANDA_READY.copy()
    beyond[0] = chain.upper[0] + 1.0  # further out than one period's speed can undo
    stuck = mink_peer.MinkController(chain, params_for(chain), 0.01).evaluate(
        beyond, np.zeros(3), no_spheres()
    )
    assert np.all(np.isnan(stuck.qd))
    assert stuck.link_clearance.shape == (chain.n_joints,)


@pytest.mark.parametrize("method", ["neo", "mink"])
def test_plan_paper_case1(neo: ModuleType, mink_peer: ModuleType, method: str) -> None:
    """The registry's peer plans the paper's case 1 through sidestep's planner."""
    problem = load_scenario("paper/case1").problem
    trajectory = plan(problem, method)
    assert trajectory.status == "reached", trajectory.reason
    assert np.all(np.isfinite(trajectory.qd))
    assert np.all(trajectory.priority == 0.0)
    assert trajectory.n_active.max() > 0
