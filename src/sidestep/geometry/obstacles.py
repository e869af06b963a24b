"""Sphere obstacles and their motion.

Every motion is piecewise-linear through timed points: a static sphere has one point, the linear
motion "from ``center`` to ``to`` over ``duration`` seconds, then at rest" has two. Before the first
time and after the last the sphere rests.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from sidestep.robots.chain import FloatArray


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


@dataclass(frozen=True, eq=False)
class Motion:
    """Piecewise-linear motion through ``points`` at increasing ``times``.

    Attributes:
        times: shape (k,), seconds, strictly increasing.
        points: shape (k, 3).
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

    def position(self, t: float) -> FloatArray:
        """Centre at time t (s), shape (3,)."""
        return np.array([np.interp(t, self.times, self.points[:, k]) for k in range(3)])

    def velocity(self, t: float) -> FloatArray:
        """Velocity at time t (s), shape (3,): slope of the segment that starts at or before t."""
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        if k < 0 or k >= len(self.times) - 1:
            return np.zeros(3)
        return (self.points[k + 1] - self.points[k]) / (self.times[k + 1] - self.times[k])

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


@dataclass(frozen=True, eq=False)
class Obstacles:
    """A fixed set of spheres, evaluated in batch at any time."""

    spheres: tuple[Sphere, ...]
    _moving: tuple[int, ...] = field(init=False, repr=False)
    _static: SphereArrays = field(init=False, repr=False)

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

    def __len__(self) -> int:
        return len(self.spheres)

    @property
    def moving(self) -> bool:
        """True if any sphere moves."""
        return bool(self._moving)

    def at(self, t: float) -> SphereArrays:
        """All spheres at time t (s), in the form the velocity law takes (fresh arrays: a
        caller may change them without touching later calls)."""
        if not self._moving:
            return SphereArrays(*(array.copy() for array in self._static))
        centers = self._static.centers.copy()
        velocities = np.zeros_like(centers)
        for k in self._moving:
            centers[k] = self.spheres[k].motion.position(t)
            velocities[k] = self.spheres[k].motion.velocity(t)
        return SphereArrays(
            centers,
            velocities,
            self._static.radii.copy(),
            self._static.safety_radii.copy(),
            self._static.full_priority_radii.copy(),
        )
