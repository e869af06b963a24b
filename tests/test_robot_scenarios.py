"""Every scenario in scenarios/robots/, planned with gp-wadv and checked from its trajectory alone.

The arm's collision geometry is recomputed from the joint trajectory by Pinocchio (its own URDF
parser, kinematics and collision placements; a rail is Pinocchio's prismatic root joint), and
its distances to boxes and planes by coal (to point clouds by NumPy over every point, the
nearest confirmed by coal), so a bug in sidestep's loader, kernels or shape
distances cannot hide a collision. Joint positions are checked against
the limits in the URDF file itself.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from sidestep import Obstacles, builtin_scenarios, load_scenario, plan
from sidestep.robots.models import BUILTIN_ARMS

pin = pytest.importorskip("pinocchio")

ROBOTS = sorted(name for name in builtin_scenarios() if name.startswith("robots/"))
SUBSAMPLES = 4  # states checked between recorded steps (q and spheres interpolated linearly)


def test_the_issue_s_robot_scenarios_are_built_in() -> None:
    assert len(ROBOTS) >= 4
    kinds = {load_scenario(name).spec.robot.type for name in ROBOTS}
    assert {"panda", "iiwa14"} <= kinds
    assert any(load_scenario(name).spec.robot.rail is not None for name in ROBOTS)  # type: ignore[union-attr]


class PinocchioArm:
    """The scenario's arm as Pinocchio sees it: world capsules of its moving collision shapes."""

    def __init__(self, robot_type: str, rail_axis: list[float] | None) -> None:
        filename = BUILTIN_ARMS[robot_type][0]
        path = Path(str(resources.files("sidestep.robots") / "data" / filename))
        if rail_axis is None:
            self.model = pin.buildModelFromUrdf(str(path))
        else:
            assert rail_axis == [1.0, 0.0, 0.0]  # the scenarios' rails run along x
            self.model = pin.buildModelFromUrdf(str(path), pin.JointModelPX())
        self.geometry = pin.buildGeomFromUrdf(self.model, str(path), pin.GeometryType.COLLISION)
        self.data = self.model.createData()
        self.geometry_data = pin.GeometryData(self.geometry)
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        # shapes on the fixed base cannot move: no obstacle is avoided by them (self-collision
        # checks them, `named`)
        self.moving = [k for k, g in enumerate(self.geometry.geometryObjects) if g.parentJoint != 0]
        self.index = {g.name: k for k, g in enumerate(self.geometry.geometryObjects)}

    def named(self, q: np.ndarray, names: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`capsules` of the shapes ``names`` (Pinocchio's: ``panda_link3_1`` is the second
        collision element of panda_link3), base shapes included."""
        self._place(q)
        return self._segments([self.index[name] for name in names])

    def _place(self, q: np.ndarray) -> None:
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.geometry, self.geometry_data)

    def capsules(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World segment ends, each shape (k, 3), and radii (k,) of the moving shapes at q."""
        self._place(q)
        return self._segments(self.moving)

    def _segments(self, shapes: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        starts, ends, radii = [], [], []
        for k in shapes:
            shape = self.geometry.geometryObjects[k].geometry
            placement = self.geometry_data.oMg[k]
            center = placement.translation
            # a cylinder's capsule runs along its z axis; a sphere has no half length
            half = getattr(shape, "halfLength", 0.0) * placement.rotation[:, 2]
            starts.append(center - half)
            ends.append(center + half)
            radii.append(shape.radius)
        return np.array(starts), np.array(ends), np.array(radii)


def segment_point_distances(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance of each segment a[i]-b[i] to each point, shape (k, s)."""
    ab = (b - a)[:, None, :]
    length_sq = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    t = np.clip(np.sum((points[None] - a[:, None]) * ab, axis=-1) / length_sq, 0.0, 1.0)
    closest = a[:, None] + t[..., None] * ab
    return np.linalg.norm(points[None] - closest, axis=-1)


def coal_shape_clearance(
    starts: np.ndarray, ends: np.ndarray, radii: np.ndarray, obstacles: Obstacles, t: float
) -> float:
    """The least distance from the capsules to the boxes and planes at time t, by coal (its own
    GJK and half-space code, not sidestep's distances)."""
    coal = pytest.importorskip("coal")
    request = coal.DistanceRequest()
    scene = []
    for shape in obstacles.shapes:
        if shape.kind == "box":
            pose = coal.Transform3s(shape.rotation, shape.motion.position(t))
            scene.append((coal.Box(*(2 * shape.half_extents)), pose))
        else:
            offset = float(shape.normal @ shape.motion.position(t))
            scene.append((coal.Halfspace(shape.normal, offset), coal.Transform3s()))
    least = np.inf
    for a, b, radius in zip(starts, ends, radii, strict=True):
        capsule, pose = coal_capsule(a, b, float(radius))
        for shape, shape_pose in scene:
            result = coal.DistanceResult()
            least = min(least, coal.distance(capsule, pose, shape, shape_pose, request, result))
    return float(least)


def coal_cloud_clearance(
    starts: np.ndarray, ends: np.ndarray, radii: np.ndarray, obstacles: Obstacles, t: float
) -> float:
    """The least distance from the capsules to the point clouds at time t: every point's
    distance to every capsule's axis by NumPy (not sidestep's tree or grid), each capsule's
    three nearest points measured again by coal as capsule x sphere (a point's ball; radius
    1e-9 for bare points)."""
    coal = pytest.importorskip("coal")
    request = coal.DistanceRequest()
    least = np.inf
    for cloud in obstacles.clouds:
        points = cloud.at(t)
        distances = segment_point_distances(starts, ends, points)
        ball = coal.Sphere(max(float(cloud.radius), 1e-9))
        for i, (a, b, radius) in enumerate(zip(starts, ends, radii, strict=True)):
            capsule, pose = coal_capsule(a, b, float(radius))
            for row in np.argsort(distances[i])[:3]:
                result = coal.DistanceResult()
                at = coal.Transform3s(np.eye(3), points[row])
                least = min(least, coal.distance(capsule, pose, ball, at, request, result))
    return float(least)


def coal_capsule(a: np.ndarray, b: np.ndarray, radius: float):  # type: ignore[no-untyped-def]
    """coal's capsule along a-b (its axis is its frame's z) and its pose."""
    coal = pytest.importorskip("coal")
    length = float(np.linalg.norm(b - a))
    axis = (b - a) / length if length > 0 else np.array([0.0, 0.0, 1.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, axis)
    x /= np.linalg.norm(x)
    frame = np.column_stack([x, np.cross(axis, x), axis])
    return coal.Capsule(radius, length), coal.Transform3s(frame, 0.5 * (a + b))


@pytest.fixture(scope="module", params=ROBOTS)
def planned(request: pytest.FixtureRequest):  # type: ignore[no-untyped-def]
    scenario = load_scenario(request.param)
    return request.param, scenario, plan(scenario.problem, "gp-wadv")


def test_reaches_every_waypoint(planned) -> None:  # type: ignore[no-untyped-def]
    name, scenario, trajectory = planned
    assert trajectory.status == "reached", (name, trajectory.reason)
    path = scenario.problem.path
    for waypoint in path.points[1:]:
        assert np.linalg.norm(trajectory.tip - waypoint, axis=1).min() <= path.tolerance


def test_positive_clearance_everywhere_by_pinocchio(planned) -> None:  # type: ignore[no-untyped-def]
    """Clearance > 0 at every step and between steps, from Pinocchio's collision placements."""
    name, scenario, trajectory = planned
    spec = scenario.spec.robot
    rail = None if spec.rail is None else [float(v) for v in spec.rail.axis]
    arm = PinocchioArm(spec.type, rail)
    obstacles = scenario.problem.obstacles
    worst = np.inf
    for k in range(trajectory.steps):
        for f in np.linspace(0.0, 1.0, SUBSAMPLES + 1)[:-1]:
            q = (1 - f) * trajectory.q[k] + f * trajectory.q[k + 1]
            t = (1 - f) * trajectory.t[k] + f * trajectory.t[k + 1]
            spheres = obstacles.at(float(t))
            starts, ends, radii = arm.capsules(q)
            clearance = (
                segment_point_distances(starts, ends, spheres.centers)
                - radii[:, None]
                - spheres.radii[None, :]
            )
            worst = min(worst, float(clearance.min(initial=np.inf)))
            if obstacles.shapes:
                worst = min(worst, coal_shape_clearance(starts, ends, radii, obstacles, float(t)))
            if obstacles.clouds:
                worst = min(worst, coal_cloud_clearance(starts, ends, radii, obstacles, float(t)))
    assert worst > 0.0, (name, worst)
    # sidestep's own record agrees with the independent check to the resolution of the samples
    assert trajectory.min_clearance.min() >= worst - 5e-3


def test_no_joint_outside_the_urdf_limits(planned) -> None:  # type: ignore[no-untyped-def]
    """Every recorded joint position within the limits the URDF file states (rail: travel)."""
    name, scenario, trajectory = planned
    spec = scenario.spec.robot
    rail = None if spec.rail is None else [float(v) for v in spec.rail.axis]
    arm = PinocchioArm(spec.type, rail)
    q = trajectory.q
    if rail is not None:
        arm.lower[0], arm.upper[0] = spec.rail.travel
    assert np.all(q >= arm.lower - 1e-12) and np.all(q <= arm.upper + 1e-12), name
    speeds = np.abs(trajectory.qd)
    limits = scenario.problem.chain.velocity_limits
    assert np.all(speeds <= limits * (1 + 1e-12)), name


def test_no_interior_step_exceeds_the_acceleration_limits(planned) -> None:  # type: ignore[no-untyped-def]
    """Issue 10/12: every interior step's finite-difference acceleration within the robot's
    published limits (the start from rest and the stop at the end are reported apart)."""
    from sidestep.planning.metrics import joint_accelerations

    name, scenario, trajectory = planned
    limits = scenario.problem.chain.acceleration_limits
    accel = np.abs(joint_accelerations(trajectory, scenario.problem.path.dt))
    assert np.all(accel <= limits * (1 + 1e-9)), (name, float((accel / limits).max()))


def test_the_summary_reports_the_limits(planned) -> None:  # type: ignore[no-untyped-def]
    from sidestep import summarize

    _, scenario, trajectory = planned
    report = summarize(scenario.problem, trajectory)["joint_limits"]
    assert report["max_violation"] == 0.0
    assert report["steps_scaled"] == int(np.count_nonzero(trajectory.limit_scale < 1))


def pinocchio_names(names: tuple[str, ...]) -> list[str]:
    """sidestep's capsules (`SelfCollision.names`: each one's URDF link) by Pinocchio's names:
    the i-th capsule of a link is ``link_i``."""
    seen: dict[str, int] = {}
    out = []
    for name in names:
        out.append(f"{name}_{seen.get(name, 0)}")
        seen[name] = seen.get(name, 0) + 1
    return out


def coal_self_clearance(arm: PinocchioArm, q: np.ndarray, pairs) -> float:  # type: ignore[no-untyped-def]
    """The least distance of the checked pairs at q: Pinocchio's placements, coal's distances."""
    coal = pytest.importorskip("coal")
    starts, ends, radii = arm.named(q, pinocchio_names(pairs.names))
    least = np.inf
    for a, b in pairs.pairs:
        one, pose_one = coal_capsule(starts[a], ends[a], float(radii[a]))
        two, pose_two = coal_capsule(starts[b], ends[b], float(radii[b]))
        result = coal.DistanceResult()
        distance = coal.distance(one, pose_one, two, pose_two, coal.DistanceRequest(), result)
        least = min(least, float(distance))
    return least


def test_no_self_collision_everywhere_by_pinocchio_and_coal(planned) -> None:  # type: ignore[no-untyped-def]
    """The arm's checked capsule pairs (on by default for these arms) stay apart at every step
    and between steps, by Pinocchio's placements and coal's capsule distances."""
    name, scenario, trajectory = planned
    pairs = scenario.problem.self_collision
    assert pairs is not None and len(pairs.pairs), name
    spec = scenario.spec.robot
    rail = None if spec.rail is None else [float(v) for v in spec.rail.axis]
    arm = PinocchioArm(spec.type, rail)
    worst = np.inf
    for k in range(trajectory.steps):
        for f in np.linspace(0.0, 1.0, SUBSAMPLES + 1)[:-1]:
            q = (1 - f) * trajectory.q[k] + f * trajectory.q[k + 1]
            worst = min(worst, coal_self_clearance(arm, q, pairs))
    assert worst > 0.0, (name, worst)
