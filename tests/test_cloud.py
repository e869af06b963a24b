"""Point clouds: the grid's nearest-point query against brute force, capsule-cloud distances
against coal, the proxies' claim, the sweep, the Controller, and bad input.

The grid's answer must equal a NumPy brute force over every point (same point distance, nothing
nearer missed within the limit); the far field must never exceed the true Chebyshev distance to an
occupied cell (it is what lets the query skip cells). coal (Pinocchio's collision library)
measures capsule x sphere for each point of small clouds; sidestep's segment distance less the
capsule's radius must equal coal's least distance.
"""

from __future__ import annotations

import base64
import re
from pathlib import Path

import coal
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sidestep.control.methods import Controller
from sidestep.errors import ControllerInputError, ScenarioError, ShapeUnsupportedError
from sidestep.geometry.cloud import (
    PointCloud,
    build_grid,
    cloud_arrays,
    far_field,
    grid_dims,
    nearest_point,
    segment_cloud,
)
from sidestep.geometry.obstacles import Motion, Obstacles, SphereArrays
from sidestep.geometry.proxies import REACH, with_proxies
from sidestep.geometry.shapes import normal_frame
from sidestep.limits import MAX_CLOUD_POINTS
from sidestep.outputs import obstacles_record
from sidestep.planning.planner import plan, plan_stepwise
from sidestep.planning.sweep import (
    capsule_segments,
    clearances,
    cloud_distances,
    first_collision_between,
)
from sidestep.robots.models import panda
from sidestep.scenario import Scenario, load_scenario, read_document

coordinate = st.floats(-1.0, 1.0, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate).map(np.array)


def _brute(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Every point's distance to the segment a-b, shape (N,)."""
    ab = b - a
    length2 = float(ab @ ab)
    t = np.zeros(len(points)) if length2 == 0 else np.clip((points - a) @ ab / length2, 0, 1)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


@st.composite
def clouds(draw: st.DrawFn) -> np.ndarray:
    """A cloud of 1-400 points: uniform in a box, or on a few clusters, or on a plane."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    count = draw(st.integers(1, 400))
    kind = draw(st.sampled_from(["box", "clusters", "plane"]))
    if kind == "box":
        return rng.uniform(-0.6, 0.6, (count, 3))
    if kind == "clusters":
        centres = rng.uniform(-0.8, 0.8, (3, 3))
        return centres[rng.integers(0, 3, count)] + rng.normal(0, 0.05, (count, 3))
    flat = rng.uniform(-0.7, 0.7, (count, 3))
    flat[:, 2] = 0.1
    return flat


@settings(max_examples=300, deadline=None, derandomize=True)
@given(clouds(), point, point, st.floats(0.01, 0.4), st.sampled_from([0.0, 0.05, 0.3, np.inf]))
def test_grid_nearest_point_matches_brute_force(points, a, b, margin, limit) -> None:  # type: ignore[no-untyped-def]
    cloud = PointCloud(points, safety_margin=margin)
    distance, row = nearest_point(cloud.grid.as_tuple(), 0, a, b, limit)
    # a hint (any row, in the cloud or not) changes nothing
    for hint in (0, len(points) // 2, len(points) - 1, len(points) + 5):
        assert nearest_point(cloud.grid.as_tuple(), 0, a, b, limit, hint) == (distance, row)
    every = _brute(cloud.points, a, b)
    if every.min() < limit:
        assert row >= 0
        assert distance == pytest.approx(every.min(), abs=1e-12)
        assert _brute(cloud.points[row : row + 1], a, b)[0] == pytest.approx(distance, abs=1e-12)
    else:  # nothing nearer than the limit: nothing found
        assert row == -1 and distance == np.inf


@settings(max_examples=60, deadline=None, derandomize=True)
@given(point, point, st.integers(0, 2**32 - 1))
def test_dense_cells_and_packed_clouds_match_brute_force(a, b, seed) -> None:  # type: ignore[no-untyped-def]
    """Two clouds packed in one `Obstacles`: a dense one (thousands of points per cell, cut into
    sub-cells) and a sparse one; every capsule's distance to each equals the brute force."""
    rng = np.random.default_rng(seed)
    dense = rng.normal(0.0, 0.05, (5000, 3))
    sparse = rng.uniform(-1.0, 1.0, (50, 3))
    clouds = (PointCloud(dense, safety_margin=0.3), PointCloud(sparse, 0.05, radius=0.01))
    assert (clouds[0].grid.dense >= 0).any() and clouds[0].grid.subs[0] > 1
    obstacles = Obstacles((), (), clouds)
    now = obstacles.clouds_at(0.0)
    found = cloud_distances(a[None], b[None], now.grid.as_tuple(), now.offsets)[0]
    assert found[0] == pytest.approx(_brute(dense, a, b).min(), abs=1e-12)
    assert found[1] == pytest.approx(max(_brute(sparse, a, b).min() - 0.01, 0.0), abs=1e-12)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(st.lists(st.tuples(*[st.integers(0, 5)] * 3), min_size=1, max_size=8), st.integers(1, 6))
def test_far_field_never_exceeds_the_chebyshev_distance(occupied, size) -> None:  # type: ignore[no-untyped-def]
    dims = np.array([6, size, 4])
    cells = {(i, min(j, size - 1), min(k, 3)) for i, j, k in occupied}
    points = np.array([[i + 0.5, j + 0.5, k + 0.5] for i, j, k in cells])
    ordered, table = build_grid(points, np.zeros(3), 1.0, dims)
    far = far_field(table, dims)
    for i in range(6):
        for j in range(size):
            for k in range(4):
                true = min(max(abs(i - p), abs(j - q), abs(k - r)) for p, q, r in cells)
                assert far[(i * size + j) * 4 + k] == min(true, 255)
    assert len(ordered) == len(points)


def test_a_wide_cloud_gets_larger_cells_within_the_budget() -> None:
    cell, dims = grid_dims(np.zeros(3), np.array([100.0, 100.0, 1.0]), 0.01, 1000)
    assert int(np.prod(dims)) <= 8 * 1000 + 4096 and cell > 0.01


def _coal_capsule(a: np.ndarray, b: np.ndarray, radius: float) -> tuple[coal.Capsule, object]:
    length = float(np.linalg.norm(b - a))
    axis = (b - a) / length if length > 0 else np.array([0.0, 0.0, 1.0])
    return coal.Capsule(radius, length), coal.Transform3s(normal_frame(axis), 0.5 * (a + b))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    clouds().map(lambda p: p[:40]),
    point,
    point,
    st.floats(0.001, 0.2),
    st.sampled_from([0.0, 0.02]),
    point.map(lambda v: 0.2 * v),
)
def test_capsule_cloud_distance_matches_coal(points, a, b, radius, ball, offset) -> None:  # type: ignore[no-untyped-def]
    cloud = PointCloud(points, safety_margin=0.1, radius=ball)
    on_cloud = np.empty(3)
    distance, _ = segment_cloud(cloud.grid.as_tuple(), 0, a, b, offset, np.inf, on_cloud)
    capsule, pose = _coal_capsule(a, b, radius)
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    sphere = coal.Sphere(max(ball, 1e-9))
    theirs = np.inf
    for p in points + offset:
        result = coal.DistanceResult()
        pose_p = coal.Transform3s(np.eye(3), p)
        theirs = min(theirs, coal.distance(capsule, pose, sphere, pose_p, request, result))
    if theirs > 1e-6:
        assert distance - radius == pytest.approx(theirs, abs=1e-6)
        # the point returned lies on a ball's surface, at that distance from the segment
        assert _brute(on_cloud[None], a, b)[0] == pytest.approx(distance, abs=1e-9)
        assert np.min(np.linalg.norm(points + offset - on_cloud, axis=1)) == pytest.approx(
            ball, abs=1e-9
        )
    else:
        assert distance - radius <= 1e-6


def _panda_q() -> np.ndarray:
    return np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])


def test_each_capsule_s_proxy_is_its_nearest_cloud_point() -> None:
    """Every capsule within reach of the cloud gets a proxy at exactly its distance to the
    cloud (the proxy is a point of a ball), and no capsule out of reach gets one."""
    chain = panda()
    rng = np.random.default_rng(3)
    points = np.array([0.5, -0.1, 0.3]) + rng.normal(0, 0.08, (3000, 3))
    cloud = PointCloud(points, safety_margin=0.06, radius=0.004)
    empty = SphereArrays(np.empty((0, 3)), np.empty((0, 3)), np.empty(0), np.empty(0), np.empty(0))
    q = _panda_q()
    augmented, owner = with_proxies(chain.arrays(), q, empty, None, 0.0, cloud_arrays([cloud]))
    starts, ends = capsule_segments(chain, q)
    radii = chain.collision.radii
    truth = np.array(
        [_brute(points, a, b).min() - 0.004 for a, b in zip(starts, ends, strict=True)]
    )
    within = truth < REACH * 0.06 + radii
    seen = np.array(
        [
            _brute(augmented.centers, a, b).min() if len(owner) else np.inf
            for a, b in zip(starts, ends, strict=True)
        ]
    )
    assert np.all(owner == 0)
    assert within.any()
    # a capsule in reach sees its distance exactly; every other proxy is a point of the cloud
    np.testing.assert_allclose(seen[within], truth[within], atol=1e-9)
    for centre in augmented.centers:
        assert np.linalg.norm(points - centre, axis=1).min() == pytest.approx(0.004, abs=1e-9)


def _cloud_document(points: object, **changes: object) -> dict[str, object]:
    document, _, _ = read_document("robots/panda-cloud")
    document["point_clouds"] = [{"points": points, "safety_margin": 0.1}]
    document.update(changes)
    return document


def test_panda_cloud_pinv_collides_and_gp_wadv_reaches() -> None:
    problem = load_scenario("robots/panda-cloud").problem
    hit = plan(problem, "pinv")
    assert hit.status == "collision" and "cloud 0" in hit.reason
    reached = plan(problem, "gp-wadv")
    assert reached.status == "reached", reached.reason
    assert reached.min_clearance.min() > 0.02
    # the stepwise loop (the Controller, cycle by cycle) plans the same
    stepwise = plan_stepwise(problem, "gp-wadv")
    assert stepwise.steps == reached.steps
    np.testing.assert_allclose(stepwise.q, reached.q, atol=1e-9)


@pytest.mark.parametrize("method", ["neo", "mink", "global", "gp-wadv+global"])
def test_methods_without_shapes_refuse_clouds(method: str) -> None:
    problem = load_scenario("robots/panda-cloud").problem
    with pytest.raises(ShapeUnsupportedError, match=f"method '{re.escape(method)}'.*cloud 0"):
        plan(problem, method)


def test_the_sweep_finds_a_cloud_crossed_within_one_step() -> None:
    """A step that carries the arm through a thin wall of points from clear to clear is a
    collision between the steps."""
    chain = panda()
    q0 = _panda_q()
    q1 = q0.copy()
    q1[0] += 1.6
    # a small lump of points where the hand passes half way
    middle = chain.tip_pose(0.5 * (q0 + q1))[:3, 3]
    wall = middle + np.random.default_rng(0).uniform(-0.003, 0.003, (200, 3))
    obstacles = Obstacles((), (), (PointCloud(wall, safety_margin=0.05),))
    start = float(clearances(chain, q0, obstacles, 0.0).min())
    end = float(clearances(chain, q1, obstacles, 0.0).min())
    assert start > 0 and end > 0
    hit = first_collision_between(chain, obstacles, q0, q1, 0.0, 0.02, start)
    assert hit is not None
    # the law saw no proxy (the lump out of reach): the sweep measures the cloud itself
    blind = first_collision_between(chain, obstacles, q0, q1, 0.0, 0.02, np.inf)
    assert blind is not None and blind[0] == pytest.approx(hit[0])
    assert clearances(chain, hit[1], obstacles, hit[0]).min() < 1e-6


def test_a_moving_cloud_is_where_its_motion_puts_it() -> None:
    points = np.array([[0.5, 0.0, 0.5], [0.6, 0.0, 0.5]])
    cloud = PointCloud(points, 0.05, motion=Motion.linear([0, 0, 0], [0.0, 0.2, 0.0], 2.0))
    obstacles = Obstacles((), (), (cloud,))
    now = obstacles.clouds_at(1.0)
    np.testing.assert_allclose(now.offsets, [[0.0, 0.1, 0.0]])
    np.testing.assert_allclose(now.velocities, [[0.0, 0.1, 0.0]])
    np.testing.assert_allclose(np.sort(cloud.at(1.0)[:, 0]), [0.5, 0.6])
    assert obstacles.moving


def test_the_controller_takes_a_new_cloud_each_cycle() -> None:
    problem = load_scenario("robots/panda-cloud").problem
    controller = Controller(problem.chain, problem.params, period=problem.path.dt)
    spheres = problem.obstacles.at(0.0)
    points = problem.obstacles.clouds[0].points
    q = plan(problem, "pinv").q[-20]  # close to the post
    xd = np.array([0.0, 0.1, 0.0])
    from_obstacles = controller.evaluate(q, xd, spheres, clouds=problem.obstacles.clouds_at(0.0))
    controller.reset()
    shuffled = points[np.random.default_rng(0).permutation(len(points))]
    fresh = controller.evaluate(q, xd, spheres, clouds=PointCloud(shuffled, 0.10, 0.03))
    np.testing.assert_allclose(from_obstacles.qd, fresh.qd, atol=1e-12)
    controller.reset()
    none = controller.evaluate(q, xd, spheres)
    assert np.all(np.isinf(none.link_clearance))
    assert 0 < np.min(fresh.link_clearance) < 0.05
    assert np.all(fresh.closest_sphere[np.isfinite(fresh.link_clearance)] == 0)
    with pytest.raises(ControllerInputError, match="clouds"):
        controller.evaluate(q, xd, spheres, clouds=[points])  # type: ignore[list-item]


def test_obstacles_json_lists_the_cloud_subsampled() -> None:
    problem = load_scenario("robots/panda-cloud").problem
    record = obstacles_record(problem)
    (entry,) = record["point_clouds"]
    assert entry["index"] == 0 and entry["count"] == 20_000
    assert entry["points_shown"] == len(entry["points"]) <= 2000


@pytest.mark.parametrize(
    ("change", "field", "reason"),
    [
        ({"file": "missing.npy"}, "point_clouds[0].file", "cannot be read"),
        ({"file": "cloud.txt"}, "point_clouds[0].file", "must be a .npy or .ply"),
        ({"file": "wrong-shape.npy"}, "point_clouds[0].file", r"shape \(N, 3\)"),
        ({"file": "nan.npy"}, "point_clouds[0].file", "point 1 is not finite"),
        ({"file": "too-many.npy"}, "point_clouds[0].file", f"at most {MAX_CLOUD_POINTS}"),
        ({"file": "objects.npy"}, "point_clouds[0].file", "needs numbers"),
        ({"file": "broken.ply"}, "point_clouds[0].file", "PLY"),
        ({"file": "a.npy", "points": [[0, 0, 0]]}, "point_clouds[0]", "exactly one of"),
        ({"points": [[0.0, 0.0]]}, "point_clouds[0].points[0]", "needs 3 coordinates"),
        ({"points": [[0.5, 0.0, 0.5]], "radius": -1.0}, "point_clouds[0].radius", ""),
        (
            {"points": [[0.5, 0.0, 0.5]], "full_priority_margin": 0.2},
            "point_clouds[0].full_priority_margin",
            "smaller than safety_margin",
        ),
    ],
)
def test_bad_clouds_name_the_file_and_field(
    tmp_path: Path, change: dict[str, object], field: str, reason: str
) -> None:
    np.save(tmp_path / "wrong-shape.npy", np.zeros((5, 4)))
    np.save(tmp_path / "nan.npy", np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]]))
    np.save(tmp_path / "too-many.npy", np.zeros((MAX_CLOUD_POINTS + 1, 3)))
    np.save(tmp_path / "objects.npy", np.array([[None, 1, 2]], dtype=object), allow_pickle=True)
    (tmp_path / "cloud.txt").write_text("0 0 0\n")
    (tmp_path / "broken.ply").write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1")
    document = _cloud_document([[0.5, 0.0, 0.5]])
    spec = {"safety_margin": 0.1, **change}
    if "file" in change and "points" not in change:
        spec.pop("points", None)
    document["point_clouds"] = [spec]
    with pytest.raises(ScenarioError) as caught:
        Scenario.from_dict(document, "cloud.yaml", tmp_path)
    assert caught.value.field == field
    assert re.search(reason, caught.value.reason), caught.value.reason


def test_a_ply_cloud_loads(tmp_path: Path) -> None:
    vertices = np.array([[0.8, 0.3, 0.1], [0.8, 0.31, 0.1], [0.81, 0.3, 0.12]])
    header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    header += "property float z\nend_header\n"
    body = "".join(f"{x} {y} {z}\n" for x, y, z in vertices)
    (tmp_path / "scan.ply").write_text(header + body)
    document = _cloud_document([[0.0, 0.0, 0.0]])
    document["point_clouds"] = [{"file": "scan.ply", "safety_margin": 0.05}]
    cloud = Scenario.from_dict(document, "cloud.yaml", tmp_path).problem.obstacles.clouds[0]
    np.testing.assert_allclose(np.sort(cloud.points, axis=0), np.sort(vertices, axis=0), atol=1e-6)


def test_a_start_inside_the_cloud_is_refused() -> None:
    chain = panda()
    tip = capsule_segments(chain, _panda_q())[1][-1]
    document = _cloud_document([tip.tolist()])
    with pytest.raises(ScenarioError, match=r"q0: the start is in collision.*point_clouds\[0\]"):
        Scenario.from_dict(document, "cloud.yaml")


def test_a_waypoint_inside_the_cloud_is_refused() -> None:
    document = _cloud_document([[0.45, 0.30, 0.45]])
    with pytest.raises(ScenarioError, match=r"path.waypoints\[1\].*point_clouds\[0\]"):
        Scenario.from_dict(document, "cloud.yaml")


def test_a_planar_arm_takes_a_two_column_cloud() -> None:
    document, _, _ = read_document("paper/case1")
    rng = np.random.default_rng(1)
    angles = rng.uniform(0, 2 * np.pi, 400)
    ring = np.column_stack([2 + np.cos(angles), 2 + np.sin(angles)])
    document["obstacles"] = []
    document["point_clouds"] = [{"points": ring.tolist(), "safety_margin": 0.5}]
    problem = Scenario.from_dict(document, "planar.yaml").problem
    reached = plan(problem, "gp-wadv")
    assert reached.min_clearance.min() > 0
    assert np.all(problem.obstacles.clouds[0].points[:, 2] == 0.0)


def test_a_cloud_plan_writes_its_figures_and_replay(tmp_path: Path) -> None:
    from sidestep.outputs import write_results
    from sidestep.viz.folder import read_folder
    from sidestep.viz.payload import scene_payload

    problem = load_scenario("robots/panda-cloud").problem
    folder = write_results(problem, plan(problem, "gp-wadv"), tmp_path, figures=True)
    for name in ("snapshots.png", "clearance.png", "obstacles.json", "summary.json"):
        assert (folder / name).exists()
    (clouds,) = scene_payload([read_folder(folder)])["clouds"]
    assert len(np.frombuffer(base64.b64decode(clouds), dtype="<f4")) == 3 * 2000
