"""Capsule-capsule distance: the closest points of two segments, as numba kernels.

Two capsules are apart by the distance between their segments less both radii. The closest
points are found by minimising |P(s) - Q(t)|^2 over the unit square (s, t in [0, 1]): the
unconstrained minimum where the segments are not parallel, clamped to the square by fixing one
parameter at a time, with zero-length segments (points) and parallel segments (any minimiser
along the overlap) handled apart, so every case gives a closest pair, never NaN.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray, IntArray

#: Below this share of |d1|^2 |d2|^2 the segments count as parallel (the determinant of the
#: 2 x 2 system, |d1 x d2|^2, is then lost in rounding).
PARALLEL = 1e-12


@njit(cache=True)
def _clamp01(x: float) -> float:
    return min(1.0, max(0.0, x))


@njit(cache=True)
def segment_parameters(
    p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray
) -> tuple[float, float]:
    """Parameters (s, t), each in [0, 1], of the closest points P = p0 + s (p1 - p0) and
    Q = q0 + t (q1 - q0) of two segments (points of shape (3,)); zero-length segments are
    points (parameter 0), parallel ones give the closest pair at the start of their overlap.
    Scalar arithmetic only: no array is allocated (it runs for every pair every step)."""
    a = e = b = c = f = 0.0
    for r in range(3):
        d1 = p1[r] - p0[r]
        d2 = q1[r] - q0[r]
        w = p0[r] - q0[r]
        a += d1 * d1
        e += d2 * d2
        b += d1 * d2
        c += d1 * w
        f += d2 * w
    if a <= 0.0 and e <= 0.0:
        return 0.0, 0.0
    if a <= 0.0:
        return 0.0, _clamp01(f / e)
    if e <= 0.0:
        return _clamp01(-c / a), 0.0
    denominator = a * e - b * b
    s = _clamp01((b * f - c * e) / denominator) if denominator > PARALLEL * a * e else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        return _clamp01(-c / a), 0.0
    if t > 1.0:
        return _clamp01((b - c) / a), 1.0
    return s, t


@njit(cache=True)
def segment_segment(
    p0: FloatArray,
    p1: FloatArray,
    q0: FloatArray,
    q1: FloatArray,
    on_p: FloatArray,
    on_q: FloatArray,
) -> float:
    """Distance between segments p0-p1 and q0-q1 (each point shape (3,)); the closest points
    are written into ``on_p`` and ``on_q`` (each (3,))."""
    s, t = segment_parameters(p0, p1, q0, q1)
    squared = 0.0
    for r in range(3):
        on_p[r] = p0[r] + s * (p1[r] - p0[r])
        on_q[r] = q0[r] + t * (q1[r] - q0[r])
        squared += (on_p[r] - on_q[r]) ** 2
    return np.sqrt(squared)


@njit(cache=True)
def rows_distance(starts: FloatArray, ends: FloatArray, a: int, b: int) -> float:
    """`segment_segment`'s distance between segments ``a`` and ``b`` of ``starts``/``ends``
    (each (k, 3)), read in place (no row views: this runs for every pair in every sweep)."""
    s, t = segment_parameters(starts[a], ends[a], starts[b], ends[b])
    squared = 0.0
    for r in range(3):
        p = starts[a, r] + s * (ends[a, r] - starts[a, r])
        q = starts[b, r] + t * (ends[b, r] - starts[b, r])
        squared += (p - q) ** 2
    return np.sqrt(squared)


@njit(cache=True)
def pair_clearances(
    starts: FloatArray, ends: FloatArray, radii: FloatArray, pairs: IntArray
) -> FloatArray:
    """Clearance of every capsule pair: segment distance less both radii, shape (P,).

    Args:
        starts, ends: the capsules' world segments, each shape (k, 3); radii: shape (k,).
        pairs: shape (P, 2), int64, capsule indices.
    """
    out = np.empty(pairs.shape[0])
    for k in range(pairs.shape[0]):
        a, b = pairs[k, 0], pairs[k, 1]
        out[k] = rows_distance(starts, ends, a, b) - radii[a] - radii[b]
    return out
