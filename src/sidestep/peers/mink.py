"""mink differential IK (https://github.com/kevinzakka/mink) on a MuJoCo model built from a
sidestep Chain.

The model (`chain_spec`, `chain_model`), built with ``mujoco.MjSpec``:

* one body per joint, nested, at the chain's fixed transforms ``T_parent_joint``; each body has
  its joint (hinge or slide) about or along the chain's axis, with the chain's position limits
  where they are finite (radians: the spec's compiler is set to radians);
* each collision capsule of ``chain.collision`` as a capsule geom on its link's body (a sphere
  geom where the segment has zero length), of exactly sidestep's radius (MuJoCo refuses a zero
  size at compile time, so a placeholder is compiled and the true radius, 0 included, written
  into ``model.geom_size`` afterwards; the placeholder only enlarges the broad-phase bound);
* a site ``"tip"`` at ``T_last_tip`` on the last body;
* one mocap body per obstacle sphere, each with one sphere geom. Mocap bodies are their own
  welds, so mink keeps every (arm geom, sphere geom) pair. mink drops a pair when one geom's weld
  is the parent weld of the other's; a geom on the world body (weld 0) is the parent weld of the
  first link, and so is a geom on a fixed base body between the world and the arm, because MuJoCo
  welds a body without joints to its parent: such a base would not help. With mocap spheres all
  n_capsules * n_spheres pairs are checked (the Panda: 160, against 140 with spheres on the
  world body).

Every control period the mocap bodies are put at the spheres' centres (``data.mocap_pos``) before
``Configuration.update``. The obstacle geoms are added when the spheres are first seen (their
number is not known before the first call) and rebuilt only if their number, radii or safety
radii change.

The step: a ``FrameTask`` on the tip site (position cost 1; orientation cost 1 only if the task has
orientation rows, else 0) targeted at the current tip pose T = (R, p) moved by the commanded twist
for one period, T exp(dt (R^T v, R^T w)) (for a position task p + v dt, R kept). mink's error is
the log of the remaining motion in the tip's frame and its Jacobian carries the SE(3) Jacobian of
log, which maps that twist to itself: the QP's solution is J qd = xd_ee exactly, to first order
(a target of p + v dt with exp(w dt) R instead is off by O(|v| |w| dt)). Then ``solve_ik`` with

* ``ConfigurationLimit`` if any joint has position limits;
* ``VelocityLimit`` of the joints with finite speed limits;
* one ``CollisionAvoidanceLimit`` per distinct influence distance between every arm geom and the
  spheres that have it: ``collision_detection_distance`` = sidestep's safety zone as a surface
  distance (``safety_radii - radii``), ``minimum_distance_from_collisions`` = 5% of it
  (`sidestep.peers.common.STOP_FRACTION`), mink's default gain 0.85.

mink's collision bound is ``gain (d - d_min) / dt`` on the QP's variable, which is the
displacement dq = qd dt (mink's position and velocity limits bound dq with ``q_max - q`` and
``v_max dt``). The closing speed is thus bounded by gain (d - d_min) / dt^2, 1/dt times a damper
that closes a fraction ``gain`` of the gap per step: at dt = 0.01 s the limit binds only once the
gap left to d_min is below 1/85 of what the pair would close in that step. ``bound="per-step"``
sets the limit's gain to 0.85 dt (dt in seconds), so that a pair closes at most 85% of its gap per
step; the default ``"mink"`` keeps mink's bound.
"""

from __future__ import annotations

from typing import Any, Literal, NamedTuple

import mink
import mujoco
import numpy as np
import qpsolvers

from sidestep.arrays import FloatArray
from sidestep.control.methods import AvoidanceParams
from sidestep.geometry.obstacles import SphereArrays
from sidestep.peers.common import (
    PeerController,
    capsule_frames,
    influence_distances,
    no_spheres,
)
from sidestep.robots.chain import PRISMATIC, Chain

CollisionBound = Literal["mink", "per-step"]

#: mink's CollisionAvoidanceLimit default gain (the fraction of the gap closed per step).
COLLISION_GAIN = 0.85
#: Names in the model.
TIP_SITE = "tip"
#: Where mink or qpsolvers give up (returned as a NaN velocity, never raised).
_SOLVE_ERRORS = (mink.NoSolutionFound, qpsolvers.QPError, np.linalg.LinAlgError, ValueError)


def _quat(R: FloatArray) -> FloatArray:
    """MuJoCo's (w, x, y, z) quaternion of a rotation matrix (3, 3)."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(R, dtype=float).reshape(9))
    return quat


def _placeholder(radius: float, scale: float) -> float:
    """A size MuJoCo compiles (it must be > 0); the true radius is written after compiling."""
    return radius if radius > 0 else 1e-6 * scale


def chain_spec(chain: Chain) -> tuple[Any, list[str]]:
    """The arm as an ``mujoco.MjSpec``: nested bodies ``link0..``, their joints, the capsule geoms
    ``capsule0..`` (in ``chain.collision`` order) and the ``"tip"`` site. Returns the spec and the
    capsule geom names."""
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    parent = spec.worldbody
    bodies = []
    for i in range(chain.n_joints):
        T = chain.T_parent_joint[i]
        body = parent.add_body(
            name=f"link{i}",
            pos=T[:3, 3],
            quat=_quat(T[:3, :3]),
            mass=1.0,  # kinematics only; MuJoCo needs a mass on moving bodies
            inertia=[1.0, 1.0, 1.0],
            explicitinertial=True,
        )
        _add_joint(chain, i, body)
        bodies.append(body)
        parent = body
    parent.add_site(
        name=TIP_SITE, pos=chain.T_last_tip[:3, 3], quat=_quat(chain.T_last_tip[:3, :3])
    )
    names = []
    for b, (link, pose, length, radius) in enumerate(zip(*capsule_frames(chain), strict=True)):
        name = f"capsule{b}"
        kind = mujoco.mjtGeom.mjGEOM_CAPSULE if length > 0 else mujoco.mjtGeom.mjGEOM_SPHERE
        bodies[link].add_geom(
            name=name,
            type=kind,
            pos=pose[:3, 3],
            quat=_quat(pose[:3, :3]),
            size=[_placeholder(float(radius), chain.reach), 0.5 * float(length), 0.0],
        )
        names.append(name)
    return spec, names


def _add_joint(chain: Chain, i: int, body: Any) -> None:
    """Joint i on its body: hinge or slide, the chain's axis and (finite) position limits."""
    kind = mujoco.mjtJoint.mjJNT_SLIDE
    if chain.joint_types[i] != PRISMATIC:
        kind = mujoco.mjtJoint.mjJNT_HINGE
    joint = body.add_joint(name=chain.joint_names[i], type=kind, axis=chain.joint_axes[i])
    lower, upper = float(chain.lower[i]), float(chain.upper[i])
    if np.isfinite(lower) or np.isfinite(upper):
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.range = [max(lower, -mujoco.mjMAXVAL), min(upper, mujoco.mjMAXVAL)]
    else:
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE


class Scene(NamedTuple):
    """A compiled model of the arm and s obstacle spheres, with mink's objects on it.

    Fields:
        model, configuration: the MuJoCo model and mink's Configuration (its data).
        capsules: shape (k,), the arm's geom ids in ``chain.collision`` order.
        spheres: shape (s,), the sphere geom ids; ``mocap``: their mocap indices.
        collision: the CollisionAvoidanceLimits (one per distinct influence distance).
        limits: every limit passed to ``solve_ik``.
        radii, influence: the spheres' radii and influence distances the scene was built for.
    """

    model: Any
    configuration: Any
    capsules: np.ndarray
    spheres: np.ndarray
    mocap: np.ndarray
    collision: list[Any]
    limits: list[Any]
    radii: FloatArray
    influence: FloatArray


def chain_model(
    chain: Chain, radii: FloatArray | None = None
) -> tuple[Any, np.ndarray, np.ndarray]:
    """The compiled model of the arm and one mocap sphere per radius (shape (s,), none if None).

    Returns:
        model: the MjModel, geom sizes exactly sidestep's radii.
        capsules: shape (k,), the arm's geom ids in ``chain.collision`` order.
        spheres: shape (s,), the obstacle sphere geom ids (bodies ``obstacle0..``, mocap).
    """
    radii = np.empty(0) if radii is None else np.asarray(radii, dtype=float)
    spec, names = chain_spec(chain)
    for j, radius in enumerate(radii):
        body = spec.worldbody.add_body(name=f"obstacle{j}", mocap=True)
        body.add_geom(
            name=f"sphere{j}",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[_placeholder(float(radius), chain.reach), 0.0, 0.0],
        )
    model = spec.compile()
    capsules = np.array([model.geom(name).id for name in names], dtype=np.int64)
    spheres = np.array([model.geom(f"sphere{j}").id for j in range(len(radii))], dtype=np.int64)
    model.geom_size[capsules, 0] = chain.collision.radii
    model.geom_size[spheres, 0] = radii
    return model, capsules, spheres


class MinkController(PeerController):
    """mink differential IK with collision avoidance on the chain (see the module docstring).

    Args:
        chain: the robot.
        params: the scenario's parameters (only for sidestep's diagnostics: the peers' influence
            distance comes from each sphere's safety radius).
        period: the control period dt, s (mink's dt).
        bound: ``"mink"`` (mink's collision bound, the default) or ``"per-step"`` (gain 0.85 dt,
            see the module docstring).
        damping: ``solve_ik``'s Levenberg-Marquardt damping (mink's default 1e-12). The QP's
            Hessian J^T J + damping I is singular but for it; at the default daqp's solution
            follows the command to J qd = xd_ee within ~2e-4 relative on the Panda (a loss of
            precision), at 1e-11 reach^2 within ~1e-9 (the damping's own bias).
        solver: a qpsolvers solver name.
    """

    def __init__(
        self,
        chain: Chain,
        params: AvoidanceParams,
        period: float,
        *,
        bound: CollisionBound = "mink",
        damping: float = 1e-12,
        solver: str = "daqp",
    ) -> None:
        if bound not in ("mink", "per-step"):
            raise ValueError("bound must be 'mink' or 'per-step'")
        super().__init__(chain, params, period, solver)
        self.bound = bound
        self.damping = float(damping)
        position = len(chain.position_rows) > 0
        self.task = mink.FrameTask(
            TIP_SITE,
            "site",
            position_cost=1.0 if position else 0.0,
            orientation_cost=1.0 if chain.has_orientation else 0.0,
        )
        self._position_rows = chain.position_rows
        self._rotation_rows = chain.task_rows[chain.task_rows >= 3] - 3
        self._position_index = np.flatnonzero(chain.task_rows < 3)
        self._rotation_index = np.flatnonzero(chain.task_rows >= 3)
        self.scene = self._build(no_spheres())

    # ---- set-up -------------------------------------------------------------------------------

    def _build(self, spheres: SphereArrays) -> Scene:
        """The model with these spheres, its Configuration and the limits."""
        model, capsules, sphere_geoms = chain_model(self.chain, spheres.radii)
        configuration = mink.Configuration(model)
        limits: list[Any] = []
        if np.any(model.jnt_limited):
            limits.append(mink.ConfigurationLimit(model))
        speeds = {
            name: float(speed)
            for name, speed in zip(self.chain.joint_names, self.chain.velocity_limits, strict=True)
            if np.isfinite(speed)
        }
        if speeds:
            limits.append(mink.VelocityLimit(model, speeds))
        influence, stop = influence_distances(spheres)
        collision = []
        for value in np.unique(influence):
            group = sphere_geoms[influence == value]
            limit = mink.CollisionAvoidanceLimit(
                model,
                [(capsules.tolist(), group.tolist())],
                gain=COLLISION_GAIN,
                minimum_distance_from_collisions=float(stop[influence == value][0]),
                collision_detection_distance=float(value),
            )
            if self.bound == "per-step":
                limit.gain = COLLISION_GAIN * self.period
            collision.append(limit)
        limits += collision
        mocap = model.body_mocapid[model.geom_bodyid[sphere_geoms]]
        return Scene(
            model,
            configuration,
            capsules,
            sphere_geoms,
            mocap,
            collision,
            limits,
            spheres.radii.copy(),
            influence,
        )

    def _scene_for(self, spheres: SphereArrays) -> Scene:
        """The scene, rebuilt if the spheres' number, radii or influence distances changed."""
        scene = self.scene
        influence = spheres.safety_radii - spheres.radii
        if not (
            np.array_equal(spheres.radii, scene.radii)
            and np.array_equal(influence, scene.influence)
        ):
            scene = self.scene = self._build(spheres)
        return scene

    # ---- the step -----------------------------------------------------------------------------

    def update(self, q: FloatArray, spheres: SphereArrays) -> Scene:
        """Put the spheres' mocap bodies at their centres and run mink's forward kinematics at q."""
        scene = self._scene_for(spheres)
        scene.configuration.data.mocap_pos[scene.mocap] = spheres.centers
        scene.configuration.update(q)
        return scene

    def _solve(self, q: FloatArray, xd_ee: FloatArray, spheres: SphereArrays) -> FloatArray | None:
        """mink's ``solve_ik`` at q for the tip target xd_ee leads to in one period (mink keeps
        no state: the configuration is set every call)."""
        scene = self.update(q, spheres)
        self.task.set_target(self._target(scene.configuration, xd_ee))
        try:
            qd = mink.solve_ik(
                scene.configuration,
                [self.task],
                self.period,
                self.solver,
                damping=self.damping,
                limits=scene.limits,
            )
        except _SOLVE_ERRORS:
            return None
        return np.asarray(qd, dtype=float)

    def _target(self, configuration: Any, xd_ee: FloatArray) -> Any:
        """The tip's current pose T = (R, p) moved by the twist xd_ee for one period:
        T exp(dt (R^T v, R^T w)), v and w the commanded linear and angular velocity (world frame;
        w = 0 without orientation rows, when this is p + v dt with R kept)."""
        pose = configuration.get_transform_frame_to_world(TIP_SITE, "site")
        R = pose.rotation().as_matrix()
        twist = np.zeros(6)
        twist[self._position_rows] = xd_ee[self._position_index]
        twist[3 + self._rotation_rows] = xd_ee[self._rotation_index]
        body = np.r_[R.T @ twist[:3], R.T @ twist[3:]] * self.period
        return pose @ mink.SE3.exp(body)
