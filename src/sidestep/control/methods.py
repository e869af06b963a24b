"""The methods sidestep plans with, in one registry, and the online controller over them.

Every method turns (q, commanded tip velocity, spheres) into a joint velocity through one
protocol, `StepController`, so the planner, the metrics and the figures treat them alike. Most
are configurations of the single velocity-law kernel (`sidestep.control.law`):

* ``gp-wadv`` (default): the paper's law with METHOD.md section 5's safeguards: damped inverses,
  the k-free derived form, compensation of the applied primary motion, tip deviation inside a
  safety zone and obstacle-velocity feed-forward.
* ``paper-literal``: eq 20 as printed, undamped, (J_d N)^+ with N = k P, no safeguards.
* ``pinv``: pseudo-inverse path following (damped like gp-wadv), no avoidance.
* ``mk85``: Maciejewski & Klein 1985: the single closest (capsule, sphere) pair escapes at
  alpha v0 through the null space, activated by lambda(d), the path kept at full speed.
* ``gp-gradient``: Liegeois 1977: the null-space projection of the gradient of a clearance
  potential, at a fixed gain (`sidestep.control.law`'s ``GRADIENT``).

The peers are adapters over other libraries, imported only when used (``pip install
"sidestep[peers]"``): ``neo`` (roboticstoolbox-python's NEO QP) and ``mink`` (mink's
differential IK with collision limits), see `sidestep.peers`.

``global`` is not a controller: it plans the whole known path at once (a layered graph of
inverse-kinematics samples searched for the cheapest collision-free chain,
`sidestep.planning.global_plan`), named here by an import string so that this package never
imports the planner; ``gp-wadv+global`` is gp-wadv with the global planner taking over where it
stalls (`sidestep.planning.fallback`).

Only ``gp-wadv`` steers joints off their position limits through the null space; every kernel
method's velocity is scaled down where it would pass a joint's speed or position limit
(`sidestep.control.law.limit_step`).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.control.checks import PROBLEMS, SPHERE_PROBLEMS, first_bad_input
from sidestep.control.law import (
    ACCELERATION_LIMIT,
    CLOSEST_PAIR,
    GRADIENT,
    NO_LIMIT,
    POSITION_LIMIT,
    VELOCITY_LIMIT,
    LawParams,
    initial_law_state,
    joint_velocity_from_tuples,
)
from sidestep.control.self_avoidance import self_avoidance
from sidestep.errors import ControllerInputError, MethodUnavailableError
from sidestep.geometry.cloud import CloudArrays, PointCloud, cloud_arrays
from sidestep.geometry.obstacles import SphereArrays
from sidestep.geometry.proxies import owner_of_proxies, with_proxies
from sidestep.geometry.shapes import ShapeArrays
from sidestep.robots.chain import PRISMATIC, Chain
from sidestep.robots.self_collision import SelfCollision

NullspaceForm = Literal["derived", "literal"]
LimitKind = Literal["", "position", "velocity", "acceleration"]
#: The names of the law's limit kinds (`sidestep.control.law.NO_LIMIT`, ...).
LIMIT_KINDS: dict[int, LimitKind] = {
    NO_LIMIT: "",
    POSITION_LIMIT: "position",
    VELOCITY_LIMIT: "velocity",
    ACCELERATION_LIMIT: "acceleration",
}


@dataclass(frozen=True)
class AvoidanceParams:
    """Scenario-wide parameters of the method (METHOD.md section 4, names of section 9).

    Attributes:
        safety_radius: d_m, default radius of every safety zone (from the sphere's centre).
        full_priority_radius: d_i, default radius of full avoidance priority.
        escape_speed: v0, ideal escape speed, length/s.
        nullspace_gain: k of eq 6 (paper: 6).
        nullspace_form: ``"derived"`` (N (J_d N)^+, k cancels; the default because it is what
            substituting eq 10 into eq 7 gives, and the closest point then escapes at exactly
            alpha v0) or ``"literal"`` ((J_d N)^+ as eq 15-20 print it, avoidance scaled by 1/k).
        damping: damping of J^+ and of (J_d N)^+, as a fraction of the chain's reach.
        feedforward: add a moving obstacle's approach speed to the escape speed.
        tip_deviation: let the tip leave the path inside a safety zone.
        lookahead_steps: zones of moving spheres are centred where each sphere will be this many
            control periods ahead (see `sidestep.control.law.LawParams.lookahead`); 0 disables.
        damper: bound every pair's closing speed by its clearance (a velocity damper), solved
            with the joint limits in the safety filter (`sidestep.control.filter`), and check the
            bound over the whole period.
        directional_blend: slow the path (the (1 - Lambda) blend) only where it closes on an
            obstacle (`sidestep.control.law.LawParams.directional_blend`).
        joint_weights: the joint metric, one positive weight per joint (cost w_j qd_j^2); None
            gives the physical default of `joint_scales` (1 per revolute joint, 1 / reach^2 per
            prismatic joint), so a plan does not depend on the length unit.
        acceleration_limits: keep each joint within the robot's acceleration limits
            (`Chain.acceleration_limits`, where it has them) from one control period to the
            next, from rest, in the safety filter; a damper that could not otherwise be met
            overrides them (`sidestep.control.law.ACCEL_YIELD`).
        global_samples: the global planner's resolution: samples of the posture kept at each path
            point (`sidestep.planning.global_plan`).
        recovery: when a plan stalls, search the self-motion for a configuration from which
            progress resumes (the paper's Remark 1, `sidestep.planning.recovery`; only methods
            whose registry entry ``recovers``).
        limit_band: joints within this fraction of their range from a position limit are pushed
            away from it through the null space (`sidestep.control.law.LawParams.limit_band`).
        limit_time: s, how fast a joint is pushed out of its limit band (band / limit_time, or
            its speed limit if lower).
    """

    safety_radius: float
    full_priority_radius: float
    escape_speed: float
    nullspace_gain: float = 6.0
    nullspace_form: NullspaceForm = "derived"
    damping: float = 0.02
    feedforward: bool = True
    tip_deviation: bool = True
    lookahead_steps: float = 1.0
    damper: bool = True
    limit_band: float = 0.1
    limit_time: float = 0.5
    directional_blend: bool = True
    joint_weights: tuple[float, ...] | None = None
    recovery: bool = True
    acceleration_limits: bool = True
    global_samples: int = 16

    def __post_init__(self) -> None:
        positive = {
            "safety_radius": self.safety_radius,
            "escape_speed": self.escape_speed,
            "nullspace_gain": self.nullspace_gain,
            "damping": self.damping,
        }
        for name, value in positive.items():
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"AvoidanceParams.{name} must be a finite number > 0")
        if not 0 <= self.full_priority_radius < self.safety_radius:
            raise ValueError("AvoidanceParams.full_priority_radius must be in [0, safety_radius)")
        if not (np.isfinite(self.lookahead_steps) and self.lookahead_steps >= 0):
            raise ValueError("AvoidanceParams.lookahead_steps must be a finite number >= 0")
        if not 0 <= self.limit_band < 0.5:
            raise ValueError("AvoidanceParams.limit_band must be in [0, 0.5)")
        if not (np.isfinite(self.limit_time) and self.limit_time > 0):
            raise ValueError("AvoidanceParams.limit_time must be a finite number > 0")
        if self.nullspace_form not in ("derived", "literal"):
            raise ValueError("AvoidanceParams.nullspace_form must be 'derived' or 'literal'")
        if isinstance(self.global_samples, bool) or not (
            isinstance(self.global_samples, int) and self.global_samples >= 1
        ):
            raise ValueError("AvoidanceParams.global_samples must be an integer >= 1")
        if self.joint_weights is not None and not all(
            np.isfinite(w) and w > 0 for w in self.joint_weights
        ):
            raise ValueError("AvoidanceParams.joint_weights must be finite numbers > 0")


#: The safety filter's weight on a change of the tip's velocity, relative to the same change in
#: the null space (times 1 / reach^2, so it is unit-free): the filter moves the tip only where
#: moving links through the null space would cost 100 times more.
TIP_WEIGHT = 100.0

#: `Controller.evaluate`'s default gain toward a preferred posture, 1/s: the null-space part of
#: the posture error closes in about a second (as a posture task's gain in mink or pink).
POSTURE_GAIN = 1.0

#: The safety filter's sweeps at most (`sidestep.control.filter`).
FILTER_SWEEPS = 100


def joint_scales(chain: Chain, weights: tuple[float, ...] | None = None) -> FloatArray:
    """The law's joint scales s_j = 1 / sqrt(w_j), shape (n,) (METHOD.md section 7).

    The redundancy resolution minimises sum w_j qd_j^2. The default weighs a revolute joint's
    radian like a prismatic joint's reach of the chain (w = 1 / reach^2): either moves the tip by
    about one reach, and the metric, so the plan, is the same in mm and in m.

    Raises:
        ValueError: ``weights`` does not hold one weight per joint.
    """
    if weights is None:
        prismatic = chain.joint_types == PRISMATIC
        return np.where(prismatic, chain.reach, 1.0).astype(float)
    if len(weights) != chain.n_joints:
        raise ValueError(
            f"joint_weights needs {chain.n_joints} weights for {chain.name}, got {len(weights)}"
        )
    return 1.0 / np.sqrt(np.asarray(weights, dtype=float))


class StepController(Protocol):
    """What every method gives the planner: one joint velocity per control cycle."""

    def evaluate(
        self,
        q: FloatArray,
        xd_ee: FloatArray,
        spheres: SphereArrays,
        waypoint: FloatArray | None = None,
    ) -> VelocityCommand:
        """The joint velocity for q (n,) and the commanded tip velocity (m,), with diagnostics;
        ``waypoint`` is the tip position the command leads to (position coordinates of the task),
        if known."""
        ...

    def reset(self) -> None:
        """Forget any state kept between cycles (before a new plan)."""
        ...


LawConfiguration = Callable[[Chain, "AvoidanceParams", float], LawParams]
ControllerFactory = Callable[[Chain, "AvoidanceParams", float], StepController]
#: A whole-path planner: (problem, method name) -> trajectory (`sidestep.planning`'s types,
#: which this package does not import).
PathPlanner = Callable[[Any, str], Any]


@dataclass(frozen=True)
class Method:
    """A registered method.

    Attributes:
        name: the registry key (``--method``).
        description: one line on what it is.
        configure: for a method of the law kernel, its `LawParams` from (chain, params, period).
        adapter: for a peer, ``"module:Class"``, a `StepController` taking (chain, params,
            period), imported only when the method is used.
        install: the pip requirement that provides a peer's libraries.
        planner: for a method that plans the whole path at once (not one step at a time),
            ``"module:function"`` taking (problem, method name) and returning the trajectory,
            imported only when the method is used.
        recovers: the planner searches the self-motion for a way on when a plan stalls
            (`sidestep.planning.recovery`; the paper's Remark 1).
    """

    name: str
    description: str
    configure: LawConfiguration | None = None
    adapter: str | None = None
    install: str = ""
    recovers: bool = False
    planner: str | None = None

    @property
    def is_peer(self) -> bool:
        """An adapter over another library (not a configuration of sidestep's kernel)."""
        return self.adapter is not None

    @property
    def plans_whole_path(self) -> bool:
        """A global planner (`path_planner`), not a controller."""
        return self.planner is not None

    def path_planner(self) -> PathPlanner:
        """A whole-path method's planning function, imported now."""
        if self.planner is None:
            raise ValueError(f"{self.name!r} plans one step at a time")
        module_name, function_name = self.planner.split(":")
        planner: PathPlanner = getattr(importlib.import_module(module_name), function_name)
        return planner

    def controller(
        self,
        chain: Chain,
        params: AvoidanceParams,
        period: float = 0.0,
        self_collision: SelfCollision | None = None,
    ) -> StepController:
        """A fresh controller of this method for the chain; ``self_collision``: the pairs a
        kernel method's `Controller` keeps apart (a peer does not avoid them: the planner
        only checks them).

        Raises:
            MethodUnavailableError: a peer whose library is not installed.
            ValueError: a method that plans the whole path (it has no controller).
        """
        if self.configure is not None:
            return Controller(chain, params, self.name, period, self_collision)
        return self.adapter_class()(chain, params, period)

    def adapter_class(self) -> ControllerFactory:
        """A peer's controller class, imported now.

        Raises:
            MethodUnavailableError: its library is not installed.
        """
        if self.adapter is None:
            raise ValueError(f"{self.name!r} is not a peer adapter (it has no controller)")
        module_name, class_name = self.adapter.split(":")
        try:
            factory: ControllerFactory = getattr(importlib.import_module(module_name), class_name)
        except ImportError as error:
            raise MethodUnavailableError(self.name, str(error), self.install) from None
        return factory


def _gp_wadv(chain: Chain, p: AvoidanceParams, period: float) -> LawParams:
    eps = p.damping * chain.reach
    return LawParams(
        avoid=True,
        escape_speed=p.escape_speed,
        nullspace_gain=p.nullspace_gain,
        literal_gain=p.nullspace_form == "literal",
        sigma0=eps,
        eps_j=eps,
        eps_a=eps,
        compensate_actual=True,
        ee_deviation=p.tip_deviation,
        feedforward=p.feedforward,
        priority_by_contact=True,
        lookahead=p.lookahead_steps * period,
        filter_sweeps=FILTER_SWEEPS if p.damper else 0,
        limit_band=p.limit_band,
        limit_time=p.limit_time,
        period=period,
        discrete_damper=p.damper,
        directional_blend=p.directional_blend,
        tip_weight=TIP_WEIGHT / chain.reach**2,
        joint_scales=joint_scales(chain, p.joint_weights),
        acceleration_limits=(
            np.array(chain.acceleration_limits, dtype=float)
            if p.acceleration_limits
            else np.full(chain.n_joints, np.inf)
        ),
    )


def _paper_literal(chain: Chain, p: AvoidanceParams, period: float) -> LawParams:
    return LawParams(
        avoid=True,
        escape_speed=p.escape_speed,
        nullspace_gain=p.nullspace_gain,
        literal_gain=True,
        sigma0=0.0,
        eps_j=0.0,
        eps_a=0.0,
        compensate_actual=False,
        ee_deviation=False,
        feedforward=False,
        priority_by_contact=False,
        lookahead=0.0,
        filter_sweeps=0,
        limit_band=0.0,
        limit_time=p.limit_time,
        period=period,
        joint_scales=np.ones(chain.n_joints),  # the Moore-Penrose metric, as printed
        acceleration_limits=np.full(chain.n_joints, np.inf),
    )


def _pinv(chain: Chain, p: AvoidanceParams, period: float) -> LawParams:
    return _gp_wadv(chain, p, period)._replace(avoid=False, limit_band=0.0, discrete_damper=False)


def _baseline(chain: Chain, p: AvoidanceParams, period: float) -> LawParams:
    """The damped null-space avoidance the baselines share: no blend, tip deviation,
    feed-forward, look-ahead, damper or limit push (the baselines as their papers state them)."""
    return _gp_wadv(chain, p, period)._replace(
        blend_primary=False,
        ee_deviation=False,
        feedforward=False,
        lookahead=0.0,
        filter_sweeps=0,
        discrete_damper=False,
        limit_band=0.0,
    )


def _mk85(chain: Chain, p: AvoidanceParams, period: float) -> LawParams:
    return _baseline(chain, p, period)._replace(pair_weighting=CLOSEST_PAIR)


def _gp_gradient(chain: Chain, p: AvoidanceParams, period: float) -> LawParams:
    # k / reach^2 (rad^2 / length^2): a closest point whose J_d is half the reach long, free to
    # move in the null space, then escapes at about k / 4 alpha v0
    gain = p.nullspace_gain / chain.reach**2
    return _baseline(chain, p, period)._replace(
        pair_weighting=GRADIENT, gradient_gain=gain, literal_gain=False
    )


_PEERS = "sidestep[peers]"

METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "gp-wadv",
            "GP-WADV with the safeguards of docs/method-notes.md",
            _gp_wadv,
            recovers=True,
        ),
        Method("paper-literal", "eq 20 exactly as printed, no safeguards", _paper_literal),
        Method("pinv", "pseudo-inverse path following, no avoidance", _pinv),
        Method("mk85", "Maciejewski & Klein 1985: the closest point escapes", _mk85),
        Method("gp-gradient", "Liegeois 1977: projected clearance gradient", _gp_gradient),
        Method(
            "neo",
            "roboticstoolbox-python's NEO QP with collision dampers (peer)",
            adapter="sidestep.peers.neo:NeoController",
            install=_PEERS,
        ),
        Method(
            "mink",
            "mink differential IK with collision limits (peer)",
            adapter="sidestep.peers.mink:MinkController",
            install=_PEERS,
        ),
        Method(
            "global",
            "global plan along the known path: IK samples per path point, cheapest "
            "collision-free chain (Descartes / Stampede)",
            planner="sidestep.planning.global_plan:plan_global",
        ),
        Method(
            "global-relaxed",
            "global plan whose tip may leave the path inside a safety zone, toward its edge "
            "(the relaxed feasibility label)",
            planner="sidestep.planning.global_plan:plan_global_relaxed",
        ),
        Method(
            "gp-wadv+global",
            "gp-wadv, and where it stalls or is hit the global planner for the rest of the path",
            planner="sidestep.planning.fallback:plan_with_fallback",
        ),
    )
}
DEFAULT_METHOD = "gp-wadv"


def get_method(name: str) -> Method:
    """The registered method called ``name``; `KeyError` naming the known ones otherwise."""
    try:
        return METHODS[name]
    except KeyError:
        known = ", ".join(METHODS)
        raise KeyError(f"unknown method {name!r} (known: {known})") from None


@dataclass(frozen=True, eq=False)
class VelocityCommand:
    """One control cycle's result.

    Attributes:
        qd: joint velocity, shape (n,).
        link_clearance: per link, min over spheres of d - r - r_link, shape (n,).
        closest_sphere: per link, index of that sphere, shape (n,) (-1 if there are none).
        priority: Lambda, the weighted avoidance priority in [0, 1].
        n_active: (link, sphere) pairs inside their safety zone.
        tip_in_zone: the tip is inside a safety zone and deviates from the path.
        limit_scale: the factor qd was scaled by so no joint passes a limit (1: not scaled).
        limiting_joint: the joint that set it (-1 if none).
        limit_kind: ``"position"``, ``"velocity"`` or ``""`` (none).
    """

    qd: FloatArray
    link_clearance: FloatArray
    closest_sphere: IntArray
    priority: float
    n_active: int
    tip_in_zone: bool
    limit_scale: float = 1.0
    limiting_joint: int = -1
    limit_kind: LimitKind = ""


class Controller:
    """Online obstacle-avoiding velocity controller: call `velocity` once per control cycle.

    Example::

        controller = Controller(planar([1.0] * 7), AvoidanceParams(1.5, 1.0, 0.5))
        qd = controller.velocity(q, xd_ee, spheres=[[2.0, 2.0, 1.0]])

    Every number it is given is checked (q, the tip velocity, the spheres' centres,
    velocities and radii, the waypoint, the period): NaN, inf, a radius <= 0 or zones out of
    order raise `ControllerInputError` naming the argument and the row, never a NaN velocity.

    One controller serves one motion: it keeps the way the tip goes round a safety zone between
    cycles, so two arms, or two motions planned at once, each need their own (or `reset`
    between them).

    Args:
        chain: the robot.
        params: the method's parameters.
        method: a name in `METHODS`.
        period: the control period, s (the planner's time step), finite and >= 0; with
            ``params.lookahead_steps`` it sets how far ahead moving spheres are anticipated.
        self_collision: the arm's capsule pairs to keep apart
            (`sidestep.robots.self_collision.self_collision`; their escape velocity is added
            through the null space and, where the method filters, each pair inside its zone
            is a velocity damper of the safety filter, `sidestep.control.self_avoidance`);
            None: none.
    """

    def __init__(
        self,
        chain: Chain,
        params: AvoidanceParams,
        method: str = DEFAULT_METHOD,
        period: float = 0.0,
        self_collision: SelfCollision | None = None,
    ) -> None:
        if isinstance(period, str | bool) or not self._finite_at_least_zero(period):
            raise ControllerInputError(
                f"period must be a finite number of seconds >= 0, got {period!r}"
            )
        self.chain = chain
        self.params = params
        self.method = get_method(method)
        if self.method.configure is None:
            raise ValueError(
                f"{method!r} is a peer adapter: use get_method({method!r}).controller"
                if self.method.is_peer
                else f"{method!r} plans the whole path at once: it has no controller"
            )
        self._arrays = chain.arrays()
        self._law = self.method.configure(chain, params, period)
        self._arrays_tuple = tuple(self._arrays)
        self._law_tuple = tuple(self._law)
        self._law_state = initial_law_state(chain.n_joints)
        self._no_bias = np.zeros(chain.n_joints)
        self._self_fields = None if self_collision is None else self_collision.fields
        n_pairs = 0 if self_collision is None else len(self_collision.pairs)
        # the pairs' damper rows and floors, written each cycle (`self_avoidance`)
        self._self_rows = (np.empty((n_pairs, chain.n_joints)), np.empty(n_pairs))
        # each capsule's nearest point of each cloud at the last cycle: where the grid's query
        # starts (any point will do: a new cloud's rows are as good a start as any)
        self._cloud_hints = np.full((len(chain.collision.radii) + 1, 0), -1, dtype=np.int64)

    @staticmethod
    def _finite_at_least_zero(value: object) -> bool:
        try:
            number = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            return False
        return math.isfinite(number) and number >= 0

    def reset(self) -> None:
        """Forget the state kept between cycles: the way round the obstacles the tip was taking,
        and the last velocity (the acceleration limits' reference: the arm is taken to be at
        rest, as at the first cycle); and each capsule's nearest cloud point (only where the
        clouds' queries start: it never changes a result but in a tie)."""
        self._law_state[:] = initial_law_state(self.chain.n_joints)
        self._cloud_hints[:] = -1

    def spheres(
        self, spheres: FloatArray | list[list[float]], velocities: FloatArray | None = None
    ) -> SphereArrays:
        """Spheres given as rows of centre and radius, with the default safety zones.

        Args:
            spheres: shape (s, m + 1): (x, y, r) for a planar arm, (x, y, z, r) in space.
            velocities: centre velocities, shape (s, m); zero if omitted.
        """
        rows = np.atleast_2d(np.asarray(spheres, dtype=float))
        dim = len(self.chain.position_rows)
        if rows.size == 0:
            rows = np.empty((0, dim + 1))
        if rows.ndim != 2 or rows.shape[1] != dim + 1:
            raise ValueError(f"spheres must be rows of {dim} coordinates and a radius")
        s = rows.shape[0]
        centers = np.zeros((s, 3))
        centers[:, : rows.shape[1] - 1] = rows[:, :-1]
        moving = np.zeros((s, 3))
        if velocities is not None and s:
            v = np.atleast_2d(np.asarray(velocities, dtype=float))
            if v.shape != (s, dim):
                raise ValueError(f"velocities must have shape ({s}, {dim}), got {v.shape}")
            moving[:, :dim] = v
        return SphereArrays(
            centers,
            moving,
            rows[:, -1].copy(),
            np.full(s, self.params.safety_radius),
            np.full(s, self.params.full_priority_radius),
        )

    def evaluate(
        self,
        q: FloatArray,
        xd_ee: FloatArray,
        spheres: SphereArrays,
        waypoint: FloatArray | None = None,
        shapes: ShapeArrays | None = None,
        posture: FloatArray | None = None,
        posture_gain: float = POSTURE_GAIN,
        clouds: CloudArrays | PointCloud | Sequence[PointCloud] | None = None,
    ) -> VelocityCommand:
        """The joint velocity and its diagnostics for joint positions q (n,) and tip velocity (m,).

        ``waypoint``, the tip position the command leads to (shape (2,) for a planar arm, (3,) in
        space), keeps the safety zones from holding the tip off it; None if not known.

        ``shapes``, boxes and planes at this instant (`sidestep.geometry.shapes.ShapeArrays`,
        e.g. `Obstacles.shapes_at`), are avoided as well, through their proxies
        (`sidestep.geometry.proxies`); ``closest_sphere`` then counts them after the spheres
        (shape k is ``s + k``).

        ``clouds``, point clouds at this instant: a `sidestep.geometry.cloud.PointCloud` (or a
        list of them) made from this cycle's points, e.g. ``PointCloud(points,
        safety_margin=0.05)`` (its voxel grid is built when it is made: under 1 ms for 10,000
        points, 8-11 ms for 100,000, see docs/shapes.md), or `Obstacles.clouds_at`. Each one's
        nearest point to each capsule (and the tip) within reach becomes a proxy after the
        shapes';
        ``closest_sphere`` counts cloud c as ``s + S + c``.

        ``posture``, joint positions to move toward (shape (n,), e.g. a global plan's state at
        this instant, `sidestep.planning.global_plan`), adds ``posture_gain`` (1/s) times
        (posture - q) through the null space (in the law's joint metric): the arm drifts toward
        it without moving the tip, and never against a damper or limit, since the safety filter
        comes after it. None adds nothing.

        The controller remembers which way the tip goes round the safety zones it is in, until it
        leaves them, and the velocity it last commanded: where the robot has acceleration limits
        (and ``period`` > 0), each joint's next velocity stays within limit * period of it, from
        rest at the first call (`reset` forgets both).
        """
        q, xd_ee, arrays, point = self._checked(q, xd_ee, spheres, waypoint)
        bias, self_dampers = self._bias(q, posture, posture_gain)
        s = spheres.centers.shape[0]
        arrays, owner = self._with_proxies(q, arrays, shapes, clouds)
        out = joint_velocity_from_tuples(
            self._arrays_tuple,
            q,
            xd_ee,
            arrays,
            self._law_tuple,
            self._law_state,
            bias,
            point,
            self_dampers,
        )
        qd, clearance, closest, total_priority, n_active, tip_in_zone, scale, joint, kind = out
        if owner is not None:
            owner_of_proxies(closest, s, owner)
        return VelocityCommand(
            qd,
            clearance,
            closest,
            total_priority,
            n_active,
            tip_in_zone,
            scale,
            joint,
            LIMIT_KINDS[kind],
        )

    def _checked(
        self,
        q: FloatArray,
        xd_ee: FloatArray,
        spheres: SphereArrays,
        waypoint: FloatArray | None,
    ) -> tuple[FloatArray, FloatArray, tuple[FloatArray, ...], FloatArray]:
        """`evaluate`'s q, tip velocity and spheres as contiguous float arrays, and the waypoint
        as the kernel takes it (`_waypoint`); `ValueError` for a wrong shape,
        `ControllerInputError` for a number that is not finite or zones out of order."""
        q = np.ascontiguousarray(q, dtype=float)
        xd_ee = np.ascontiguousarray(xd_ee, dtype=float)
        n, m = self.chain.n_joints, self.chain.task_dim
        if q.shape != (n,):
            raise ValueError(f"q must have shape ({n},) for {self.chain.name}, got {q.shape}")
        if xd_ee.shape != (m,):
            raise ValueError(
                f"xd_ee must have shape ({m},) for {self.chain.name}, got {xd_ee.shape}"
            )
        s = spheres.centers.shape[0]
        if (
            spheres.centers.shape != (s, 3)
            or spheres.velocities.shape != (s, 3)
            or any(a.shape != (s,) for a in spheres[2:])
        ):
            raise ValueError("spheres: centers and velocities need shape (s, 3), radii (s,)")
        arrays = tuple(np.ascontiguousarray(a, dtype=float) for a in spheres)
        point = self._waypoint(waypoint)
        centers, velocities, radii, safety, full = arrays
        code, where = first_bad_input(q, xd_ee, centers, velocities, radii, safety, full, point)
        if code:
            item = "sphere" if code in SPHERE_PROBLEMS else "element"
            raise ControllerInputError(f"{PROBLEMS[code]} ({item} {where})")
        return q, xd_ee, arrays, point

    def _bias(
        self, q: FloatArray, posture: FloatArray | None, gain: float
    ) -> tuple[FloatArray, tuple[FloatArray, FloatArray]]:
        """The kernel's secondary velocity, shape (n,): the pull toward ``posture``
        (`_posture_bias`; none for None) plus the self-collision pairs' escape velocity at q
        (`sidestep.control.self_avoidance`); and the kernel's ``self_dampers``, the pairs inside
        their zones as damper rows (r, n) and floors (r,) (none without pairs)."""
        bias = self._no_bias
        if posture is not None:
            bias = self._posture_bias(q, posture, gain)
        rows, floors = self._self_rows
        count = 0
        if self._self_fields is not None and len(self._self_fields[0]):
            bias = bias.copy()
            _, count = self_avoidance(
                self._arrays, q, self._self_fields, self._law.escape_speed, bias, rows, floors
            )
        return bias, (rows[:count], floors[:count])

    def _with_proxies(
        self,
        q: FloatArray,
        arrays: tuple[FloatArray, ...],
        shapes: ShapeArrays | None,
        clouds: CloudArrays | PointCloud | Sequence[PointCloud] | None,
    ) -> tuple[tuple[FloatArray, ...], IntArray | None]:
        """The five sphere arrays with the proxies of ``shapes`` and ``clouds`` near the arm at q
        appended (`sidestep.geometry.proxies.with_proxies`), and each proxy's obstacle (None,
        and ``arrays`` as they are, without shapes and clouds); `ControllerInputError` for a
        shape or cloud number that is not finite."""
        n_shapes = 0 if shapes is None else len(shapes.kinds)
        if shapes is not None and n_shapes and not all(np.all(np.isfinite(a)) for a in shapes):
            raise ControllerInputError("shapes: every number must be finite")
        cloud_now = self._clouds(clouds)
        n_clouds = 0 if cloud_now is None else len(cloud_now.safety_margins)
        if not (n_shapes or n_clouds):
            return arrays, None
        horizon = self._law.lookahead + self._law.period
        if self._cloud_hints.shape[1] != n_clouds:
            self._cloud_hints = np.full(
                (len(self.chain.collision.radii) + 1, n_clouds), -1, dtype=np.int64
            )
        augmented, owner = with_proxies(
            self._arrays,
            q,
            SphereArrays(*arrays),
            shapes,
            horizon,
            cloud_now,
            self._cloud_hints,
        )
        return tuple(augmented), owner

    @staticmethod
    def _clouds(
        clouds: CloudArrays | PointCloud | Sequence[PointCloud] | None,
    ) -> CloudArrays | None:
        """The clouds as `CloudArrays` (packed once per call from `PointCloud` objects);
        `ControllerInputError` for anything else or an offset or velocity not finite."""
        if clouds is None:
            return None
        if isinstance(clouds, PointCloud):
            clouds = [clouds]
        if not isinstance(clouds, CloudArrays):
            items = list(clouds)
            if not all(isinstance(item, PointCloud) for item in items):
                raise ControllerInputError(
                    "clouds: give a PointCloud, a list of them, or Obstacles.clouds_at(t)"
                )
            return cloud_arrays(items)
        if not all(np.all(np.isfinite(a)) for a in clouds[1:]):
            raise ControllerInputError("clouds: every offset and velocity must be finite")
        return clouds

    def _posture_bias(self, q: FloatArray, posture: FloatArray, gain: float) -> FloatArray:
        """``gain * (posture - q)``, shape (n,), rad/s or length/s; `ControllerInputError` for a
        posture of the wrong shape or not finite, or a gain that is not a finite number >= 0."""
        target = np.asarray(posture, dtype=float)
        if target.shape != q.shape or not np.all(np.isfinite(target)):
            raise ControllerInputError(
                f"posture must be {q.shape[0]} finite joint positions, got shape {target.shape}"
            )
        if isinstance(gain, bool) or not self._finite_at_least_zero(gain):
            raise ControllerInputError(f"posture_gain must be a finite number >= 0, got {gain!r}")
        return float(gain) * (target - q)

    def _waypoint(self, waypoint: FloatArray | None) -> FloatArray:
        """The waypoint as the kernel takes it: shape (3,), NaN if None."""
        out = np.full(3, np.nan)
        if waypoint is not None:
            rows = self.chain.position_rows
            point = np.asarray(waypoint, dtype=float)
            if point.shape != (len(rows),):
                raise ValueError(f"waypoint must have shape ({len(rows)},), got {point.shape}")
            out[:] = 0.0
            out[rows] = point
        return out

    def velocity(
        self,
        q: FloatArray,
        xd_ee: FloatArray,
        spheres: SphereArrays | FloatArray | list[list[float]],
        sphere_velocities: FloatArray | None = None,
    ) -> FloatArray:
        """Joint velocity, shape (n,), for one control cycle.

        Args:
            q: joint positions, shape (n,).
            xd_ee: desired tip velocity, shape (m,) (angular velocity, rad/s, in the
                orientation rows of a full-pose task).
            spheres: a `SphereArrays`, or rows (x, y, r) / (x, y, z, r) using the default zones.
            sphere_velocities: centre velocities when ``spheres`` is given as rows.
        """
        if not isinstance(spheres, SphereArrays):
            spheres = self.spheres(spheres, sphere_velocities)
        return self.evaluate(q, xd_ee, spheres).qd
