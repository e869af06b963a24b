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

from sidestep.arrays import FloatArray

#: Shape kinds (`sidestep.geometry.shapes.ShapeArrays.kinds`).
BOX, PLANE = 0, 1


@njit(cache=True)
def _excess(x: float, half: float) -> float:
    """How far x lies outside [-half, half] (signed: negative below), 0 inside."""
    return x - min(max(x, -half), half)


@njit(cache=True)
def _slope(
    t: float, p: tuple[float, float, float], d: tuple[float, float, float], h: FloatArray
) -> float:
    """Half the derivative in t of the squared distance of the point p + t d (box frame) to the
    box [-h, h]."""
    slope = 0.0
    for k in range(3):
        slope += _excess(p[k] + t * d[k], h[k]) * d[k]
    return slope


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

    In the box's frame the squared distance g(t) of the point a + t (b - a) is a convex, piecewise
    quadratic function of t whose pieces change where a coordinate crosses a face's plane (at most
    six breakpoints). Its slope is non-decreasing, so the least value lies on the piece between
    the last breakpoint (0 included) where the slope is <= 0 and the first (1 included) where it
    is > 0; there g is one quadratic, minimised in closed form. No allocation, no sorting.

    Args:
        a, b: the segment's ends, shape (3,), world.
        center: the box's centre, shape (3,); rotation: world from box, shape (3, 3); half: the
            half extents, shape (3,), each >= 0.
        on_box: shape (3,), set to the box's point closest to the segment (world).

    Returns:
        distance: >= 0; t: in [0, 1].
    """
    r = rotation
    ax, ay, az = a[0] - center[0], a[1] - center[1], a[2] - center[2]
    bx, by, bz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    p = (
        r[0, 0] * ax + r[1, 0] * ay + r[2, 0] * az,
        r[0, 1] * ax + r[1, 1] * ay + r[2, 1] * az,
        r[0, 2] * ax + r[1, 2] * ay + r[2, 2] * az,
    )
    d = (
        r[0, 0] * bx + r[1, 0] * by + r[2, 0] * bz,
        r[0, 1] * bx + r[1, 1] * by + r[2, 1] * bz,
        r[0, 2] * bx + r[1, 2] * by + r[2, 2] * bz,
    )
    if _slope(0.0, p, d, half) >= 0.0:
        t = 0.0
    elif _slope(1.0, p, d, half) <= 0.0:
        t = 1.0
    else:
        low, high = 0.0, 1.0
        for k in range(3):
            if d[k] != 0.0:
                for side in (-1.0, 1.0):
                    cut = (side * half[k] - p[k]) / d[k]
                    if low < cut < high:
                        if _slope(cut, p, d, half) <= 0.0:
                            low = cut
                        else:
                            high = cut
        middle = 0.5 * (low + high)
        num, den = 0.0, 0.0
        for k in range(3):
            x = p[k] + middle * d[k]
            if x > half[k] or x < -half[k]:  # outside this face's slab all along the piece
                num += (p[k] - (half[k] if x > 0 else -half[k])) * d[k]
                den += d[k] * d[k]
        t = min(max(-num / den, low), high) if den > 0.0 else low
    gap = 0.0
    for k in range(3):
        x = p[k] + t * d[k]
        inside = min(max(x, -half[k]), half[k])
        gap += (x - inside) * (x - inside)
        p_world = inside
        for row in range(3):
            if k == 0:
                on_box[row] = center[row]
            on_box[row] += r[row, k] * p_world
    return np.sqrt(gap), t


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
