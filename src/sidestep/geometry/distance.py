"""Point-to-segment distance and closest point (paper eq 1-2), as numba kernels."""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray


@njit(cache=True)
def segment_parameter(a: FloatArray, b: FloatArray, p: FloatArray) -> float:
    """Parameter r in [0, 1] of the point of segment a-b nearest p (eq 2: project AP on AB, clamp).

    A zero-length segment gives 0. Points a, b, p have shape (3,).
    """
    ab0 = b[0] - a[0]
    ab1 = b[1] - a[1]
    ab2 = b[2] - a[2]
    length_sq = ab0 * ab0 + ab1 * ab1 + ab2 * ab2
    if length_sq <= 0.0:
        return 0.0
    r = ((p[0] - a[0]) * ab0 + (p[1] - a[1]) * ab1 + (p[2] - a[2]) * ab2) / length_sq
    return min(1.0, max(0.0, r))


@njit(cache=True)
def closest_point_on_segment(a: FloatArray, b: FloatArray, p: FloatArray) -> FloatArray:
    """The point of segment a-b closest to p, shape (3,) (the paper's obstacle avoidance point)."""
    return a + segment_parameter(a, b, p) * (b - a)


@njit(cache=True)
def segment_distance(a: FloatArray, b: FloatArray, p: FloatArray) -> tuple[float, float]:
    """Parameter of the point of segment a-b nearest p, and the distance to it (eq 1-2)."""
    t = segment_parameter(a, b, p)
    d0 = a[0] + t * (b[0] - a[0]) - p[0]
    d1 = a[1] + t * (b[1] - a[1]) - p[1]
    d2 = a[2] + t * (b[2] - a[2]) - p[2]
    return t, np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True)
def point_segment_distance(a: FloatArray, b: FloatArray, p: FloatArray) -> float:
    """Shortest distance from p to segment a-b (eq 1)."""
    return segment_distance(a, b, p)[1]


@njit(cache=True)
def link_point_distances(starts: FloatArray, ends: FloatArray, points: FloatArray) -> FloatArray:
    """Distance of every segment to every point, shape (k, n_points).

    Args:
        starts, ends: segments, each shape (k, 3) (e.g. collision capsules, see
            `sidestep.robots.kinematics.body_segments`).
        points: e.g. obstacle centres, shape (s, 3).
    """
    out = np.empty((starts.shape[0], points.shape[0]))
    for i in range(starts.shape[0]):
        for j in range(points.shape[0]):
            out[i, j] = point_segment_distance(starts[i], ends[i], points[j])
    return out
