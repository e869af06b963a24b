"""A capsule that encloses a point set: the collision envelope of a URDF mesh (and, in closed
form, of a URDF box: `box_capsule`).

The fit is conservative: every point lies inside the capsule (its radius is the largest
distance of a point from the fitted segment, computed last, so rounding cannot leave a vertex
out). It is not the minimum-volume capsule, which is a hard non-convex problem; it is the best of
a few candidate axes, each fitted exactly:

1. Candidate directions: the three principal axes of the points (PCA: the eigenvectors of their
   covariance) and the three axes of the frame they are given in (a CAD part is usually modelled
   along its own axes, and for a box mesh these are the box's edges, where PCA of its 8 corners
   is degenerate).
2. Along a direction u, the axis line is placed where the radius is least: through the centre of
   the smallest circle enclosing the points projected on the plane normal to u (Welzl's
   algorithm). That circle's radius r is the least radius of any capsule along u.
3. With that line and r, the segment is the shortest one that covers every point: a point at
   height t along u and distance rho from the line is inside when the segment reaches within
   s = sqrt(r^2 - rho^2) of t, so the segment runs from min(t + s) up to max(t - s) (a point, a
   sphere, when those cross).
4. Of the candidates, the capsule of least volume (pi r^2 L + 4/3 pi r^3) is kept: volume is how
   much space around the part the envelope claims, in every direction at once. For an elongated
   link (a robot's usual part) it is the long axis; for a cube it is the enclosing sphere.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sidestep.arrays import FloatArray

Point2 = tuple[float, float]
"""A point of the plane, (x, y)."""

#: Points this close (relative to the set's size) to a circle count as on it (Welzl's test).
_ON_CIRCLE = 1e-12


class Capsule(NamedTuple):
    """A segment with a radius.

    Fields:
        start, end: shape (3,), the segment's ends (equal for a sphere), in the points' frame.
        radius: the radius, in the points' unit; every fitted point is within it of the segment.
    """

    start: FloatArray
    end: FloatArray
    radius: float

    @property
    def volume(self) -> float:
        """pi r^2 L + 4/3 pi r^3."""
        length = float(np.linalg.norm(self.end - self.start))
        return math.pi * self.radius**2 * (length + 4.0 * self.radius / 3.0)


def segment_distances(points: FloatArray, start: FloatArray, end: FloatArray) -> FloatArray:
    """Distance of each of ``points`` (shape (k, 3)) from the segment start-end; shape (k,)."""
    axis = end - start
    length2 = float(axis @ axis)
    t = np.zeros(len(points)) if length2 == 0.0 else (points - start) @ axis / length2
    closest = start + np.clip(t, 0.0, 1.0)[:, None] * axis
    return np.linalg.norm(points - closest, axis=1)


def fit_capsule(points: FloatArray) -> Capsule:
    """The least-volume capsule of the candidates of the module docstring around ``points``.

    Args:
        points: shape (k, 3), k >= 1, finite.
    """
    points = np.asarray(points, dtype=float)
    extreme = _hull_vertices(points)
    candidates = [_capsule_along(extreme, u) for u in _directions(extreme)]
    best = min(candidates, key=lambda capsule: capsule.volume)
    # the radius over every point, not only the hull's (exact containment, whatever qhull did)
    radius = float(np.max(segment_distances(points, best.start, best.end)))
    return Capsule(best.start, best.end, radius)


def box_capsule(size: FloatArray) -> Capsule:
    """The capsule around a box centred at the origin of its frame, edges along the frame's axes.

    Its segment runs through the centre along the longest edge (the first of equal ones), the
    whole edge's length; its radius is half the diagonal of the other two edges' face. That is
    the least radius along that axis (the face's corners lie on the circle), and with it the
    segment cannot be shortened: the corners of the end faces are on the cylinder's surface, so
    they are inside only if the segment reaches the end faces. (A larger radius buys a shorter
    segment: for a near-cubic box a capsule of less volume, 13.5 % less for a cube at its best,
    but one that stands farther off the box's long sides.) Of the three capsules along the box's
    edges this one, along the longest, is always the one of least volume.

    Closed form rather than `fit_capsule` over the 8 corners, on purpose. In the box's frame the
    fit's frame-axis candidates are exactly these three capsules, and for a box whose sides
    differ (an arm's link, a rail, a carriage) it keeps this one too, so a box-shaped mesh
    modelled along its own axes gets the capsule of the ``<box>`` it stands for. Where two sides
    are (nearly) equal, the fit's PCA axes are arbitrary within their plane and one across it
    can give a rounder capsule of up to 11 % less volume (a cube: the sphere around it); but
    which one it finds then swings with the last digits of the sizes. Here the capsule follows
    the sizes continuously, its radius across the long axis is always the least, and nothing
    (qhull, Welzl's circle) stands between the URDF's numbers and it.

    Args:
        size: the box's edge lengths along x, y, z, shape (3,), each finite and >= 0, length unit.

    Returns:
        The capsule in the box's frame; every point of the box is inside it (a box of zero
        size is a sphere of radius 0 at the origin).
    """
    size = np.asarray(size, dtype=float)
    longest = int(np.argmax(size))
    half = np.zeros(3)
    half[longest] = 0.5 * size[longest]
    across = np.delete(size, longest)
    return Capsule(-half, half, 0.5 * math.hypot(float(across[0]), float(across[1])))


def _hull_vertices(points: FloatArray) -> FloatArray:
    """The points on the convex hull (a capsule is convex: enclosing them encloses all), or all
    of them where qhull cannot build a 3-D hull (fewer than 4 points, a flat mesh)."""
    from scipy.spatial import ConvexHull, QhullError

    if len(points) < 5:
        return points
    try:
        return points[ConvexHull(points).vertices]
    except QhullError:
        return points


def _directions(points: FloatArray) -> FloatArray:
    """Unit candidate axes, shape (6, 3): principal axes then the frame's axes."""
    centred = points - points.mean(axis=0)
    _, vectors = np.linalg.eigh(centred.T @ centred)
    return np.vstack([vectors.T[::-1], np.eye(3)])


def _capsule_along(points: FloatArray, u: FloatArray) -> Capsule:
    """The capsule along the unit direction ``u`` of least radius, then of shortest segment."""
    v = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
    v /= np.linalg.norm(v)
    w = np.cross(u, v)
    plane = points @ np.column_stack([v, w])
    centre, r = enclosing_circle(plane)
    heights = points @ u
    rho2 = np.sum((plane - centre) ** 2, axis=1)
    reach = np.sqrt(np.maximum(r * r - rho2, 0.0))
    low, high = float(np.min(heights + reach)), float(np.max(heights - reach))
    if low > high:
        low = high = 0.5 * (low + high)
    on_axis = centre[0] * v + centre[1] * w
    start, end = on_axis + low * u, on_axis + high * u
    return Capsule(start, end, float(np.max(segment_distances(points, start, end))))


def enclosing_circle(points: FloatArray) -> tuple[FloatArray, float]:
    """The smallest circle around ``points`` (shape (k, 2), k >= 1): (centre, radius).

    Welzl's incremental algorithm (expected linear time) over the points in a fixed shuffled
    order (seeded: the same points always give the same circle).
    """
    order = np.random.default_rng(0).permutation(len(points))
    p = [(float(x), float(y)) for x, y in np.asarray(points, dtype=float)[order]]
    scale = max(max(abs(x), abs(y)) for x, y in p) or 1.0
    slack = _ON_CIRCLE * scale

    def outside(q: Point2, c: Point2, r: float) -> bool:
        return math.hypot(q[0] - c[0], q[1] - c[1]) > r + slack

    c, r = p[0], 0.0
    for i in range(1, len(p)):
        if not outside(p[i], c, r):
            continue
        c, r = p[i], 0.0
        for j in range(i):
            if not outside(p[j], c, r):
                continue
            c, r = _diameter_circle(p[i], p[j])
            for k in range(j):
                if outside(p[k], c, r):
                    c, r = _circle_through(p[i], p[j], p[k])
    return np.array(c), r


def _diameter_circle(a: Point2, b: Point2) -> tuple[Point2, float]:
    """The circle with the segment ab as diameter."""
    centre = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]))
    return centre, 0.5 * math.hypot(a[0] - b[0], a[1] - b[1])


def _circle_through(a: Point2, b: Point2, c: Point2) -> tuple[Point2, float]:
    """The circle through three points; for (nearly) collinear ones, the circle on the farthest
    pair as diameter, which then holds all three."""
    bx, by, cx, cy = b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]
    d = 2.0 * (bx * cy - by * cx)
    b2, c2 = bx * bx + by * by, cx * cx + cy * cy
    if abs(d) <= 1e-14 * max(b2, c2, 1e-300):
        pairs = [(a, b), (a, c), (b, c)]
        return max((_diameter_circle(p, q) for p, q in pairs), key=lambda circle: circle[1])
    ux, uy = (cy * b2 - by * c2) / d, (bx * c2 - cx * b2) / d
    return (a[0] + ux, a[1] + uy), math.hypot(ux, uy)
