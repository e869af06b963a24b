"""Scenario files: the YAML schema, its validation, and the built-in scenarios.

A scenario file describes one planning problem (robot, start, path, obstacles, method parameters).
Every problem is reported as a `ScenarioError` naming the file, the field (dotted, with list
indices: ``obstacles[1].radius``) and what is wrong.
"""

from __future__ import annotations

import dataclasses
import difflib
import re
from importlib import resources
from pathlib import Path as FilePath
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    model_validator,
)

from sidestep.cloud_files import read_cloud
from sidestep.control.methods import METHODS, AvoidanceParams, NullspaceForm
from sidestep.errors import RobotModelError, ScenarioError, brief, brief_repr
from sidestep.geometry.cloud import PointCloud
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere
from sidestep.geometry.rings import ring_count, sphere_ring
from sidestep.geometry.self_pairs import least_self_clearance
from sidestep.geometry.shapes import Box, Plane, Shape
from sidestep.limits import (
    MAX_CLOUDS,
    MAX_GLOBAL_SAMPLES,
    MAX_MAGNITUDE,
    MAX_NAME_LENGTH,
    MAX_SHAPES,
    MAX_SPHERES,
    MAX_STEPS,
)
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import clearances, cloud_distances, shape_distances
from sidestep.robots.chain import Chain
from sidestep.robots.models import SLIDING_LINK_LENGTH_MM, builtin_arm, planar, sliding
from sidestep.robots.self_collision import SelfCollision, self_collision
from sidestep.robots.srdf import read_disabled_pairs, urdf_link_names
from sidestep.robots.urdf import CollisionModel, Rail, load_urdf
from sidestep.yamldoc import load_yaml, read_text

Real = Annotated[float, Field(ge=-MAX_MAGNITUDE, le=MAX_MAGNITUDE)]
Positive = Annotated[float, Field(gt=0.0, le=MAX_MAGNITUDE)]
NonNegative = Annotated[float, Field(ge=0.0, le=MAX_MAGNITUDE)]
Vector = list[Real]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class PlanarRobot(_Strict):
    """``type: planar``: n revolute joints about +z, links along x (relative angles)."""

    type: Literal["planar"]
    link_lengths: Annotated[list[Positive], Field(min_length=1)]
    link_radius: NonNegative = 0.0

    def chain(self, folder: FilePath) -> Chain:
        return planar(self.link_lengths, self.link_radius)


class SlidingRobot(_Strict):
    """``type: sliding``: a rail along +x, then revolute joints about +y (q0 starts on the rail)."""

    type: Literal["sliding"]
    link_lengths: Annotated[list[Positive], Field(min_length=1)] = Field(
        default_factory=lambda: [SLIDING_LINK_LENGTH_MM] * 6
    )
    link_radius: NonNegative = 0.0

    def chain(self, folder: FilePath) -> Chain:
        return sliding(self.link_lengths, self.link_radius)


class RailSpec(_Strict):
    """A linear axis under the arm's base (a prismatic joint first in q)."""

    axis: Vector
    travel: Annotated[list[Real], Field(min_length=2, max_length=2)]
    speed: Positive | None = None

    def rail(self) -> Rail:
        if len(self.axis) != 3:
            raise RobotModelError("rail.axis", f"needs 3 coordinates, got {len(self.axis)}")
        speed = float("inf") if self.speed is None else self.speed
        return Rail(
            (self.axis[0], self.axis[1], self.axis[2]), (self.travel[0], self.travel[1]), speed
        )


class UrdfRobot(_Strict):
    """``type: urdf``: the serial chain of a URDF file from ``base_link`` to ``tip_link``.

    ``file`` is relative to the scenario file's folder.
    """

    type: Literal["urdf"]
    file: Annotated[str, Field(min_length=1)]
    base_link: Annotated[str, Field(min_length=1)]
    tip_link: Annotated[str, Field(min_length=1)]
    link_radius: NonNegative = 0.0
    collision: CollisionModel = "urdf"
    rail: RailSpec | None = None
    srdf: Annotated[str, Field(min_length=1)] | None = None

    def disabled_pairs(self, folder: FilePath) -> tuple[tuple[str, str], ...]:
        """The SRDF's ``disable_collisions`` pairs (``srdf`` relative to the scenario file's
        folder), none without one."""
        if self.srdf is None:
            return ()
        return read_disabled_pairs(folder / self.srdf, urdf_link_names(folder / self.file))

    def chain(self, folder: FilePath) -> Chain:
        rail = None if self.rail is None else self.rail.rail()
        scheme = re.match(r"^([A-Za-z][A-Za-z0-9+.-]*)://", self.file)
        if scheme:  # FilePath would fold the "//" and report a path that was never given
            raise RobotModelError(
                "file",
                f"{brief_repr(self.file)}: {scheme[1]}:// locations are not resolved; give the "
                "URDF's path (relative to the scenario file)",
            )
        path = folder / self.file
        return load_urdf(
            path, self.base_link, self.tip_link, self.link_radius, self.collision, rail
        )


class ArmRobot(_Strict):
    """``type: panda`` or ``type: iiwa14``: a built-in arm, base to flange, in metres."""

    type: Literal["panda", "iiwa14"]
    link_radius: NonNegative = 0.06
    collision: CollisionModel = "urdf"
    rail: RailSpec | None = None

    def chain(self, folder: FilePath) -> Chain:
        rail = None if self.rail is None else self.rail.rail()
        return builtin_arm(self.type, rail, self.collision, self.link_radius)


RobotSpec = Annotated[
    PlanarRobot | SlidingRobot | UrdfRobot | ArmRobot, Field(discriminator="type")
]


class PoseWaypoint(_Strict):
    """A waypoint with an orientation (a full-pose task): ``quaternion`` (x, y, z, w) or ``rpy``
    (roll, pitch, yaw in rad about the fixed x, y, z axes, as in URDF)."""

    position: Vector
    quaternion: Annotated[list[Real], Field(min_length=4, max_length=4)] | None = None
    rpy: Annotated[list[Real], Field(min_length=3, max_length=3)] | None = None

    @model_validator(mode="after")
    def _one_orientation(self) -> PoseWaypoint:
        if (self.quaternion is None) == (self.rpy is None):
            raise ValueError("give exactly one of quaternion and rpy")
        if self.quaternion is not None and not np.linalg.norm(self.quaternion) > 0:
            raise ValueError("quaternion must be non-zero")
        return self

    def rotation(self) -> np.ndarray:
        """World-from-tip rotation matrix, shape (3, 3)."""
        return _rotation(self.quaternion, self.rpy)


def _rotation(quaternion: list[float] | None, rpy: list[float] | None) -> np.ndarray:
    """The rotation matrix (3, 3) of a quaternion (x, y, z, w) or of roll, pitch, yaw (rad, about
    the fixed x, y, z axes, as in URDF); the identity if neither is given."""
    from scipy.spatial.transform import Rotation  # slow to import: only where a file rotates

    if quaternion is not None:
        return np.asarray(Rotation.from_quat(quaternion).as_matrix())
    if rpy is not None:
        return np.asarray(Rotation.from_euler("xyz", rpy).as_matrix())
    return np.eye(3)


def _waypoint_kind(value: Any) -> str:
    return "pose" if isinstance(value, dict) else "point"


WaypointSpec = Annotated[
    Annotated[Vector, Tag("point")] | Annotated[PoseWaypoint, Tag("pose")],
    Discriminator(_waypoint_kind),
]


class PathSpec(_Strict):
    """The tip path: waypoints after the start, the step per planning step, speed and tolerance.

    Waypoints are positions, or all carry an orientation (`PoseWaypoint`): then the task is the
    tip's full pose, the orientation interpolated along each segment.
    """

    waypoints: Annotated[list[WaypointSpec], Field(min_length=1)]
    step: Positive
    speed: Positive | None = None
    tolerance: Positive = 1e-3
    angular_speed: Positive = 0.5
    angular_tolerance: Positive = 0.01


class TimedPoint(_Strict):
    """A point of a piecewise-linear motion: time t (s) and the centre there."""

    t: NonNegative
    center: Vector


class MotionSpec(_Strict):
    """Linear (``to`` + ``duration``) or piecewise-linear (``points``) motion of a sphere."""

    to: Vector | None = None
    duration: Positive | None = None
    points: Annotated[list[TimedPoint], Field(min_length=2)] | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> MotionSpec:
        linear = self.to is not None or self.duration is not None
        if linear and self.points is not None:
            raise ValueError("give either to + duration or points, not both")
        if linear and (self.to is None or self.duration is None):
            raise ValueError("a linear motion needs both to and duration")
        if not linear and self.points is None:
            raise ValueError("give to + duration or points")
        if self.points is not None and any(
            b.t <= a.t for a, b in zip(self.points, self.points[1:], strict=False)
        ):
            raise ValueError("points must have strictly increasing t")
        return self


class _Zones(_Strict):
    safety_radius: Positive | None = None
    full_priority_radius: NonNegative | None = None


class SphereSpec(_Zones):
    """One sphere (a circle for a planar arm)."""

    center: Vector
    radius: Positive
    motion: MotionSpec | None = None


class RingGeometry(_Strict):
    """A hole's edge: ``count`` spheres, or as many as keep neighbours ``spacing`` apart."""

    center: Vector
    normal: Vector
    ring_radius: Positive
    sphere_radius: Positive
    count: Annotated[int, Field(ge=3)] | None = None
    spacing: Positive | None = None

    @model_validator(mode="after")
    def _count_or_spacing(self) -> RingGeometry:
        if (self.count is None) == (self.spacing is None):
            raise ValueError("give exactly one of count and spacing")
        return self


class RingSpec(_Zones):
    """A closed gap modelled as a ring of spheres (paper Fig. 1b)."""

    ring: RingGeometry


class _Margins(_Strict):
    safety_margin: Positive | None = None
    full_priority_margin: NonNegative | None = None


Quaternion = Annotated[list[Real], Field(min_length=4, max_length=4)]
Rpy = Annotated[list[Real], Field(min_length=3, max_length=3)]


class BoxSpec(_Margins):
    """An oriented box: ``center``, ``size`` (edge lengths) or ``half_extents`` along its own
    axes, and its orientation: ``rpy`` (roll, pitch, yaw in rad about the fixed x, y, z axes, as
    in URDF) or ``quaternion`` (x, y, z, w) in space, ``angle`` (rad about +z) for a planar
    arm; unrotated if none. Zones are margins from its surface."""

    center: Vector
    size: list[Positive] | None = None
    half_extents: list[Positive] | None = None
    rpy: Rpy | None = None
    quaternion: Quaternion | None = None
    angle: Real | None = None
    motion: MotionSpec | None = None

    @model_validator(mode="after")
    def _one_each(self) -> BoxSpec:
        if (self.size is None) == (self.half_extents is None):
            raise ValueError("give exactly one of size and half_extents")
        turns = [k for k in ("rpy", "quaternion", "angle") if getattr(self, k) is not None]
        if len(turns) > 1:
            raise ValueError(f"give at most one of rpy, quaternion and angle, got {turns}")
        if self.quaternion is not None and not np.linalg.norm(self.quaternion) > 0:
            raise ValueError("quaternion must be non-zero")
        return self


class PlaneSpec(_Margins):
    """A half-space: a ``point`` on its plane and the ``normal`` pointing to the free side (a
    line and its side for a planar arm). Zones are margins from the plane."""

    point: Vector
    normal: Vector
    motion: MotionSpec | None = None


class CloudSpec(_Margins):
    """A point cloud: its points from a ``file`` (``.npy`` or ``.ply``, relative to the
    scenario file) or given inline as ``points`` (for small ones), each a ball of ``radius``
    (default 0). Zones are margins from the balls' surfaces. ``motion`` moves the whole cloud
    without turning: its ``to`` and ``points[].center`` are displacements from where the points
    are given (the cloud starts at displacement 0). ``cell``: the voxel grid's cell edge
    (default: half the safety margin; `sidestep.geometry.cloud.PointCloud`)."""

    file: Annotated[str, Field(min_length=1, max_length=4096)] | None = None
    points: Annotated[list[Vector], Field(min_length=1)] | None = None
    radius: NonNegative = 0.0
    cell: Positive | None = None
    motion: MotionSpec | None = None

    @model_validator(mode="after")
    def _one_source(self) -> CloudSpec:
        if (self.file is None) == (self.points is None):
            raise ValueError("give exactly one of file and points")
        return self


def _obstacle_kind(value: Any) -> str:
    return "ring" if isinstance(value, dict) and "ring" in value else "sphere"


ObstacleSpec = Annotated[
    Annotated[SphereSpec, Tag("sphere")] | Annotated[RingSpec, Tag("ring")],
    Discriminator(_obstacle_kind),
]


class AvoidanceSpec(_Strict):
    """Scenario-wide method parameters (METHOD.md sections 4 and 9): every `AvoidanceParams`
    field under its own name and with its default, bounded for a file, and the obstacles' default
    margins (``safety_margin``, ``full_priority_margin``). `_check_avoidance_spec` checks, on
    import, that the two keep the same names and defaults; `params` builds the dataclass."""

    safety_radius: Positive
    full_priority_radius: NonNegative
    escape_speed: Positive
    nullspace_gain: Positive = AvoidanceParams.nullspace_gain
    nullspace_form: NullspaceForm = AvoidanceParams.nullspace_form
    damping: Positive = AvoidanceParams.damping
    feedforward: bool = AvoidanceParams.feedforward
    tip_deviation: bool = AvoidanceParams.tip_deviation
    lookahead_steps: NonNegative = AvoidanceParams.lookahead_steps
    damper: bool = AvoidanceParams.damper
    limit_band: Annotated[float, Field(ge=0.0, lt=0.5)] = AvoidanceParams.limit_band
    limit_time: Positive = AvoidanceParams.limit_time
    directional_blend: bool = AvoidanceParams.directional_blend
    joint_weights: Annotated[list[Positive], Field(min_length=1)] | None = None
    recovery: bool = AvoidanceParams.recovery
    acceleration_limits: bool = AvoidanceParams.acceleration_limits
    global_samples: Annotated[int, Field(ge=1, le=MAX_GLOBAL_SAMPLES)] = (
        AvoidanceParams.global_samples
    )
    safety_margin: Positive | None = None
    full_priority_margin: NonNegative | None = None

    @model_validator(mode="after")
    def _ordered(self) -> AvoidanceSpec:
        if self.full_priority_radius >= self.safety_radius:
            raise ValueError("full_priority_radius must be smaller than safety_radius")
        return self

    def params(self) -> AvoidanceParams:
        """The method parameters: each `AvoidanceParams` field's value from this spec's field of
        the same name (``joint_weights`` as a tuple)."""
        values = {
            field.name: getattr(self, field.name) for field in dataclasses.fields(AvoidanceParams)
        }
        if self.joint_weights is not None:
            values["joint_weights"] = tuple(self.joint_weights)
        return AvoidanceParams(**values)


#: `AvoidanceSpec` fields that are not `AvoidanceParams` fields: the obstacles' default margins.
_MARGIN_FIELDS = ("safety_margin", "full_priority_margin")


def _check_avoidance_spec(spec: type[BaseModel]) -> None:
    """Raise TypeError unless ``spec`` (`AvoidanceSpec`, checked on import) has exactly
    `AvoidanceParams`' fields in its order (plus `_MARGIN_FIELDS`), each with the dataclass's
    default, and required where the dataclass's is."""
    fields = {name: f for name, f in spec.model_fields.items() if name not in _MARGIN_FIELDS}
    params = {f.name: f for f in dataclasses.fields(AvoidanceParams)}
    if list(fields) != list(params):
        raise TypeError(
            f"{spec.__name__}'s fields {list(fields)} are not AvoidanceParams' {list(params)}"
        )
    for name, param in params.items():
        factory = param.default_factory
        required = param.default is dataclasses.MISSING and factory is dataclasses.MISSING
        default = param.default if factory is dataclasses.MISSING else factory()
        if fields[name].is_required() != required or (
            not required and fields[name].get_default(call_default_factory=True) != default
        ):
            raise TypeError(f"{spec.__name__}.{name}'s default is not AvoidanceParams'")


_check_avoidance_spec(AvoidanceSpec)


class ScenarioSpec(_Strict):
    """A whole scenario file."""

    name: Annotated[
        str,
        Field(min_length=1, max_length=MAX_NAME_LENGTH, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$"),
    ]
    description: str = ""
    robot: RobotSpec
    q0: Annotated[list[Real], Field(min_length=1)]
    path: PathSpec
    obstacles: list[ObstacleSpec] = Field(default_factory=list)
    boxes: Annotated[list[BoxSpec], Field(max_length=MAX_SHAPES)] = Field(default_factory=list)
    planes: Annotated[list[PlaneSpec], Field(max_length=MAX_SHAPES)] = Field(default_factory=list)
    point_clouds: Annotated[list[CloudSpec], Field(max_length=MAX_CLOUDS)] = Field(
        default_factory=list
    )
    avoidance: AvoidanceSpec
    method: str | None = None
    max_steps: Annotated[int, Field(ge=1, le=MAX_STEPS)] = 5000
    stall_steps: Annotated[int, Field(ge=1, le=MAX_STEPS)] = 200
    self_collision: bool = False


_UNION_TAGS = {
    ("robot",): {"planar", "sliding", "urdf", "panda", "iiwa14"},
    ("obstacles", int): {"sphere", "ring"},
    ("path", "waypoints", int): {"point", "pose"},
}


def _field_path(loc: tuple[Any, ...]) -> str:
    """``('obstacles', 0, 'ring', 'ring', 'count')`` -> ``obstacles[0].ring.count``.

    pydantic puts the union member's tag after the union's own location (``robot``,
    ``obstacles[k]``); only there is it dropped, so real fields of the same name survive. A key
    that is not a string (``1.5: x``) is shown as YAML wrote it; every part is cut short.
    """
    out = ""
    for k, part in enumerate(loc):
        shape = _shape(loc[:k])
        if isinstance(part, str) and part in _UNION_TAGS.get(shape, ()):
            continue
        if isinstance(part, int):
            out += f"[{part}]"
        elif not (isinstance(part, str) and part.startswith("function-")):
            text = brief(part, 40)
            out += f".{text}" if out else text
    return out


def _shape(loc: tuple[Any, ...]) -> tuple[Any, ...]:
    """A location with its list indices as ``int`` (the keys of `_UNION_TAGS`)."""
    return tuple(int if isinstance(p, int) else p for p in loc)


def _first_error(source: str, error: ValidationError) -> ScenarioError:
    """The most useful of pydantic's errors, as a `ScenarioError` in our words.

    An unknown field is reported before a missing one at the same place (a misspelt required key
    produces both), with the missing name as a suggestion.
    """
    errors = error.errors()
    unknown = [e for e in errors if e["type"] == "extra_forbidden"]
    details = unknown[0] if unknown else errors[0]
    kind = details["type"]
    reason = details["msg"].removeprefix("Value error, ")
    if kind == "extra_forbidden":
        parent = tuple(details["loc"][:-1])
        missing = [
            str(e["loc"][-1])
            for e in errors
            if e["type"] == "missing" and tuple(e["loc"][:-1]) == parent
        ]
        close = difflib.get_close_matches(str(details["loc"][-1]), missing, n=1)
        reason = "unknown field" + (f" (did you mean {close[0]!r}?)" if close else "")
    elif kind == "missing":
        reason = "required field is missing"
    elif kind == "union_tag_invalid":
        ctx = details.get("ctx", {})
        reason = f"unknown type {brief_repr(ctx.get('tag'))} (known: {ctx.get('expected_tags')})"
    elif kind == "union_tag_not_found":
        known = ", ".join(sorted(_UNION_TAGS.get(_shape(tuple(details["loc"])), ())))
        reason = f"needs a type (one of: {known})" if known else reason
    elif kind in ("model_attributes_type", "model_type", "dict_type"):
        reason = f"must be a mapping of fields, got {brief_repr(details.get('input'))}"
    elif kind == "string_pattern_mismatch":
        reason = "must start with a letter or digit and hold only letters, digits, '_', '.', '-'"
    elif kind == "string_too_long" and tuple(details["loc"]) == ("name",):
        reason = (
            f"is {len(details['input'])} characters long, at most {MAX_NAME_LENGTH} "
            "(it names the output folder)"
        )
    elif kind in ("less_than_equal", "greater_than_equal"):
        ctx = details.get("ctx", {})
        bound = f"at most {ctx['le']:g}" if "le" in ctx else f"at least {ctx.get('ge', 0):g}"
        reason = f"must be {bound} (got {brief_repr(details.get('input'))})"
    elif kind == "literal_error" and "input" in details:
        reason = f"{reason} (got {brief_repr(details['input'])})"
    elif kind == "finite_number":
        reason = "must be a finite number"
    return ScenarioError(source, _field_path(tuple(details["loc"])), reason)


def _vector(source: str, field: str, value: Vector, dim: int) -> np.ndarray:
    if len(value) != dim:
        raise ScenarioError(source, field, f"needs {dim} coordinates, got {len(value)}")
    array = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ScenarioError(source, field, "coordinates must be finite")
    return array


class Scenario:
    """A validated scenario, ready to become a `Problem`.

    Build one with `load_scenario` (file or built-in name) or `Scenario.from_dict`.
    """

    def __init__(self, spec: ScenarioSpec, source: str, folder: FilePath | None = None) -> None:
        self.spec = spec
        self.source = source
        self.folder = FilePath.cwd() if folder is None else folder
        self.problem = self._build_problem()

    @classmethod
    def from_dict(
        cls, data: Any, source: str = "<dict>", folder: FilePath | None = None
    ) -> Scenario:
        """Validate a scenario given as a mapping (as loaded from YAML).

        Args:
            folder: where files the scenario names (a URDF) are looked up; default: the current
                folder.
        """
        if not isinstance(data, dict):
            raise ScenarioError(source, "", "a scenario must be a mapping of fields")
        try:
            spec = ScenarioSpec.model_validate(data)
        except ValidationError as error:
            raise _first_error(source, error) from None
        return cls(spec, source, folder)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def method(self) -> str | None:
        """The method the file asks for, if any."""
        return self.spec.method

    def _spheres(self, dim: int) -> list[tuple[str, Sphere]]:
        spec, src = self.spec, self.source
        defaults = spec.avoidance
        out: list[tuple[str, Sphere]] = []
        total = 0
        for k, item in enumerate(spec.obstacles):
            field = f"obstacles[{k}]"
            safety = item.safety_radius or defaults.safety_radius
            full = (
                defaults.full_priority_radius
                if item.full_priority_radius is None
                else item.full_priority_radius
            )
            safety_from = "" if item.safety_radius else " (avoidance.safety_radius)"
            inherited = item.full_priority_radius is None
            full_from = " (avoidance.full_priority_radius)" if inherited else ""
            if isinstance(item, SphereSpec):
                if total + 1 > MAX_SPHERES:
                    raise ScenarioError(
                        src, field, f"a scenario may hold at most {MAX_SPHERES} spheres"
                    )
                center = _vector(src, f"{field}.center", item.center, dim)
                motions = [self._motion(item.motion, center, field, dim)]
                radius = item.radius
            else:
                if dim != 3:
                    raise ScenarioError(src, f"{field}.ring", "rings need a 3-D robot")
                ring = item.ring
                normal = _vector(src, f"{field}.ring.normal", ring.normal, 3)
                if not np.linalg.norm(normal) > 0:
                    raise ScenarioError(src, f"{field}.ring.normal", "must be non-zero")
                try:
                    count = ring.count or ring_count(ring.ring_radius, ring.spacing or 0.0)
                except ValueError as error:
                    raise ScenarioError(src, f"{field}.ring.spacing", str(error)) from None
                if count + total > MAX_SPHERES:
                    what = "count" if ring.count else "spacing"
                    raise ScenarioError(
                        src,
                        f"{field}.ring.{what}",
                        f"gives {count} spheres; a scenario may hold at most {MAX_SPHERES}",
                    )
                center = _vector(src, f"{field}.ring.center", ring.center, 3)
                try:
                    centers = sphere_ring(center, normal, ring.ring_radius, count)
                except ValueError as error:  # a normal too short to give the ring's plane
                    raise ScenarioError(src, f"{field}.ring.normal", str(error)) from None
                motions = [Motion.static(c) for c in centers]
                radius = ring.sphere_radius
            if safety <= radius:
                raise ScenarioError(
                    src,
                    f"{field}.safety_radius",
                    f"{safety:g}{safety_from} must be larger than the radius {radius:g}",
                )
            if full >= safety:
                raise ScenarioError(
                    src,
                    f"{field}.full_priority_radius",
                    f"{full:g}{full_from} must be smaller than safety_radius {safety:g}"
                    f"{safety_from}",
                )
            out.extend((field, Sphere(m, radius, safety, full)) for m in motions)
            total += len(motions)
        return out

    def _motion(
        self, motion: MotionSpec | None, center: np.ndarray, field: str, dim: int
    ) -> Motion:
        if motion is None:
            return Motion.static(center)
        src = self.source
        if motion.points is None:
            assert motion.to is not None and motion.duration is not None
            end = _vector(src, f"{field}.motion.to", motion.to, dim)
            return Motion.linear(center, end, motion.duration)
        points = [
            _vector(src, f"{field}.motion.points[{i}].center", p.center, dim)
            for i, p in enumerate(motion.points)
        ]
        times = [p.t for p in motion.points]
        if times[0] > 0:
            times, points = [0.0, *times], [center, *points]
        elif not np.allclose(points[0], center):
            raise ScenarioError(
                src, f"{field}.motion.points[0].center", "at t = 0 it must equal the centre"
            )
        return Motion(np.array(times), np.array(points))

    def _margins(self, item: _Margins, field: str) -> tuple[float, float]:
        """A shape's safety and full-priority margins, its own or the scenario's defaults."""
        defaults, src = self.spec.avoidance, self.source
        safety = item.safety_margin or defaults.safety_margin
        if safety is None:
            raise ScenarioError(
                src, f"{field}.safety_margin", "give it here or as avoidance.safety_margin"
            )
        full = item.full_priority_margin
        inherited = full is None
        if full is None:
            full = defaults.full_priority_margin or 0.0
        if full >= safety:
            full_from = " (avoidance.full_priority_margin)" if inherited else ""
            raise ScenarioError(
                src,
                f"{field}.full_priority_margin",
                f"{full:g}{full_from} must be smaller than safety_margin {safety:g}",
            )
        return safety, full

    def _shapes(self, dim: int) -> list[tuple[str, Shape]]:
        """The boxes, then the planes, each with its field."""
        src = self.source
        out: list[tuple[str, Shape]] = []
        for k, box in enumerate(self.spec.boxes):
            field = f"boxes[{k}]"
            center = _vector(src, f"{field}.center", box.center, dim)
            if box.size is not None:
                half = _vector(src, f"{field}.size", box.size, dim) / 2
            else:
                assert box.half_extents is not None
                half = _vector(src, f"{field}.half_extents", box.half_extents, dim)
            if dim == 2:
                if box.rpy is not None or box.quaternion is not None:
                    raise ScenarioError(
                        src, field, "a planar arm's box turns by angle (rad about +z) only"
                    )
                turn = box.angle or 0.0
                rotation = _rotation(None, [0.0, 0.0, turn])
                half = np.append(half, half.max())  # the arm moves in z = 0: any depth will do
            elif box.angle is not None:
                raise ScenarioError(src, f"{field}.angle", "in space, give rpy or quaternion")
            else:
                try:
                    rotation = _rotation(box.quaternion, box.rpy)
                except ValueError as error:  # a quaternion whose norm underflows
                    raise ScenarioError(src, f"{field}.quaternion", str(error)) from None
            safety, full = self._margins(box, field)
            motion = self._motion(box.motion, center, field, dim)
            out.append((field, Box(motion, rotation, half, safety, full)))
        for k, plane in enumerate(self.spec.planes):
            field = f"planes[{k}]"
            point = _vector(src, f"{field}.point", plane.point, dim)
            normal = _vector(src, f"{field}.normal", plane.normal, dim)
            if not np.linalg.norm(normal) > 0:
                raise ScenarioError(src, f"{field}.normal", "must be non-zero")
            safety, full = self._margins(plane, field)
            motion = self._motion(plane.motion, point, field, dim)
            out.append((field, Plane(motion, np.append(normal, 0.0)[:3], safety, full)))
        return out

    def _clouds(self, dim: int) -> list[tuple[str, PointCloud]]:
        """The point clouds, each with its field (files read relative to the scenario's
        folder)."""
        src = self.source
        out: list[tuple[str, PointCloud]] = []
        for k, spec in enumerate(self.spec.point_clouds):
            field = f"point_clouds[{k}]"
            if spec.file is not None:
                path = self.folder / spec.file
                try:
                    points = read_cloud(path, dim)
                except ValueError as error:
                    raise ScenarioError(src, f"{field}.file", f"{spec.file}: {error}") from None
            else:
                assert spec.points is not None
                points = np.array(
                    [
                        _vector(src, f"{field}.points[{i}]", point, dim)
                        for i, point in enumerate(spec.points)
                    ]
                )
            safety, full = self._margins(spec, field)
            motion = self._motion(spec.motion, np.zeros(dim), field, dim)
            try:
                cloud = PointCloud(points, safety, full, spec.radius, motion, spec.cell)
            except ValueError as error:
                raise ScenarioError(src, field, str(error)) from None
            out.append((field, cloud))
        return out

    def _build_problem(self) -> Problem:
        spec, src = self.spec, self.source
        try:
            chain = spec.robot.chain(self.folder)
        except RobotModelError as error:
            raise ScenarioError(src, f"robot.{error.field}", error.reason) from None
        except ValueError as error:
            raise ScenarioError(src, "robot", str(error)) from None
        n, dim = chain.n_joints, chain.task_dim
        if len(spec.q0) != n:
            raise ScenarioError(
                src, "q0", f"needs {n} joint values for this robot, got {len(spec.q0)}"
            )
        q0 = _vector(src, "q0", spec.q0, n)
        self._check_limits(chain, q0)
        waypoints, orientations = self._waypoints(chain)
        if spec.method is not None and spec.method not in METHODS:
            known = ", ".join(METHODS)
            raise ScenarioError(
                src, "method", f"unknown method {brief_repr(spec.method)} (known: {known})"
            )
        located = self._spheres(dim)
        shapes = self._shapes(dim)
        clouds = self._clouds(dim)
        obstacles = Obstacles(
            tuple(sphere for _, sphere in located),
            tuple(shape for _, shape in shapes),
            tuple(cloud for _, cloud in clouds),
        )
        fields = [field for field, _ in located + shapes + clouds]
        self._check_start(chain, q0, obstacles, fields)
        pairs = self._self_pairs(chain)
        self._check_self_start(chain, q0, pairs)
        self._check_waypoints(chain, waypoints, obstacles, fields)
        a = spec.avoidance
        params = a.params()
        if a.joint_weights is not None and len(a.joint_weights) != chain.n_joints:
            raise ScenarioError(
                src,
                "avoidance.joint_weights",
                f"needs one weight per joint ({chain.n_joints}), got {len(a.joint_weights)}",
            )
        return Problem.create(
            name=spec.name,
            chain=chain,
            q0=q0,
            waypoints=waypoints,
            step=spec.path.step,
            obstacles=obstacles,
            params=params,
            speed=spec.path.speed,
            tolerance=spec.path.tolerance,
            max_steps=spec.max_steps,
            stall_steps=spec.stall_steps,
            description=spec.description,
            orientations=orientations,
            angular_speed=spec.path.angular_speed,
            angular_tolerance=spec.path.angular_tolerance,
            self_collision=pairs,
        )

    def _self_pairs(self, chain: Chain) -> SelfCollision | None:
        """The arm's self-collision pairs (`sidestep.robots.self_collision`), None where the
        scenario does not ask for them (``self_collision``, default false: docs/self-collision.md
        says why)."""
        spec = self.spec
        if not spec.self_collision:
            return None
        disabled: tuple[tuple[str, str], ...] = ()
        if isinstance(spec.robot, UrdfRobot):
            try:
                disabled = spec.robot.disabled_pairs(self.folder)
            except RobotModelError as error:
                raise ScenarioError(self.source, f"robot.{error.field}", error.reason) from None
        return self_collision(chain, disabled=disabled)

    def _check_self_start(self, chain: Chain, q0: np.ndarray, pairs: SelfCollision | None) -> None:
        """No two checked capsules of the arm may overlap at the start."""
        if pairs is None:
            return
        q = np.ascontiguousarray(q0, dtype=np.float64)
        gap, pair = least_self_clearance(chain.arrays(), q, pairs.fields)
        if gap < 0:
            raise ScenarioError(
                self.source,
                "q0",
                f"the start is in self-collision: {pairs.pair_label(pair)} overlap by {-gap:.4g}",
            )

    def _waypoints(self, chain: Chain) -> tuple[np.ndarray, np.ndarray | None]:
        """Waypoint positions, shape (k, m_p), and orientations, shape (k, 3, 3) or None."""
        src, dim = self.source, len(chain.position_rows)
        given = self.spec.path.waypoints
        poses = [isinstance(w, PoseWaypoint) for w in given]
        if any(poses) and not all(poses):
            i = poses.index(not poses[0])
            raise ScenarioError(
                src, f"path.waypoints[{i}]", "give an orientation for every waypoint or for none"
            )
        if any(poses) and dim != 3:
            raise ScenarioError(src, "path.waypoints[0]", "an orientation needs a 3-D robot")
        positions = []
        for i, w in enumerate(given):
            field = f"path.waypoints[{i}]"
            if isinstance(w, PoseWaypoint):
                positions.append(_vector(src, f"{field}.position", w.position, dim))
            else:
                positions.append(_vector(src, field, w, dim))
        if not any(poses):
            return np.array(positions), None
        rotations = np.array([w.rotation() for w in given if isinstance(w, PoseWaypoint)])
        return np.array(positions), rotations

    def _check_limits(self, chain: Chain, q0: np.ndarray) -> None:
        outside = (q0 < chain.lower) | (q0 > chain.upper)
        if np.any(outside):
            i = int(np.argmax(outside))
            raise ScenarioError(
                self.source,
                f"q0[{i}]",
                f"{q0[i]:g} is outside the limits of {chain.joint_names[i]} "
                f"[{chain.lower[i]:g}, {chain.upper[i]:g}]",
            )

    def _check_start(
        self, chain: Chain, q0: np.ndarray, obstacles: Obstacles, fields: list[str]
    ) -> None:
        if not len(obstacles):
            return
        clearance = clearances(chain, q0, obstacles, 0.0)
        body, sphere = np.unravel_index(int(np.argmin(clearance)), clearance.shape)
        if clearance[body, sphere] < 0:
            link = int(chain.collision.links[body])
            raise ScenarioError(
                self.source,
                "q0",
                f"the start is in collision: link {link + 1} is {-clearance[body, sphere]:.4g} "
                f"inside {fields[sphere]}",
            )

    def _check_waypoints(
        self, chain: Chain, waypoints: np.ndarray, obstacles: Obstacles, fields: list[str]
    ) -> None:
        """No waypoint may lie inside a static obstacle (the tip could never reach it)."""
        self._check_waypoints_in_shapes(chain, waypoints, obstacles, fields)
        self._check_waypoints_in_clouds(chain, waypoints, obstacles, fields)
        static = [k for k, sphere in enumerate(obstacles.spheres) if sphere.motion.is_static]
        if not static:
            return
        centers = np.array([obstacles.spheres[k].motion.points[0] for k in static])
        radii = np.array([obstacles.spheres[k].radius for k in static]) + chain.tip_radius
        for i, waypoint in enumerate(waypoints):
            offsets = centers[:, chain.position_rows] - waypoint
            inside = np.einsum("ij,ij->i", offsets, offsets) < radii**2
            if np.any(inside):
                k = static[int(np.argmax(inside))]
                raise ScenarioError(self.source, f"path.waypoints[{i}]", f"lies inside {fields[k]}")

    def _check_waypoints_in_shapes(
        self, chain: Chain, waypoints: np.ndarray, obstacles: Obstacles, fields: list[str]
    ) -> None:
        static = [k for k, shape in enumerate(obstacles.shapes) if shape.motion.is_static]
        if not static:
            return
        shapes = obstacles.shapes_at(0.0)
        points = np.zeros((len(waypoints), 3))
        points[:, chain.position_rows] = waypoints
        distances = shape_distances(
            points, points, shapes.kinds, shapes.centers, shapes.rotations, shapes.half_extents
        )
        self._refuse_inside(chain, distances, static, fields[len(obstacles.spheres) :], "")

    def _refuse_inside(
        self,
        chain: Chain,
        distances: np.ndarray,
        static: list[int],
        fields: list[str],
        note: str,
    ) -> None:
        """A `ScenarioError` for the first waypoint (row of ``distances``, each waypoint's
        distance to each obstacle) within the tip's radius of a static obstacle (``fields``
        name the columns)."""
        for i in range(len(distances)):
            for k in static:
                if distances[i, k] < chain.tip_radius or distances[i, k] == 0.0:
                    raise ScenarioError(
                        self.source, f"path.waypoints[{i}]", f"lies inside {fields[k]}{note}"
                    )

    def _check_waypoints_in_clouds(
        self, chain: Chain, waypoints: np.ndarray, obstacles: Obstacles, fields: list[str]
    ) -> None:
        static = [k for k, cloud in enumerate(obstacles.clouds) if cloud.moving_motion.is_static]
        if not static:
            return
        clouds = obstacles.clouds_at(0.0)
        points = np.zeros((len(waypoints), 3))
        points[:, chain.position_rows] = waypoints
        distances = cloud_distances(points, points, clouds.grid.as_tuple(), clouds.offsets)
        first = len(obstacles.spheres) + len(obstacles.shapes)
        note = " (within the tip's radius of a point)"
        self._refuse_inside(chain, distances, static, fields[first:], note)


def builtin_scenarios() -> dict[str, str]:
    """Built-in scenario names (e.g. ``paper/case1``) and their one-line descriptions."""
    root = resources.files("sidestep") / "scenarios"
    out: dict[str, str] = {}
    for group in sorted(root.iterdir(), key=lambda p: p.name):
        if not group.is_dir():
            continue
        for entry in sorted(group.iterdir(), key=lambda p: p.name):
            if entry.name.endswith(".yaml"):
                data = yaml.safe_load(entry.read_text(encoding="utf-8"))
                name = f"{group.name}/{entry.name.removesuffix('.yaml')}"
                out[name] = str(data.get("description", "")).strip()
    return out


def _read(source: str) -> tuple[str, str, FilePath]:
    """The text of a scenario file or built-in name, the name to report it by, and its folder."""
    path = FilePath(source)
    if path.exists() or path.is_symlink():
        return read_text(path, source), str(path), path.parent
    builtin = resources.files("sidestep") / "scenarios" / f"{source}.yaml"
    if not path.suffix and builtin.is_file():
        folder = FilePath(str(builtin)).parent
        return builtin.read_text(encoding="utf-8"), f"builtin:{source}", folder
    raise ScenarioError(
        source, "", "no such file or built-in scenario (`sidestep scenarios` lists them)"
    )


def read_document(source: str) -> tuple[Any, str, FilePath]:
    """The parsed YAML of a scenario file or built-in name (not yet validated), the name to
    report it by and the folder its relative paths start from.

    Raises:
        ScenarioError: no such file or scenario, unreadable, larger than
            `sidestep.yamldoc.MAX_FILE_BYTES`, invalid YAML, or outside the bounds of
            `sidestep.yamldoc` (nesting, aliases, duplicate keys).
    """
    text, name, folder = _read(source)
    return load_yaml(text, name), name, folder


def load_scenario(source: str) -> Scenario:
    """Load and validate a scenario from a file path or a built-in name such as ``paper/case1``."""
    return Scenario.from_dict(*read_document(source))
