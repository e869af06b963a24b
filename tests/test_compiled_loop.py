"""The compiled planning loop (`sidestep.planning.loop`) plans what the step-by-step loop plans.

Three references: `plan_stepwise` (the Python loop over a `StepController`, which `plan` keeps for
the peers), trajectories recorded with the planner as it was before the compiled
loop (tests/data/planner, see make_reference.py there), and numpy versions of the ported pieces
written out here as they were.
"""

from __future__ import annotations

import dataclasses
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sidestep.control.methods import AvoidanceParams
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere
from sidestep.planning import loop, planner
from sidestep.planning.path import TipPath
from sidestep.planning.planner import PROGRESS_STEPS, plan, plan_stepwise
from sidestep.planning.problem import Problem, tip_position
from sidestep.planning.sweep import clearances, displacement_bound, first_collision_between
from sidestep.planning.trajectory import Trajectory
from sidestep.robots import planar
from sidestep.scenario import Scenario, builtin_scenarios, load_scenario, read_document

REFERENCE = np.load(Path(__file__).parent / "data" / "planner" / "reference_stepwise.npz")
CASES = [tuple(REFERENCE[key][:2]) for key in REFERENCE.files if key.endswith("/case")]
FIELDS = [
    key[2:]
    for key in REFERENCE.files
    if key.startswith("0/") and key[2:] not in ("case", "ints", "pairs_off")
]
METHODS = ("gp-wadv", "pinv", "paper-literal", "mk85")
ARRAYS = (
    "t",
    "q",
    "qd",
    "tip",
    "tip_rotation",
    "link_clearance",
    "priority",
    "limit_scale",
)
INTS = ("closest_sphere", "n_active", "tip_in_zone", "target", "limiting_joint")


@cache
def _problem(name: str) -> Problem:
    return load_scenario(name).problem


def _position_scenarios() -> list[str]:
    return [name for name in builtin_scenarios() if not _problem(name).path.has_orientation]


def _pose_scenarios() -> list[str]:
    return [name for name in builtin_scenarios() if _problem(name).path.has_orientation]


#: Tolerances against trajectories recorded on another machine (tests/data/planner, an Intel
#: Xeon): on another CPU the kernels' rounding (FMA contraction, libm) differs in the last bits and
#: grows over a plan's steps (seen on an AMD EPYC: 7e-14 in joint speeds of 1e-2 after 150 steps).
RECORDED_RTOL, RECORDED_ATOL = 1e-10, 1e-12


def _close(
    actual: np.ndarray, expected: np.ndarray, what: str, rtol: float = 1e-12, atol: float = 0.0
) -> None:
    assert actual.shape == expected.shape, what
    finite = np.isfinite(expected)
    np.testing.assert_array_equal(np.isfinite(actual), finite, err_msg=what)
    np.testing.assert_array_equal(actual[~finite], expected[~finite], err_msg=what)
    np.testing.assert_allclose(actual[finite], expected[finite], rtol=rtol, atol=atol, err_msg=what)


def assert_same(actual: Trajectory, expected: Trajectory) -> None:
    assert (actual.method, actual.status, actual.reason) == (
        expected.method,
        expected.status,
        expected.reason,
    )
    assert (actual.steps, actual.waypoints_reached) == (expected.steps, expected.waypoints_reached)
    for name in ARRAYS:
        _close(getattr(actual, name), getattr(expected, name), name)
    for name in INTS:
        value = getattr(actual, name)
        assert value.dtype == getattr(expected, name).dtype, name
        np.testing.assert_array_equal(value, getattr(expected, name), err_msg=name)
    assert actual.limit_kind == expected.limit_kind


def _compiled(problem: Problem, method: str, monkeypatch: pytest.MonkeyPatch) -> Trajectory:
    """`plan`, made to fail should it fall back to the Python loop."""

    def refuse(*args: object) -> None:
        raise AssertionError("planned step by step")

    with monkeypatch.context() as patch:
        patch.setattr(planner, "_run_stepwise", refuse)
        return plan(problem, method)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", _position_scenarios())
def test_compiled_plan_equals_the_stepwise_plan(
    name: str, method: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    # the step-by-step loop does not recover from stalls (`sidestep.planning.recovery`)
    problem = _problem(name)
    problem = dataclasses.replace(
        problem, params=dataclasses.replace(problem.params, recovery=False)
    )
    assert_same(_compiled(problem, method, monkeypatch), plan_stepwise(problem, method))


def _without_recovery(problem: Problem) -> Problem:
    """The problem with the recoveries off: the step-by-step loop has none."""
    return dataclasses.replace(problem, params=dataclasses.replace(problem.params, recovery=False))


def _pose_with_a_moving_sphere() -> Problem:
    """robots/panda-rail-pose with a second sphere crossing the arm's way at 0.2 m/s for the
    first 6 s (the law is active against it while it moves)."""
    data = read_document("robots/panda-rail-pose")[0]
    data["name"] = "pose-moving-sphere"
    crossing = {"center": [0.5, -0.6, 0.74], "radius": 0.05}
    data["obstacles"].append(crossing | {"motion": {"to": [0.5, 0.6, 0.74], "duration": 6.0}})
    return Scenario.from_dict(data).problem


# A full pose: the same kernels in both loops (the orientation's in `sidestep.planning.path`,
# `TipPath` calls them), so the plans are the same bit for bit on this machine (measured); the
# comparison allows 1e-12 relative, as for position paths above, for numba compiling a kernel
# inlined into `run_steps` with other contractions than alone. The integer fields and the
# status are compared exactly.
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", _pose_scenarios())
def test_compiled_full_pose_plan_equals_the_stepwise_plan(
    name: str, method: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    problem = _without_recovery(_problem(name))
    assert problem.chain.task_dim == 6
    assert_same(_compiled(problem, method, monkeypatch), plan_stepwise(problem, method))


@pytest.mark.parametrize("method", ["gp-wadv", "mk85"])
def test_a_full_pose_with_a_moving_sphere_plans_alike(
    method: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    problem = _without_recovery(_pose_with_a_moving_sphere())
    assert problem.obstacles.moving
    compiled = _compiled(problem, method, monkeypatch)
    assert compiled.status == {"gp-wadv": "reached", "mk85": "stalled"}[method]
    moving = compiled.t < problem.obstacles.motion_ends()[1]
    assert np.any(compiled.closest_sphere[moving][compiled.n_active[moving] > 0] == 1)
    assert_same(compiled, plan_stepwise(problem, method))


def test_full_pose_plans_recover_in_the_compiled_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    # robots/panda-rail-pose makes no progress for 173 steps (fewer than stall_steps) while the
    # sphere holds the forearm; with the recoveries a self-motion is kept there instead
    problem = _problem("robots/panda-rail-pose")
    plain = plan(_without_recovery(problem))
    recovered = _compiled(problem, "gp-wadv", monkeypatch)
    assert plain.reached and recovered.reached
    assert recovered.steps != plain.steps
    np.testing.assert_array_equal(recovered.q[:400], plain.q[:400])  # the same until the stall


@pytest.mark.parametrize("case", range(len(CASES)), ids=[" ".join(c) for c in CASES])
def test_compiled_plan_equals_the_recorded_stepwise_plan(case: int) -> None:
    # robot plans with their self-collision pairs off (``pairs_off``), as the suites plan, and
    # the iiwa's with them on but never in a zone: recorded before the pairs' damper rows
    name, method, status, reason = REFERENCE[f"{case}/case"]
    problem = _problem(str(name))
    if REFERENCE[f"{case}/pairs_off"]:
        problem = dataclasses.replace(problem, self_collision=None)
    trajectory = plan(problem, str(method))
    assert (trajectory.status, trajectory.reason) == (status, reason)
    steps, reached = REFERENCE[f"{case}/ints"]
    assert (trajectory.steps, trajectory.waypoints_reached) == (steps, reached)
    for field in FIELDS:
        expected = REFERENCE[f"{case}/{field}"]
        _close(getattr(trajectory, field), expected, field, RECORDED_RTOL, RECORDED_ATOL)


def test_a_moving_sphere_met_between_steps_is_reported_alike(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    problem = _problem("robustness/fast-obstacle")
    assert problem.obstacles.moving
    compiled = _compiled(problem, "pinv", monkeypatch)
    assert compiled.status == "collision"
    assert compiled.reason.endswith("(between steps)")
    assert compiled.t[-1] - compiled.t[-2] < problem.path.dt  # the instant found in the step
    assert compiled.min_clearance[-1] < 0 < compiled.min_clearance[-2]
    assert_same(compiled, plan_stepwise(problem, "pinv"))


def test_a_stall_is_reported_alike(monkeypatch: pytest.MonkeyPatch) -> None:
    """A target beyond reach: the arm stretches toward it and stops making progress. (This was
    paper-literal on sliding-two-holes-r100, until the sweep found that plan's flung arm
    passing through a sphere within one step: a collision.)"""
    data = load_scenario("paper/case1").spec.model_dump()
    data |= {"name": "far", "stall_steps": 20}
    data["path"]["waypoints"] = [[20.0, 0.0]]
    data["avoidance"]["recovery"] = False  # the restarts are the compiled planner's alone
    problem = Scenario.from_dict(data).problem
    compiled = _compiled(problem, "gp-wadv", monkeypatch)
    assert compiled.status == "stalled"
    assert compiled.reason.startswith("no progress toward waypoint 1 for 20 steps")
    assert_same(compiled, plan_stepwise(problem, "gp-wadv"))


def test_the_step_limit_is_reported_alike(monkeypatch: pytest.MonkeyPatch) -> None:
    problem = dataclasses.replace(_problem("paper/dynamic"), max_steps=12)
    problem = dataclasses.replace(  # the restarts are the compiled planner's alone
        problem, params=dataclasses.replace(problem.params, recovery=False)
    )
    compiled = _compiled(problem, "gp-wadv", monkeypatch)
    assert (compiled.status, compiled.reason) == ("step_limit", "step limit of 12 reached")
    assert compiled.steps == 12
    assert_same(compiled, plan_stepwise(problem, "gp-wadv"))


def test_no_obstacles(monkeypatch: pytest.MonkeyPatch) -> None:
    problem = dataclasses.replace(_problem("paper/multiple"), obstacles=Obstacles(()))
    compiled = _compiled(problem, "gp-wadv", monkeypatch)
    assert compiled.reached and np.all(np.isinf(compiled.link_clearance))
    assert_same(compiled, plan_stepwise(problem, "gp-wadv"))


def test_progress_is_reported_between_chunks_without_changing_the_plan() -> None:
    problem = _problem("robots/panda-spheres")  # without the recovery's jumps: steps 250, 500, ...
    problem = dataclasses.replace(
        problem, params=dataclasses.replace(problem.params, recovery=False)
    )
    calls: list[tuple[int, int]] = []
    trajectory = plan(problem, progress=lambda step, limit: calls.append((step, limit)))
    assert trajectory.steps > 2 * PROGRESS_STEPS
    expected = range(PROGRESS_STEPS, trajectory.steps + 1, PROGRESS_STEPS)
    assert calls == [(step, problem.max_steps) for step in expected]
    assert_same(trajectory, plan(problem))


def test_peers_plan_step_by_step(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object) -> None:
        raise AssertionError("compiled")

    monkeypatch.setattr(planner, "run_steps", refuse)
    pytest.importorskip("roboticstoolbox")
    short = dataclasses.replace(_problem("paper/case1"), max_steps=3)
    assert plan(short, "neo").steps == 3


def test_step_outcome_checks_in_order() -> None:
    state, fstate = loop.initial_state()
    qd = np.zeros(3)
    args = (False, 0, 5, 0.1, 100, state, fstate)  # moving, step, stall_steps, min_progress, max
    assert loop.step_outcome(np.array([0.0, np.nan, 0.0]), -1.0, True, 1.0, *args) == loop.DIVERGED
    assert loop.step_outcome(qd, -1.0, True, 1.0, *args) == loop.COLLISION
    assert loop.step_outcome(qd, 1.0, True, 1.0, *args) == loop.REACHED
    assert loop.step_outcome(qd, 1.0, False, 1.0, *args) == loop.RUNNING
    assert fstate[loop.BEST_REMAINING] == 1.0 and state[loop.LAST_PROGRESS] == 0
    rest = args[2:]
    for step in range(1, 5):  # too little progress, not yet for stall_steps steps
        assert loop.step_outcome(qd, 1.0, False, 0.95, False, step, *rest) == loop.RUNNING
    assert loop.step_outcome(qd, 1.0, False, 0.95, False, 5, *rest) == loop.STALLED
    assert fstate[loop.STALL_REMAINING] == 0.95
    assert loop.step_outcome(qd, 1.0, False, 0.5, False, 100, *rest) == loop.STEP_LIMIT


def test_no_stall_while_a_sphere_that_matters_still_moves() -> None:
    state, fstate = loop.initial_state()
    qd = np.zeros(3)
    rest = (5, 0.1, 100, state, fstate)  # stall_steps, min_progress, max_steps
    assert loop.step_outcome(qd, 1.0, False, 1.0, False, 0, *rest) == loop.RUNNING
    for step in range(1, 9):  # no progress, but a sphere near the arm still moves
        assert loop.step_outcome(qd, 1.0, False, 0.95, True, step, *rest) == loop.RUNNING
    assert state[loop.LAST_PROGRESS] == 8 and fstate[loop.BEST_REMAINING] == 1.0
    for step in range(9, 13):  # it rests: the window starts at its last moving step
        assert loop.step_outcome(qd, 1.0, False, 0.95, False, step, *rest) == loop.RUNNING
    assert loop.step_outcome(qd, 1.0, False, 0.95, False, 13, *rest) == loop.STALLED


def _held_problem(*spheres: Sphere) -> Problem:
    """A planar 4R arm whose only waypoint is the centre of a circle: link 4 is held at the
    circle's safety zone and the remaining path stops shrinking at once (a stall 30 steps later
    when the circle rests; no recovery, which the stall rule does not depend on)."""
    chain = planar([1.0] * 4)
    q0 = np.full(4, 0.3)
    goal = tip_position(chain, q0) + np.array([-1.0, 0.0])
    return Problem.create(
        "held",
        chain,
        q0,
        goal[None],
        0.1,
        Obstacles(tuple(sphere(goal) for sphere in spheres)),
        AvoidanceParams(0.5, 0.3, 0.5, recovery=False),
        max_steps=600,
        stall_steps=30,
    )


def _resting(goal: np.ndarray) -> Sphere:
    return Sphere(Motion.static(goal), 0.2, 0.5, 0.3)


def _drifting(goal: np.ndarray) -> Sphere:
    """The circle at the goal drifting 0.01 over 40 s (200 steps), then at rest."""
    return Sphere(Motion.linear(goal, goal + np.array([0.0, -0.01]), 40.0), 0.2, 0.5, 0.3)


def _far_and_moving(goal: np.ndarray) -> Sphere:
    """A circle moving for 100 s, always more than two zone radii from the arm."""
    return Sphere(Motion.linear([-20.0, -20.0], [-20.0, -30.0], 100.0), 0.2, 0.5, 0.3)


def test_no_stall_while_the_sphere_that_holds_the_arm_still_moves(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    resting = plan(_held_problem(_resting), "gp-wadv")
    assert resting.status == "stalled" and resting.steps < 60
    problem = _held_problem(_drifting)
    end = problem.obstacles.motion_ends()[0]
    assert end == 40.0
    trajectory = _compiled(problem, "gp-wadv", monkeypatch)
    assert trajectory.status == "stalled"
    assert trajectory.min_clearance.min() > 0
    # link 4 is in the zone the whole time the circle moves, and the path makes no progress
    moving = trajectory.t < end
    assert np.all(trajectory.n_active[moving][resting.steps :] > 0)
    # the window starts at the last step the circle moves (t = 39.8 s, step 199)
    assert trajectory.steps == 199 + problem.stall_steps
    assert trajectory.t[-1] >= end
    assert_same(trajectory, plan_stepwise(problem, "gp-wadv"))
    # without the rule it would have stalled while the circle still moved
    with monkeypatch.context() as patch:
        patch.setattr(Obstacles, "motion_ends", lambda self: np.full(len(self), -np.inf))
        early = plan(problem, "gp-wadv")
    assert early.status == "stalled" and early.t[-1] < end


def test_a_sphere_moving_far_from_the_arm_does_not_hold_off_a_stall() -> None:
    alone = plan(_held_problem(_resting), "gp-wadv")
    with_far = plan(_held_problem(_resting, _far_and_moving), "gp-wadv")
    assert with_far.status == "stalled"
    assert with_far.steps == alone.steps
    np.testing.assert_array_equal(with_far.q, alone.q)


def test_a_moving_sphere_matters_within_one_zone_radius_of_its_zone() -> None:
    chain = planar([1.0], link_radius=0.1)  # one capsule from (0, 0) to (1, 0), radius 0.1
    q = np.zeros(1)
    safety = np.array([0.5])
    # 2 d_m + r_capsule = 1.1 from the segment
    for y, expected in ((1.09, True), (1.11, False), (0.3, True)):
        centers = np.array([[0.5, y, 0.0]])
        moving = np.array([5.0])
        assert loop.moving_sphere_near(chain.arrays(), q, centers, safety, moving, 1.0) is expected
        # a sphere whose motion has ended, or that never moves, does not matter
        for ended in (1.0, 0.5, -np.inf):
            assert not loop.moving_sphere_near(
                chain.arrays(), q, centers, safety, np.array([ended]), 1.0
            )


def test_a_motion_ends_at_its_last_change() -> None:
    assert Motion.static([1.0, 2.0]).end_time == -np.inf
    assert Motion.linear([0.0, 0.0], [1.0, 0.0], 2.0).end_time == 2.0
    rest_then_back = Motion(
        np.array([0.0, 1.0, 2.0, 3.0, 4.0]),
        np.array([[0.0, 0], [1, 0], [1, 0], [0, 0], [0, 0]]),
    )
    assert rest_then_back.end_time == 3.0  # a pause in between is not the end


# The pieces as numpy code, as they were before they became kernels.


def _numpy_command(path: TipPath, tip: np.ndarray, target: int) -> np.ndarray:
    a, b = path.points[target - 1], path.points[target]
    ab = b - a
    length = float(np.linalg.norm(ab))
    if length <= 0:
        aim = b
    else:
        s = float(np.clip(np.dot(tip - a, ab) / length, 0.0, length))
        aim = a + ab * (min(s + path.step, length) / length)
    offset = aim - tip
    distance = float(np.linalg.norm(offset))
    if distance <= 0:
        return np.zeros_like(tip)
    return offset * (min(path.speed, distance / path.dt) / distance)


def test_the_path_command_is_the_numpy_one() -> None:
    rng = np.random.default_rng(4)
    for dim in (2, 3):
        points = np.cumsum(rng.normal(size=(5, dim)), axis=0)
        points[2] = points[1]  # a zero-length segment
        path = TipPath(points, 0.1, 0.5, 1e-3)
        for _ in range(200):
            target = int(rng.integers(1, 5))
            tip = points[target] + rng.normal(size=dim) * rng.choice([1e-3, 0.05, 1.0])
            # to a few ulp: numba may contract a * b + c into one fused multiply-add
            np.testing.assert_allclose(
                path.command(tip, target), _numpy_command(path, tip, target), rtol=1e-14, atol=1e-16
            )
            # never past the waypoint: a tip one step short aims at the waypoint itself
            if target != 2:
                short = points[target] + 0.5 * path.step * (
                    (points[target - 1] - points[target])
                    / np.linalg.norm(points[target - 1] - points[target])
                )
                np.testing.assert_allclose(
                    short + path.command(short, target) * path.dt, points[target], atol=1e-12
                )


def test_motion_is_numpy_interp() -> None:
    times = np.array([0.5, 1.0, 2.5, 4.0])
    points = np.array([[0.0, 1.0, 2.0], [1.0, 1.0, 0.0], [1.0, -3.0, 0.5], [2.0, 0.0, 0.0]])
    motion = Motion(times, points)
    for t in [-1.0, 0.0, *times, 0.7, 1.3, 2.5000001, 3.99, 4.0, 7.0]:
        expected = [np.interp(t, times, points[:, k]) for k in range(3)]
        np.testing.assert_array_equal(motion.position(t), expected)
        k = int(np.searchsorted(times, t, side="right")) - 1
        velocity = (
            np.zeros(3)
            if k < 0 or k >= len(times) - 1
            else (points[k + 1] - points[k]) / (times[k + 1] - times[k])
        )
        np.testing.assert_array_equal(motion.velocity(t), velocity)


def _numpy_bound(chain: object, q0: np.ndarray, q1: np.ndarray) -> float:
    from sidestep.planning.sweep import levers
    from sidestep.robots.chain import PRISMATIC

    assert hasattr(chain, "joint_types")
    dq = np.abs(q1 - q0)
    prismatic = chain.joint_types == PRISMATIC
    extension = np.where(prismatic, np.maximum(np.abs(q0), np.abs(q1)), 0.0)
    offsets, reach = levers(chain)  # type: ignore[arg-type]
    beyond = np.cumsum((offsets + extension)[::-1])[::-1]
    lever = np.append(beyond[1:], 0.0) + reach
    return float(np.sum(np.where(prismatic, dq, dq * lever)))


def _numpy_sweep(
    problem: Problem, q0: np.ndarray, q1: np.ndarray, t0: float, t1: float, c0: float
) -> tuple[float, np.ndarray] | None:
    """The sweep of `sidestep.planning.sweep.sweep_step`, written again over `Motion`."""
    from sidestep.planning.sweep import CONTACT, MAX_SAMPLES, SCAN_SAMPLES, levers

    chain, obstacles = problem.chain, problem.obstacles
    motions = [sphere.motion for sphere in obstacles.spheres]

    def path_length(m: Any) -> float:
        inside = [t for t in m.times if t0 < t < t1]
        points = [m.position(t) for t in [t0, *inside, t1]]
        return float(sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))

    def speed_from(t: float) -> tuple[float, float]:
        speed, until = 0.0, t1
        for m in motions:
            k = int(np.searchsorted(m.times, t, side="right")) - 1
            if k + 1 < len(m.times):
                until = min(until, float(m.times[k + 1]))
                if k >= 0:
                    piece = np.linalg.norm(m.points[k + 1] - m.points[k])
                    speed = max(speed, piece / (m.times[k + 1] - m.times[k]))
        return speed, until

    arm = _numpy_bound(chain, q0, q1)
    if arm + max(map(path_length, motions)) < 0.5 * c0:
        return None
    offsets, reach = levers(chain)
    contact = CONTACT * (reach + offsets.sum())
    t, clearance = t0, c0
    for _ in range(MAX_SAMPLES):
        sphere_speed, until = speed_from(t)
        speed = arm / (t1 - t0) + sphere_speed
        t = min(t + max(0.5 * clearance, contact) / speed, until)
        f = (t - t0) / (t1 - t0)
        q = q1 if t >= t1 else (1 - f) * q0 + f * q1
        clearance = float(clearances(chain, q, obstacles, t).min())
        if clearance < 0:
            return float(t), q
        if t >= t1:
            return None
    stopped, q_stopped = t, q
    for f in np.linspace((t - t0) / (t1 - t0), 1.0, SCAN_SAMPLES + 1)[1:]:
        q = (1 - f) * q0 + f * q1
        t = (1 - f) * t0 + f * t1
        if clearances(chain, q, obstacles, t).min() < 0:
            return float(t), q
    return float(stopped), q_stopped


@pytest.mark.parametrize("name", ["paper/sliding-two-holes", "robustness/fast-obstacle"])
def test_the_sweep_is_the_numpy_one(name: str) -> None:
    problem = _problem(name)
    chain = problem.chain
    scale = np.where(chain.joint_types == 1, 50.0, 1.0)
    rng = np.random.default_rng(5)
    hits = 0
    for _ in range(40):
        q0 = problem.q0 + rng.normal(size=chain.n_joints) * 0.05 * scale
        q1 = q0 + rng.normal(size=chain.n_joints) * 0.2 * scale
        c0 = float(clearances(chain, q0, problem.obstacles, 0.3).min())
        if c0 <= 0:
            continue
        bound = displacement_bound(chain, q0, q1)
        assert bound == pytest.approx(_numpy_bound(chain, q0, q1), rel=1e-15)
        found = first_collision_between(chain, problem.obstacles, q0, q1, 0.3, 0.5, c0)
        expected = _numpy_sweep(problem, q0, q1, 0.3, 0.5, c0)
        assert (found is None) == (expected is None)
        if found is not None and expected is not None:
            hits += 1
            assert found[0] == pytest.approx(expected[0], rel=1e-12)
            np.testing.assert_allclose(found[1], expected[1], rtol=1e-12)
    assert hits > 0


def test_obstacles_at_mixes_static_and_moving_spheres() -> None:
    obstacles = Obstacles(
        (
            Sphere(Motion.static([1.0, 2.0]), 0.1, 0.5, 0.2),
            Sphere(Motion.linear([0.0, 0.0], [1.0, 0.0], 2.0), 0.1, 0.5, 0.2),
        )
    )
    spheres = obstacles.at(1.0)
    np.testing.assert_array_equal(spheres.centers, [[1.0, 2.0, 0.0], [0.5, 0.0, 0.0]])
    np.testing.assert_array_equal(spheres.velocities, [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
