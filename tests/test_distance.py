"""Point-to-segment distance (geometry/distance.py, paper eq 1-2)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from sidestep.geometry.distance import (
    closest_point_on_segment,
    link_point_distances,
    point_segment_distance,
    segment_parameter,
)

FAST = settings(max_examples=80, deadline=None)
points = hnp.arrays(np.float64, 3, elements=st.floats(-10.0, 10.0))


@FAST
@given(a=points, b=points, p=points)
def test_distance_is_the_minimum_over_the_segment(
    a: np.ndarray, b: np.ndarray, p: np.ndarray
) -> None:
    d = point_segment_distance(a, b, p)
    assert d >= 0.0
    r = segment_parameter(a, b, p)
    assert 0.0 <= r <= 1.0
    c = closest_point_on_segment(a, b, p)
    np.testing.assert_allclose(c, a + r * (b - a), atol=1e-12)
    # c lies on the segment
    length = np.linalg.norm(b - a)
    assert np.linalg.norm(c - a) + np.linalg.norm(c - b) <= length + 1e-9
    np.testing.assert_allclose(d, np.linalg.norm(p - c), atol=1e-12)
    # no sampled point of the segment is closer
    samples = a + np.linspace(0.0, 1.0, 201)[:, None] * (b - a)
    assert np.linalg.norm(samples - p, axis=1).min() >= d - 1e-9
    # nor are the end points
    assert min(np.linalg.norm(p - a), np.linalg.norm(p - b)) >= d - 1e-12


@FAST
@given(a=points, b=points, p=points)
def test_distance_is_symmetric_in_the_end_points(
    a: np.ndarray, b: np.ndarray, p: np.ndarray
) -> None:
    np.testing.assert_allclose(
        point_segment_distance(a, b, p), point_segment_distance(b, a, p), atol=1e-9
    )
    np.testing.assert_allclose(
        closest_point_on_segment(a, b, p), closest_point_on_segment(b, a, p), atol=1e-9
    )


@FAST
@given(a=points, b=points, t=st.floats(0.0, 1.0))
def test_zero_on_the_segment(a: np.ndarray, b: np.ndarray, t: float) -> None:
    p = a + t * (b - a)
    assert point_segment_distance(a, b, p) <= 1e-12 * max(1.0, np.abs(p).max(), np.abs(b - a).max())


@FAST
@given(
    a=points,
    direction=points,
    t=st.floats(-2.0, 3.0),
    offset=points,
    size=st.floats(1e-3, 5.0),
)
def test_positive_off_the_segment(
    a: np.ndarray, direction: np.ndarray, t: float, offset: np.ndarray, size: float
) -> None:
    """A point moved perpendicular to the line, or beyond an end, has the expected distance."""
    length = np.linalg.norm(direction)
    if length < 1e-3:
        direction = np.array([1.0, 0.0, 0.0])
        length = 1.0
    u = direction / length
    perp = offset - np.dot(offset, u) * u
    if np.linalg.norm(perp) < 1e-3:
        perp = np.cross(u, [0.0, 0.0, 1.0] if abs(u[2]) < 0.9 else [1.0, 0.0, 0.0])
    perp = size * perp / np.linalg.norm(perp)
    b = a + direction
    p = a + t * direction + perp
    along = max(0.0, -t, t - 1.0) * length  # distance along the line past the nearest end
    expected = np.hypot(along, size)
    d = point_segment_distance(a, b, p)
    assert d > 0.0
    np.testing.assert_allclose(d, expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(segment_parameter(a, b, p), min(1.0, max(0.0, t)), atol=1e-9)


@FAST
@given(a=points, p=points)
def test_zero_length_segment(a: np.ndarray, p: np.ndarray) -> None:
    assert segment_parameter(a, a.copy(), p) == 0.0
    np.testing.assert_allclose(closest_point_on_segment(a, a.copy(), p), a, atol=0)
    np.testing.assert_allclose(
        point_segment_distance(a, a.copy(), p), np.linalg.norm(p - a), rtol=1e-12
    )


@FAST
@given(
    origins=hnp.arrays(
        np.float64, st.tuples(st.integers(2, 8), st.just(3)), elements=st.floats(-10, 10)
    ),
    centres=hnp.arrays(
        np.float64, st.tuples(st.integers(0, 5), st.just(3)), elements=st.floats(-10, 10)
    ),
)
def test_link_point_distances_matches_pairwise(origins: np.ndarray, centres: np.ndarray) -> None:
    out = link_point_distances(origins[:-1], origins[1:], centres)
    assert out.shape == (len(origins) - 1, len(centres))
    for i in range(len(origins) - 1):
        for j in range(len(centres)):
            assert out[i, j] == point_segment_distance(origins[i], origins[i + 1], centres[j])


def test_paper_figure_2_cases() -> None:
    """Eq 2's three cases: r <= 0 gives |AP|, r >= 1 gives |BP|, else |CP|."""
    a = np.array([0.0, 0.0, 0.0])
    b = np.array([2.0, 0.0, 0.0])
    assert point_segment_distance(a, b, np.array([-3.0, 4.0, 0.0])) == 5.0
    assert point_segment_distance(a, b, np.array([5.0, 0.0, 4.0])) == 5.0
    assert point_segment_distance(a, b, np.array([1.5, -2.0, 0.0])) == 2.0
    assert segment_parameter(a, b, np.array([1.5, -2.0, 0.0])) == 0.75
