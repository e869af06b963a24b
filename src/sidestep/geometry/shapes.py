"""Obstacle shapes beyond spheres: oriented boxes and planes (half-spaces), with their zones.

A shape's zones are margins measured from its surface (a sphere's radii are measured from its
centre): ``safety_margin`` is the width of the band around the shape where avoidance acts,
``full_priority_margin`` the band inside it where avoidance has full priority. A shape moves as a
sphere does (a `Motion` of its centre, or of a plane's point), without turning.

The velocity law takes spheres only; `sidestep.geometry.proxies` turns every shape into points
of its surface, one per collision capsule and one for the tip, each step (docs/shapes.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.geometry.shape_distance import BOX, PLANE

if TYPE_CHECKING:  # obstacles.py imports this module
    from sidestep.geometry.obstacles import Motion


class ShapeArrays(NamedTuple):
    """Shapes at one instant, as arrays (S shapes, 3-D, the chain's length unit).

    Fields:
        kinds: shape (S,), int64, `BOX` or `PLANE`.
        centers: shape (S, 3): a box's centre, a point of a plane.
        velocities: shape (S, 3), length/s.
        rotations: shape (S, 3, 3), world from shape; a plane's outward normal is column 2.
        half_extents: shape (S, 3), a box's half sizes along its own axes (zero for a plane).
        safety_margins: shape (S,), the safety zone's width from the surface (d_m - r).
        full_priority_margins: shape (S,), the full-priority band's width from the surface.
    """

    kinds: IntArray
    centers: FloatArray
    velocities: FloatArray
    rotations: FloatArray
    half_extents: FloatArray
    safety_margins: FloatArray
    full_priority_margins: FloatArray


def _check_margins(safety_margin: float, full_priority_margin: float) -> None:
    if not safety_margin > 0:
        raise ValueError("safety_margin must be > 0")
    if not 0 <= full_priority_margin < safety_margin:
        raise ValueError("full_priority_margin must be >= 0 and smaller than safety_margin")


@dataclass(frozen=True, eq=False)
class Box:
    """An oriented box.

    Attributes:
        motion: where its centre is over time (`sidestep.geometry.obstacles.Motion`).
        rotation: world from box, shape (3, 3), a rotation matrix; fixed.
        half_extents: half the edge lengths along the box's own x, y, z, shape (3,), each > 0.
        safety_margin, full_priority_margin: the zones, from the surface.
    """

    motion: Motion
    rotation: FloatArray
    half_extents: FloatArray
    safety_margin: float
    full_priority_margin: float

    kind = "box"

    def __post_init__(self) -> None:
        rotation = np.array(self.rotation, dtype=float).reshape(3, 3)
        if not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9) or not (
            np.linalg.det(rotation) > 0
        ):
            raise ValueError("rotation must be a rotation matrix")
        half = np.array(self.half_extents, dtype=float).reshape(3)
        if not np.all(half > 0):
            raise ValueError("half_extents must be > 0")
        _check_margins(self.safety_margin, self.full_priority_margin)
        for array in (rotation, half):
            array.setflags(write=False)
        object.__setattr__(self, "rotation", rotation)
        object.__setattr__(self, "half_extents", half)

    def corners(self, t: float = 0.0) -> FloatArray:
        """The eight corners at time t, shape (8, 3) (x, y, z signs in binary order)."""
        signs = np.array([[(k >> 2) & 1, (k >> 1) & 1, k & 1] for k in range(8)]) * 2.0 - 1.0
        return np.asarray(self.motion.position(t) + (signs * self.half_extents) @ self.rotation.T)

    def to_dict(self, dim: int = 3) -> dict[str, object]:
        """JSON-ready description (centre, size and motion with their first ``dim`` coordinates;
        the rotation as a matrix, world from box)."""
        return {
            "kind": "box",
            "center": self.motion.points[0, :dim].tolist(),
            "size": (2.0 * self.half_extents[:dim]).tolist(),
            "rotation": self.rotation.tolist(),
            "safety_margin": self.safety_margin,
            "full_priority_margin": self.full_priority_margin,
            "motion": self.motion.to_dict(dim),
        }


def normal_frame(normal: Sequence[float] | FloatArray) -> FloatArray:
    """A rotation whose third column is the unit ``normal`` (shape (3,), non-zero)."""
    n = np.asarray(normal, dtype=float).reshape(3)
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, n)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(n, x), n])


@dataclass(frozen=True, eq=False)
class Plane:
    """A half-space: everything on the far side of a plane (a table top, a wall, the floor).

    Attributes:
        motion: where its point is over time (`sidestep.geometry.obstacles.Motion`).
        normal: the unit normal pointing to the free side, shape (3,) (normalised here).
        safety_margin, full_priority_margin: the zones, from the plane.
    """

    motion: Motion
    normal: FloatArray
    safety_margin: float
    full_priority_margin: float

    kind = "plane"

    def __post_init__(self) -> None:
        normal = np.array(self.normal, dtype=float).reshape(3)
        length = np.linalg.norm(normal)
        if not (np.isfinite(length) and length > 0):
            raise ValueError("normal must be a finite non-zero vector")
        normal = normal / length
        normal.setflags(write=False)
        object.__setattr__(self, "normal", normal)
        _check_margins(self.safety_margin, self.full_priority_margin)

    @property
    def rotation(self) -> FloatArray:
        """A frame whose third column is the normal (`normal_frame`)."""
        return normal_frame(self.normal)

    def to_dict(self, dim: int = 3) -> dict[str, object]:
        """JSON-ready description (point, normal and motion, their first ``dim`` coordinates)."""
        return {
            "kind": "plane",
            "point": self.motion.points[0, :dim].tolist(),
            "normal": self.normal[:dim].tolist(),
            "safety_margin": self.safety_margin,
            "full_priority_margin": self.full_priority_margin,
            "motion": self.motion.to_dict(dim),
        }


Shape = Box | Plane


def static_shape_arrays(shapes: Sequence[Shape]) -> ShapeArrays:
    """The shapes at their first positions and at rest, as arrays (read-only)."""
    count = len(shapes)
    arrays = ShapeArrays(
        np.array([BOX if isinstance(s, Box) else PLANE for s in shapes], dtype=np.int64),
        np.array([s.motion.points[0] for s in shapes], dtype=float).reshape(count, 3),
        np.zeros((count, 3)),
        np.array([s.rotation for s in shapes], dtype=float).reshape(count, 3, 3),
        np.array(
            [s.half_extents if isinstance(s, Box) else np.zeros(3) for s in shapes], dtype=float
        ).reshape(count, 3),
        np.array([s.safety_margin for s in shapes], dtype=float),
        np.array([s.full_priority_margin for s in shapes], dtype=float),
    )
    for array in arrays:
        array.setflags(write=False)
    return arrays
