"""A closed gap (a hole in a wall) modelled as a ring of spheres along its edge (paper Fig. 1b)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sidestep.arrays import FloatArray


def ring_basis(normal: Sequence[float] | FloatArray) -> tuple[FloatArray, FloatArray]:
    """Two unit vectors, each shape (3,), spanning the plane orthogonal to ``normal``."""
    n = np.asarray(normal, dtype=float)
    norm = np.linalg.norm(n)
    if n.shape != (3,) or norm < 1e-12:
        raise ValueError("normal must be a non-zero 3-D vector")
    n = n / norm
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


#: Largest ring `ring_count` will size (a guard against a vanishing spacing).
MAX_RING_COUNT = 10**9


def ring_count(ring_radius: float, spacing: float) -> int:
    """Number of spheres so that neighbouring centres are at most ``spacing`` apart (>= 3)."""
    if not spacing > 0:
        raise ValueError("spacing must be > 0")
    chord_angle = 2.0 * math.asin(min(1.0, spacing / (2.0 * ring_radius)))
    count = 2.0 * math.pi / chord_angle if chord_angle > 0 else math.inf
    if count > MAX_RING_COUNT:
        raise ValueError(f"spacing gives more than {MAX_RING_COUNT} spheres")
    return max(3, math.ceil(count - 1e-9))


def sphere_ring(
    center: Sequence[float] | FloatArray,
    normal: Sequence[float] | FloatArray,
    ring_radius: float,
    count: int,
) -> FloatArray:
    """Centres of ``count`` spheres evenly spaced on a circle, shape (count, 3).

    Args:
        center: centre of the hole, shape (3,).
        normal: normal of the hole's plane, shape (3,).
        ring_radius: radius of the hole's edge.
        count: number of spheres (>= 3); see `ring_count` to derive it from a spacing.
    """
    if not ring_radius > 0:
        raise ValueError("ring_radius must be > 0")
    if count < 3:
        raise ValueError("count must be >= 3")
    u, v = ring_basis(normal)
    angles = 2.0 * np.pi * np.arange(count) / count
    c = np.asarray(center, dtype=float)
    return c + ring_radius * (np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v)
