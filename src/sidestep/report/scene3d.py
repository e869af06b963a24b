"""The geometry of the 3-D snapshot view, without drawing: where the eye is, the data box, the
paint order of bodies by depth, the view's scale, sphere meshes, where and when each sphere is
drawn, and where the plan's closest approach is.

World points are shape (3,) or (k, 3), in the problem's length unit; angles are in degrees.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.geometry.cloud import segment_cloud
from sidestep.geometry.obstacles import Sphere
from sidestep.geometry.shape_distance import segment_shape
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments, clearances
from sidestep.planning.trajectory import Trajectory

if TYPE_CHECKING:
    from mpl_toolkits.mplot3d.axes3d import Axes3D

ELEVATION = 24.0  # deg, of the eye above the x-y plane
_REACH_ANGLE = 50.0  # deg between the eye and the arm's reach (the base-to-path direction)
# zorders (computed_zorder is off: bodies are painted far to near by `Depth`)
BACK, _BODIES, FRONT, ON_TOP = 1.0, 10.0, 30.0, 40.0


def eye_direction(elevation: float, azimuth: float) -> FloatArray:
    """Unit vector from the scene towards the eye of `Axes3D.view_init` (angles in degrees)."""
    e, a = np.radians(elevation), np.radians(azimuth)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def view_azimuth(
    nominal: FloatArray, base: FloatArray, spheres: Sequence[tuple[FloatArray, float]] = ()
) -> float:
    """Azimuth, deg, of the view: from the front, about `_REACH_ANGLE` to one side of the arm's
    reach (the direction from the ``base`` to the nominal path, world points shape (k, 3)), so
    that the arm is neither foreshortened nor seen from behind; to the side from which the path
    runs most across the image (the first, clockwise, on a tie); and turned by up to 20 deg more
    or less if that hides fewer of the ``spheres`` ((centre, radius) pairs) behind one another.

    The path's direction is its start-to-end chord in the x-y plane, else (a closed path) its
    main x-y direction; a path with little horizontal extent (mostly up or down) has none. A path
    centred over the base is seen as if it reached square-on to it.
    """
    flat = nominal[:, :2]
    reach = flat.mean(axis=0) - base[:2]
    size = float(np.ptp(flat, axis=0).max())
    across = flat[-1] - flat[0]
    if size > 0 and np.linalg.norm(across) < 0.2 * size:
        across = np.linalg.svd(flat - flat.mean(axis=0))[2][0]
    if size < 0.2 * float(np.ptp(nominal, axis=0).max()):
        across = np.zeros(2)
    if np.linalg.norm(reach) <= 1e-9 * size:
        if not np.linalg.norm(across) > 0:
            return -60.0  # matplotlib's default
        reach = np.array([across[1], -across[0]])  # square-on to the path

    def crossing(azimuth: float) -> float:
        """|sin| of the angle between the eye and the path: 1 when the path runs across."""
        if not np.linalg.norm(across) > 0:
            return 0.0
        eye = eye_direction(0.0, azimuth)[:2]
        sine = abs(float(eye[0] * across[1] - eye[1] * across[0])) / float(np.linalg.norm(across))
        return round(sine, 9)

    front = float(np.degrees(np.arctan2(reach[1], reach[0])))
    candidates: list[float] = []
    for turn in (0.0, -10.0, 10.0, -20.0, 20.0):  # in order of preference
        pair = (front - _REACH_ANGLE - turn, front + _REACH_ANGLE + turn)
        candidates += sorted(pair, key=crossing, reverse=True)
    best = min(candidates, key=lambda a: _hidden(spheres, eye_direction(ELEVATION, a)))
    return (best + 180.0) % 360.0 - 180.0


def _hidden(spheres: Sequence[tuple[FloatArray, float]], eye: FloatArray) -> int:
    """How many of the ``spheres`` ((centre, radius) pairs) are mostly hidden behind a nearer
    one when seen from the direction ``eye`` (a unit vector, orthographic): their centres,
    projected, are less than half their radius inside the nearer one's outline."""
    if len(spheres) < 2:
        return 0
    centres = np.array([c for c, _ in spheres])
    radii = np.array([r for _, r in spheres])
    depth = centres @ eye
    flat = centres - np.outer(depth, eye)
    apart = np.linalg.norm(flat[:, None, :] - flat[None, :, :], axis=2)  # [front, back]
    behind = depth[:, None] > depth[None, :]
    covered = apart < radii[:, None] - 0.5 * radii[None, :]
    return int(np.any(behind & covered, axis=0).sum())


class Depth:
    """zorders that paint bodies far to near: `_BODIES` (farthest) to ``_BODIES + 10``.

    Args:
        eye: unit vector towards the eye, shape (3,).
        lower, upper: corners of the drawn box, shape (3,) each.
    """

    def __init__(self, eye: FloatArray, lower: FloatArray, upper: FloatArray) -> None:
        corners = np.array(np.meshgrid(*zip(lower, upper, strict=True))).reshape(3, -1).T
        along = corners @ eye
        self.eye = eye
        self.far, self.span = float(along.min()), float(np.ptp(along)) or 1.0

    def __call__(self, point: FloatArray) -> float:
        """The zorder of a body centred at ``point``, shape (3,)."""
        return _BODIES + 10.0 * (float(point @ self.eye) - self.far) / self.span


class Box:
    """The data box of the 3-D view: grown by points (with a pad each), then made roomy."""

    def __init__(self) -> None:
        self.lower = np.full(3, np.inf)
        self.upper = np.full(3, -np.inf)

    def add(self, points: FloatArray, pad: float | FloatArray = 0.0) -> None:
        """Grow the box to hold ``points`` (shape (3,) or (k, 3)), each padded by ``pad`` (one
        for all, or shape (k,))."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        pads = np.broadcast_to(np.asarray(pad, dtype=float).reshape(-1, 1), (len(points), 1))
        self.lower = np.minimum(self.lower, (points - pads).min(axis=0))
        self.upper = np.maximum(self.upper, (points + pads).max(axis=0))

    def limits(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) with a 4 % margin, no side shorter than a quarter of the longest."""
        centre = 0.5 * (self.lower + self.upper)
        half = 0.5 * (self.upper - self.lower) * 1.04
        half = np.maximum(half, 0.25 * float(half.max()) or 1.0)
        return centre - half, centre + half


def sphere_surface(
    centre: FloatArray, radius: float, resolution: int = 16
) -> tuple[FloatArray, ...]:
    """x, y, z grids of a sphere for `Axes3D.plot_surface`, ``resolution`` faces pole to pole;
    each shape (2 ``resolution`` + 1, ``resolution`` + 1)."""
    u = np.linspace(0.0, 2.0 * np.pi, 2 * resolution + 1)
    v = np.linspace(0.0, np.pi, resolution + 1)
    return (
        centre[0] + radius * np.outer(np.cos(u), np.sin(v)),
        centre[1] + radius * np.outer(np.sin(u), np.sin(v)),
        centre[2] + radius * np.outer(np.ones_like(u), np.cos(v)),
    )


def wire_sphere(
    centre: FloatArray, radius: float, eye: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """A wireframe sphere (6 meridians, 5 parallels) as short segments, shape (k, 2, 3) each:
    those on the far half from the ``eye`` (a unit vector towards it), and those on the near
    half."""
    t = np.linspace(0.0, 2.0 * np.pi, 73)
    circles = []
    for phi in np.linspace(0.0, np.pi, 6, endpoint=False):
        direction = np.array([np.cos(phi), np.sin(phi), 0.0])
        circles.append(np.outer(np.cos(t), direction) + np.outer(np.sin(t), [0.0, 0.0, 1.0]))
    for latitude in np.radians([-60.0, -30.0, 0.0, 30.0, 60.0]):
        ring = np.column_stack([np.cos(t), np.sin(t), np.zeros_like(t)]) * np.cos(latitude)
        circles.append(ring + np.array([0.0, 0.0, np.sin(latitude)]))
    unit = np.concatenate([np.stack([c[:-1], c[1:]], axis=1) for c in circles])
    near = unit.mean(axis=1) @ eye > 0
    segments = centre + radius * unit
    return segments[~near], segments[near]


def sphere_times(sphere: Sphere, times: FloatArray, tones: FloatArray) -> list[tuple[float, float]]:
    """(time, tone) pairs at which a sphere is drawn: each drawn time (s, shape (k,)) at which it
    is somewhere new (the latest there; a static sphere once, at the last)."""
    pairs: dict[tuple[float, ...], tuple[float, float]] = {}
    for t, tone in zip(times, tones, strict=True):
        pairs[tuple(sphere.motion.position(float(t)))] = (float(t), float(tone))
    return sorted(pairs.values())


class Approach(NamedTuple):
    """The closest approach of the plan: at step ``step``, capsule ``capsule`` and sphere
    ``sphere`` are ``clearance`` apart (length unit), between the points ``on_arm`` and
    ``on_sphere`` (their surfaces, shape (3,) each; swapped over when they overlap)."""

    step: int
    capsule: int
    sphere: int
    clearance: float
    on_arm: FloatArray
    on_sphere: FloatArray


def closest_approach(problem: Problem, trajectory: Trajectory) -> Approach | None:
    """The step with the smallest clearance and where it is, None without obstacles."""
    if not len(problem.obstacles) or not np.isfinite(trajectory.min_clearance).any():
        return None
    step = int(
        np.nanargmin(
            np.where(np.isfinite(trajectory.min_clearance), trajectory.min_clearance, np.nan)
        )
    )
    chain = problem.chain
    t = float(trajectory.t[step])
    q = trajectory.q[step]
    table = clearances(chain, q, problem.obstacles, t)
    capsule, sphere = (int(i) for i in np.unravel_index(np.argmin(table), table.shape))
    starts, ends = capsule_segments(chain, q)
    start, along = starts[capsule], ends[capsule] - starts[capsule]
    spheres = problem.obstacles.spheres
    if sphere < len(spheres):
        centre, radius = spheres[sphere].motion.position(t), spheres[sphere].radius
        length2 = float(along @ along)
        f = 0.0 if length2 == 0 else float(np.clip((centre - start) @ along / length2, 0.0, 1.0))
    elif sphere >= len(spheres) + len(problem.obstacles.shapes):  # a cloud's closest point
        clouds = problem.obstacles.clouds_at(t)
        c = sphere - len(spheres) - len(problem.obstacles.shapes)
        centre, radius = np.empty(3), 0.0
        segment_cloud(
            clouds.grid.as_tuple(),
            c,
            starts[capsule],
            ends[capsule],
            clouds.offsets[c],
            np.inf,
            centre,
        )
        length2 = float(along @ along)
        f = 0.0 if length2 == 0 else float(np.clip((centre - start) @ along / length2, 0.0, 1.0))
    else:  # a box or a plane: its closest point, as a sphere of radius 0 there
        shapes, k = problem.obstacles.shapes_at(t), sphere - len(spheres)
        centre, radius = np.empty(3), 0.0
        _, f = segment_shape(
            int(shapes.kinds[k]),
            starts[capsule],
            ends[capsule],
            shapes.centers[k],
            shapes.rotations[k],
            shapes.half_extents[k],
            centre,
        )
    axis = start + f * along
    gap = centre - axis
    distance = float(np.linalg.norm(gap))
    unit = gap / distance if distance > 0 else np.array([0.0, 0.0, 1.0])
    on_arm = axis + float(chain.collision.radii[capsule]) * unit
    on_sphere = centre - radius * unit
    return Approach(step, capsule, sphere, float(table[capsule, sphere]), on_arm, on_sphere)


def points_per_unit(ax: Axes3D, centre: FloatArray, eye: FloatArray, length: float) -> float:
    """Points per length unit across the view at ``centre``, shape (3,), measured over ``length``
    (length unit) square to ``eye`` (unit vector towards the eye); in an orthographic view, once
    drawn, the same everywhere."""
    from mpl_toolkits.mplot3d import proj3d

    across = np.cross(eye, [0.0, 0.0, 1.0])
    across = across / np.linalg.norm(across) if np.linalg.norm(across) > 1e-9 else np.eye(3)[0]
    ends = np.stack([centre, centre + length * across])
    x, y, _ = proj3d.proj_transform(ends[:, 0], ends[:, 1], ends[:, 2], ax.get_proj())
    pixels = ax.transData.transform(np.column_stack([x, y]))
    dpi = float(ax.figure.dpi)
    return float(np.linalg.norm(pixels[1] - pixels[0])) * 72.0 / dpi / length
