"""Every paper scenario, planned with gp-wadv and checked from its trajectory alone.

The checks recompute the arm's geometry from the joint trajectory with independent closed-form
kinematics (not sidestep's kernels) and the obstacles from the scenario numbers of METHOD.md
section 7, so a bug in the planner's own bookkeeping cannot hide a collision.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sidestep import Scenario, builtin_scenarios, load_scenario, plan
from sidestep.control.methods import AvoidanceParams
from sidestep.planning.trajectory import Trajectory
from sidestep.scenario import AvoidanceSpec, _check_avoidance_spec

PAPER = [
    "paper/case1",
    "paper/case2",
    "paper/multiple",
    "paper/dynamic",
    "paper/sliding-two-holes",
    "paper/sliding-two-holes-r100",
]
ROBUSTNESS = ["robustness/fast-obstacle"]
SUBSAMPLES = 8  # check the arm between recorded steps too (q interpolated linearly)


def planar_points(q: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Joint origins and tip of a planar arm with relative angles, shape (n + 1, 3)."""
    angles = np.cumsum(q)
    steps = lengths[:, None] * np.column_stack([np.cos(angles), np.sin(angles), 0 * angles])
    return np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])


def sliding_points(q: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Rail joint, revolute origins and tip of the sliding arm (x-z plane), shape (n + 1, 3)."""
    angles = np.cumsum(q[1:])
    steps = lengths[:, None] * np.column_stack([np.cos(angles), 0 * angles, -np.sin(angles)])
    carriage = np.array([q[0], 0.0, 0.0])
    return np.vstack([np.zeros(3), carriage, carriage + np.cumsum(steps, axis=0)])


def segment_distances(points: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Distance of each segment points[i]-points[i+1] to each centre, shape (n, s)."""
    a, b = points[:-1, None, :], points[1:, None, :]
    ab = b - a
    length_sq = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    t = np.clip(np.sum((centers[None] - a) * ab, axis=-1) / length_sq, 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.linalg.norm(centers[None] - closest, axis=-1)


@pytest.fixture(scope="module", params=PAPER + ROBUSTNESS)
def planned(request: pytest.FixtureRequest) -> tuple[str, object, Trajectory]:
    scenario = load_scenario(request.param)
    return request.param, scenario, plan(scenario.problem, "gp-wadv")


def arm_points(scenario: object, q: np.ndarray) -> np.ndarray:
    robot = scenario.spec.robot  # type: ignore[attr-defined]
    lengths = np.array(robot.link_lengths, dtype=float)
    return planar_points(q, lengths) if robot.type == "planar" else sliding_points(q, lengths)


def test_paper_scenarios_are_built_in() -> None:
    assert set(PAPER + ROBUSTNESS) <= set(builtin_scenarios())


def test_reaches_every_waypoint_in_order(planned: tuple[str, object, Trajectory]) -> None:
    name, scenario, trajectory = planned
    assert trajectory.status == "reached", trajectory.reason
    spec = scenario.spec  # type: ignore[attr-defined]
    dim = 2 if spec.robot.type == "planar" else 3
    tips = np.array([arm_points(scenario, q)[-1, :dim] for q in trajectory.q])
    np.testing.assert_allclose(tips, trajectory.tip, atol=1e-9)
    first_step = 0
    for waypoint in np.array(spec.path.waypoints):
        distance = np.linalg.norm(tips[first_step:] - waypoint, axis=1)
        hits = np.flatnonzero(distance <= spec.path.tolerance)
        assert hits.size, f"{name}: waypoint {waypoint} never reached"
        first_step += int(hits[0])
    assert np.linalg.norm(tips[-1] - np.array(spec.path.waypoints[-1])) <= spec.path.tolerance


def test_positive_clearance_at_every_step_and_between(
    planned: tuple[str, object, Trajectory],
) -> None:
    name, scenario, trajectory = planned
    problem = scenario.problem  # type: ignore[attr-defined]
    radii = np.array([s.radius for s in problem.obstacles.spheres])
    link_radius = scenario.spec.robot.link_radius  # type: ignore[attr-defined]
    worst = np.inf
    for k in range(trajectory.steps):
        for f in np.linspace(0.0, 1.0, SUBSAMPLES, endpoint=False):
            q = (1 - f) * trajectory.q[k] + f * trajectory.q[k + 1]
            t = (1 - f) * trajectory.t[k] + f * trajectory.t[k + 1]
            centers = np.array([s.motion.position(t) for s in problem.obstacles.spheres])
            clearance = segment_distances(arm_points(scenario, q), centers) - radii - link_radius
            worst = min(worst, float(clearance.min()))
    assert worst > 0.0, f"{name}: minimum clearance {worst}"


def test_no_joint_velocity_spikes(planned: tuple[str, object, Trajectory]) -> None:
    name, scenario, trajectory = planned
    problem = scenario.problem  # type: ignore[attr-defined]
    dt = problem.path.dt
    # A joint may not move more than 0.2 rad (or 0.2 link lengths for the rail) in one step, and
    # its velocity may not change by more than that per step.
    reach = float(problem.chain.reach) / problem.chain.n_joints
    scale = np.where(problem.chain.joint_types == 1, reach, 1.0)
    step_motion = np.abs(trajectory.qd) * dt / scale
    assert step_motion.max() < 0.2, name
    assert (np.abs(np.diff(trajectory.qd[:-1], axis=0)) * dt / scale).max() < 0.2, name


def test_dynamic_obstacle_actually_moves() -> None:
    problem = load_scenario("paper/dynamic").problem
    motion = problem.obstacles.spheres[0].motion
    np.testing.assert_allclose(motion.position(0.0)[:2], [4.0, 5.0])
    np.testing.assert_allclose(motion.position(5.0)[:2], [3.5, 5.5])
    np.testing.assert_allclose(motion.position(30.0)[:2], [3.0, 6.0])


@pytest.mark.parametrize(
    ("name", "start"),
    [
        ("paper/case1", (6.3192, 2.6717)),
        ("paper/case2", (0.8550, 0.0944)),
        ("paper/dynamic", (2.4861, 6.3945)),
        ("paper/sliding-two-holes", (30.33, 0.0, 141.52)),
    ],
)
def test_paper_initial_positions(name: str, start: tuple[float, ...]) -> None:
    problem = load_scenario(name).problem
    np.testing.assert_allclose(
        problem.path.points[0], start, atol=1e-2 if len(start) == 3 else 1e-4
    )


def test_pinv_collides_where_the_path_alone_is_unsafe() -> None:
    """Why avoidance is needed: the plain path hits the multiple-obstacle case."""
    trajectory = plan(load_scenario("paper/multiple").problem, "pinv")
    assert trajectory.status == "collision"
    assert trajectory.min_clearance.min() < 0


@pytest.mark.parametrize(
    ("name", "change", "failure"),
    [
        ("robustness/fast-obstacle", {"lookahead_steps": 0.0}, "collision"),
        # without tip deviation the sphere pins the tip, which the safety filter holds off
        # until the plan stalls
        ("robustness/fast-obstacle", {"tip_deviation": False}, "stalled"),
        # without tip deviation and the damper the sphere reaches the tip (with the damper the
        # filter lets the tip give way: reached, at clearance 0.011 instead of 0.10)
        ("paper/dynamic", {"tip_deviation": False, "damper": False}, "collision"),
        # the literal holes: without tip deviation and the damper the path drives the tip into
        # a ring sphere
        ("paper/sliding-two-holes-r100", {"tip_deviation": False, "damper": False}, "collision"),
    ],
)
def test_each_safeguard_is_needed(name: str, change: dict[str, object], failure: str) -> None:
    """Switching one safeguard off turns a reached plan into a failure."""
    problem = load_scenario(name).problem
    ablated = replace(problem, params=replace(problem.params, **change))
    assert plan(problem).status == "reached"
    assert plan(ablated).status == failure


def test_static_obstacle_by_the_goal_never_collides() -> None:
    """Eq 20's pair terms can push one link into its sphere; the velocity damper stops that.

    Case 1 with the circle moved to (3, 3): the goal lies inside its safety zone and the arm must
    squeeze past. Without the damper gp-wadv collided (clearance -0.0008 at step 73); with it the
    plan may stall, but no link ever touches the sphere.
    """
    data = load_scenario("paper/case1").spec.model_dump()
    data["obstacles"] = [{"center": [3.0, 3.0], "radius": 1.0}]
    problem = Scenario.from_dict(data).problem
    trajectory = plan(problem)
    assert trajectory.status != "collision"
    assert trajectory.min_clearance.min() > 0
    undamped = replace(problem, params=replace(problem.params, damper=False))
    assert plan(undamped).status == "collision"


def test_avoidance_spec_mirrors_avoidance_params() -> None:
    """The file's ``avoidance:`` block builds `AvoidanceParams` field by field, and a spec whose
    fields or defaults drift from the dataclass's is refused (checked on import)."""
    spec = AvoidanceSpec(
        safety_radius=1.5, full_priority_radius=1.0, escape_speed=0.5, joint_weights=[1.0, 2.0]
    )
    assert spec.params() == AvoidanceParams(1.5, 1.0, 0.5, joint_weights=(1.0, 2.0))
    assert AvoidanceSpec(
        safety_radius=1.5, full_priority_radius=1.0, escape_speed=0.5
    ).params() == (AvoidanceParams(1.5, 1.0, 0.5))

    class Drifted(AvoidanceSpec):
        damping: float = 0.5

    class Extended(AvoidanceSpec):
        unknown_switch: bool = True

    with pytest.raises(TypeError, match=r"Drifted\.damping's default"):
        _check_avoidance_spec(Drifted)
    with pytest.raises(TypeError, match="Extended's fields"):
        _check_avoidance_spec(Extended)
