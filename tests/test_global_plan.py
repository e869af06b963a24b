"""The global planner (method ``global``): its plans re-checked independently, its refusals."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from sidestep import Controller, Scenario, load_scenario, plan, summarize
from sidestep.cli import main
from sidestep.control.methods import get_method
from sidestep.planning.global_kernels import solve_tip_pose
from sidestep.planning.global_plan import PROVABLY_INFEASIBLE, joint_speeds, plan_global_relaxed
from sidestep.planning.path import TipPath
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import (
    clearances,
    first_collision_between,
    levers,
    nearby_spheres,
    sweep_step,
)
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.kinematics import joint_poses
from sidestep.scenario import read_document

#: States checked inside every step of a plan, besides the sweep.
SUB_STEPS = 20


def _check_plan(problem: Problem, trajectory: Trajectory) -> None:
    """A reached global plan, checked with what the planner did not use to make it: dense
    clearances inside every step and the public sweep, the tip against the path (on each
    nominal point where the plan keeps the nominal schedule), the joint position, speed and
    acceleration limits."""
    assert trajectory.status == "reached", trajectory.reason
    chain, path = problem.chain, problem.path
    dt = path.dt
    points, _ = path.nominal_points()
    np.testing.assert_allclose(trajectory.t, np.arange(len(trajectory.t)) * dt)
    np.testing.assert_allclose(trajectory.q[0], problem.q0)
    if np.all(trajectory.limit_scale == 1.0):  # the nominal schedule: one row per path point
        assert len(trajectory.t) == len(points)
        # the tip, from an FK pass of its own, on each nominal point within the path's tolerance
        for q, point in zip(trajectory.q, points, strict=True):
            _, origins, _ = joint_poses(chain.arrays(), q)
            assert np.linalg.norm(origins[-1, chain.position_rows] - point) <= path.tolerance
    else:  # slowed for the acceleration limits: more rows, the tip still on the path
        assert len(trajectory.t) > len(points)
        assert set(trajectory.limit_kind) == {"", "acceleration"}
    _, origins, _ = joint_poses(chain.arrays(), trajectory.q[-1])
    assert np.linalg.norm(origins[-1, chain.position_rows] - points[-1]) <= path.tolerance
    assert path.deviation(trajectory.tip).max() <= path.tolerance
    if path.has_orientation and np.all(trajectory.limit_scale == 1.0):
        turns = Rotation.from_matrix(trajectory.tip_rotation).inv() * Rotation.from_matrix(
            path.nominal_rotations()
        )
        assert turns.magnitude().max() <= path.angular_tolerance
    # limits: positions, each joint's speed over every step, its acceleration at every interior
    # step (finite differences of the rows, as the summary measures it)
    assert np.all(trajectory.q >= chain.lower - 1e-12)
    assert np.all(trajectory.q <= chain.upper + 1e-12)
    speeds = np.abs(np.diff(trajectory.q, axis=0)) / dt
    assert np.all(speeds <= joint_speeds(problem) * (1 + 1e-9))
    np.testing.assert_allclose(trajectory.q[:-1] + trajectory.qd[:-1] * dt, trajectory.q[1:])
    accelerations = np.abs(np.diff(trajectory.q, n=2, axis=0)) / dt**2
    assert np.all(accelerations <= chain.acceleration_limits * (1 + 1e-9))
    _check_clear(problem, trajectory)


def _check_clear(problem: Problem, trajectory: Trajectory) -> None:
    """Dense clearances inside every step of a plan, and the public sweep."""
    chain, obstacles = problem.chain, problem.obstacles
    if not len(obstacles):
        return
    for k in range(len(trajectory.t) - 1):
        q0, q1 = trajectory.q[k], trajectory.q[k + 1]
        t0, t1 = trajectory.t[k], trajectory.t[k + 1]
        for f in np.linspace(0.0, 1.0, SUB_STEPS + 1):
            state = (1 - f) * q0 + f * q1
            assert clearances(chain, state, obstacles, (1 - f) * t0 + f * t1).min() > 0
        c0 = float(clearances(chain, q0, obstacles, t0).min())
        assert first_collision_between(chain, obstacles, q0, q1, t0, t1, c0) is None


@pytest.mark.parametrize("name", ["paper/case1", "paper/case2", "robots/panda-moving-sphere"])
def test_a_plan_is_collision_free_on_the_path_within_the_limits(name: str) -> None:
    problem = load_scenario(name).problem
    _check_plan(problem, plan(problem, "global"))


def _sharp_corner(**changes: Any) -> dict[str, Any]:
    """The Panda's flange along two sides of a square at 0.5 m/s, turning 90 degrees at the
    corner: at the nominal schedule the tip's velocity turns within one 10 ms step (about 70
    m/s^2), far beyond what Franka's joint acceleration limits allow."""
    data = load_scenario("robots/panda-spheres").spec.model_dump(exclude_none=True)
    data["name"] = "panda-corner"
    data["path"].update(
        waypoints=[[0.45, 0.0, 0.45], [0.45, 0.0, 0.30]], step=0.005, speed=0.5, tolerance=0.002
    )
    data["obstacles"] = [{"center": [0.2, 0.3, 0.8], "radius": 0.05}]
    data.update(changes)
    return data


def test_a_sharp_corner_is_slowed_to_the_acceleration_limits() -> None:
    problem = Scenario.from_dict(_sharp_corner()).problem
    trajectory = plan(problem, "global")
    _check_plan(problem, trajectory)  # every interior step within the acceleration limits
    # it was slowed where the limits asked for it, and says so
    slowed = np.flatnonzero(trajectory.limit_scale < 1.0)
    assert len(slowed) and all(trajectory.limit_kind[k] == "acceleration" for k in slowed)
    assert np.all(trajectory.limiting_joint[slowed] >= 0)
    assert "slowed on" in trajectory.reason
    assert summarize(problem, trajectory)["max_interior_accel_ratio"] <= 1 + 1e-9


def test_a_plan_longer_than_max_steps_is_a_step_limit() -> None:
    problem = load_scenario("paper/case1").problem
    nominal = len(problem.path.nominal_points()[0]) - 1
    short = dataclasses.replace(problem, max_steps=nominal - 5)
    trajectory = plan(short, "global")
    assert trajectory.status == "step_limit"
    assert trajectory.reason == f"step limit of {nominal - 5} reached"
    assert trajectory.steps == nominal - 5 and trajectory.waypoints_reached == 0
    assert plan(dataclasses.replace(problem, max_steps=nominal), "global").reached
    # the Panda's corner slowed: within the nominal steps, not within the slowed ones
    corner = Scenario.from_dict(_sharp_corner()).problem
    steps = plan(corner, "global").steps
    nominal = len(corner.path.nominal_points()[0]) - 1
    assert steps > nominal
    cut = plan(dataclasses.replace(corner, max_steps=steps - 1), "global")
    assert cut.status == "step_limit" and cut.steps == steps - 1


def test_a_full_pose_path_is_planned_with_the_orientation() -> None:
    data = read_document("robots/panda-rail-pose")[0]
    data["obstacles"] = [{"center": [1.5, 0.8, 0.8], "radius": 0.05}]  # out of the way
    problem = Scenario.from_dict(data).problem
    assert problem.chain.task_dim == 6
    _check_plan(problem, plan(problem, "global"))


def test_the_rail_pose_scenario_is_planned_past_its_sphere() -> None:
    """robots/panda-rail-pose with its sphere (not found before the search carried each
    sample's motion: its samples died at path point 361 of 630, where the forearm passes the
    sphere)."""
    problem = load_scenario("robots/panda-rail-pose").problem
    _check_plan(problem, plan(problem, "global"))


@pytest.mark.parametrize("name", ["paper/dynamic", "robustness/fast-obstacle"])
def test_the_relaxed_label_lets_the_tip_leave_the_path_inside_a_zone(name: str) -> None:
    """Strictly infeasible (the tip's own path crosses the sphere at its nominal time), feasible
    relaxed: the tip off the path only inside a safety zone, and there no farther than the
    zone's edge straight out from the sphere's centre."""
    problem = load_scenario(name).problem
    assert plan(problem, "global").reason.startswith(PROVABLY_INFEASIBLE)
    trajectory = plan_global_relaxed(problem)
    assert trajectory.status == "reached", trajectory.reason
    assert trajectory.method == "global-relaxed"
    _check_clear(problem, trajectory)
    path = problem.path
    points, _ = path.nominal_points()
    assert len(trajectory.t) == len(points)  # the planar arm has no acceleration limits
    rows = problem.chain.position_rows
    for tip, point, t in zip(trajectory.tip, points, trajectory.t, strict=True):
        off = np.linalg.norm(tip - point)
        if off <= path.tolerance:
            continue
        spheres = problem.obstacles.at(float(t))
        centre_distance = np.linalg.norm(spheres.centers[:, rows] - point, axis=1)
        room = spheres.safety_radii - centre_distance
        assert off <= room.max() + path.tolerance
    assert path.deviation(trajectory.tip).max() > 10 * path.tolerance  # it did leave the path


def test_a_strictly_feasible_task_is_feasible_relaxed_with_the_same_plan() -> None:
    problem = load_scenario("paper/case1").problem
    np.testing.assert_array_equal(plan_global_relaxed(problem).q, plan(problem, "global").q)


def test_nominal_orientations_turn_no_faster_than_the_angular_speed() -> None:
    path = load_scenario("robots/panda-rail-pose").problem.path
    rotations = Rotation.from_matrix(path.nominal_rotations())
    turns = (rotations[:-1].inv() * rotations[1:]).magnitude()
    assert turns.max() <= path.angular_speed * path.dt * (1 + 1e-9)
    np.testing.assert_allclose(rotations[-1].as_matrix(), path.rotations[-1], atol=1e-12)
    assert len(rotations) == len(path.nominal_points()[0])


def test_a_plan_is_the_same_every_time() -> None:
    problem = load_scenario("paper/case2").problem
    first, second = plan(problem, "global"), plan(problem, "global")
    np.testing.assert_array_equal(first.q, second.q)


def _wall(arm: str) -> dict[str, Any]:
    """A scenario with a wall of touching spheres across the tip's path: no posture gets the tip
    through."""
    if arm == "planar":
        data = load_scenario("paper/case1").spec.model_dump(exclude_none=True)
        # case 1's tip runs from (6.32, 2.67) to (2.2, 4); the wall stands across it at x = 4
        centers = [(4.0, y) for y in np.arange(2.0, 6.01, 0.5)]
        radius = 0.3
    else:
        data = load_scenario("robots/panda-spheres").spec.model_dump(exclude_none=True)
        # the flange runs along y from (0.45, -0.3, 0.45) to (0.45, 0.3, 0.45): a wall at y = 0.15
        grid = np.arange(0.3, 0.56, 0.05)
        centers = [(x, 0.15, z) for x in grid for z in grid]
        radius = 0.04
    data["name"] = f"{arm}-wall"
    data["obstacles"] = [{"center": [float(c) for c in p], "radius": radius} for p in centers]
    return data


@pytest.mark.parametrize("arm", ["planar", "panda"])
def test_a_wall_across_the_path_is_labelled_infeasible(arm: str) -> None:
    problem = Scenario.from_dict(_wall(arm)).problem
    trajectory = plan(problem, "global")
    assert trajectory.status == "no_plan"
    assert trajectory.reason.startswith(PROVABLY_INFEASIBLE), trajectory.reason
    assert "no chain at this resolution" in trajectory.reason
    # what it does return, the chain as far as the graph goes, is clear and short of the wall
    assert trajectory.min_clearance.min() > 0
    assert trajectory.waypoints_reached < problem.path.n_waypoints


def test_more_samples_are_a_finer_resolution() -> None:
    problem = load_scenario("paper/multiple").problem
    for samples in (16, 32):
        finer = dataclasses.replace(
            problem, params=dataclasses.replace(problem.params, global_samples=samples)
        )
        trajectory = plan(finer, "global")
        assert f"{samples} samples per layer" in trajectory.reason
        if trajectory.reached:
            _check_plan(finer, trajectory)
        else:
            assert trajectory.status == "no_plan"


def test_samples_per_layer_are_read_from_the_scenario() -> None:
    data = load_scenario("paper/case1").spec.model_dump()
    data["avoidance"]["global_samples"] = 3
    assert Scenario.from_dict(data).problem.params.global_samples == 3
    data["avoidance"]["global_samples"] = 0
    with pytest.raises(Exception, match="global_samples"):
        Scenario.from_dict(data)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=2, max_size=5, unique=True),
    st.floats(0.05, 2.0),
)
@example(corners=[(0.0, 0.0), (0.0, 7.328148480489701e-211)], step=1.0)
@example(
    corners=[(0.0, 0.0), (0.0, 5.94476065362965e-187), (0.0, 1.8360400730718255e-249)], step=1.0
)
def test_nominal_points_are_one_step_apart_along_the_path(
    corners: list[tuple[int, int]], step: float
) -> None:
    path = TipPath(np.array(corners) / 1000.0, step, 1.0, 1e-3)
    points, targets = path.nominal_points()
    np.testing.assert_array_equal(points[0], path.points[0])
    # a segment whose length underflows to 0 (corners 1e-213 apart, found by hypothesis) is skipped
    # as a zero-length one: its waypoint is the previous point to within that
    np.testing.assert_allclose(points[-1], path.points[-1], atol=1e-12)
    assert np.all(np.linalg.norm(np.diff(points, axis=0), axis=1) <= step * (1 + 1e-9))
    assert path.deviation(points).max() <= 1e-9
    # a zero-length segment has no point of its own (the global planner finds a waypoint's point
    # as the last one pursuing it or an earlier one), so the last point pursues the last
    # waypoint of positive length
    lengths = path.segment_lengths()
    last = max((i + 1 for i, length in enumerate(lengths) if length > 0), default=1)
    assert np.all(np.diff(targets) >= 0) and targets[-1] == last
    for k in range(1, path.n_waypoints + 1):  # every waypoint is a point, and ends its segment
        assert np.min(np.linalg.norm(points - path.points[k], axis=1)) <= 1e-9
    # no more points than a step at a time needs
    lengths = path.segment_lengths()
    expected = sum(max(1, int(np.ceil(length / step - 1e-9))) for length in lengths if length > 0)
    assert len(points) == 1 + expected


def test_inverse_kinematics_puts_the_tip_on_the_target() -> None:
    problem = load_scenario("robots/panda-spheres").problem
    chain = problem.chain
    rng = np.random.default_rng(4)
    scales = np.ones(chain.n_joints)
    for _ in range(20):
        q = problem.q0 + rng.normal(0, 0.05, chain.n_joints)
        target = np.array([0.45, 0.0, 0.45]) + rng.normal(0, 0.02, 3)
        ok = solve_tip_pose(
            chain.arrays(),
            target,
            np.eye(3),  # not read: a position task
            q,
            scales,
            (chain.lower, chain.upper),
            (1e-6, 1e-6),
            (1e-3, 0.1, 1.0),
            50,
        )
        _, origins, _ = joint_poses(chain.arrays(), q)
        assert ok and np.linalg.norm(origins[-1] - target) <= 1e-6
        assert np.all((q >= chain.lower) & (q <= chain.upper))


def test_the_broad_phase_keeps_every_sphere_that_can_touch() -> None:
    """The sweep against `nearby_spheres` finds what the sweep against every sphere finds."""
    problem = load_scenario("paper/sliding-two-holes").problem
    chain, obstacles = problem.chain, problem.obstacles
    offsets, reach = levers(chain)
    motions, radii = obstacles.motion_arrays(), obstacles.at(0.0).radii
    rng = np.random.default_rng(7)
    kept = []
    for _ in range(60):
        q0 = problem.q0 + rng.normal(0, 0.05, chain.n_joints) * np.where(
            chain.joint_types == 1, 40.0, 1.0
        )
        c0 = float(clearances(chain, q0, obstacles, 0.0).min())
        if c0 <= 0:
            continue
        q1 = q0 + rng.normal(0, 0.1, chain.n_joints)
        full = sweep_step(chain.arrays(), offsets, reach, motions, radii, q0, q1, 0.0, 1.0, c0)
        near, near_radii, near_c0 = nearby_spheres(
            chain.arrays(), offsets, reach, motions, radii, q0, q1, 0.0, 1.0
        )
        kept.append(len(near_radii))
        if not len(near_radii):
            assert np.isnan(full[1])
            continue
        assert near_c0 >= c0
        culled = sweep_step(chain.arrays(), offsets, reach, near, near_radii, q0, q1, 0, 1, near_c0)
        assert np.isnan(full[1]) == np.isnan(culled[1])
    assert min(kept) < len(radii)  # it does cull


def test_the_method_is_registered_as_a_whole_path_planner() -> None:
    method = get_method("global")
    assert method.plans_whole_path and not method.is_peer and method.configure is None
    chain = load_scenario("paper/case1").problem.chain
    with pytest.raises(ValueError, match="plans the whole path at once"):
        Controller(chain, load_scenario("paper/case1").problem.params, "global")


def test_the_command_line_plans_with_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["run", "paper/case1", "--method", "global", "-o", str(out), "--no-figures"]) == 0
    assert "reached (global)" in capsys.readouterr().out
    wall = tmp_path / "wall.yaml"
    wall.write_text(yaml.safe_dump(_wall("planar")))
    assert main(["run", str(wall), "--method", "global", "-o", str(out), "--no-figures"]) == 1
    assert "no_plan (global)" in capsys.readouterr().out
