"""Sphere obstacles and their motion.

Every motion is piecewise-linear through timed points: a static sphere has one point, the linear
motion "from ``center`` to ``to`` over ``duration`` seconds, then at rest" has two. Before the first
time and after the last the sphere rests.

Positions and velocities come from small numba kernels (`motion_position`, `motion_velocity`,
`spheres_at`) over the timed points packed as arrays (`MotionArrays`), the same code for
`Motion`, `Obstacles.at` and the compiled planning loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray, IntArray
from sidestep.frozen import KeepsArraysReadOnly
from sidestep.geometry.cloud import CloudArrays, CloudGrid, PointCloud, cloud_references, pack_grids
from sidestep.geometry.shapes import Shape, ShapeArrays, static_shape_arrays


def _as_point(value: Sequence[float] | FloatArray) -> FloatArray:
    """A 2-D or 3-D point as shape (3,) (z = 0 for planar input)."""
    point = np.asarray(value, dtype=float).reshape(-1)
    if point.shape == (2,):
        point = np.append(point, 0.0)
    if point.shape != (3,):
        raise ValueError(f"a point needs 2 or 3 coordinates, got {point.shape[0]}")
    return point


class SphereArrays(NamedTuple):
    """Spheres at one instant, as arrays (s spheres, 3-D centres, the chain's length unit).

    Fields:
        centers: shape (s, 3).
        velocities: shape (s, 3), length/s.
        radii: shape (s,).
        safety_radii: d_m, shape (s,), measured from the centre.
        full_priority_radii: d_i, shape (s,), measured from the centre.
    """

    centers: FloatArray
    velocities: FloatArray
    radii: FloatArray
    safety_radii: FloatArray
    full_priority_radii: FloatArray


class MotionArrays(NamedTuple):
    """The timed points of s motions, packed (the form the kernels take).

    Fields:
        times: shape (p,), every motion's times one after the other.
        points: shape (p, 3), the points at those times.
        first: shape (s + 1,), int64: motion j's rows are ``first[j]:first[j + 1]``.
    """

    times: FloatArray
    points: FloatArray
    first: IntArray


@njit(cache=True)
def last_time_at_or_before(times: FloatArray, t: float) -> int:
    """Index of the last of ``times`` (increasing, shape (k,)) that is <= t; -1 if none is."""
    j = -1
    while j + 1 < times.shape[0] and times[j + 1] <= t:
        j += 1
    return j


@njit(cache=True)
def motion_position(times: FloatArray, points: FloatArray, t: float, out: FloatArray) -> None:
    """Write the centre at time t into ``out`` (3,): ``np.interp`` of each coordinate over
    ``times`` (k,) and ``points`` (k, 3), with numpy's arithmetic (rest before the first time and
    after the last)."""
    k = times.shape[0]
    j = last_time_at_or_before(times, t)
    for r in range(3):
        if j < 0:
            out[r] = points[0, r]
        elif j == k - 1 or times[j] == t:
            out[r] = points[j, r]
        else:
            slope = (points[j + 1, r] - points[j, r]) / (times[j + 1] - times[j])
            value = slope * (t - times[j]) + points[j, r]
            if np.isnan(value):  # as np.interp: from the right end, then a flat segment
                value = slope * (t - times[j + 1]) + points[j + 1, r]
                if np.isnan(value) and points[j, r] == points[j + 1, r]:
                    value = points[j, r]
            out[r] = value


@njit(cache=True)
def motion_velocity(times: FloatArray, points: FloatArray, t: float, out: FloatArray) -> None:
    """Write the velocity at time t into ``out`` (3,): the slope of the segment that starts at
    or before t (zero before the first time and from the last on)."""
    k = times.shape[0]
    j = last_time_at_or_before(times, t)
    for r in range(3):
        if j < 0 or j >= k - 1:
            out[r] = 0.0
        else:
            out[r] = (points[j + 1, r] - points[j, r]) / (times[j + 1] - times[j])


@njit(cache=True)
def spheres_at(
    times: FloatArray,
    points: FloatArray,
    first: IntArray,
    t: float,
    centers: FloatArray,
    velocities: FloatArray,
) -> None:
    """Write every sphere's centre and velocity at time t into ``centers`` and ``velocities``
    (each (s, 3)), from the packed motions (`MotionArrays`' fields)."""
    for j in range(first.shape[0] - 1):
        a, b = first[j], first[j + 1]
        motion_position(times[a:b], points[a:b], t, centers[j])
        motion_velocity(times[a:b], points[a:b], t, velocities[j])


@dataclass(frozen=True, eq=False)
class Motion(KeepsArraysReadOnly):
    """Piecewise-linear motion through ``points`` at increasing ``times``.

    Points take 2 coordinates for a planar arm (its x-y plane) or 3 in space; they are kept as
    3-D points, z = 0 for planar ones.

    Attributes:
        times: shape (k,), seconds, strictly increasing.
        points: shape (k, 3) (given as (k, 2) or (k, 3)), the chain's length unit.
    """

    times: FloatArray
    points: FloatArray

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=float).reshape(-1)
        points = np.array([_as_point(p) for p in self.points])
        if len(times) == 0 or len(times) != len(points):
            raise ValueError("a motion needs as many times as points, at least one")
        if np.any(np.diff(times) <= 0):
            raise ValueError("motion times must be strictly increasing")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "points", points)

    @classmethod
    def static(cls, center: Sequence[float] | FloatArray) -> Motion:
        """A sphere at rest at ``center``."""
        return cls(np.zeros(1), np.array([_as_point(center)]))

    @classmethod
    def linear(
        cls, start: Sequence[float] | FloatArray, end: Sequence[float] | FloatArray, duration: float
    ) -> Motion:
        """From ``start`` at t = 0 to ``end`` at t = ``duration`` (s), then at rest."""
        return cls(np.array([0.0, float(duration)]), np.array([_as_point(start), _as_point(end)]))

    @property
    def is_static(self) -> bool:
        """True when the sphere never moves."""
        return bool(np.all(self.points == self.points[0]))

    @property
    def end_time(self) -> float:
        """When the motion ends, s: the time of the first point from which the sphere rests for
        good (every later point equal to it); -inf for a sphere that never moves. Before it the
        sphere is still moving, or resting only to move again."""
        if self.is_static:
            return -np.inf
        last = len(self.points) - 1
        while last > 0 and np.all(self.points[last - 1] == self.points[-1]):
            last -= 1
        return float(self.times[last])

    def position(self, t: float) -> FloatArray:
        """Centre at time t (s), shape (3,)."""
        out = np.empty(3)
        motion_position(self.times, self.points, float(t), out)
        return out

    def velocity(self, t: float) -> FloatArray:
        """Velocity at time t (s), shape (3,): slope of the segment that starts at or before t."""
        out = np.empty(3)
        motion_velocity(self.times, self.points, float(t), out)
        return out

    def to_dict(self, dim: int = 3) -> dict[str, object]:
        """JSON-ready description, points with their first ``dim`` coordinates."""
        if self.is_static:
            return {"type": "static"}
        return {
            "type": "piecewise_linear",
            "times": self.times.tolist(),
            "points": self.points[:, :dim].tolist(),
        }


@dataclass(frozen=True, eq=False)
class Sphere:
    """A spherical obstacle (a circle for a planar arm) with its safety zone.

    Attributes:
        motion: where the centre is over time.
        radius: r.
        safety_radius: d_m, radius of the safety zone around the centre.
        full_priority_radius: d_i, inside it avoidance has full priority (lambda = 1).
    """

    motion: Motion
    radius: float
    safety_radius: float
    full_priority_radius: float

    def __post_init__(self) -> None:
        if not self.radius > 0:
            raise ValueError("radius must be > 0")
        if not self.safety_radius > self.radius:
            raise ValueError("safety_radius must be larger than radius")
        if not 0 <= self.full_priority_radius < self.safety_radius:
            raise ValueError("full_priority_radius must be >= 0 and smaller than safety_radius")


def _packed(motions: Sequence[Motion]) -> MotionArrays:
    """The motions' timed points packed one after the other (read-only)."""
    packed = MotionArrays(
        np.concatenate([m.times for m in motions]) if motions else np.empty(0),
        np.concatenate([m.points for m in motions]) if motions else np.empty((0, 3)),
        np.cumsum([0] + [len(m.times) for m in motions]).astype(np.int64),
    )
    for array in packed:
        array.setflags(write=False)
    return packed


def _ends_of(motions: Sequence[Motion]) -> FloatArray:
    """Every motion's `Motion.end_time`, shape (s,) (read-only)."""
    ends = np.array([m.end_time for m in motions], dtype=float)
    ends.setflags(write=False)
    return ends


@dataclass(frozen=True, eq=False)
class Obstacles(KeepsArraysReadOnly):
    """A fixed set of spheres and shapes, evaluated in batch at any time (`at`, `shapes_at`).

    Attributes:
        spheres: the spheres; a sphere's index here is the one every per-sphere result uses
            (the rows of `SphereArrays`).
        shapes: boxes and planes (`sidestep.geometry.shapes`).
        clouds: point clouds (`sidestep.geometry.cloud`). An obstacle's index (in
            `Trajectory.closest_sphere`, obstacles.json) counts the spheres first, then the
            shapes, then the clouds: shape k is obstacle ``len(spheres) + k``, cloud c is
            ``len(spheres) + len(shapes) + c``.
    """

    spheres: tuple[Sphere, ...]
    shapes: tuple[Shape, ...] = ()
    clouds: tuple[PointCloud, ...] = ()
    _moving: tuple[int, ...] = field(init=False, repr=False)
    _static: SphereArrays = field(init=False, repr=False)
    _motions: MotionArrays = field(init=False, repr=False)
    _ends: FloatArray = field(init=False, repr=False)
    _shape_static: ShapeArrays = field(init=False, repr=False)
    _shape_motions: MotionArrays = field(init=False, repr=False)
    _shape_ends: FloatArray = field(init=False, repr=False)
    _cloud_grid: CloudGrid = field(init=False, repr=False)
    _cloud_motions: MotionArrays = field(init=False, repr=False)
    _cloud_ends: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        moving = tuple(k for k, s in enumerate(self.spheres) if not s.motion.is_static)
        object.__setattr__(self, "_moving", moving)
        s = len(self.spheres)
        centers = np.empty((s, 3))
        for k, sphere in enumerate(self.spheres):
            centers[k] = sphere.motion.points[0]
        static = SphereArrays(
            centers,
            np.zeros((s, 3)),
            np.array([sp.radius for sp in self.spheres], dtype=float),
            np.array([sp.safety_radius for sp in self.spheres], dtype=float),
            np.array([sp.full_priority_radius for sp in self.spheres], dtype=float),
        )
        object.__setattr__(self, "_static", static)
        motions = [sphere.motion for sphere in self.spheres]
        object.__setattr__(self, "_motions", _packed(motions))
        object.__setattr__(self, "_ends", _ends_of(motions))
        object.__setattr__(self, "shapes", tuple(self.shapes))
        object.__setattr__(self, "_shape_static", static_shape_arrays(self.shapes))
        shape_motions = [shape.motion for shape in self.shapes]
        object.__setattr__(self, "_shape_motions", _packed(shape_motions))
        object.__setattr__(self, "_shape_ends", _ends_of(shape_motions))
        object.__setattr__(self, "clouds", tuple(self.clouds))
        object.__setattr__(self, "_cloud_grid", pack_grids(self.clouds))
        cloud_motions = [cloud.moving_motion for cloud in self.clouds]
        object.__setattr__(self, "_cloud_motions", _packed(cloud_motions))
        object.__setattr__(self, "_cloud_ends", _ends_of(cloud_motions))

    def __len__(self) -> int:
        """How many obstacles: spheres, shapes and clouds."""
        return len(self.spheres) + len(self.shapes) + len(self.clouds)

    @property
    def moving(self) -> bool:
        """True if any sphere, shape or cloud moves."""
        return (
            bool(self._moving)
            or bool(np.any(np.isfinite(self._shape_ends)))
            or bool(np.any(np.isfinite(self._cloud_ends)))
        )

    def label(self, index: int) -> str:
        """Obstacle ``index`` in words: ``"sphere 3"``, ``"box 0"``, ``"plane 1"``,
        ``"cloud 0"`` (each kind counted on its own, as obstacles.json lists them)."""
        s = len(self.spheres)
        if index < s:
            return f"sphere {index}"
        if index >= s + len(self.shapes):
            return f"cloud {index - s - len(self.shapes)}"
        kind = self.shapes[index - s].kind
        return f"{kind} {sum(1 for sh in self.shapes[: index - s] if sh.kind == kind)}"

    def shape_motion_arrays(self) -> MotionArrays:
        """Every shape's motion, packed for the kernels (read-only; built once)."""
        return self._shape_motions

    def shape_motion_ends(self) -> FloatArray:
        """Every shape's `Motion.end_time`, shape (S,) (read-only; built once)."""
        return self._shape_ends

    def shape_geometry(self) -> ShapeArrays:
        """The shapes at their first positions and at rest (read-only; built once): the fields
        that never change (kinds, rotations, half extents, margins) for the kernels."""
        return self._shape_static

    def shapes_at(self, t: float) -> ShapeArrays:
        """All shapes at time t (s) (fresh centres and velocities)."""
        static = self._shape_static
        centers = np.empty_like(static.centers)
        velocities = np.empty_like(centers)
        spheres_at(*self._shape_motions, float(t), centers, velocities)
        return static._replace(centers=centers, velocities=velocities)

    def cloud_grid(self) -> CloudGrid:
        """Every cloud's voxel grid, packed (read-only; built once)."""
        return self._cloud_grid

    def cloud_motion_arrays(self) -> MotionArrays:
        """Every cloud's motion, packed for the kernels (read-only; built once)."""
        return self._cloud_motions

    def cloud_motion_ends(self) -> FloatArray:
        """Every cloud's `Motion.end_time`, shape (C,) (read-only; built once)."""
        return self._cloud_ends

    def clouds_at(self, t: float) -> CloudArrays:
        """All clouds at time t (s): their grids with fresh offsets and velocities (what
        `sidestep.control.methods.Controller.evaluate` takes as ``clouds``)."""
        count = len(self.clouds)
        positions = np.empty((count, 3))
        velocities = np.empty((count, 3))
        spheres_at(*self._cloud_motions, float(t), positions, velocities)
        return CloudArrays(
            self._cloud_grid,
            positions - cloud_references(self._cloud_motions),
            velocities,
            np.array([cloud.safety_margin for cloud in self.clouds], dtype=float),
            np.array([cloud.full_priority_margin for cloud in self.clouds], dtype=float),
        )

    def motion_arrays(self) -> MotionArrays:
        """Every sphere's motion, packed for the kernels (read-only; built once)."""
        return self._motions

    def motion_ends(self) -> FloatArray:
        """Every sphere's `Motion.end_time`, shape (s,) (read-only; built once)."""
        return self._ends

    def at(self, t: float) -> SphereArrays:
        """All spheres at time t (s), in the form the velocity law takes (fresh arrays: a
        caller may change them without touching later calls)."""
        if not self._moving:
            return SphereArrays(*(array.copy() for array in self._static))
        centers = np.empty_like(self._static.centers)
        velocities = np.empty_like(centers)
        spheres_at(*self._motions, float(t), centers, velocities)
        return SphereArrays(
            centers,
            velocities,
            self._static.radii.copy(),
            self._static.safety_radii.copy(),
            self._static.full_priority_radii.copy(),
        )
