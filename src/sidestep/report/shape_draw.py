"""Boxes, planes and point clouds in the snapshot figures: in a 2-D view a box's outline (its
safety zone dashed, rounded by the margin), a plane's line (its zone's edge dashed) and a cloud's
points (at most `DRAWN_POINTS` of each, evenly strided); in the 3-D view a box's faces, a patch of
each plane and the clouds' points (as many)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.geometry.shapes import Box, Plane
from sidestep.planning.problem import Problem
from sidestep.report import style

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from mpl_toolkits.mplot3d.axes3d import Axes3D

#: At most this many points of each cloud are drawn (a stride through the cloud's tree order, so
#: every part of it keeps some; the legend says so).
DRAWN_POINTS = 2000

#: The faces of a box as indices into `Box.corners` (sign bits x, y, z).
_FACES = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5))


def _outline(points: FloatArray) -> FloatArray:
    """The convex hull of 2-D points, shape (k, 2), counter-clockwise (monotone chain)."""
    ordered = sorted(map(tuple, np.round(points, 12)))

    def half(seq: list[tuple[float, ...]]) -> list[tuple[float, ...]]:
        hull: list[tuple[float, ...]] = []
        for p in seq:
            while (
                len(hull) >= 2
                and (
                    (hull[-1][0] - hull[-2][0]) * (p[1] - hull[-2][1])
                    - (hull[-1][1] - hull[-2][1]) * (p[0] - hull[-2][0])
                )
                <= 0
            ):
                hull.pop()
            hull.append(p)
        return hull

    lower, upper = half(ordered), half(ordered[::-1])
    return np.array(lower[:-1] + upper[:-1])


def draw_shapes_2d(
    ax: Axes, problem: Problem, t: float, view: tuple[int, int, int], level: float
) -> None:
    """Every box as its outline projected on the view plane (filled) with its safety zone dashed
    (each edge pushed out by the margin, corners rounded), every plane as the line where it
    meets the view plane at ``level`` along ``view[2]``, with the zone's edge dashed; shapes at
    time t (s)."""
    from matplotlib.patches import PathPatch, Polygon
    from matplotlib.path import Path

    red = style.shaded(style.OBSTACLE_COLORS)(1.0)
    a, b, c = view
    for shape in problem.obstacles.shapes:
        if isinstance(shape, Box):
            hull = _outline(shape.corners(t)[:, [a, b]])
            ax.add_patch(Polygon(hull, closed=True, facecolor=red, edgecolor=red, alpha=0.5))
            zone = _rounded(hull, shape.safety_margin)
            ax.add_patch(
                PathPatch(Path(zone), fill=False, color=red, linestyle="--", linewidth=0.8)
            )
            continue
        assert isinstance(shape, Plane)
        point, normal = shape.motion.position(t), shape.normal
        across = np.array([-normal[b], normal[a]])
        if not np.linalg.norm(across) > 1e-12:
            continue  # the plane is parallel to the view plane
        # the point of the line: n_a u + n_b v = n . p - n_c level, nearest the origin
        offset = float(normal @ point - normal[c] * level)
        scale = normal[a] ** 2 + normal[b] ** 2
        on_line = offset / scale * np.array([normal[a], normal[b]])
        inward = -np.array([normal[a], normal[b]]) / np.sqrt(scale)
        ax.axline(tuple(on_line), tuple(on_line + across), color=red, linewidth=1.4)
        edge = on_line - shape.safety_margin * inward
        ax.axline(tuple(edge), tuple(edge + across), color=red, linestyle="--", linewidth=0.8)


def _rounded(hull: FloatArray, margin: float, arc: int = 8) -> FloatArray:
    """The outline of a convex polygon (k, 2, counter-clockwise) grown by ``margin``: each edge
    pushed out, arcs around the corners; shape (k (arc + 1) + 1, 2), closed."""
    points = []
    k = len(hull)
    for i in range(k):
        before, here, after = hull[i - 1], hull[i], hull[(i + 1) % k]
        n_in = _outward(here - before)
        n_out = _outward(after - here)
        start, end = np.arctan2(n_in[1], n_in[0]), np.arctan2(n_out[1], n_out[0])
        if end < start:
            end += 2 * np.pi
        for angle in np.linspace(start, end, arc + 1):
            points.append(here + margin * np.array([np.cos(angle), np.sin(angle)]))
    points.append(points[0])
    return np.array(points)


def _outward(edge: FloatArray) -> FloatArray:
    """The outward unit normal of a counter-clockwise polygon's edge vector (2,)."""
    normal = np.array([edge[1], -edge[0]])
    return normal / np.linalg.norm(normal)


def shape_bounds(problem: Problem, t: float) -> FloatArray:
    """The boxes' corners and the clouds' drawn points at time t, shape (k, 3), for the view's
    extent (planes have none)."""
    corners = [s.corners(t) for s in problem.obstacles.shapes if isinstance(s, Box)]
    corners += [cloud.drawn(DRAWN_POINTS, t) for cloud in problem.obstacles.clouds]
    return np.vstack(corners) if corners else np.empty((0, 3))


def draw_clouds_2d(ax: Axes, problem: Problem, t: float, view: tuple[int, int, int]) -> None:
    """Every point cloud's drawn points (`DRAWN_POINTS` at most) at time t, projected on the
    view plane (coordinates ``view[0]``, ``view[1]``), as small dots."""
    red = style.shaded(style.OBSTACLE_COLORS)(1.0)
    a, b, _ = view
    for cloud in problem.obstacles.clouds:
        points = cloud.drawn(DRAWN_POINTS, t)
        ax.scatter(points[:, a], points[:, b], s=1.5, color=red, alpha=0.6, linewidths=0)


def draw_clouds_3d(ax: Axes3D, problem: Problem, t: float, zorder: float) -> None:
    """Every point cloud's drawn points (`DRAWN_POINTS` at most) at time t as small dots,
    painted at ``zorder``."""
    color = style.shaded(style.OBSTACLE_COLORS)(0.8)
    for cloud in problem.obstacles.clouds:
        points = cloud.drawn(DRAWN_POINTS, t)
        ax.scatter(
            points[:, 0],
            points[:, 1],
            points[:, 2],
            s=1.5,
            color=color,
            alpha=0.6,
            linewidths=0,
            depthshade=False,
            zorder=zorder,
        )


def draw_shapes_3d(
    ax: Axes3D, problem: Problem, t: float, limits: tuple[FloatArray, FloatArray], zorder: float
) -> None:
    """Every box as its six translucent faces, every plane as a translucent patch over the
    view's extent ``limits`` (lower, upper corners), at time t (s); painted at ``zorder``."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    color = style.shaded(style.OBSTACLE_COLORS)(0.6)
    lower, upper = limits
    middle, size = 0.5 * (lower + upper), float(np.linalg.norm(upper - lower))
    faces: list[FloatArray] = []
    for shape in problem.obstacles.shapes:
        if isinstance(shape, Box):
            corners = shape.corners(t)
            faces.extend(corners[list(face)] for face in _FACES)
        else:
            point, frame = shape.motion.position(t), shape.rotation
            centre = middle - float(frame[:, 2] @ (middle - point)) * frame[:, 2]
            u, v = 0.5 * size * frame[:, 0], 0.5 * size * frame[:, 1]
            faces.append(np.array([centre - u - v, centre + u - v, centre + u + v, centre - u + v]))
    if faces:
        ax.add_collection3d(
            Poly3DCollection(
                faces,
                facecolors=[(*color[:3], 0.25)],
                edgecolors=[(*color[:3], 0.8)],
                linewidths=0.6,
                zorder=zorder,
                axlim_clip=True,
            )
        )
