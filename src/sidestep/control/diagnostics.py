"""sidestep's own geometry diagnostics for a joint velocity that its velocity law did not make
(a peer's step, a row of a global plan): the per-link clearances, closest spheres and active
pairs of the plain pseudo-inverse kernel.

Here, in control/, so that both `sidestep.peers` and `sidestep.planning.global_plan` take it
without planning/ importing peers/.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.control.methods import AvoidanceParams, Controller, VelocityCommand
from sidestep.geometry.obstacles import SphereArrays
from sidestep.robots.chain import Chain


class Diagnostics:
    """sidestep's geometry diagnostics for a joint velocity another method made (a peer's, a
    global plan's), so every metric is computed by the same kernel whatever the method.

    Everything comes from one call of the plain pseudo-inverse `Controller` (the same velocity-law
    kernel, avoidance off, a zero command: a cheap call) without look-ahead, so that its count of
    (capsule, sphere) pairs inside their safety zone, ``n_active``, is the number of pairs within
    the peers' influence distance now (`influence_distances`); the per-link clearance and closest
    sphere are the planner's own.

    Args:
        chain: the robot.
        params: the scenario's parameters.
        period: the control period, s.
    """

    def __init__(self, chain: Chain, params: AvoidanceParams, period: float) -> None:
        self.chain = chain
        now = dataclasses.replace(params, lookahead_steps=0.0)
        self._controller = Controller(chain, now, "pinv", period)
        self._zero = np.zeros(chain.task_dim)

    def reset(self) -> None:
        """Forget the reference controller's state (it keeps none that matters here)."""
        self._controller.reset()

    def command(self, qd: FloatArray, q: FloatArray, spheres: SphereArrays) -> VelocityCommand:
        """The `VelocityCommand` carrying a peer's joint velocity qd (n,) at q (n,).

        priority is 0, tip_in_zone False and the limit fields their defaults: the peers have no
        such notions.
        """
        reference = self._controller.evaluate(q, self._zero, spheres)
        return VelocityCommand(
            qd=qd,
            link_clearance=reference.link_clearance,
            closest_sphere=reference.closest_sphere,
            priority=0.0,
            n_active=reference.n_active,
            tip_in_zone=False,
        )

    def failed(self, q: FloatArray, spheres: SphereArrays) -> VelocityCommand:
        """The command for a failed solve: qd all NaN (the planner reports "diverged")."""
        return self.command(np.full(self.chain.n_joints, np.nan), q, spheres)
