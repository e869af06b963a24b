"""Joint limits (null-space push, step scaling, the summary's report) and the full-pose task."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sidestep import AvoidanceParams, Controller, Obstacles, Problem, Scenario, plan, summarize
from sidestep.control.law import POSITION_LIMIT, VELOCITY_LIMIT, limit_step
from sidestep.errors import ScenarioError
from sidestep.planning.path import TipPath
from sidestep.planning.problem import tip_pose
from sidestep.robots import POSE_ROWS, Chain, panda, planar
from sidestep.robots.kinematics import joint_frames, tip_jacobian

PARAMS = AvoidanceParams(0.5, 0.2, 0.5)


def limited_planar(n: int, lower: list[float], upper: list[float], speed: float = 10.0) -> Chain:
    base = planar([1.0] * n)
    return Chain(
        name="limited",
        joint_types=base.joint_types,
        joint_axes=base.joint_axes,
        T_parent_joint=base.T_parent_joint,
        T_last_tip=base.T_last_tip,
        link_radii=base.link_radii,
        task_rows=base.task_rows,
        joint_names=base.joint_names,
        lower=np.array(lower),
        upper=np.array(upper),
        velocity_limits=np.full(n, speed),
    )


def test_limit_step_scales_to_the_speed_limit() -> None:
    chain = limited_planar(3, [-3.0] * 3, [3.0] * 3, speed=0.5)
    scale, joint, kind = limit_step(chain.arrays(), np.zeros(3), np.array([0.1, -2.0, 1.0]), 0.0)
    assert kind == VELOCITY_LIMIT and joint == 1
    assert scale == pytest.approx(0.25)


def test_limit_step_stops_exactly_at_a_position_limit() -> None:
    chain = limited_planar(3, [-1.0] * 3, [1.0, 1.0, 0.3])
    q = np.array([0.0, 0.0, 0.2])
    qd = np.array([0.0, 0.5, 2.0])
    scale, joint, kind = limit_step(chain.arrays(), q, qd, 0.1)
    assert kind == POSITION_LIMIT and joint == 2
    np.testing.assert_allclose(q[2] + scale * qd[2] * 0.1, 0.3)
    assert limit_step(chain.arrays(), q, 0.1 * qd, 0.1) == (1.0, -1, 0)


def test_a_joint_near_its_limit_is_pushed_off_through_the_null_space() -> None:
    """Panda with joint 4 inside its limit band and no commanded motion: joint 4 moves away from
    the limit and the tip does not move (the push lies in the null space)."""
    chain = panda()
    q = np.array([0.0, -0.3, 0.0, -0.12, 0.0, 1.5, 0.7])  # joint 4: upper limit -0.0698
    # from rest the acceleration limits would clip the push joint by joint, off the null space
    free = AvoidanceParams(0.2, 0.1, 0.1, acceleration_limits=False)
    controller = Controller(chain, free, period=0.02)
    qd = controller.velocity(q, np.zeros(3), np.empty((0, 4)))
    assert qd[3] < -1e-3  # away from the upper limit
    arrays = chain.arrays()
    J = tip_jacobian(arrays, *joint_frames(arrays, q))
    np.testing.assert_allclose(J @ qd, 0.0, atol=1e-9)
    literal = Controller(chain, AvoidanceParams(0.2, 0.1, 0.1), "paper-literal", period=0.02)
    assert np.allclose(literal.velocity(q, np.zeros(3), np.empty((0, 4))), 0.0)


def _problem(chain: Chain, q0: list[float], waypoint: list[float]) -> Problem:
    return Problem.create(
        "limits", chain, np.array(q0), np.array([waypoint]), 0.02, Obstacles(()), PARAMS,
        max_steps=2000, stall_steps=100,
    )  # fmt: skip


def test_redundancy_keeps_a_limited_joint_inside_and_still_reaches() -> None:
    """Planar 4R whose plain pseudo-inverse motion would take joint 1 past 0.35 rad: the null
    space holds it back and the tip still arrives."""
    free = _problem(planar([1.0] * 4), [0.1, 0.4, 0.4, 0.4], [0.0, 3.0])
    unlimited = plan(free, "gp-wadv")
    assert unlimited.reached and unlimited.q[:, 0].max() > 0.45
    chain = limited_planar(4, [-3.0] * 4, [0.35, 3.0, 3.0, 3.0])
    trajectory = plan(_problem(chain, [0.1, 0.4, 0.4, 0.4], [0.0, 3.0]), "gp-wadv")
    assert trajectory.reached, trajectory.reason
    assert trajectory.q[:, 0].max() <= 0.35 + 1e-12


def test_a_limit_the_null_space_cannot_avoid_is_reported_not_crossed() -> None:
    """A 2R arm has no null space: its path needs joint 1 past its limit, so the step is scaled,
    the plan stalls at the limit, and the summary names the joint."""
    chain = limited_planar(2, [-3.0, -3.0], [0.3, 3.0])
    trajectory = plan(_problem(chain, [0.0, 0.5], [0.2, 1.9]), "gp-wadv")
    assert trajectory.status == "stalled"
    assert trajectory.q[:, 0].max() <= 0.3 + 1e-12
    report = summarize(_problem(chain, [0.0, 0.5], [0.2, 1.9]), trajectory)["joint_limits"]
    assert report["steps_scaled"] > 0 and report["max_violation"] == 0.0
    assert {"joint": "joint1", "limit": "position"}.items() <= report["events"][0].items()


# --- full pose -------------------------------------------------------------------------------


def test_orientation_is_slerped_along_the_segment() -> None:
    a, b = Rotation.identity(), Rotation.from_euler("z", 1.0)
    path = TipPath(
        np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), 0.1, 1.0, 1e-3,
        np.stack([a.as_matrix(), b.as_matrix()]), angular_speed=10.0,
    )  # fmt: skip
    halfway = path.orientation_at(np.array([0.4, 0.0, 0.0]), 1)  # aims at 0.5
    np.testing.assert_allclose(halfway, Rotation.from_euler("z", 0.5).as_matrix(), atol=1e-12)
    omega = path.angular_command(np.array([0.4, 0.0, 0.0]), np.eye(3), 1)
    np.testing.assert_allclose(omega, [0.0, 0.0, 0.5 / path.dt])
    slow = TipPath(path.points, 0.1, 1.0, 1e-3, path.rotations, angular_speed=0.2)
    assert np.linalg.norm(slow.angular_command(np.array([0.4, 0, 0]), np.eye(3), 1)) == 0.2
    assert not path.at_waypoint(np.array([1.0, 0.0, 0.0]), np.eye(3), 1)
    assert path.at_waypoint(np.array([1.0, 0.0, 0.0]), b.as_matrix(), 1)


def test_a_pose_problem_plans_the_full_pose() -> None:
    chain = panda()
    q0 = np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])
    target = Rotation.from_euler("xyz", [np.pi, 0.0, 0.2]).as_matrix()
    problem = Problem.create(
        "pose", chain, q0, np.array([[0.4, 0.1, 0.5]]), 0.002, Obstacles(()),
        AvoidanceParams(0.2, 0.1, 0.1), speed=0.1, tolerance=0.002,
        orientations=target[None], angular_tolerance=0.005,
    )  # fmt: skip
    assert tuple(problem.chain.task_rows) == POSE_ROWS
    trajectory = plan(problem)
    assert trajectory.reached, trajectory.reason
    final = trajectory.tip_rotation[-1]
    assert Rotation.from_matrix(final @ target.T).magnitude() <= 0.005


SPEC = {
    "name": "pose",
    "robot": {"type": "panda"},
    "q0": [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398],
    "path": {"waypoints": [], "step": 0.002},
    "avoidance": {"safety_radius": 0.2, "full_priority_radius": 0.1, "escape_speed": 0.1},
}


@pytest.mark.parametrize(
    ("waypoints", "field", "reason"),
    [
        (
            [[0.4, 0.1, 0.5], {"position": [0.4, 0.0, 0.5], "rpy": [3.1, 0.0, 0.0]}],
            "path.waypoints[1]",
            "every waypoint or for none",
        ),
        (
            [{"position": [0.4, 0.0, 0.5], "quaternion": [0.0, 0.0, 0.0, 0.0]}],
            "path.waypoints[0]",
            "non-zero",
        ),
        (
            [{"position": [0.4, 0.0, 0.5], "rpy": [3.1, 0, 0], "quaternion": [1.0, 0, 0, 0]}],
            "path.waypoints[0]",
            "exactly one of quaternion and rpy",
        ),
        ([{"position": [0.4, 0.0], "rpy": [3.1, 0, 0]}], "path.waypoints[0].position", "3"),
    ],
)
def test_bad_orientations_name_the_waypoint(
    waypoints: list[object], field: str, reason: str
) -> None:
    data = SPEC | {"path": SPEC["path"] | {"waypoints": waypoints}}  # type: ignore[operator]
    with pytest.raises(ScenarioError) as error:
        Scenario.from_dict(data)
    assert error.value.field == field and reason in error.value.reason


def test_a_planar_arm_cannot_take_an_orientation() -> None:
    data = SPEC | {
        "robot": {"type": "planar", "link_lengths": [1.0, 1.0, 1.0]},
        "q0": [0.1, 0.1, 0.1],
        "path": {"waypoints": [{"position": [1.0, 1.0], "rpy": [0, 0, 1]}], "step": 0.1},
    }
    with pytest.raises(ScenarioError, match="3-D robot"):
        Scenario.from_dict(data)


def test_q0_outside_the_limits_is_bad_input() -> None:
    data = SPEC | {"q0": [0.0, -0.785398, 0.0, 0.5, 0.0, 1.570796, 0.785398]}
    data["path"] = SPEC["path"] | {"waypoints": [[0.4, 0.1, 0.5]]}  # type: ignore[operator]
    with pytest.raises(ScenarioError) as error:
        Scenario.from_dict(data)
    assert error.value.field == "q0[3]" and "panda_joint4" in error.value.reason


def test_turning_in_place_is_progress_not_a_stall() -> None:
    """A waypoint 1 cm away but 1.5 rad round: the tip turns for longer than stall_steps steps
    after its position has arrived; the plan must not call that a stall."""
    chain = panda()
    q0 = np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])
    tip, R_start = tip_pose(chain, q0)
    target = Rotation.from_euler("z", 1.5).as_matrix() @ R_start
    problem = Problem.create(
        "turn", chain, q0, (tip + np.array([0.01, 0.0, 0.0]))[None], 0.002, Obstacles(()),
        AvoidanceParams(0.2, 0.1, 0.1), speed=0.1, tolerance=0.002,
        orientations=target[None], angular_speed=0.3, stall_steps=200,
    )  # fmt: skip
    trajectory = plan(problem)
    assert trajectory.reached, trajectory.reason
    assert trajectory.steps > 200  # longer than the stall window: turning counted as progress


def test_a_joint_the_task_nearly_locks_is_not_pushed_into_a_limit_cycle() -> None:
    """Fresh seed 2's panda-cluttered-0003: joint 1 sits in its limit band where the position
    task nearly locks it (its row of P almost 0). The push off the limit, damped at 0.05, drove
    a self-motion of up to 10 times its speed whose direction turned with P: joints 2 and 3
    alternated at their acceleration limits for 257 steps in a row. Damped at
    `LIMIT_PUSH_DAMPING` the velocity does not reverse three times in a row anywhere."""
    from pathlib import Path

    from sidestep.planning.metrics import chatter_report
    from sidestep.scenario import load_scenario

    scenario = Path(__file__).parent / "data" / "panda-cluttered-seed2-0003.yaml"
    trajectory = plan(load_scenario(scenario).problem)
    chatter, _ = chatter_report(trajectory)
    assert chatter < 3


def test_a_joint_the_path_needs_near_its_limit_may_go_there() -> None:
    """Held-out seed 6's panda-cluttered-0048: the path turns the base to within 0.02 rad of
    panda_joint1's limit (no sphere within 0.15 m there). With the limit damper stopping a joint
    `DAMPER_MARGIN` of its band short of the limit (0.029 rad), the arm stopped 7 mm short of
    waypoint 2 and stalled; stopping `LIMIT_MARGIN` short, it reaches, never past a limit."""
    from pathlib import Path

    from sidestep.control.law import DAMPER_MARGIN, LIMIT_MARGIN
    from sidestep.scenario import load_scenario

    scenario = Path(__file__).parent / "data" / "panda-cluttered-seed6-0048.yaml"
    problem = load_scenario(scenario).problem
    trajectory = plan(problem)
    assert trajectory.reached and not trajectory.restart, trajectory.reason
    chain = problem.chain
    band = problem.params.limit_band * (chain.upper - chain.lower)
    closest = np.min(np.minimum(trajectory.q - chain.lower, chain.upper - trajectory.q), axis=0)
    assert np.all(closest >= 0.0)
    assert closest[0] < DAMPER_MARGIN * band[0]  # where the old stop held it
    assert closest[0] >= LIMIT_MARGIN * band[0] * (1 - 1e-6) - 1e-12
