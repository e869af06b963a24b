"""The capsule around a point set (`sidestep.robots.capsule_fit`), checked independently.

Containment is checked with the test's own point-segment distance; the smallest enclosing
circle against brute force over every circle through two or three of the points; the radius of
a box's capsule against the capsule along its longest edge. A URDF ``<box>``'s closed-form
capsule (`box_capsule`): every corner inside at any pose, the least volume of the three along the
box's edges, and the capsule the fit gives the same corners.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from sidestep.robots.capsule_fit import Capsule, box_capsule, enclosing_circle, fit_capsule

TOL = 1e-9


def distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """|p - closest point of the segment ab|, written out here (not the module's version)."""
    ab = b - a
    if not np.any(ab):
        return math.dist(p, a)
    t = min(max(float(np.dot(p - a, ab) / np.dot(ab, ab)), 0.0), 1.0)
    return math.dist(p, a + t * ab)


def box_corners(extents: np.ndarray) -> np.ndarray:
    """The 8 corners of a box centred at the origin, shape (8, 3)."""
    return np.array(list(itertools.product(*[(-e / 2, e / 2) for e in extents])))


def tightest_box_radius(extents: np.ndarray) -> float:
    """The radius of the tightest capsule along the box's longest edge: half the diagonal of its
    two shorter edges' face (the box's shadow on the plane normal to that edge)."""
    shortest = np.sort(extents)[:2]
    return 0.5 * math.hypot(*shortest)


def _cloud(seed: int, count: int, stretch: tuple[float, float, float]) -> np.ndarray:
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(count, 3)) * np.asarray(stretch)
    return Rotation.random(random_state=seed).apply(points) + rng.normal(size=3)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(1, 400),
    stretch=st.tuples(*[st.floats(1e-3, 10.0)] * 3),
)
def test_every_point_is_inside(seed: int, count: int, stretch: tuple[float, float, float]) -> None:
    points = _cloud(seed, count, stretch)
    capsule = fit_capsule(points)
    worst = max(distance_to_segment(p, capsule.start, capsule.end) for p in points)
    assert worst <= capsule.radius + TOL


@settings(max_examples=60, deadline=None)
@given(
    extents=st.tuples(*[st.floats(0.01, 2.0)] * 3),
    angles=st.tuples(*[st.floats(-math.pi, math.pi)] * 3),
    offset=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
)
def test_a_box_gets_a_tight_capsule(
    extents: tuple[float, float, float],
    angles: tuple[float, float, float],
    offset: tuple[float, float, float],
) -> None:
    """Any pose of the box: its 8 corners inside, and at most 1.5x the least radius (the fit
    keeps the least volume, which for a near-cube is the sphere: sqrt(3)/sqrt(2) = 1.22x)."""
    size = np.asarray(extents)
    rotation = Rotation.from_euler("xyz", angles)
    corners = rotation.apply(box_corners(size)) + np.asarray(offset)
    capsule = fit_capsule(corners)
    assert max(distance_to_segment(p, capsule.start, capsule.end) for p in corners) <= (
        capsule.radius + TOL
    )
    assert capsule.radius <= 1.5 * tightest_box_radius(size) + TOL


def test_an_elongated_box_gets_its_long_axis() -> None:
    size = np.array([0.06, 0.3, 0.05])
    capsule = fit_capsule(box_corners(size))
    assert math.isclose(capsule.radius, tightest_box_radius(size), rel_tol=1e-12)
    np.testing.assert_allclose(sorted([capsule.start[1], capsule.end[1]]), [-0.15, 0.15])
    np.testing.assert_allclose(capsule.start[[0, 2]], 0.0, atol=1e-12)


def test_one_point_is_a_sphere_of_radius_zero() -> None:
    capsule = fit_capsule(np.array([[1.0, 2.0, 3.0]]))
    assert capsule.radius == 0.0
    np.testing.assert_array_equal(capsule.start, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(capsule.end, [1.0, 2.0, 3.0])


def test_flat_points_are_inside() -> None:
    """A flat mesh (no 3-D hull): every point used."""
    rng = np.random.default_rng(5)
    points = np.column_stack([rng.uniform(-1, 1, (300, 2)), np.zeros(300)])
    capsule = fit_capsule(points)
    assert max(distance_to_segment(p, capsule.start, capsule.end) for p in points) <= (
        capsule.radius + TOL
    )


def _brute_force_circle(points: np.ndarray) -> float:
    """The least radius of the circles through 2 or 3 of ``points`` that hold them all."""
    best = math.inf
    candidates: list[tuple[np.ndarray, float]] = [(points[0], 0.0)]
    for a, b in itertools.combinations(points, 2):
        candidates.append(((a + b) / 2, math.dist(a, b) / 2))
    for a, b, c in itertools.combinations(points, 3):
        matrix = 2 * np.array([b - a, c - a])
        if abs(np.linalg.det(matrix)) < 1e-12:
            continue
        centre = np.linalg.solve(matrix, [b @ b - a @ a, c @ c - a @ a])
        candidates.append((centre, math.dist(centre, a)))
    for centre, radius in candidates:
        if all(math.dist(centre, p) <= radius + 1e-9 for p in points):
            best = min(best, radius)
    return best


@settings(max_examples=80, deadline=None)
@given(
    points=st.lists(
        st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=1, max_size=9, unique=True
    )
)
def test_enclosing_circle_is_the_smallest(points: list[tuple[float, float]]) -> None:
    array = np.array(points, dtype=float)
    centre, radius = enclosing_circle(array)
    assert max(math.dist(centre, p) for p in array) <= radius + 1e-9
    assert radius <= _brute_force_circle(array) + 1e-9


# --- a URDF box's capsule ----------------------------------------------------------------------

#: Box sizes, some sides 0 (a flat box, a stick, a point).
SIZES = st.tuples(*[st.one_of(st.just(0.0), st.floats(1e-4, 5.0))] * 3)
#: A URDF origin: rpy (rad, about fixed x, y, z) and xyz.
ORIGINS = st.tuples(
    st.tuples(*[st.floats(-math.pi, math.pi)] * 3), st.tuples(*[st.floats(-10.0, 10.0)] * 3)
)


@settings(max_examples=200, deadline=None)
@given(extents=SIZES, origin=ORIGINS)
def test_a_box_capsule_holds_every_corner_at_any_pose(
    extents: tuple[float, float, float], origin: tuple[tuple[float, ...], tuple[float, ...]]
) -> None:
    """The corners and the capsule moved by one rigid motion (a URDF origin): all inside; the
    radius is the least one along the longest edge, and the segment that edge's length."""
    size, (rpy, xyz) = np.asarray(extents), origin
    rotation = Rotation.from_euler("xyz", rpy)
    capsule = box_capsule(size)
    corners = rotation.apply(box_corners(size)) + np.asarray(xyz)
    start, end = rotation.apply([capsule.start, capsule.end]) + np.asarray(xyz)
    scale = max(1.0, float(np.abs(xyz).max()))
    worst = max(distance_to_segment(p, start, end) for p in corners)
    assert worst <= capsule.radius + 1e-12 * scale
    assert capsule.radius == tightest_box_radius(size)
    assert math.isclose(math.dist(start, end), float(size.max()), rel_tol=1e-12, abs_tol=1e-12)


def _along_edge(size: np.ndarray, axis: int) -> Capsule:
    """The capsule along the box's edge ``axis``: that edge's length, the other two's half
    diagonal."""
    half = np.zeros(3)
    half[axis] = size[axis] / 2
    return Capsule(-half, half, 0.5 * float(np.linalg.norm(np.delete(size, axis))))


@settings(max_examples=200, deadline=None)
@given(extents=SIZES)
def test_a_box_capsule_is_the_least_volume_one_along_an_edge(
    extents: tuple[float, float, float],
) -> None:
    size = np.asarray(extents)
    least = min(_along_edge(size, axis).volume for axis in range(3))
    assert box_capsule(size).volume <= least * (1 + 1e-12)


@settings(max_examples=100, deadline=None)
@given(extents=st.tuples(*[st.floats(1e-3, 5.0)] * 3))
def test_a_box_capsule_is_what_the_fit_gives_its_corners(
    extents: tuple[float, float, float],
) -> None:
    """In the box's frame: the fit's capsule where the sides differ by 10 % (the fit's own slack
    aside); where two are close, the fit may find a rounder one, never 11 % smaller (a cube's
    sphere: 0.89 of the capsule along an edge)."""
    size = np.asarray(extents)
    ours, fit = box_capsule(size), fit_capsule(box_corners(size))
    assert fit.volume >= 0.89 * ours.volume
    short, middle, long = np.sort(size)
    if long >= 1.1 * middle and middle >= 1.1 * short:
        assert math.isclose(ours.radius, fit.radius, rel_tol=1e-9)
        assert math.isclose(ours.volume, fit.volume, rel_tol=1e-6)


def test_a_cube_capsule_runs_along_x() -> None:
    capsule = box_capsule(np.array([0.2, 0.2, 0.2]))
    np.testing.assert_array_equal(capsule.start, [-0.1, 0.0, 0.0])
    np.testing.assert_array_equal(capsule.end, [0.1, 0.0, 0.0])
    assert capsule.radius == 0.5 * math.hypot(0.2, 0.2)
