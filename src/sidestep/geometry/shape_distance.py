"""Distance from a segment (a capsule's axis) to an oriented box or a half-space, as numba kernels.

A capsule of radius r around the segment a-b has clearance ``distance - r`` to the shape. Both
distances are exact (up to rounding) and unsigned: a segment that enters the shape is at distance
0, and the shape's point returned is then a point of the segment inside it.

Shapes are given the way `sidestep.geometry.shapes.ShapeArrays` packs them: a kind (`BOX`,
`PLANE`), a centre c (a plane: a point on it), a rotation R (world from shape; a plane's outward
normal, pointing to the free side, is R's third column) and half extents h (a box's, in its own
frame; unused for a plane).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.robots.chain import FloatArray

#: Shape kinds (`sidestep.geometry.shapes.ShapeArrays.kinds`).
BOX, PLANE = 0, 1


@njit(cache=True)
def _box_gap(local: FloatArray, half: FloatArray) -> float:
    """Squared distance of a point in the box's frame, shape (3,), to the box [-h, h]."""
    gap = 0.0
    for k in range(3):
        excess = local[k] - min(max(local[k], -half[k]), half[k])
        gap += excess * excess
    return gap


@njit(cache=True)
def segment_box(
    a: FloatArray,
    b: FloatArray,
    center: FloatArray,
    rotation: FloatArray,
    half: FloatArray,
    on_box: FloatArray,
) -> tuple[float, float]:
    """Distance from segment a-b to the box, and the segment parameter of the closest point.

    In the box's frame the squared distance of the point a + t (b - a) is a convex, piecewise
    quadratic function of t whose pieces change where a coordinate crosses a face (at most six
    breakpoints). Each piece's least value, clamped to the piece, is taken; the smallest of them
    is the answer.

    Args:
        a, b: the segment's ends, shape (3,), world.
        center: the box's centre, shape (3,); rotation: world from box, shape (3, 3); half: the
            half extents, shape (3,), each >= 0.
        on_box: shape (3,), set to the box's point closest to the segment (world).

    Returns:
        distance: >= 0; t: in [0, 1].
    """
    pa = np.empty(3)
    d = np.empty(3)
    for k in range(3):
        pa[k] = (
            rotation[0, k] * (a[0] - center[0])
            + rotation[1, k] * (a[1] - center[1])
            + rotation[2, k] * (a[2] - center[2])
        )
        d[k] = (
            rotation[0, k] * (b[0] - a[0])
            + rotation[1, k] * (b[1] - a[1])
            + rotation[2, k] * (b[2] - a[2])
        )
    cuts = np.empty(8)
    cuts[0], cuts[1] = 0.0, 1.0
    count = 2
    for k in range(3):
        if d[k] != 0.0:
            for side in (-1.0, 1.0):
                t = (side * half[k] - pa[k]) / d[k]
                if 0.0 < t < 1.0:
                    cuts[count] = t
                    count += 1
    cuts = np.sort(cuts[:count])
    point = np.empty(3)
    best_t, best_gap = 0.0, np.inf
    for piece in range(count - 1):
        t0, t1 = cuts[piece], cuts[piece + 1]
        middle = 0.5 * (t0 + t1)
        num, den = 0.0, 0.0
        for k in range(3):
            x = pa[k] + middle * d[k]
            if x > half[k]:
                alpha = pa[k] - half[k]
            elif x < -half[k]:
                alpha = pa[k] + half[k]
            else:
                continue
            num += alpha * d[k]
            den += d[k] * d[k]
        t = min(max(-num / den, t0), t1) if den > 0.0 else t0
        for k in range(3):
            point[k] = pa[k] + t * d[k]
        gap = _box_gap(point, half)
        if gap < best_gap:
            best_t, best_gap = t, gap
    for k in range(3):
        point[k] = pa[k] + best_t * d[k]
        point[k] = min(max(point[k], -half[k]), half[k])
    for r in range(3):
        on_box[r] = center[r] + (
            rotation[r, 0] * point[0] + rotation[r, 1] * point[1] + rotation[r, 2] * point[2]
        )
    dist = 0.0
    for r in range(3):
        gap_r = a[r] + best_t * (b[r] - a[r]) - on_box[r]
        dist += gap_r * gap_r
    return np.sqrt(dist), best_t


@njit(cache=True)
def segment_half_space(
    a: FloatArray, b: FloatArray, point: FloatArray, normal: FloatArray, on_plane: FloatArray
) -> tuple[float, float]:
    """Distance from segment a-b to the half-space {x : n . (x - p) <= 0}, and the segment
    parameter of the closest point.

    The height n . (x - p) is linear along the segment, so the closest point is the lower end
    (``a`` where both are equally high), at that height; a segment reaching into the half-space
    is at distance 0, its closest point where it crosses the plane (or its lower end, if both ends
    are inside).

    Args:
        point: a point of the plane, shape (3,); normal: its unit outward normal, shape (3,).
        on_plane: shape (3,), set to the half-space's point closest to the segment.
    """
    ha = 0.0
    hb = 0.0
    for r in range(3):
        ha += normal[r] * (a[r] - point[r])
        hb += normal[r] * (b[r] - point[r])
    if ha > 0.0 and hb > 0.0:
        t, h = (0.0, ha) if ha <= hb else (1.0, hb)
        for r in range(3):
            on_plane[r] = a[r] + t * (b[r] - a[r]) - h * normal[r]
        return h, t
    # one end on each side: where the segment crosses the plane; else the lower end
    t = ha / (ha - hb) if ha > 0.0 or hb > 0.0 else (0.0 if ha <= hb else 1.0)
    for r in range(3):
        on_plane[r] = a[r] + t * (b[r] - a[r])
    return 0.0, t


@njit(cache=True)
def segment_shape(
    kind: int,
    a: FloatArray,
    b: FloatArray,
    center: FloatArray,
    rotation: FloatArray,
    half: FloatArray,
    on_shape: FloatArray,
) -> tuple[float, float]:
    """`segment_box` or `segment_half_space` by ``kind`` (a plane's normal: ``rotation[:, 2]``)."""
    if kind == PLANE:
        return segment_half_space(a, b, center, rotation[:, 2], on_shape)
    return segment_box(a, b, center, rotation, half, on_shape)
