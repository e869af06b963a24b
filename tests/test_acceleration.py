"""The robot's acceleration limits in the safety filter (issues 10 and 12): a path with a sharp
corner, which the unbounded law takes as a velocity step, keeps every joint within its limit."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sidestep.control.law import braking_speed, initial_law_state
from sidestep.control.methods import AvoidanceParams, Controller
from sidestep.planning.metrics import joint_accelerations
from sidestep.planning.planner import plan
from sidestep.robots.models import panda
from sidestep.scenario import Scenario, load_scenario

DATA = Path(__file__).parent / "data"

CORNER = {
    "name": "panda-corner",
    "robot": {"type": "panda"},
    "q0": [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398],
    "path": {
        # a right-angle corner at full speed: the command turns 90 degrees in one step
        "waypoints": [[0.45, -0.15, 0.45], [0.45, -0.15, 0.30]],
        "step": 0.004,
        "speed": 0.2,
        "tolerance": 0.002,
    },
    "obstacles": [],
    "avoidance": {"safety_radius": 0.1, "full_priority_radius": 0.05, "escape_speed": 0.1},
    "max_steps": 2000,
}


def _corner_plan(bounded: bool):  # type: ignore[no-untyped-def]
    problem = Scenario.from_dict(CORNER, "corner").problem
    problem = replace(problem, params=replace(problem.params, acceleration_limits=bounded))
    return problem, plan(problem)


@pytest.mark.parametrize("bounded", [True, False])
def test_a_sharp_corner_within_the_acceleration_limits(bounded: bool) -> None:
    problem, trajectory = _corner_plan(bounded)
    assert trajectory.status == "reached", trajectory.reason
    ratio = np.abs(joint_accelerations(trajectory, problem.path.dt)).max(axis=0)
    ratio /= problem.chain.acceleration_limits
    if bounded:
        assert ratio.max() <= 1 + 1e-9
        assert "acceleration" in trajectory.limit_kind  # the bound did act
    else:
        assert ratio.max() > 1.5  # the same corner without the bound: the check can fail


def test_the_controller_ramps_from_rest_and_remembers_its_last_velocity() -> None:
    chain = panda()
    params = AvoidanceParams(0.1, 0.05, 0.1)
    period = 0.01
    controller = Controller(chain, params, period=period)
    q = np.array(CORNER["q0"])
    xd = np.array([0.0, 0.5, 0.0])  # far faster than one period's acceleration allows
    no_spheres = controller.spheres(np.empty((0, 4)))
    step = chain.acceleration_limits * period
    previous = np.zeros(chain.n_joints)
    for _ in range(5):
        qd = controller.evaluate(q, xd, no_spheres).qd
        assert np.all(np.abs(qd - previous) <= step * (1 + 1e-9))
        previous = qd
        q = q + qd * period
    assert np.abs(previous).max() > step.max()  # it did speed up, over several periods
    controller.reset()
    first = controller.evaluate(q, xd, no_spheres).qd
    assert np.all(np.abs(first) <= step * (1 + 1e-9))  # from rest again


def test_the_law_state_starts_at_rest() -> None:
    state = initial_law_state(7)
    assert state.shape == (11,)
    assert np.all(np.isnan(state[:3])) and np.all(state[3:] == 0.0)


def test_slowing_for_the_discrete_damper_keeps_the_acceleration_limits() -> None:
    """A sphere crossing the forearm at up to 0.3 m/s: the step slowed for the damper's one-period
    check stays within each joint's acceleration of the last (it once stopped the arm dead in one
    period, at up to 3.0 times Franka's limits), and the plan still reaches."""
    problem = load_scenario(DATA / "panda-elbow-crossing-0040.yaml").problem  # suite seed 0
    trajectory = plan(problem)
    assert trajectory.status == "reached", trajectory.reason
    ratio = np.abs(joint_accelerations(trajectory, problem.path.dt)) / np.array(
        problem.chain.acceleration_limits
    )
    assert ratio.max() <= 1 + 1e-9


def test_a_joint_brakes_in_time_for_its_position_limit() -> None:
    """A sphere crossing the elbow drives panda_joint2 toward its lower limit: the joint slows
    early enough to stop there within its acceleration limit (before the braking bound, the
    position limit's last cycle took 1.07 times the limit), and the plan still reaches."""
    problem = load_scenario(DATA / "panda-elbow-crossing-seed6-0005.yaml").problem
    trajectory = plan(problem)
    assert trajectory.status == "reached", trajectory.reason
    ratio = np.abs(joint_accelerations(trajectory, problem.path.dt)) / np.array(
        problem.chain.acceleration_limits
    )
    assert ratio.max() <= 1 + 1e-9
    assert np.all(trajectory.q >= problem.chain.lower - 1e-12)
    assert np.all(trajectory.q <= problem.chain.upper + 1e-12)


@settings(max_examples=300, deadline=None)
@given(
    distance=st.floats(0.0, 3.0),
    acceleration=st.floats(0.5, 50.0),
    period=st.floats(0.001, 0.2),
)
def test_the_braking_speed_stops_short_of_the_limit(
    distance: float, acceleration: float, period: float
) -> None:
    """One cycle at the braking speed, then slowing by acceleration * period a cycle to rest,
    covers no more than the distance; the bound is the largest v with v T + v^2 / (2 a) = d (so
    it is not trivially 0), never above the position limit's d / T, and consistent from cycle
    to cycle: one cycle at v later, the bound is still within one acceleration step of v, so an
    arm that keeps it can keep it (the joint box never has to choose between the two)."""
    speed = braking_speed(distance, acceleration, period)
    covered, v = 0.0, speed
    while v > 0.0:
        covered += v * period
        v -= acceleration * period
    assert covered <= distance * (1 + 1e-9) + 1e-15
    assert speed * period + speed**2 / (2 * acceleration) == pytest.approx(
        distance, rel=1e-9, abs=1e-15
    )
    assert 0.0 <= speed <= distance / period * (1 + 1e-9) + 1e-15
    later = braking_speed(max(0.0, distance - speed * period), acceleration, period)
    assert later >= speed - acceleration * period - 1e-9


def test_the_braking_speed_without_a_limit_and_past_one() -> None:
    assert braking_speed(np.inf, 10.0, 0.04) == np.inf
    assert braking_speed(0.0, 10.0, 0.04) == 0.0
    assert braking_speed(-0.1, 10.0, 0.04) == 0.0
