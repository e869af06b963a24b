"""A serial kinematic chain as frozen arrays, ready for the compiled kernels.

Conventions (METHOD.md section 2-3): joint ``i`` sits at the origin of frame ``i``; link ``i`` is
carried by joint ``i``'s frame after the joint's own motion (as a URDF child link), so only joints
``0..i`` move a point on link ``i``; the last link carries the tip (the end-effector).

Frame ``i`` is reached from the moved frame ``i - 1`` by the fixed transform ``T_parent_joint[i]``
(``T_parent_joint[0]`` is the base-to-first-joint transform); the joint then moves its frame about
(revolute, angle in rad) or along (prismatic, in length units) its unit axis, given in its own
frame. The tip is ``T_last_tip`` after the last moved frame.

What can collide is a set of capsules (`Bodies`): segments fixed in a link's frame, each with a
radius. By default each link is one capsule, the paper's cylindrical envelope: from its joint's
origin to where the next joint sits before that joint's own motion (the tip for the last link; a
prismatic joint's travel is the slide itself, not a link). A URDF's sphere, cylinder and box
collision elements, and the capsules fitted to its collision meshes, replace them link by link
(`sidestep.robots.urdf`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from sidestep.arrays import FloatArray, IntArray
from sidestep.frozen import KeepsArraysReadOnly

REVOLUTE = 0
PRISMATIC = 1


POSE_ROWS = (0, 1, 2, 3, 4, 5)
"""Task rows of the full pose: the tip's position (rows 0-2 of its 6-D velocity: linear x, y, z)
then its orientation (rows 3-5: angular x, y, z). ``chain.with_task(POSE_ROWS)`` controls the
whole pose; a scenario or `Problem.create` with orientations at the waypoints does it for you."""


class Bodies(NamedTuple):
    """Collision capsules, each a segment fixed in a link's frame with a radius.

    Fields:
        links: shape (k,), int64, index of the link (0..n-1) carrying each capsule.
        starts: shape (k, 3), one end of each segment in its link's frame.
        ends: shape (k, 3), the other end (equal to ``starts`` for a sphere).
        radii: shape (k,), radius of each capsule (length unit).
    """

    links: IntArray
    starts: FloatArray
    ends: FloatArray
    radii: FloatArray


class ChainArrays(NamedTuple):
    """The chain as a tuple of arrays, the form the numba kernels take.

    Fields:
        joint_types: shape (n,), int64, ``REVOLUTE`` or ``PRISMATIC``.
        joint_axes: shape (n, 3), unit axes in each joint's own frame.
        T_parent_joint: shape (n, 4, 4), fixed transforms to each joint frame.
        T_last_tip: shape (4, 4), fixed transform from the last joint frame to the tip.
        task_rows: shape (m,), int64, rows of the tip's 6-D velocity (linear x, y, z, then
            angular) that form the task: (0, 1) for a planar arm in x-y, (0, 1, 2) for a position
            in space, `POSE_ROWS` for the full pose.
        body_links, body_starts, body_ends, body_radii: the collision capsules (`Bodies`).
        tip_radius: radius of the tip's envelope (the largest capsule on the last link).
        lower, upper: shape (n,), joint position limits (-inf / inf where there are none).
        velocity_limits: shape (n,), joint speed limits, > 0 (inf where there are none).
    """

    joint_types: NDArray[np.int64]
    joint_axes: FloatArray
    T_parent_joint: FloatArray
    T_last_tip: FloatArray
    task_rows: NDArray[np.int64]
    body_links: NDArray[np.int64]
    body_starts: FloatArray
    body_ends: FloatArray
    body_radii: FloatArray
    tip_radius: float
    lower: FloatArray
    upper: FloatArray
    velocity_limits: FloatArray


def _readonly(array: NDArray[Any]) -> NDArray[Any]:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


def link_segments(
    joint_types: NDArray[np.int64],
    T_parent_joint: FloatArray,
    T_last_tip: FloatArray,
    radii: FloatArray,
) -> Bodies:
    """The default bodies: link i is one capsule from its joint's origin to the next joint's
    origin before that joint's motion (the tip for the last link), with radius ``radii[i]``.

    The next joint's fixed transform already expresses that point in link i's frame, for a
    revolute and a prismatic next joint alike.
    """
    n = len(joint_types)
    ends = np.vstack([T_parent_joint[1:, :3, 3], T_last_tip[None, :3, 3]])
    return Bodies(np.arange(n, dtype=np.int64), np.zeros((n, 3)), ends, np.asarray(radii, float))


def _no_limits() -> FloatArray:
    """Default of the limit fields: an empty array, read as no limits."""
    return np.empty(0)


@dataclass(frozen=True, eq=False)
class Chain(KeepsArraysReadOnly):
    """A serial chain of revolute and prismatic joints (frozen; arrays are read-only).

    Build one with a model function (`sidestep.robots.planar`, `sidestep.robots.sliding`,
    `sidestep.robots.panda`, `sidestep.robots.load_urdf`) or directly from arrays shaped as in
    `ChainArrays`.

    Attributes:
        link_radii: shape (n,), radius of each link's default capsule (used when ``bodies`` is
            not given).
        lower, upper: joint position limits, shape (n,); left out (or empty): none (-inf, inf).
        velocity_limits: joint speed limits, shape (n,); left out (or empty): none (inf).
        acceleration_limits: the robot's joint acceleration scale, shape (n,), rad/s² or
            length/s², > 0; left out (or empty), or inf for a joint: unknown. The summary reads
            it (`sidestep.planning.metrics`: peak interior acceleration against it) and gp-wadv
            takes it as `LawParams.acceleration_limits`; it is not part of `ChainArrays`.
        bodies: the collision capsules; None for the default link segments (`link_segments`).
        length_unit: the unit of every length of the chain, for labels: ``"m"`` for an arm from
            a URDF (the format's convention) and the built-in arms; ``""`` when the chain does not
            know it (`planar`, `sliding`: the scenario's description may name it).
        base_bodies: capsules fixed to the base, in the world (base) frame, with ``links`` -1:
            they never move, so no obstacle can be avoided by them and only self-collision
            (`sidestep.robots.self_collision`) reads them; None for none (a URDF's base link
            geometry; on a rail the base rides joint 0 and its capsules are in ``bodies``).
        body_names: the URDF link each capsule of ``bodies`` then ``base_bodies`` belongs to
            (an SRDF names pairs by them); empty when the chain does not know them.
    """

    name: str
    joint_types: NDArray[np.int64]
    joint_axes: FloatArray
    T_parent_joint: FloatArray
    T_last_tip: FloatArray
    link_radii: FloatArray
    task_rows: NDArray[np.int64]
    joint_names: tuple[str, ...]
    lower: FloatArray = field(default_factory=_no_limits)
    upper: FloatArray = field(default_factory=_no_limits)
    velocity_limits: FloatArray = field(default_factory=_no_limits)
    bodies: Bodies | None = None
    acceleration_limits: FloatArray = field(default_factory=_no_limits)
    length_unit: str = ""
    base_bodies: Bodies | None = None
    body_names: tuple[str, ...] = ()
    _arrays: ChainArrays = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n = len(self.joint_types)
        shapes = {
            "joint_axes": (self.joint_axes, (n, 3)),
            "T_parent_joint": (self.T_parent_joint, (n, 4, 4)),
            "T_last_tip": (self.T_last_tip, (4, 4)),
            "link_radii": (self.link_radii, (n,)),
        }
        for name in ("lower", "upper", "velocity_limits", "acceleration_limits"):
            if np.size(getattr(self, name)):
                shapes[name] = (getattr(self, name), (n,))
        for name, (value, shape) in shapes.items():
            if np.shape(value) != shape:
                raise ValueError(f"Chain.{name} must have shape {shape}, got {np.shape(value)}")
        if n == 0:
            raise ValueError("Chain needs at least one joint")
        if not set(np.asarray(self.joint_types).tolist()) <= {REVOLUTE, PRISMATIC}:
            raise ValueError("Chain.joint_types must be REVOLUTE (0) or PRISMATIC (1)")
        if len(self.joint_names) != n:
            raise ValueError(f"Chain.joint_names must have {n} names")
        if not set(np.asarray(self.task_rows).tolist()) <= set(POSE_ROWS):
            raise ValueError("Chain.task_rows must be rows 0-5 of the tip's 6-D velocity")
        axes = np.asarray(self.joint_axes, dtype=float)
        norms = np.linalg.norm(axes, axis=1)
        if np.any(norms < 1e-12):
            raise ValueError("Chain.joint_axes must be non-zero")
        set_ = object.__setattr__
        set_(self, "joint_types", _readonly(np.asarray(self.joint_types, np.int64)))
        set_(self, "joint_axes", _readonly(axes / norms[:, None]))
        for name in ("T_parent_joint", "T_last_tip", "link_radii"):
            set_(self, name, _readonly(np.asarray(getattr(self, name), dtype=np.float64)))
        set_(self, "task_rows", _readonly(np.asarray(self.task_rows, np.int64)))
        self._set_limits(n)
        self._set_bodies(n)
        set_(self, "_arrays", self._build_arrays())

    def _set_limits(self, n: int) -> None:
        def given(value: FloatArray, default: float) -> FloatArray:
            return np.asarray(value, float) if np.size(value) else np.full(n, default)

        lower = given(self.lower, -np.inf)
        upper = given(self.upper, np.inf)
        speed = given(self.velocity_limits, np.inf)
        accel = given(self.acceleration_limits, np.inf)
        if np.any(np.isnan(lower) | np.isnan(upper)) or np.any(lower > upper):
            raise ValueError("Chain.lower must not exceed Chain.upper")
        if np.any(np.isnan(speed) | (speed <= 0)):
            raise ValueError("Chain.velocity_limits must be > 0")
        if np.any(np.isnan(accel) | (accel <= 0)):
            raise ValueError("Chain.acceleration_limits must be > 0")
        object.__setattr__(self, "lower", _readonly(lower))
        object.__setattr__(self, "upper", _readonly(upper))
        object.__setattr__(self, "velocity_limits", _readonly(speed))
        object.__setattr__(self, "acceleration_limits", _readonly(accel))

    def _set_bodies(self, n: int) -> None:
        bodies = self.bodies
        if bodies is None:
            bodies = link_segments(
                self.joint_types, self.T_parent_joint, self.T_last_tip, self.link_radii
            )
        k = len(bodies.links)
        if (
            np.shape(bodies.starts) != (k, 3)
            or np.shape(bodies.ends) != (k, 3)
            or np.shape(bodies.radii) != (k,)
        ):
            raise ValueError("Chain.bodies: starts and ends need shape (k, 3), radii (k,)")
        links = np.asarray(bodies.links, np.int64)
        if k and (links.min() < 0 or links.max() >= n):
            raise ValueError(f"Chain.bodies.links must be link indices in 0..{n - 1}")
        radii = np.asarray(bodies.radii, float)
        if np.any(~np.isfinite(radii) | (radii < 0)):
            raise ValueError("Chain.bodies.radii must be finite and >= 0")
        frozen = Bodies(
            _readonly(links),
            _readonly(np.asarray(bodies.starts, float)),
            _readonly(np.asarray(bodies.ends, float)),
            _readonly(radii),
        )
        object.__setattr__(self, "bodies", frozen)
        base = self.base_bodies
        if base is not None:
            object.__setattr__(
                self,
                "base_bodies",
                Bodies(*(_readonly(np.asarray(array)) for array in base)),
            )
        named = k + (0 if base is None else len(base.links))
        if self.body_names and len(self.body_names) != named:
            raise ValueError(f"Chain.body_names must name all {named} capsules, or none")

    @property
    def n_joints(self) -> int:
        """Number of joints n (= number of links)."""
        return len(self.joint_types)

    @property
    def task_dim(self) -> int:
        """Dimension m of the task (2 planar, 3 spatial position, 6 full pose)."""
        return len(self.task_rows)

    @property
    def position_rows(self) -> NDArray[np.int64]:
        """The task rows that are tip position coordinates (the rest are orientation)."""
        return self.task_rows[self.task_rows < 3]

    @property
    def has_orientation(self) -> bool:
        """True when the task includes the tip's orientation (the full pose)."""
        return bool(np.any(self.task_rows >= 3))

    @property
    def collision(self) -> Bodies:
        """The collision capsules (never None after construction)."""
        assert self.bodies is not None
        return self.bodies

    @property
    def tip_radius(self) -> float:
        """Radius of the tip's envelope: the largest capsule carried by the last link."""
        radii = self.collision.radii[self.collision.links == self.n_joints - 1]
        return float(radii.max()) if len(radii) else 0.0

    @property
    def reach(self) -> float:
        """Sum of the fixed translations along the chain: the length scale for damping terms."""
        offsets = np.linalg.norm(self.T_parent_joint[:, :3, 3], axis=1).sum()
        return float(offsets + np.linalg.norm(self.T_last_tip[:3, 3]))

    def with_task(self, task_rows: tuple[int, ...]) -> Chain:
        """The same robot with another task (e.g. `POSE_ROWS` for the full pose)."""
        return dataclasses.replace(self, task_rows=np.asarray(task_rows, np.int64))

    def fk(self, q: Sequence[float] | FloatArray) -> FloatArray:
        """Forward kinematics: the world pose of every joint frame and of the tip at ``q``.

        Args:
            q: joint positions, shape (n,): rad for a revolute joint, length unit for a prismatic
                one.

        Returns:
            T_world_frames: shape (n + 1, 4, 4), homogeneous transforms: row i < n is the frame
                of joint i after its own motion (the frame that carries link i), row n the tip
                (`tip_pose`). Positions are in the chain's length unit.

        Raises:
            ValueError: ``q`` is not n numbers.
        """
        from sidestep.robots.kinematics import joint_poses  # kinematics imports this module

        rotations, origins, _ = joint_poses(self._arrays, self._checked_q(q))
        T_world_frames = np.zeros((self.n_joints + 1, 4, 4))
        T_world_frames[:, :3, :3] = rotations
        T_world_frames[:, :3, 3] = origins
        T_world_frames[:, 3, 3] = 1.0
        return T_world_frames

    def tip_pose(self, q: Sequence[float] | FloatArray) -> FloatArray:
        """The tip's world pose at ``q``, ``T_world_tip``, shape (4, 4) (the last row of `fk`)."""
        return self.fk(q)[-1]

    def _checked_q(self, q: Sequence[float] | FloatArray) -> FloatArray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n_joints,):
            raise ValueError(f"q must have shape ({self.n_joints},) for {self.name}, got {q.shape}")
        return q

    def arrays(self) -> ChainArrays:
        """The chain in the tuple-of-arrays form the compiled kernels take (built once)."""
        return self._arrays

    def _build_arrays(self) -> ChainArrays:
        bodies = self.collision
        return ChainArrays(
            self.joint_types,
            self.joint_axes,
            self.T_parent_joint,
            self.T_last_tip,
            self.task_rows,
            bodies.links,
            bodies.starts,
            bodies.ends,
            bodies.radii,
            self.tip_radius,
            self.lower,
            self.upper,
            self.velocity_limits,
        )
