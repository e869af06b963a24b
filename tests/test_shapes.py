"""Boxes and planes: the segment distances against coal, the proxies' claim, the sweep.

coal (Pinocchio's collision library, an independent implementation) measures capsule x box and
capsule x half-space on random poses; sidestep's distance of the capsule's segment minus its
radius must equal coal's distance wherever coal finds them apart, and be <= 0 wherever coal finds
them in contact. The proxies (`sidestep.geometry.proxies`) must give each capsule exactly its
distance to each shape and, from the closest points, coal's direction between them.
"""

from __future__ import annotations

import coal
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sidestep.geometry.obstacles import Motion, Obstacles, SphereArrays
from sidestep.geometry.proxies import REACH, proxy_count, with_proxies
from sidestep.geometry.shape_distance import segment_box, segment_half_space
from sidestep.geometry.shapes import Box, Plane, normal_frame
from sidestep.planning.sweep import capsule_segments, clearances, first_collision_between
from sidestep.robots.models import panda

coordinate = st.floats(-1.0, 1.0, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate).map(np.array)
quaternion = st.tuples(coordinate, coordinate, coordinate, coordinate).filter(
    lambda v: np.linalg.norm(v) > 0.1
)
half = st.tuples(*[st.floats(0.02, 0.6)] * 3).map(np.array)


def _rotation(quat: tuple[float, float, float, float]) -> np.ndarray:
    x, y, z, w = np.asarray(quat) / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _coal_capsule(a: np.ndarray, b: np.ndarray, radius: float) -> tuple[coal.Capsule, object]:
    """coal's capsule along a-b (its axis is its frame's z)."""
    length = float(np.linalg.norm(b - a))
    axis = (b - a) / length if length > 0 else np.array([0.0, 0.0, 1.0])
    transform = coal.Transform3s(normal_frame(axis), 0.5 * (a + b))
    return coal.Capsule(radius, length), transform


def _coal_distance(shape_a, pose_a, shape_b, pose_b) -> tuple[float, np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    result = coal.DistanceResult()
    distance = coal.distance(shape_a, pose_a, shape_b, pose_b, request, result)
    return distance, np.array(result.getNearestPoint1()), np.array(result.getNearestPoint2())


def _agrees(ours: float, theirs: float) -> None:
    if theirs > 1e-6:
        assert ours == pytest.approx(theirs, abs=1e-6)
    else:  # in contact for coal: in contact (or touching) for sidestep
        assert ours <= 1e-6


@settings(max_examples=300, deadline=None, derandomize=True)
@given(point, point, st.floats(0.0, 0.2), point, quaternion, half)
def test_capsule_box_distance_matches_coal(a, b, radius, center, quat, halves) -> None:  # type: ignore[no-untyped-def]
    rotation = _rotation(quat)
    on_box = np.empty(3)
    distance, t = segment_box(a, b, center, rotation, halves, on_box)
    capsule, pose = _coal_capsule(a, b, max(radius, 1e-9))
    box_pose = coal.Transform3s(rotation, center)
    theirs, _, _ = _coal_distance(capsule, pose, coal.Box(*(2 * halves)), box_pose)
    _agrees(distance - radius, theirs)
    # the point returned is on (or in) the box, at that distance from the segment's point
    local = rotation.T @ (on_box - center)
    assert np.all(np.abs(local) <= halves + 1e-12)
    assert np.linalg.norm(a + t * (b - a) - on_box) == pytest.approx(distance, abs=1e-12)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(point, point, st.floats(0.0, 0.2), point, point.filter(lambda n: np.linalg.norm(n) > 0.1))
def test_capsule_half_space_distance_matches_coal(a, b, radius, on_plane, normal) -> None:  # type: ignore[no-untyped-def]
    n = normal / np.linalg.norm(normal)
    closest = np.empty(3)
    distance, _ = segment_half_space(a, b, on_plane, n, closest)
    capsule, pose = _coal_capsule(a, b, max(radius, 1e-9))
    half_space = coal.Halfspace(n, float(n @ on_plane))
    theirs, _, _ = _coal_distance(capsule, pose, half_space, coal.Transform3s())
    _agrees(distance - radius, theirs)
    assert n @ (closest - on_plane) <= 1e-12  # the point is in the half-space


def test_a_segment_through_a_box_is_at_distance_zero() -> None:
    on_box = np.empty(3)
    distance, t = segment_box(
        np.array([-2.0, 0.1, 0.0]),
        np.array([2.0, 0.1, 0.0]),
        np.zeros(3),
        np.eye(3),
        np.array([0.5, 0.5, 0.5]),
        on_box,
    )
    assert distance == 0.0
    assert abs(-2.0 + 4.0 * t) <= 0.5


def _scene(center: np.ndarray, rotation: np.ndarray, halves: np.ndarray) -> Obstacles:
    return Obstacles(
        (),
        (
            Box(Motion.static(center), rotation, halves, 0.1, 0.02),
            Plane(Motion.static([0.0, 0.0, 0.0]), [0.0, 0.0, 1.0], 0.05, 0.0),
        ),
    )


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    st.lists(st.floats(-2.5, 2.5), min_size=7, max_size=7).map(np.array),
    st.tuples(st.floats(0.2, 0.7), st.floats(-0.5, 0.5), st.floats(0.1, 0.9)).map(np.array),
    quaternion,
    half,
)
def test_each_capsule_sees_its_true_distance_and_direction(q, center, quat, halves) -> None:  # type: ignore[no-untyped-def]
    """The proxies' claim: for every capsule, the least distance over all proxies is its true
    distance to the shape (coal's), and the direction from its own proxy to the capsule's
    closest point (the law's n0) is coal's direction between the closest points."""
    chain = panda()
    obstacles = _scene(center, _rotation(quat), halves)
    shapes = obstacles.shapes_at(0.0)
    none = SphereArrays(np.empty((0, 3)), np.empty((0, 3)), np.empty(0), np.empty(0), np.empty(0))
    proxies, owner = with_proxies(chain.arrays(), q, none, shapes)
    starts, ends = capsule_segments(chain, q)
    n_bodies, n_shapes = len(starts), len(obstacles.shapes)
    assert len(proxies.centers) <= proxy_count(n_bodies, n_shapes)
    assert np.all(proxies.radii == 0.0)
    assert np.array_equal(proxies.safety_radii, shapes.safety_margins[owner])
    coal_shapes = [
        (coal.Box(*(2 * halves)), coal.Transform3s(_rotation(quat), center)),
        (coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0), coal.Transform3s()),
    ]
    radii = chain.collision.radii
    for b in range(n_bodies):
        a, e = starts[b], ends[b]
        capsule, pose = _coal_capsule(a, e, 1e-9)
        for k, (shape, shape_pose) in enumerate(coal_shapes):
            true, on_capsule, on_shape = _coal_distance(capsule, pose, shape, shape_pose)
            seen = [(*_point_segment(a, e, p), p) for p in proxies.centers[owner == k]]
            if true >= REACH * shapes.safety_margins[k] + radii[b] + 1e-6:
                # no proxy of its own: every proxy of the shape is farther (a point of it)
                assert all(d >= true - 1e-6 for d, _, _ in seen)
                continue
            assert seen, "a capsule near a shape has a proxy of it"
            distance, x0, own = min(seen, key=lambda item: item[0])
            if true > 1e-6:
                assert distance == pytest.approx(true, abs=1e-6)
                n0 = (x0 - own) / distance  # the law's escape direction for this pair
                direction = (on_capsule - on_shape) / np.linalg.norm(on_capsule - on_shape)
                assert n0 @ direction == pytest.approx(1.0, abs=1e-5)
                if k == 1:  # the plane's normal
                    assert n0 == pytest.approx([0.0, 0.0, 1.0], abs=1e-9)
            else:
                assert distance <= 1e-6


def _point_segment(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray]:
    ab = b - a
    t = 0.0 if ab @ ab == 0 else float(np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0))
    x0 = a + t * ab
    return float(np.linalg.norm(x0 - p)), x0


def test_the_sweep_catches_a_box_passing_within_one_step() -> None:
    """A thin box crossing a resting arm between two steps (clear at both ends) is found."""
    chain = panda()
    q = np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])
    start, end = [-0.2, 0.6, 0.5], [-0.2, -0.6, 0.5]
    box = Box(Motion.linear(start, end, 1.0), np.eye(3), [0.2, 0.01, 0.2], 0.05, 0.0)
    obstacles = Obstacles((), (box,))
    before = clearances(chain, q, obstacles, 0.0).min()
    after = clearances(chain, q, obstacles, 1.0).min()
    assert before > 0 and after > 0
    hit = first_collision_between(chain, obstacles, q, q, 0.0, 1.0, before)
    assert hit is not None
    assert clearances(chain, hit[1], obstacles, hit[0]).min() <= 1e-9
