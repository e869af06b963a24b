"""NEO (Haviland & Corke, "NEO: A Novel Expeditious Optimisation Algorithm for Reactive Motion
Control of Manipulators", RA-L 2021) as roboticstoolbox-python implements it, on a sidestep Chain.

Each step solves one QP in x = (qd, slack), n + m variables:

    min  1/2 x^T diag(w_q, w_s) x + (-g / (l^p tau), 0)^T x
    s.t. J qd + slack = xd_ee                      (the tip task, m rows of rtb's ``jacob0``)
         joint_velocity_damper rows                 (rtb's, where the chain has position limits)
         collision damper rows, one per (capsule, sphere) pair within the influence distance
         -qd_max <= qd <= qd_max, |slack| <= slack_max

solved by qpsolvers (daqp by default). ``g`` is rtb's manipulability Jacobian ``jacobm`` of the
task rows, used only where it applies: a redundant task (m < n) whose Jacobian has full row rank;
where J J^T is singular it is left out.

The robot is an rtb ``Robot`` of ``Link``s built from the chain's fixed transforms (`chain_robot`),
so every chain sidestep plans works; each collision capsule is a spatialgeometry shape on its rtb
link (`Capsule`, on coal's capsule: the same surface as sidestep's, one pair per (capsule, sphere)
as in sidestep and mink).

The parameters are rtb's examples' for the Panda (w_q = 0.01, w_s = 100, slack_max = 10, limit
damper ps = 0.05 rad, pi = 0.9 rad), made free of the length unit and the control period: the
dampers keep their time constants, the cost and the slack bound are scaled by the reach and the
period, so that on the Panda at 0.01 s this is exactly rtb's QP. The collision damper acts from
sidestep's safety zone (as a surface distance) and stops a pair at
`sidestep.peers.common.STOP_FRACTION` of it.

Collision rows (``damper``): the default ``"closest-point"`` builds the row NEO's paper states
(the link's Jacobian at the closest point, along the normal); ``"rtb"`` is rtb's own
``Robot.link_collision_damper``, whose row is not the rate of the distance. The derivation of
the scaling and the check of rtb's row are in docs/peers.md.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

import coal
import numpy as np
import qpsolvers
import spatialgeometry as sg
from roboticstoolbox import ET, Link
from roboticstoolbox.robot.Robot import Robot
from spatialgeometry.geom.Shape import aabb_corners

from sidestep.arrays import FloatArray
from sidestep.control.methods import AvoidanceParams
from sidestep.geometry.obstacles import SphereArrays
from sidestep.geometry.vectors import cross3
from sidestep.peers.common import (
    PeerController,
    capsule_frames,
    influence_distances,
    z_to,
)
from sidestep.robots.chain import PRISMATIC, Chain

DamperRows = Literal["closest-point", "rtb"]

#: Cost weights of the joint velocities (rtb's examples' lambda) and of the task slack.
QD_WEIGHT = 0.01
SLACK_WEIGHT = 100.0
#: Bound on each slack, reference units (m/s; rad/s for orientation rows).
SLACK_BOUND = 10.0
#: rtb's examples' joint limit damper: stop and influence angles, rad.
LIMIT_STOP = 0.05
LIMIT_INFLUENCE = 0.9
#: Time constants of the dampers, s (peer_step's (0.15 - 0.01) m / 1 m/s and (0.9 - 0.05) rad /
#: 1 rad/s), and the least number of control periods they may take.
COLLISION_DAMPER_TIME = 0.14
LIMIT_DAMPER_TIME = 0.85
MIN_DAMPER_PERIODS = 2.0
#: The scales the weights were chosen for: `sidestep.robots.panda().reach` (m) and peer_step's
#: control period (s).
REFERENCE_REACH = 1.3192623327153459
REFERENCE_PERIOD = 0.01
#: How qpsolvers and its solver give up (returned as a NaN velocity, never raised).
_SOLVE_ERRORS = (qpsolvers.QPError, np.linalg.LinAlgError, ValueError)


#: a x b for shape (3,) vectors: the velocity law's own (`sidestep.geometry.vectors.cross3`), as
#: plain Python (numba's ``py_func``; the function itself under NUMBA_DISABLE_JIT=1), cheaper than
#: np.cross on 3-vectors.
_cross: Callable[[FloatArray, FloatArray], FloatArray]
_cross = getattr(cross3, "py_func", cross3)


class Capsule(sg.CollisionShape):  # type: ignore[misc]
    """A capsule for spatialgeometry, which has none: coal's capsule, centred on its frame with
    its axis segment along z.

    Args:
        radius: length unit.
        length: length of the axis segment (the capsule is ``length + 2 radius`` long).
        **kwargs: as for any spatialgeometry shape (``pose``, ``color``...).
    """

    _repr_params = ("radius", "length")

    def __init__(self, radius: float, length: float, **kwargs: Any) -> None:
        super().__init__(stype="capsule", **kwargs)
        self.radius = float(radius)
        self.length = float(length)

    def _init_coal(self) -> None:
        self.co = coal.CollisionObject(coal.Capsule(self.radius, self.length))
        self._cinit = True

    def to_dict(self) -> dict[str, Any]:
        shape: dict[str, Any] = super().to_dict()
        shape["radius"] = self.radius
        shape["length"] = self.length
        return shape

    def _local_corners(self) -> Any:
        r, h = self.radius, 0.5 * self.length + self.radius
        return aabb_corners([-r, -r, -h], [r, r, h])


def chain_robot(chain: Chain) -> tuple[Any, FloatArray]:
    """An rtb ``Robot`` of the chain, with a fixed last link ``"tip"`` at the chain's tip.

    rtb's joints move about or along their frame's z, so rtb's link i is sidestep's moved frame i
    turned by A_i (+z onto joint i's axis): link i's ETS is A_{i-1}^-1 T_parent_joint[i] A_i then
    ``Rz`` or ``tz``; the tip link's is A_{n-1}^-1 T_last_tip.

    Returns:
        robot: the rtb Robot (links 0..n-1 the joints' links, link n the tip), no collision shapes.
        turns: shape (n, 4, 4), A_i: rtb link i's frame in sidestep's frame i.
    """
    n = chain.n_joints
    turns = np.tile(np.eye(4), (n, 1, 1))
    links: list[Any] = []
    parent = None
    undo = np.eye(4)
    for i in range(n):
        turns[i, :3, :3] = z_to(chain.joint_axes[i])
        fixed = ET.SE3(undo @ chain.T_parent_joint[i] @ turns[i])
        joint = ET.tz(jindex=i) if chain.joint_types[i] == PRISMATIC else ET.Rz(jindex=i)
        qlim = [float(chain.lower[i]), float(chain.upper[i])]
        link = Link(fixed * joint, name=f"link{i}", parent=parent, qlim=qlim)
        links.append(link)
        parent = link
        undo = np.linalg.inv(turns[i])
    links.append(Link(ET.SE3(undo @ chain.T_last_tip), name="tip", parent=parent))
    return Robot(links, name=chain.name), turns


def attach_capsules(chain: Chain, robot: Any, turns: FloatArray) -> list[Capsule]:
    """Put a `Capsule` for each of ``chain.collision`` on its rtb link; returns them in order."""
    frames = capsule_frames(chain)
    shapes = []
    for link, pose, length, radius in zip(*frames, strict=True):
        shape = Capsule(radius, length, pose=np.linalg.inv(turns[link]) @ pose)
        robot.links[link].collision.append(shape)
        shapes.append(shape)
    return shapes


def manipulability_applies(chain: Chain, robot: Any, samples: int = 3) -> bool:
    """True when the manipulability gradient can act: a redundant task (m < n) whose Jacobian has
    full row rank at some of a few seeded random configurations (its rank is structural)."""
    m, n = chain.task_dim, chain.n_joints
    if m >= n:
        return False
    rng = np.random.default_rng(0)
    tip = robot.links[-1]
    for _ in range(samples):
        q = rng.uniform(-1.0, 1.0, n) * np.where(chain.joint_types == PRISMATIC, chain.reach, 1.0)
        J = robot.jacob0(q, end=tip)[chain.task_rows]
        if np.linalg.matrix_rank(J, tol=1e-9 * max(1.0, float(np.abs(J).max()))) == m:
            return True
    return False


class NeoController(PeerController):
    """NEO on the chain: see the module docstring for the QP and its parameters.

    Args:
        chain: the robot.
        params: the scenario's parameters (only for sidestep's diagnostics: the influence
            distance comes from each sphere's safety radius).
        period: the control period dt, s.
        damper: ``"closest-point"`` (NEO's collision row at the closest point, the default) or
            ``"rtb"`` (``Robot.link_collision_damper`` as rtb computes it).
        manipulability: False leaves the manipulability gradient out even where it applies.
        solver: a qpsolvers solver name.

    Attributes:
        slack: shape (m,), the task slack of the last solve (J qd = xd_ee - slack); NaN after a
            failed solve.
    """

    def __init__(
        self,
        chain: Chain,
        params: AvoidanceParams,
        period: float,
        *,
        damper: DamperRows = "closest-point",
        manipulability: bool = True,
        solver: str = "daqp",
    ) -> None:
        if damper not in ("closest-point", "rtb"):
            raise ValueError("damper must be 'closest-point' or 'rtb'")
        super().__init__(chain, params, period, solver)
        self.damper = damper
        self.use_manipulability = manipulability
        self.robot, self._turns = chain_robot(chain)
        self._links = self.robot.links
        self._tip = self._links[-1]
        self.capsules = attach_capsules(chain, self.robot, self._turns)
        self._capsule_links = chain.collision.links
        self._set_cost()
        self._set_limit_damper()
        self._obstacles: list[Any] = []
        self._obstacle_radii = np.empty(0)
        self._obstacle_states = np.empty((0, 6))

    # ---- set-up -------------------------------------------------------------------------------

    def _set_cost(self) -> None:
        """Weights, gradient scale and bounds of the QP (module docstring)."""
        chain = self.chain
        n, m = chain.n_joints, chain.task_dim
        scale = chain.reach / REFERENCE_REACH
        tau = self.period / REFERENCE_PERIOD
        prismatic = chain.joint_types == PRISMATIC
        position = chain.task_rows < 3
        qd_weights = np.where(prismatic, QD_WEIGHT / scale**2, QD_WEIGHT)
        slack_weights = np.where(position, SLACK_WEIGHT / scale**2, SLACK_WEIGHT)
        self._P = np.diag(np.r_[qd_weights, slack_weights])
        self._gradient_scale = 1.0 / (scale ** int(position.sum()) * tau)
        slack_bound = np.where(position, SLACK_BOUND * scale, SLACK_BOUND)
        self._upper = np.r_[chain.velocity_limits, slack_bound]
        self._lower = -self._upper
        self._A_slack = np.eye(m)
        self._axes = [row in chain.task_rows for row in range(6)]
        self._manipulability = self.use_manipulability and manipulability_applies(chain, self.robot)
        self.slack = np.zeros(m)
        self._c = np.zeros(n + m)

    def _set_limit_damper(self) -> None:
        """Groups of joints sharing rtb ``joint_velocity_damper`` parameters (ps, pi, gain)."""
        chain = self.chain
        finite = np.isfinite(chain.lower) | np.isfinite(chain.upper)
        self._limit_groups: list[tuple[float, float, float, np.ndarray]] = []
        turn = 2.0 * np.pi
        revolute = np.flatnonzero(finite & (chain.joint_types != PRISMATIC))
        if len(revolute):
            self._limit_groups.append(self._limit_group(LIMIT_STOP, LIMIT_INFLUENCE, revolute))
        for j in np.flatnonzero(finite & (chain.joint_types == PRISMATIC)):
            span = float(chain.upper[j] - chain.lower[j])
            if not np.isfinite(span):  # one-sided: a full turn stands for the reach
                span = chain.reach
            group = self._limit_group(LIMIT_STOP * span / turn, LIMIT_INFLUENCE * span / turn, [j])
            self._limit_groups.append(group)

    def damper_time(self, time: float) -> float:
        """A damper's time constant, s: ``time``, but at least `MIN_DAMPER_PERIODS` periods."""
        return max(time, MIN_DAMPER_PERIODS * self.period)

    def _limit_group(
        self, stop: float, influence: float, joints: Any
    ) -> tuple[float, float, float, np.ndarray]:
        gain = (influence - stop) / self.damper_time(LIMIT_DAMPER_TIME)
        return stop, influence, gain, np.asarray(joints, dtype=np.int64)

    def _spheres(self, spheres: SphereArrays) -> list[Any]:
        """spatialgeometry spheres at this call's centres and velocities (rebuilt only if the
        radii change; a sphere is moved only if its centre or velocity changed)."""
        if not np.array_equal(spheres.radii, self._obstacle_radii):
            self._obstacles = [sg.Sphere(radius=float(r)) for r in spheres.radii]
            self._obstacle_radii = spheres.radii.copy()
            self._obstacle_states = np.full((len(spheres.radii), 6), np.nan)
        states = np.c_[spheres.centers, spheres.velocities]
        for j in np.flatnonzero(np.any(states != self._obstacle_states, axis=1)):
            T = np.eye(4)
            T[:3, 3] = spheres.centers[j]
            self._obstacles[j].T = T
            self._obstacles[j].v = np.r_[spheres.velocities[j], 0.0, 0.0, 0.0]
        self._obstacle_states = states
        return self._obstacles

    # ---- the step -----------------------------------------------------------------------------

    def update(self, q: FloatArray, spheres: SphereArrays) -> list[Any]:
        """Move rtb's links and their capsules to q (what rtb's own simulator step does) and the
        obstacle spheres to this call's centres; returns the spheres (spatialgeometry)."""
        obstacles = self._spheres(spheres)
        self.robot.q = q
        self.robot._update_link_tf(q)
        self.robot.update()
        return obstacles

    def _solve(self, q: FloatArray, xd_ee: FloatArray, spheres: SphereArrays) -> FloatArray | None:
        """NEO's QP at q for the tip velocity xd_ee (module docstring); sets `slack` (NaN when
        the QP fails or is not finite, and then None)."""
        n = self.chain.n_joints
        obstacles = self.update(q, spheres)
        J0 = self.robot.jacob0(q, end=self._tip)
        A_eq = np.c_[J0[self.chain.task_rows], self._A_slack]
        self._c[:n] = -self._gradient(q, J0)
        G, h = self._inequalities(q, spheres, obstacles)
        try:
            x = qpsolvers.solve_qp(
                self._P,
                self._c,
                G,
                h,
                A_eq,
                xd_ee,
                lb=self._lower,
                ub=self._upper,
                solver=self.solver,
            )
        except _SOLVE_ERRORS:
            x = None
        if x is None or not np.all(np.isfinite(x)):
            self.slack = np.full(self.chain.task_dim, np.nan)
            return None
        self.slack = np.asarray(x[n:], dtype=float)
        return np.asarray(x[:n], dtype=float)

    def _gradient(self, q: FloatArray, J0: FloatArray) -> FloatArray:
        """rtb's ``jacobm`` of the task rows, scaled (module docstring); zero where it does not
        apply or J J^T is singular. Shape (n,)."""
        if not self._manipulability:
            return np.zeros(self.chain.n_joints)
        try:
            g = self.robot.jacobm(q, J=J0, end=self._tip, axes=self._axes)
        except np.linalg.LinAlgError:
            return np.zeros(self.chain.n_joints)
        return np.asarray(g, dtype=float).reshape(-1) * self._gradient_scale

    def _inequalities(
        self, q: FloatArray, spheres: SphereArrays, obstacles: list[Any]
    ) -> tuple[FloatArray | None, FloatArray | None]:
        """G x <= h of the limit and collision dampers (None, None if there are no rows)."""
        rows, bounds = self._limit_rows(q)
        influence, stop = influence_distances(spheres)
        gains = (influence - stop) / self.damper_time(COLLISION_DAMPER_TIME)
        if self.damper == "rtb":
            more, more_bounds = self._rtb_collision_rows(q, obstacles, influence, stop, gains)
        else:
            more, more_bounds = self._collision_rows(q, spheres, obstacles, influence, stop, gains)
        rows += more
        bounds += more_bounds
        if not rows:
            return None, None
        G = np.vstack(rows)
        return np.c_[G, np.zeros((G.shape[0], self.chain.task_dim))], np.concatenate(bounds)

    def _limit_rows(self, q: FloatArray) -> tuple[list[FloatArray], list[FloatArray]]:
        """rtb's ``joint_velocity_damper`` rows, one per joint with a position limit."""
        rows, bounds = [], []
        n = self.chain.n_joints
        for stop, influence, gain, joints in self._limit_groups:
            A, b = self.robot.joint_velocity_damper(q, stop, influence, n, gain)
            rows.append(A[joints])
            bounds.append(b[joints])
        return rows, bounds

    def _collision_rows(
        self,
        q: FloatArray,
        spheres: SphereArrays,
        obstacles: list[Any],
        influence: FloatArray,
        stop: FloatArray,
        gains: FloatArray,
    ) -> tuple[list[FloatArray], list[FloatArray]]:
        """NEO's damper at the closest point, one row per (capsule, sphere) pair within influence:
        n^T J(p) qd <= xi (d - ds) / (di - ds) + n^T v, n the unit normal from the capsule's
        closest point p toward the sphere's centre, v the sphere's velocity."""
        rows: list[FloatArray] = []
        bounds: list[FloatArray] = []
        jacobians: dict[int, FloatArray] = {}
        n = self.chain.n_joints
        for j, obstacle in enumerate(obstacles):
            center = spheres.centers[j]
            for shape, link in zip(self.capsules, self._capsule_links, strict=True):
                d, point, _ = shape.closest_point(obstacle, influence[j])
                if d is None:
                    continue
                normal = center - point
                normal /= np.sqrt(normal @ normal)
                if link not in jacobians:
                    jacobians[link] = self.robot.jacob0(q, end=self._links[link])
                J = jacobians[link]
                row = np.zeros(n)
                row[: J.shape[1]] = (
                    normal @ J[:3] + _cross(point - self._links[link]._wT[:3, 3], normal) @ J[3:]
                )
                rows.append(row[None, :])
                bound = gains[j] * (d - stop[j]) / (influence[j] - stop[j])
                bounds.append(np.array([bound + normal @ spheres.velocities[j]]))
        return rows, bounds

    def _rtb_collision_rows(
        self,
        q: FloatArray,
        obstacles: list[Any],
        influence: FloatArray,
        stop: FloatArray,
        gains: FloatArray,
    ) -> tuple[list[FloatArray], list[FloatArray]]:
        """rtb's ``link_collision_damper`` rows for each sphere, as rtb computes them."""
        rows: list[FloatArray] = []
        bounds: list[FloatArray] = []
        first = self._links[0]
        for j, obstacle in enumerate(obstacles):
            A, b = self.robot.link_collision_damper(
                obstacle, q, influence[j], stop[j], gains[j], start=first, end=self._tip
            )
            if A is not None:
                rows.append(np.atleast_2d(A))
                bounds.append(np.atleast_1d(b).reshape(-1))
        return rows, bounds
