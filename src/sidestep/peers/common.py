"""What both peer adapters share: the step around a peer's solve (`PeerController`), input
checks, the peers' influence and stop distances, the collision capsules as centred frames
(sidestep's own geometry diagnostics for a peer's step are `sidestep.control.diagnostics`).

Nothing here imports a peer library.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.control.diagnostics import Diagnostics
from sidestep.geometry.obstacles import SphereArrays
from sidestep.robots.chain import Chain

if TYPE_CHECKING:
    from sidestep.control.methods import AvoidanceParams, VelocityCommand

#: A peer's collision constraint stops a pair at this fraction of its influence distance (the
#: benchmark's 0.01 m of a 0.15 m band is 6.7%; relative, so that it scales with the scenario).
STOP_FRACTION = 0.05


def influence_distances(spheres: SphereArrays) -> tuple[FloatArray, FloatArray]:
    """Surface distances at which the peers' collision constraints act on each sphere.

    Returns:
        influence: shape (s,), sidestep's safety zone as a surface distance, ``safety_radii -
            radii`` (a capsule of radius r_c is in the zone when d - r - r_c is below it).
        stop: shape (s,), ``STOP_FRACTION * influence``, where the constraints stop a pair.
    """
    influence = spheres.safety_radii - spheres.radii
    return influence, STOP_FRACTION * influence


def no_spheres() -> SphereArrays:
    """An empty `SphereArrays` (s = 0)."""
    return SphereArrays(np.empty((0, 3)), np.empty((0, 3)), np.empty(0), np.empty(0), np.empty(0))


def z_to(direction: FloatArray) -> FloatArray:
    """The rotation, shape (3, 3), that turns +z onto the unit vector ``direction`` (3,).

    The shortest rotation (Rodrigues); a half turn about x for -z.
    """
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    v = np.cross([0.0, 0.0, 1.0], u)
    c = float(u[2])
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


class CapsuleFrames(NamedTuple):
    """The chain's collision capsules as shapes centred on their own frames, axis along z.

    Fields:
        links: shape (k,), the link (0..n-1) carrying each capsule.
        poses: shape (k, 4, 4), each capsule's frame in its link's frame: origin at the segment's
            midpoint, z along the segment (start to end).
        lengths: shape (k,), length of each axis segment (0 for a sphere).
        radii: shape (k,).
    """

    links: IntArray
    poses: FloatArray
    lengths: FloatArray
    radii: FloatArray


def capsule_frames(chain: Chain) -> CapsuleFrames:
    """`CapsuleFrames` of ``chain.collision``: the same surfaces, as peer shapes describe them."""
    bodies = chain.collision
    k = len(bodies.links)
    poses = np.tile(np.eye(4), (k, 1, 1))
    axes = bodies.ends - bodies.starts
    lengths = np.linalg.norm(axes, axis=1)
    for b in range(k):
        poses[b, :3, 3] = 0.5 * (bodies.starts[b] + bodies.ends[b])
        if lengths[b] > 0:
            poses[b, :3, :3] = z_to(axes[b])
    return CapsuleFrames(bodies.links.copy(), poses, lengths, bodies.radii.copy())


def check_inputs(chain: Chain, q: FloatArray, xd_ee: FloatArray) -> tuple[FloatArray, FloatArray]:
    """q (n,) and xd_ee (m,) as contiguous float arrays; `ValueError` on a wrong shape."""
    q = np.ascontiguousarray(q, dtype=float)
    xd_ee = np.ascontiguousarray(xd_ee, dtype=float)
    if q.shape != (chain.n_joints,):
        raise ValueError(f"q must have shape ({chain.n_joints},), got {q.shape}")
    if xd_ee.shape != (chain.task_dim,):
        raise ValueError(f"xd_ee must have shape ({chain.task_dim},), got {xd_ee.shape}")
    return q, xd_ee


class PeerController:
    """The step of a peer method (`sidestep.control.methods.StepController`): check the inputs,
    let the peer solve (`_solve`), and give its joint velocity with sidestep's own geometry
    diagnostics, so that every method's records mean the same.

    Args:
        chain: the robot.
        params: the scenario's parameters (only for the diagnostics: the peers' influence
            distance comes from each sphere's safety radius).
        period: the control period dt, s (the peer's time step).
        solver: a qpsolvers solver name.
    """

    def __init__(self, chain: Chain, params: AvoidanceParams, period: float, solver: str) -> None:
        if not period > 0:
            raise ValueError("period must be > 0")
        self.chain = chain
        self.params = params
        self.period = float(period)
        self.solver = solver
        self._diagnostics = Diagnostics(chain, params, period)

    def reset(self) -> None:
        """Forget state between plans (the peers keep none; the diagnostics do)."""
        self._diagnostics.reset()

    def evaluate(
        self,
        q: FloatArray,
        xd_ee: FloatArray,
        spheres: SphereArrays,
        waypoint: FloatArray | None = None,
    ) -> VelocityCommand:
        """One step: the joint velocity for joint positions q (n,) and tip velocity xd_ee (m,),
        with sidestep's geometry diagnostics; qd is NaN if the solve fails or is not finite
        (``waypoint`` is not used: the peers have no notion of one)."""
        q, xd_ee = check_inputs(self.chain, q, xd_ee)
        qd = self._solve(q, xd_ee, spheres)
        if qd is None or not np.all(np.isfinite(qd)):
            return self._diagnostics.failed(q, spheres)
        return self._diagnostics.command(qd, q, spheres)

    def _solve(self, q: FloatArray, xd_ee: FloatArray, spheres: SphereArrays) -> FloatArray | None:
        """The peer's joint velocity, shape (n,), for checked inputs; None if its solver fails."""
        raise NotImplementedError
