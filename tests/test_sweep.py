"""Collisions between recorded steps are found and reported, never hidden."""

from __future__ import annotations

import numpy as np

from sidestep import Scenario, load_scenario, plan
from sidestep.planning import sweep
from sidestep.planning.sweep import clearances, displacement_bound, first_collision_between


def _tunnel_problem():  # type: ignore[no-untyped-def]
    """Case 1 with a small sphere that sweeps across link 2 within one 0.2 s step."""
    data = load_scenario("paper/case1").spec.model_dump()
    data["name"] = "tunnel"
    data["obstacles"] = [
        {"center": [1.5, -3.0], "radius": 0.3, "motion": {"to": [1.5, 3.0], "duration": 0.2}}
    ]
    return Scenario.from_dict(data).problem


def test_sphere_crossing_within_one_step_is_a_collision() -> None:
    problem = _tunnel_problem()
    trajectory = plan(problem)
    assert trajectory.status == "collision"
    assert "between steps" in trajectory.reason
    # the last row is the colliding instant inside the first step, with negative clearance
    assert 0.0 < trajectory.t[-1] < problem.path.dt
    assert trajectory.min_clearance[-1] < 0
    # both recorded states themselves are clear: only the sweep could find it
    assert trajectory.min_clearance[0] > 0
    q_end = trajectory.q[0] + trajectory.qd[0] * problem.path.dt
    assert clearances(problem.chain, q_end, problem.obstacles, problem.path.dt).min() > 0


def test_small_steps_are_not_sampled() -> None:
    problem = load_scenario("paper/case1").problem
    chain, obstacles, q0 = problem.chain, problem.obstacles, problem.q0
    c0 = float(clearances(chain, q0, obstacles, 0.0).min())
    offsets, reach = sweep.levers(chain)
    arrays = (chain.arrays(), offsets, reach, obstacles.motion_arrays(), obstacles.at(0.0).radii)
    samples, t, _ = sweep.sweep_step(*arrays, q0, q0 + 1e-6, 0.0, 1.0, c0)
    assert samples == 0 and np.isnan(t)
    assert first_collision_between(chain, obstacles, q0, q0 + 1e-6, 0, 1, c0) is None
    # a larger step that stays clear is sampled, and found clear
    samples, t, _ = sweep.sweep_step(*arrays, q0, q0 + 0.05, 0.0, 1.0, c0)
    assert samples > 0 and np.isnan(t)
    assert first_collision_between(chain, obstacles, q0, q0 + 0.05, 0, 1, c0) is None


def test_displacement_bound_holds() -> None:
    """No point of the arm moves further along the step than the bound says."""
    chain = load_scenario("paper/sliding-two-holes").problem.chain
    scale = np.where(chain.joint_types == 1, 50.0, 1.0)
    rng = np.random.default_rng(2)
    for _ in range(50):
        q0 = rng.uniform(-1, 1, chain.n_joints) * scale
        q1 = q0 + rng.uniform(-0.5, 0.5, chain.n_joints) * scale
        ends = [
            sweep.capsule_segments(chain, (1 - f) * q0 + f * q1)[1] for f in np.linspace(0, 1, 400)
        ]
        travelled = np.linalg.norm(np.diff(np.array(ends), axis=0), axis=2).sum(axis=0).max()
        assert travelled <= displacement_bound(chain, q0, q1) + 1e-9


def test_a_step_through_a_static_sphere_is_found() -> None:
    problem = load_scenario("paper/case1").problem
    q0 = problem.q0
    q1 = q0 + np.array([1.2, 0, 0, 0, 0, 0, 0])  # swings the whole arm through the circle
    c0 = float(clearances(problem.chain, q0, problem.obstacles, 0.0).min())
    hit = first_collision_between(problem.chain, problem.obstacles, q0, q1, 0.0, 1.0, c0)
    assert hit is not None
    t, q = hit
    assert 0.0 < t <= 1.0
    assert clearances(problem.chain, q, problem.obstacles, t).min() < 0
