"""Time one obstacle-avoiding velocity step of sidestep's GP-WADV law beside peer controllers.

Usage: python benchmarks/peer_step.py [--runs 7] [--out benchmarks/results/peer_step.md]
       [--json benchmarks/results/peer_step.json] [--solver daqp] [--run-seconds 0.3]

Every row is one velocity step of a Franka Panda at the same joint configuration, with the same
10 static spheres (radius 0.05 m) near the forearm and wrist and the same commanded flange velocity
XD (m/s, a position task). A step starts from the joint angles and includes all the kinematics,
distance queries and the solve that the method needs to return a joint velocity:

* sidestep: ``Controller(panda(), AvoidanceParams(0.2, 0.1, 0.1), "gp-wadv", period=0.01)
  .evaluate(q, XD, spheres)``, and, if it can still be called that way, the kernel alone,
  ``sidestep.control.law.joint_velocity`` called from Python with the controller's own arrays.
* floor: Pinocchio ``computeFrameJacobian`` of ``panda_link8`` (forward kinematics along the chain
  plus the frame Jacobian, LOCAL_WORLD_ALIGNED) on our URDF and ``np.linalg.lstsq`` of the 6x7
  Jacobian against the twist (XD, 0): a pseudo-inverse step with no obstacles at all.
* pink: ``Configuration.update`` (FK, Jacobians, Pinocchio/coal distances of every collision pair)
  and ``solve_ik`` with a position-only ``FrameTask`` on ``panda_link8``, the default joint position
  and velocity limits and a ``SelfCollisionBarrier`` over every (arm capsule, sphere) pair. The
  collision model is our URDF's, with each cylinder replaced by the capsule sidestep reads it as;
  the spheres are geometry objects fixed to the world.
* mink: ``Configuration.update`` and ``solve_ik`` with a position-only ``FrameTask`` on a site at
  the flange, ``ConfigurationLimit``, ``VelocityLimit`` (the URDF's speeds) and a
  ``CollisionAvoidanceLimit`` between the arm's geoms and 10 sphere geoms. The MuJoCo model is our
  URDF compiled by MuJoCo (``MjSpec.from_file``) with every cylinder turned into a capsule of the
  same size, a site at the flange and the spheres added to the world body.
* rtb NEO: the NEO formulation of roboticstoolbox-python's examples on ``rtb.models.Panda()``: a QP
  in (qd, slack) with an equality on the flange's linear velocity (``jacob0`` position rows), the
  manipulability gradient (``jacobm``) in the linear cost, ``joint_velocity_damper`` rows and one
  ``link_collision_damper`` per sphere (``spatialgeometry.Sphere``), panda_link1 to panda_link8;
  the step also updates the link transforms for q, as the example's simulator step does.

The peers' shared parameters follow sidestep's: sidestep's safety zone of 0.2 m round a sphere's
centre is 0.15 m of surface distance for a 0.05 m sphere (INFLUENCE), the stopping distance is
MIN_DISTANCE and the time step is the controller's period. Every QP goes to the same solver
(``--solver``, default daqp) through qpsolvers.

The calls alternate between Q_READY and Q_READY + Q_NUDGE: pink's barrier reuses its Jacobian while
``np.allclose`` holds for q, so a constant q would measure a cache hit, not a step.

Each method is warmed up, then timed in loops of at least ``--run-seconds`` (MIN_CALLS to
MAX_CALLS calls), ``--runs`` times, the methods taking turns in every run. The table gives the
median and the spread (min-max) of the per-call time in microseconds and each row's ratio to
sidestep's evaluate. A peer that is not installed is skipped with an install hint.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

import sidestep
from _common import (
    Runner,
    Timing,
    cpu_ticks,
    cpu_usage,
    load_average,
    loop_ns,
    machine_info,
    measure_in_turns,
)
from sidestep.control.law import no_self_dampers

REPO = Path(__file__).resolve().parents[1]
URDF = REPO / "src" / "sidestep" / "robots" / "data" / "panda.urdf"
FLANGE = "panda_link8"
INSTALL_HINT = 'pip install ".[peers]"'

#: Panda's "ready" pose, rad.
Q_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
NO_BIAS = np.zeros(7)
NO_WAYPOINT = np.full(3, np.nan)
NO_SELF = no_self_dampers(7)
#: Every other call is made at Q_READY + Q_NUDGE (rad), beyond np.allclose's tolerance.
Q_NUDGE = 1e-4
#: Commanded flange velocity, m/s (a position task; angular velocity left free).
XD = np.array([0.05, 0.05, -0.02])
PERIOD = 0.01  # s: sidestep's control period, the peers' dt
PARAMS = sidestep.AvoidanceParams(safety_radius=0.2, full_priority_radius=0.1, escape_speed=0.1)
SPHERE_RADIUS = 0.05
#: Sphere centres, m: the first five are 0.03-0.065 m from the arm's capsules (inside sidestep's
#: safety zones), the last five 0.175-0.25 m (outside them), round the forearm and the wrist.
CENTERS = np.array(
    [
        [0.05, 0.00, 0.87],  # above the forearm
        [0.10, 0.25, 0.70],  # beside the forearm, +y
        [0.46, 0.00, 0.65],  # beyond the wrist, +x
        [0.30, 0.20, 0.62],  # beside the wrist, +y
        [-0.21, 0.00, 0.82],  # above the elbow
        [0.00, -0.34, 0.70],  # beside the forearm, -y
        [0.55, 0.15, 0.45],  # beyond the wrist, low
        [0.31, -0.34, 0.64],  # beside the wrist, -y
        [0.307, 0.00, 0.30],  # below the flange
        [-0.10, 0.30, 0.95],  # above and behind
    ]
)
#: Surface distance at which the peers' avoidance constraints become active: sidestep's safety
#: radius (from the sphere's centre) less the sphere's radius.
INFLUENCE = PARAMS.safety_radius - SPHERE_RADIUS
#: Surface distance the peers' constraints stop a pair at, m.
MIN_DISTANCE = 0.01
#: NEO's weights: joint velocities (the examples' lambda) and the slack of the tip equality.
NEO_QD_WEIGHT = 0.01
NEO_SLACK_WEIGHT = 100.0
NEO_SLACK_BOUND = 10.0
#: NEO's joint-limit damper (the examples' values): stop and influence angles, rad.
NEO_LIMIT_STOP, NEO_LIMIT_INFLUENCE = 0.05, 0.9

MIN_CALLS, MAX_CALLS = 20, 20_000
WARMUP_SECONDS = 0.2

PEER_PACKAGES = (
    "pin",
    "coal",
    "pin-pink",
    "mink",
    "mujoco",
    "roboticstoolbox-python",
    "spatialgeometry",
    "spatialmath-python",
    "qpsolvers",
    "daqp",
)

#: One step: joint angles in, joint velocity out.
Step = Callable[[np.ndarray], np.ndarray]


@dataclass
class Method:
    """A timed step and what it was set up with.

    Attributes:
        key: short name (JSON).
        label: table label.
        step: the step.
        setup: how the problem was set up, for the report.
        checks: what the method sees at Q_READY (pairs, clearance, constraint rows).
    """

    key: str
    label: str
    step: Step
    setup: str
    checks: dict[str, object] = field(default_factory=dict)


# --------------------------------------------------------------------------------------------
# Shared helpers


def sphere_rows() -> np.ndarray:
    """The spheres as rows (x, y, z, r)."""
    return np.c_[CENTERS, np.full(len(CENTERS), SPHERE_RADIUS)]


def urdf_velocity_limits() -> dict[str, float]:
    """Joint name -> speed limit (rad/s) from our URDF."""
    root = ET.parse(URDF).getroot()
    return {
        j.get("name"): float(j.find("limit").get("velocity"))
        for j in root.iter("joint")
        if j.get("type") == "revolute"
    }


def flange_position_jacobian() -> Callable[[np.ndarray], np.ndarray]:
    """J_pos(q) of the flange (world frame) with Pinocchio: to check each method's tip velocity."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    frame = model.getFrameId(FLANGE)

    def jacobian(q: np.ndarray) -> np.ndarray:
        return pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]

    return jacobian


def missing(name: str, error: Exception) -> None:
    print(f"skipped {name}: {error.__class__.__name__}: {error}. Install the peers: {INSTALL_HINT}")


# --------------------------------------------------------------------------------------------
# The methods


def sidestep_methods() -> list[Method]:
    """sidestep's evaluate and, if callable that way, its kernel called from Python."""
    controller = sidestep.Controller(sidestep.robots.panda(), PARAMS, "gp-wadv", period=PERIOD)
    spheres = controller.spheres(sphere_rows())
    start = time.perf_counter()
    command = controller.evaluate(Q_READY, XD, spheres)
    first_ms = (time.perf_counter() - start) * 1e3
    clearance = float(command.link_clearance.min())
    if not clearance > 0.0:
        raise RuntimeError(f"a sphere touches the arm (min clearance {clearance:.4f} m)")
    checks = {
        "first_call_ms": first_ms,
        "capsules": int(controller._arrays.body_links.shape[0]),
        "pairs": int(controller._arrays.body_links.shape[0]) * len(CENTERS),
        "active_pairs": int(command.n_active),
        "tip_in_zone": bool(command.tip_in_zone),
        "min_clearance_m": clearance,
        "per_link_clearance_m": [float(v) for v in command.link_clearance],
    }
    setup = (
        "Controller(panda(), AvoidanceParams(safety_radius=0.2, full_priority_radius=0.1, "
        "escape_speed=0.1), 'gp-wadv', period=0.01).evaluate(q, XD, spheres); spheres from "
        "controller.spheres(rows)"
    )

    def evaluate(q: np.ndarray) -> np.ndarray:
        return controller.evaluate(q, XD, spheres).qd

    methods = [Method("sidestep", "sidestep gp-wadv: Controller.evaluate", evaluate, setup, checks)]
    try:
        from sidestep.control.law import joint_velocity

        args = (controller._arrays, controller._law, controller._law_state)
        chain, law_params, axis = args
        joint_velocity(chain, Q_READY, XD, spheres, law_params, axis, NO_BIAS, NO_WAYPOINT, NO_SELF)

        def kernel(q: np.ndarray) -> np.ndarray:
            return joint_velocity(
                chain, q, XD, spheres, law_params, axis, NO_BIAS, NO_WAYPOINT, NO_SELF
            )[0]

        methods.append(
            Method(
                "sidestep_kernel",
                "sidestep gp-wadv: kernel alone (joint_velocity)",
                kernel,
                "sidestep.control.law.joint_velocity(controller._arrays, q, XD, spheres, "
                "controller._law, controller._law_state), called from Python (no input checks, "
                "no VelocityCommand)",
            )
        )
    except (ImportError, AttributeError, TypeError) as error:
        print(f"skipped the kernel-alone row: {error.__class__.__name__}: {error}")
    controller.reset()
    return methods


def _flange_jacobian() -> Callable[[np.ndarray], np.ndarray]:
    """q -> the Panda flange's 6x7 world-aligned Jacobian by Pinocchio, on our URDF."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    frame = model.getFrameId(FLANGE)
    world = pin.LOCAL_WORLD_ALIGNED

    def jacobian(q: np.ndarray) -> np.ndarray:
        return pin.computeFrameJacobian(model, data, q, frame, world)

    return jacobian


def floor_method() -> Method:
    """Pinocchio FK + flange Jacobian + 6x7 least squares: no obstacles."""
    flange_jacobian = _flange_jacobian()
    twist = np.r_[XD, 0.0, 0.0, 0.0]

    def step(q: np.ndarray) -> np.ndarray:
        J = flange_jacobian(q)
        return np.linalg.lstsq(J, twist, rcond=None)[0]

    return Method(
        "floor",
        "floor: Pinocchio FK + Jacobian + np.linalg.lstsq (no obstacles)",
        step,
        "pin.computeFrameJacobian(model, data, q, panda_link8, LOCAL_WORLD_ALIGNED) (6x7) on our "
        "URDF, then np.linalg.lstsq(J, [XD, 0, 0, 0], rcond=None) (SVD-based LAPACK gelsd)",
    )


def floor_cholesky_method() -> Method:
    """The floor with the cheapest exact solve: J^T (J J^T)^-1 twist by LAPACK dposv."""
    from scipy.linalg import lapack

    flange_jacobian = _flange_jacobian()
    twist = np.r_[XD, 0.0, 0.0, 0.0]
    posv = lapack.dposv

    def step(q: np.ndarray) -> np.ndarray:
        J = flange_jacobian(q)
        y, info = posv(J @ J.T, twist)[1:]
        if info:
            raise np.linalg.LinAlgError(f"dposv info {info}")
        return J.T @ y

    return Method(
        "floor_cholesky",
        "floor: Pinocchio FK + Jacobian + LAPACK dposv (no obstacles)",
        step,
        "the same Jacobian, then J^T y with (J J^T) y = [XD, 0, 0, 0] solved by "
        "scipy.linalg.lapack.dposv (Cholesky; the minimum-norm solution, = lstsq's at full rank), "
        "i.e. without np.linalg's per-call overhead",
    )


def pinocchio_capsule_model(pin: object, coal: object) -> tuple[object, object, list[int]]:
    """Our URDF's Pinocchio model and collision model with capsules and the world spheres.

    Returns the model, the geometry model and the indices of the arm's geometry objects (the
    base link's cylinder is left out, as sidestep leaves out geometry fixed to the base).
    """
    model = pin.buildModelFromUrdf(str(URDF))
    urdf_geometry = pin.buildGeomFromUrdf(model, str(URDF), pin.GeometryType.COLLISION)
    geometry = pin.GeometryModel()
    arm: list[int] = []
    for obj in urdf_geometry.geometryObjects:
        if obj.parentJoint == 0:
            continue
        shape = obj.geometry
        if isinstance(shape, coal.Cylinder):
            shape = coal.Capsule(shape.radius, 2.0 * shape.halfLength)
        capsule = pin.GeometryObject(
            obj.name, obj.parentJoint, obj.parentFrame, obj.placement, shape
        )
        arm.append(geometry.addGeometryObject(capsule))
    obstacles = []
    for j, center in enumerate(CENTERS):
        sphere = pin.GeometryObject(
            f"sphere_{j}", 0, 0, pin.SE3(np.eye(3), center), coal.Sphere(SPHERE_RADIUS)
        )
        obstacles.append(geometry.addGeometryObject(sphere))
    for a in arm:
        for s in obstacles:
            geometry.addCollisionPair(pin.CollisionPair(a, s))
    return model, geometry, arm


def pink_method(solver: str, closest: bool = False) -> Method:
    """pink differential IK with a collision barrier over every (capsule, sphere) pair.

    With ``closest`` the barrier keeps only as many of the closest pairs as are within INFLUENCE
    at Q_READY (pink's ``n_collision_pairs`` below the number of pairs).
    """
    import coal
    import pink
    import pinocchio as pin
    from pink.barriers import SelfCollisionBarrier
    from pink.tasks import FrameTask

    model, geometry, arm = pinocchio_capsule_model(pin, coal)
    n_pairs = len(geometry.collisionPairs)
    configuration = pink.Configuration(model, model.createData(), Q_READY, collision_model=geometry)
    task = FrameTask(FLANGE, position_cost=1.0, orientation_cost=0.0)
    distances = [r.min_distance for r in configuration.collision_data.distanceResults]
    within = int(sum(d < INFLUENCE for d in distances))
    dim = within if closest else n_pairs
    barrier = SelfCollisionBarrier(n_collision_pairs=dim, d_min=MIN_DISTANCE)
    offset = XD * PERIOD

    def step(q: np.ndarray) -> np.ndarray:
        configuration.update(q)
        target = configuration.get_transform_frame_to_world(FLANGE).copy()
        target.translation = target.translation + offset
        task.set_target(target)
        return pink.solve_ik(
            configuration, [task], PERIOD, solver=solver, barriers=[barrier], safety_break=False
        )

    step(Q_READY)
    problem = pink.build_ik(configuration, [task], PERIOD, barriers=[barrier])
    per_link = np.full(model.nq, np.inf)
    for pair, result in zip(
        geometry.collisionPairs, configuration.collision_data.distanceResults, strict=True
    ):
        link = geometry.geometryObjects[pair.first].parentJoint - 1
        per_link[link] = min(per_link[link], result.min_distance)
    checks = {
        "capsules": len(arm),
        "pairs": n_pairs,
        "barrier_pairs": dim,
        "pairs_within_influence": within,
        "min_clearance_m": float(min(distances)),
        "qp_variables": int(problem.P.shape[0]),
        "qp_inequality_rows": int(problem.G.shape[0]),
        "per_link_clearance_m": per_link.tolist(),
    }
    setup = (
        f"pink.Configuration(model, data, q, collision_model) with our URDF's {len(arm)} arm "
        f"capsules (cylinders as capsules, base link left out) and 10 coal.Sphere objects fixed to "
        f"the world, {n_pairs} collision pairs; per step: configuration.update(q), FrameTask("
        f"'{FLANGE}', position_cost=1, orientation_cost=0) targeted XD*dt ahead, solve_ik(dt="
        f"{PERIOD}, solver='{solver}', default configuration and velocity limits, barriers=["
        f"SelfCollisionBarrier(n_collision_pairs={dim}, d_min={MIN_DISTANCE}, gain=1, "
        f"safe_displacement_gain=1)])"
    )
    if closest:
        setup += f": the {dim} closest pairs, as many as are within {INFLUENCE:.2f} m at q"
        label = f"pink: solve_ik + SelfCollisionBarrier, {dim} closest pairs ({solver})"
        return Method("pink_closest", label, step, setup, checks)
    label = f"pink: solve_ik + SelfCollisionBarrier, all {dim} pairs ({solver})"
    return Method("pink", label, step, setup, checks)


def mujoco_capsule_model(mujoco: object) -> tuple[object, list[int], list[int]]:
    """Our URDF compiled by MuJoCo, cylinders as capsules, a flange site and the 10 spheres.

    Returns the model, the arm's geom ids (those not on the world body, into which MuJoCo fuses
    the fixed base link) and the spheres' geom ids.
    """
    spec = mujoco.MjSpec.from_file(str(URDF))
    for geom in spec.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_CYLINDER:
            geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE  # same size fields: radius, half-length
    spec.body(FLANGE).add_site(name="flange", pos=[0.0, 0.0, 0.0])
    for j, center in enumerate(CENTERS):
        spec.worldbody.add_geom(
            name=f"sphere_{j}",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[SPHERE_RADIUS, 0.0, 0.0],
            pos=center,
        )
    model = spec.compile()
    names = {f"sphere_{j}" for j in range(len(CENTERS))}
    spheres = [g for g in range(model.ngeom) if model.geom(g).name in names]
    arm = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]
    return model, arm, spheres


def mink_method(solver: str) -> Method:
    """mink differential IK with a CollisionAvoidanceLimit between the arm and the spheres."""
    import mink
    import mujoco

    model, arm, spheres = mujoco_capsule_model(mujoco)
    configuration = mink.Configuration(model, Q_READY)
    task = mink.FrameTask("flange", "site", position_cost=1.0, orientation_cost=0.0)
    collision = mink.CollisionAvoidanceLimit(
        model,
        [(arm, spheres)],
        minimum_distance_from_collisions=MIN_DISTANCE,
        collision_detection_distance=INFLUENCE,
    )
    limits = [
        mink.ConfigurationLimit(model),
        mink.VelocityLimit(model, urdf_velocity_limits()),
        collision,
    ]
    offset = XD * PERIOD

    def step(q: np.ndarray) -> np.ndarray:
        configuration.update(q)
        pose = configuration.get_transform_frame_to_world("flange", "site")
        target = mink.SE3.from_rotation_and_translation(
            pose.rotation(), pose.translation() + offset
        )
        task.set_target(target)
        return mink.solve_ik(configuration, [task], PERIOD, solver, limits=limits)

    step(Q_READY)
    rows = collision.compute_qp_inequalities(configuration, PERIOD)
    fromto = np.empty(6)
    per_link = np.full(model.nq, np.inf)  # body i is panda_link{i}: link0 is fused into the world
    for a in arm:
        for b in spheres:
            link = model.geom_bodyid[a] - 1
            distance = mujoco.mj_geomDistance(model, configuration.data, a, b, 1.0, fromto)
            per_link[link] = min(per_link[link], distance)
    distances = [
        mujoco.mj_geomDistance(model, configuration.data, a, b, 1.0, fromto)
        for a, b in collision.geom_id_pairs
    ]
    problem = mink.build_ik(configuration, [task], PERIOD, limits=limits)
    checks = {
        "arm_geoms": len(arm),
        "pairs": len(collision.geom_id_pairs),
        "pairs_within_influence": int(np.isfinite(rows.h).sum()),
        "min_clearance_m": float(min(distances)),
        "qp_variables": int(problem.P.shape[0]),
        "qp_inequality_rows": int(problem.G.shape[0]),
        "per_link_clearance_m": per_link.tolist(),
    }
    setup = (
        f"MuJoCo model: our URDF through mujoco.MjSpec.from_file, every cylinder made a capsule of "
        f"the same radius and half-length, a site at {FLANGE}, 10 sphere geoms on the world body "
        f"(MuJoCo fuses the fixed base link into it); {len(arm)} arm geoms. Per step: "
        f"configuration.update(q), FrameTask('flange', 'site', position_cost=1, "
        f"orientation_cost=0) targeted XD*dt ahead, solve_ik(dt={PERIOD}, solver='{solver}', "
        f"limits=[ConfigurationLimit, VelocityLimit(URDF speeds), CollisionAvoidanceLimit("
        f"{len(collision.geom_id_pairs)} pairs, collision_detection_distance={INFLUENCE:.2f}, "
        f"minimum_distance_from_collisions={MIN_DISTANCE}, gain=0.85)]); mink drops the pairs of "
        f"panda_link1, whose parent is the world body the spheres are on"
    )
    return Method(
        "mink", f"mink: solve_ik + CollisionAvoidanceLimit ({solver})", step, setup, checks
    )


def neo_method(solver: str) -> Method:
    """roboticstoolbox-python's NEO QP with one link collision damper per sphere."""
    import qpsolvers
    import roboticstoolbox as rtb
    import spatialgeometry as sg
    import spatialmath as sm

    panda = rtb.models.Panda()
    n = 7
    start, end = panda.link_dict["panda_link1"], panda.link_dict[FLANGE]
    obstacles = [sg.Sphere(radius=SPHERE_RADIUS, pose=sm.SE3(*center)) for center in CENTERS]
    Q = np.diag(np.r_[np.full(n, NEO_QD_WEIGHT), np.full(3, NEO_SLACK_WEIGHT)])
    bound = np.r_[panda.qdlim[:n], np.full(3, NEO_SLACK_BOUND)]
    slack_eye = np.eye(3)
    last_rows = [0]

    def step(q: np.ndarray) -> np.ndarray:
        panda.q = q
        panda._update_link_tf(q)  # what Robot.closest_point and the simulator step do
        panda.update()
        J = panda.jacob0(q, end=end)[:3]
        A_eq = np.c_[J, slack_eye]
        A_in = [np.zeros((n, n + 3))]
        b_in = [np.zeros(n)]
        A_in[0][:, :n], b_in[0] = panda.joint_velocity_damper(
            q, NEO_LIMIT_STOP, NEO_LIMIT_INFLUENCE, n
        )
        for obstacle in obstacles:
            A, b = panda.link_collision_damper(
                obstacle, q, INFLUENCE, MIN_DISTANCE, 1.0, start=start, end=end
            )
            if A is not None:
                A_in.append(np.c_[A, np.zeros((A.shape[0], 3))])
                b_in.append(b)
        c = np.r_[-panda.jacobm(q, end=end).reshape(n), np.zeros(3)]
        G, h = np.vstack(A_in), np.concatenate(b_in)
        last_rows[0] = G.shape[0] - n
        x = qpsolvers.solve_qp(Q, c, G, h, A_eq, XD, lb=-bound, ub=bound, solver=solver)
        return x[:n]

    step(Q_READY)
    distances = [
        d
        for obstacle in obstacles
        for link in panda.links[1:9]
        if (d := link.closest_point(obstacle, 10.0)[0]) is not None
    ]
    checks = {
        "collision_shapes": sum(len(link.collision) for link in panda.links[1:9]),
        "pairs": sum(len(link.collision) for link in panda.links[1:9]) * len(CENTERS),
        "collision_rows": last_rows[0],
        "min_clearance_m": float(min(distances)),
        "qp_variables": n + 3,
        "qp_inequality_rows": last_rows[0] + n,
    }
    setup = (
        f"rtb.models.Panda() (its own URDF; collision shapes: 1 cylinder + 2 spheres per link), "
        f"10 spatialgeometry.Sphere(radius=0.05); per step: link transforms updated for q, "
        f"x = (qd, slack_3), Q = diag({NEO_QD_WEIGHT} I7, {NEO_SLACK_WEIGHT} I3), c = (-jacobm(q), "
        f"0), A_eq = [jacob0(q, end={FLANGE})[:3], I3], b_eq = XD, joint_velocity_damper(ps="
        f"{NEO_LIMIT_STOP}, pi={NEO_LIMIT_INFLUENCE}) rows and link_collision_damper(sphere, q, "
        f"di={INFLUENCE:.2f}, ds={MIN_DISTANCE}, xi=1, start=panda_link1, end={FLANGE}) rows for "
        f"each sphere, bounds qdlim and +-{NEO_SLACK_BOUND} on the slack, "
        f"qpsolvers.solve_qp(solver='{solver}')"
    )
    return Method(
        "rtb_neo", f"rtb NEO: QP + link collision dampers ({solver})", step, setup, checks
    )


# --------------------------------------------------------------------------------------------
# Timing


def runner(step: Step, qs: tuple[np.ndarray, np.ndarray]) -> Runner:
    """``calls`` steps, alternating between the two configurations."""
    q0, q1 = qs

    def run(calls: int) -> None:
        for i in range(calls):
            step(q1 if i & 1 else q0)

    return run


def calls_for(step: Step, qs: tuple[np.ndarray, np.ndarray], run_seconds: float) -> int:
    """Warm up for WARMUP_SECONDS, then the call count that makes one run last run_seconds."""
    run = runner(step, qs)
    calls, elapsed = 0, 0
    while elapsed < WARMUP_SECONDS * 1e9:
        batch = max(1, calls)
        elapsed += loop_ns(run, batch)[0]
        calls += batch
    per_call = elapsed / calls
    wanted = math.ceil(run_seconds * 1e9 / per_call)
    return int(min(MAX_CALLS, max(MIN_CALLS, wanted + (wanted & 1))))


def measure(methods: list[Method], runs: int, run_seconds: float) -> list[Timing]:
    """Timings of every method, taking turns within each run, the garbage collector off."""
    qs = (Q_READY.copy(), Q_READY + Q_NUDGE)
    calls = [calls_for(m.step, qs, run_seconds) for m in methods]
    runners = [runner(m.step, qs) for m in methods]
    return measure_in_turns(runners, calls, runs, collect_garbage=True)


# --------------------------------------------------------------------------------------------
# Report


def version(package: str) -> str | None:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None


def peer_machine_info() -> dict[str, object]:
    """`machine_info` and the installed peers' versions."""
    return {**machine_info(), "peers": {p: version(p) for p in PEER_PACKAGES}}


def behaviour(methods: list[Method]) -> dict[str, dict[str, object]]:
    """Each method's joint velocity at Q_READY and the flange velocity it gives (Pinocchio)."""
    try:
        J = flange_position_jacobian()(Q_READY)
    except ImportError:
        return {}
    out = {}
    for m in methods:
        qd = np.asarray(m.step(Q_READY), dtype=float)
        out[m.key] = {"qd": qd.tolist(), "tip_velocity": (J @ qd).tolist()}
    return out


def fmt_check(key: str, value: object) -> str:
    if isinstance(value, float):
        return f"{value:.0f}" if key.endswith("_ms") else f"{value:.4f}"
    return str(value)


def fmt_us(value: float) -> str:
    return f"{value:,.1f}" if value < 1e3 else f"{value:,.0f}"


def table(methods: list[Method], timings: list[Timing], runs: int) -> list[str]:
    base = timings[0].median_us
    lines = [
        f"| step | µs per call, median [min-max] of {runs} runs | calls per run | "
        "ratio to sidestep evaluate |",
        "|---|---:|---:|---:|",
    ]
    for m, t in zip(methods, timings, strict=True):
        spread = f"{fmt_us(t.median_us)} [{fmt_us(t.min_us)}-{fmt_us(t.max_us)}]"
        lines.append(f"| {m.label} | {spread} | {t.calls:,} | {t.median_us / base:.2f} |")
    return lines


@dataclass(frozen=True)
class Results:
    """What a run measured, for `markdown` and `json_report`.

    Attributes:
        methods: the timed steps, sidestep's evaluate first; ``timings``: theirs, in order.
        info: `peer_machine_info`; ``conditions``: `measure_under_load`'s.
        moves: `behaviour`; ``skipped``: the peers not timed, with why.
    """

    methods: list[Method]
    timings: list[Timing]
    info: dict[str, object]
    conditions: dict[str, object]
    moves: dict[str, dict[str, object]]
    skipped: list[str]


def markdown(results: Results, args: argparse.Namespace) -> str:
    methods, timings, info = results.methods, results.timings, results.info
    conditions, moves, skipped = results.conditions, results.moves, results.skipped
    peers = ", ".join(f"{k} {v}" for k, v in info["peers"].items() if v)  # type: ignore[union-attr]
    lines = [
        "# One obstacle-avoiding velocity step: sidestep and its peers",
        "",
        f"Generated by `python benchmarks/peer_step.py --runs {args.runs} --solver {args.solver}` "
        f"on {info['date']} (commit `{info['commit']}`).",
        "",
        f"* Machine: {info['cpu_model']}, {info['cpu_count']} CPUs, {info['platform']}.",
        f"* Python {info['python']}, NumPy {info['numpy']}, numba {info['numba']}, "
        f"sidestep {info['sidestep']}; {peers}.",
        f"* Load average (1 min) before, after: {conditions['load_average_1min']}; all CPUs busy "
        f"during the timing: {conditions['cpu_busy_share']} (stolen by the hypervisor: "
        f"{conditions['cpu_steal_share']}); this process on a CPU for "
        f"{conditions['min_on_cpu']} of its timed loops at worst.",
        "",
        "## Scene",
        "",
        f"Franka Panda at q = {Q_READY.tolist()} rad (every other call at q + {Q_NUDGE} rad on "
        f"each joint), commanded flange velocity XD = {XD.tolist()} m/s (position task; "
        f"orientation free), dt = {PERIOD} s, 10 static spheres of radius {SPHERE_RADIUS} m at "
        "(m):",
        "",
        "```",
        *(f"{c.tolist()}" for c in CENTERS),
        "```",
        "",
        f"Peers' activation distance {INFLUENCE:.2f} m of surface distance (sidestep's 0.2 m "
        f"safety radius from the centre, less the sphere's radius); stopping distance "
        f"{MIN_DISTANCE} m; QP solver `{args.solver}` through qpsolvers for all.",
        "",
        "## Results",
        "",
        *table(methods, timings, args.runs),
        "",
    ]
    if skipped:
        lines += [f"Skipped (not installed; `{INSTALL_HINT}`): {', '.join(skipped)}.", ""]
    lines += [
        "A step starts from q and returns qd: kinematics, distance queries and the solve are all "
        "inside the timed call (see the module docstring of the script for details). The calls "
        "alternate between the two configurations because pink's barrier keeps its Jacobian while "
        "q stays `np.allclose` to the previous one. The methods are not equivalent controllers: "
        "the flange velocities below show how each one treats the same command near the same "
        "spheres (sidestep lets the tip leave the path inside a safety zone; pink's barrier and "
        "NEO's dampers bound the approach; mink's limit only binds within a step of contact).",
        "",
    ]
    reference = methods[0].checks.get("per_link_clearance_m")
    agree = [
        f"{m.key} {np.max(np.abs(np.subtract(own, reference))):.1e} m"
        for m in methods[1:]
        if reference is not None and (own := m.checks.get("per_link_clearance_m")) is not None
    ]
    if agree:
        lines += [
            "Same geometry: the per-link clearances (min over capsules and spheres of the surface "
            "distance) that Pinocchio/coal and MuJoCo compute on the capsule models built here "
            f"differ from sidestep's by at most: {'; '.join(agree)}.",
            "",
        ]
    lines += ["## What each step does and sees at the measured q", ""]
    for m in methods:
        tip = moves.get(m.key, {}).get("tip_velocity")
        tip_text = f" Flange velocity J qd = {np.round(tip, 4).tolist()} m/s." if tip else ""
        checks = ", ".join(
            f"{k} {fmt_check(k, v)}" for k, v in m.checks.items() if k != "per_link_clearance_m"
        )
        lines.append(f"* **{m.label}**: {m.setup}.{tip_text}" + (f" ({checks})" if checks else ""))
    return "\n".join(lines) + "\n"


def build_methods(solver: str) -> tuple[list[Method], list[str]]:
    """sidestep's steps and every peer's that can be built, and the skipped peers (not
    installed, or whose set-up failed: a peer's API changed), each with why."""
    methods = sidestep_methods()
    skipped: list[str] = []
    builders = [
        ("floor (pin)", floor_method),
        ("floor, dposv (pin, scipy)", floor_cholesky_method),
        ("pink (pin-pink)", lambda: pink_method(solver)),
        ("pink, closest pairs (pin-pink)", lambda: pink_method(solver, closest=True)),
        ("mink (mink, mujoco)", lambda: mink_method(solver)),
        ("rtb NEO (roboticstoolbox-python)", lambda: neo_method(solver)),
    ]
    for name, build in builders:
        try:
            methods.append(build())
        except ImportError as error:
            missing(name, error)
            skipped.append(name)
        except Exception as error:  # a peer's API changed: report it, time the others
            print(f"skipped {name}: set-up failed: {error.__class__.__name__}: {error}")
            skipped.append(f"{name} (set-up failed: {error.__class__.__name__})")
    return methods, skipped


def measure_under_load(
    methods: list[Method], runs: int, run_seconds: float
) -> tuple[list[Timing], dict[str, object]]:
    """`measure`, and the conditions it ran in: the load average before and after, the share
    of all CPUs busy and stolen meanwhile, and the least CPU share of a timed loop."""
    load_before, ticks_before = load_average(), cpu_ticks()
    timings = measure(methods, runs, run_seconds)
    usage = cpu_usage(ticks_before, cpu_ticks())
    load_after = load_average()
    busy, steal = usage.get("busy_share"), usage.get("steal_share")
    conditions: dict[str, object] = {
        "load_average_1min": [
            None if v is None else round(v, 2) for v in (load_before, load_after)
        ],
        "cpu_busy_share": None if busy is None else f"{busy:.0%}",
        "cpu_steal_share": None if steal is None else f"{steal:.0%}",
        "min_on_cpu": f"{min(t.on_cpu for t in timings):.0%}",
    }
    return timings, conditions


def json_report(results: Results, solver: str) -> dict[str, object]:
    """The raw numbers: command, machine, conditions, scene, each method's timing and checks."""
    methods, timings, moves = results.methods, results.timings, results.moves
    base = timings[0].median_us
    return {
        "command": " ".join([Path(sys.executable).name, *sys.argv]),
        "machine": results.info,
        "conditions": results.conditions,
        "scene": {
            "q": Q_READY.tolist(),
            "q_nudge": Q_NUDGE,
            "xd": XD.tolist(),
            "period": PERIOD,
            "sphere_radius": SPHERE_RADIUS,
            "centers": CENTERS.tolist(),
            "influence_distance": INFLUENCE,
            "min_distance": MIN_DISTANCE,
            "solver": solver,
        },
        "methods": {
            m.key: {
                "label": m.label,
                "setup": m.setup,
                "checks": m.checks,
                **moves.get(m.key, {}),
                **t.to_dict(),
                "ratio_to_sidestep_evaluate": t.median_us / base,
            }
            for m, t in zip(methods, timings, strict=True)
        },
        "skipped": results.skipped,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--run-seconds", type=float, default=0.3, help="minimum length of a run")
    parser.add_argument("--solver", default="daqp", help="qpsolvers name for every QP")
    parser.add_argument("--out", type=Path, default=None, help="write the Markdown here too")
    parser.add_argument(
        "--json", type=Path, default=None, help="raw numbers (default: --out with .json)"
    )
    args = parser.parse_args()
    started = time.perf_counter()
    methods, skipped = build_methods(args.solver)
    moves = behaviour(methods)
    for m in methods:
        m.step(Q_READY)
    timings, conditions = measure_under_load(methods, args.runs, args.run_seconds)
    results = Results(methods, timings, peer_machine_info(), conditions, moves, skipped)
    text = markdown(results, args)
    print(text)
    report = json_report(results, args.solver)
    report["total_seconds"] = time.perf_counter() - started
    json_path = args.json or (args.out.with_suffix(".json") if args.out else None)
    if args.out is not None:
        args.out.write_text(text, encoding="utf-8")
    if json_path is not None:
        json_path.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    print(f"total {report['total_seconds']:.0f} s")


if __name__ == "__main__":
    main()
