"""Collisions between recorded steps are found and reported, never hidden."""

from __future__ import annotations

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sidestep import Scenario, load_scenario, plan, planar
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere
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


def test_a_fast_obstacle_crossing_the_arm_early_in_a_step_is_found() -> None:
    """The issue's case: the sphere crosses case 1's arm in the first 0.01 s of a 0.2 s step
    and rests beyond it; its displacement over the whole step says nothing of when it passed."""
    data = load_scenario("paper/case1").spec.model_dump()
    data["name"] = "fast"
    data["obstacles"] = [
        {"center": [-3, 3], "radius": 0.3, "motion": {"to": [9, 0.5], "duration": 0.01}}
    ]
    problem = Scenario.from_dict(data).problem
    trajectory = plan(problem)
    assert trajectory.status == "collision"
    assert "between steps" in trajectory.reason
    assert 0.0 < trajectory.t[-1] < 0.01
    assert trajectory.min_clearance[-1] < 0


_MOTION_POINT = st.tuples(
    st.floats(-1.0, 1.0), st.floats(-4.0, 4.0), st.floats(-4.0, 4.0)
)  # (time offset from the step's start, x, y)


@settings(max_examples=120, deadline=None)
@given(
    q0=st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3),
    dq=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
    motions=st.lists(st.lists(_MOTION_POINT, min_size=1, max_size=4), min_size=1, max_size=3),
    radius=st.floats(0.05, 0.6),
    duration=st.sampled_from([0.2, 0.01, 1e-3]),
)
def test_no_state_between_accepted_steps_penetrates(  # type: ignore[no-untyped-def]
    q0, dq, motions, radius, duration
) -> None:
    """Random piecewise-linear motions and steps: if the sweep accepts a step, no state on it
    (checked densely and at every vertex of every motion) penetrates a sphere deeper than
    `CONTACT`; if it reports a collision, the state it gives does, or is closer than its
    samples resolve, and every state before it is clear."""
    chain = planar([1.0, 1.0, 1.0])
    t0, t1 = 0.3, 0.3 + duration
    spheres = []
    for points in motions:
        offsets = sorted({round(t0 + duration * p[0], 9) for p in points})
        centers = [(p[1], p[2]) for p in points][: len(offsets)]
        motion = Motion(np.array(offsets), np.array(centers))
        spheres.append(Sphere(motion, radius, radius + 0.5, radius + 0.2))
    obstacles = Obstacles(tuple(spheres))
    q0, q1 = np.array(q0), np.array(q0) + np.array(dq)
    c0 = float(clearances(chain, q0, obstacles, t0).min())
    assume(c0 > 0)
    offsets, reach = sweep.levers(chain)
    samples, t_hit, q_hit = sweep.sweep_step(
        chain.arrays(),
        offsets,
        reach,
        obstacles.motion_arrays(),
        obstacles.at(t0).radii,
        q0,
        q1,
        t0,
        t1,
        c0,
    )
    vertices = [t for s in spheres for t in s.motion.times if t0 < t < t1]
    times = np.unique(np.concatenate([np.linspace(t0, t1, 801), vertices]))
    margin = sweep.CONTACT * (reach + offsets.sum()) + 1e-12
    found_by_advancing = samples <= sweep.MAX_SAMPLES
    if np.isnan(t_hit) or found_by_advancing:  # every state before the answer is clear
        end = t1 if np.isnan(t_hit) else t_hit
        for t in times[times < end]:
            q = q0 + (t - t0) / (t1 - t0) * (q1 - q0)
            assert clearances(chain, q, obstacles, t).min() >= -margin, (t, t_hit)
    if not np.isnan(t_hit):
        assert t0 < t_hit <= t1
        np.testing.assert_allclose(q_hit, q0 + (t_hit - t0) / (t1 - t0) * (q1 - q0), atol=1e-9)
        if found_by_advancing:
            assert clearances(chain, q_hit, obstacles, t_hit).min() < 0
