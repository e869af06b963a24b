"""``gp-wadv+global``: gp-wadv where it gets through, the global planner where it stalls."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from sidestep import load_scenario, plan, summarize
from sidestep.planning import fallback
from sidestep.planning.planner import plan as plan_one
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import clearances, first_collision_between
from sidestep.planning.trajectory import Trajectory
from sidestep.scenario import Scenario
from sidestep.suites.generate import generate_scenario
from sidestep.suites.panda import PANDA

DATA = Path(__file__).parent / "data"


def test_where_gp_wadv_gets_through_it_is_gp_wadv() -> None:
    problem = load_scenario("paper/case2").problem
    local, both = plan(problem, "gp-wadv"), plan(problem, "gp-wadv+global")
    np.testing.assert_array_equal(both.q, local.q)
    assert both.status == local.status == "reached"
    assert both.segments == (("gp-wadv", 0),)
    assert summarize(problem, both)["segments"] == [{"method": "gp-wadv", "first_step": 0}]


def _stalling() -> tuple[Problem, Trajectory]:
    """Case 1 with gp-wadv made to stall: a trajectory of it cut where it had made some
    progress and held there (what a stall looks like), in place of its own plan."""
    problem = load_scenario("paper/case1").problem
    local = plan_one(problem, "gp-wadv")
    held = 20
    cut = {
        f.name: np.concatenate(
            [getattr(local, f.name)[:10], np.repeat(getattr(local, f.name)[10:11], held, axis=0)]
        )
        for f in dataclasses.fields(Trajectory)
        if isinstance(getattr(local, f.name), np.ndarray)
    }
    cut["t"] = np.arange(10 + held) * problem.path.dt
    cut["qd"][10:] = 0.0
    stalled = dataclasses.replace(
        local,
        status="stalled",
        reason="no progress toward waypoint 1 for 20 steps",
        limit_kind=local.limit_kind[:10] + (("",) * held),
        **cut,
    )
    return problem, stalled


def test_where_gp_wadv_stalls_the_global_planner_takes_over(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    problem, stalled = _stalling()
    monkeypatch.setattr(fallback, "plan", lambda problem, method: stalled)
    both = fallback.plan_with_fallback(problem)
    assert both.status == "reached", both.reason
    (first, start), (second, switch) = both.segments
    assert (first, start, second) == ("gp-wadv", 0, "global")
    # it takes over at the state of most progress: the first held row
    assert switch == 10
    np.testing.assert_array_equal(both.q[: switch + 1], stalled.q[: switch + 1])
    assert both.reason.startswith("reached all waypoints (1): gp-wadv to step 10")
    # one trajectory: time goes on by dt, every step clear, the tip ends on the waypoint
    dt = problem.path.dt
    np.testing.assert_allclose(np.diff(both.t), dt)
    np.testing.assert_allclose(both.q[:-1] + both.qd[:-1] * dt, both.q[1:], atol=1e-12)
    assert np.linalg.norm(both.tip[-1] - problem.path.points[-1]) <= problem.path.tolerance
    assert both.waypoints_reached == 1
    _assert_clear(problem, both)
    assert summarize(problem, both)["segments"][1] == {"method": "global", "first_step": 10}


def _assert_clear(problem: Problem, trajectory: Trajectory) -> None:
    """Every row clear of the spheres, and every step by the public sweep."""
    for k in range(len(trajectory.t) - 1):
        q0, q1, t0, t1 = trajectory.q[k], trajectory.q[k + 1], trajectory.t[k], trajectory.t[k + 1]
        c0 = float(clearances(problem.chain, q0, problem.obstacles, t0).min())
        hit = first_collision_between(problem.chain, problem.obstacles, q0, q1, t0, t1, c0)
        assert c0 > 0 and hit is None


def test_a_rescued_panda_plan_keeps_the_acceleration_limits_through_the_handover() -> None:
    """panda-0291 of the comparison (seed 0): gp-wadv stalls after step 141, and its restarts
    from the first step stall too. (The test was on panda-beside-path-0000, whose rescued plan
    peaked at 3.1 times Franka's before the global planner kept acceleration limits, until
    gp-wadv's tip-on-path restart reached it alone.)"""
    problem = Scenario.from_dict(generate_scenario(PANDA, 0, 291), "panda-0291").problem
    both = plan(problem, "gp-wadv+global")
    assert both.status == "reached", both.reason
    (_, _), (second, switch) = both.segments
    assert second == "global" and switch > 0
    dt, limits = problem.path.dt, problem.chain.acceleration_limits
    # the handover: gp-wadv's last velocity, then the global plan's first
    assert np.linalg.norm(both.qd[switch - 1]) > 0
    assert np.all(np.abs(both.qd[switch] - both.qd[switch - 1]) / dt <= limits * (1 + 1e-9))
    # and every interior step, from finite differences of the rows
    accelerations = np.abs(np.diff(both.q[:-1], n=2, axis=0)) / dt**2
    assert np.all(accelerations <= limits * (1 + 1e-9))
    np.testing.assert_allclose(both.q[:-1] + both.qd[:-1] * dt, both.q[1:], atol=1e-12)
    assert summarize(problem, both)["max_interior_accel_ratio"] <= 1 + 1e-9
    assert both.steps <= problem.max_steps
    _assert_clear(problem, both)


def test_a_stall_the_global_planner_cannot_leave_stays_a_stall(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    problem, stalled = _stalling()
    monkeypatch.setattr(fallback, "plan", lambda problem, method: stalled)
    monkeypatch.setattr(fallback, "RETREATS", (1.0,))
    monkeypatch.setattr(
        fallback,
        "plan_global",
        lambda rest, method, start_time, start_velocity: dataclasses.replace(
            stalled, status="no_plan", reason="no chain at this resolution (…)"
        ),
    )
    both = fallback.plan_with_fallback(problem)
    assert both.status == "stalled"
    # the handover, then the whole path again at 4 times the samples: the last attempt is named
    assert "the global planner from step 0: no chain at this resolution" in both.reason


def test_a_step_limit_is_handed_over_like_a_stall(monkeypatch: pytest.MonkeyPatch) -> None:
    problem, stalled = _stalling()
    crept = dataclasses.replace(stalled, status="step_limit", reason="step limit of 30 reached")
    monkeypatch.setattr(fallback, "plan", lambda problem, method: crept)
    both = fallback.plan_with_fallback(problem)
    assert both.status == "reached", both.reason
    assert both.segments == (("gp-wadv", 0), ("global", 10))


def test_where_no_chain_is_found_the_whole_path_is_planned_again_with_more_samples(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    problem, stalled = _stalling()
    monkeypatch.setattr(fallback, "plan", lambda problem, method: stalled)
    real = fallback.plan_global
    calls: list[tuple[int, float]] = []

    def only_finer(rest: Problem, method: str, start_time: float, start_velocity: object):
        samples = rest.params.global_samples
        calls.append((samples, start_time))
        if samples < 4 * problem.params.global_samples:
            return dataclasses.replace(
                stalled, status="no_plan", reason="no chain at this resolution"
            )
        return real(rest, method, start_time, start_velocity)

    monkeypatch.setattr(fallback, "plan_global", only_finer)
    both = fallback.plan_with_fallback(problem)
    assert both.status == "reached", both.reason
    samples = problem.params.global_samples
    # the handover at the stall, halfway back, from the start; then from the start, finer
    assert calls == [
        (samples, stalled.t[10]),
        (samples, stalled.t[5]),
        (samples, 0.0),
        (4 * samples, 0.0),
    ]
    assert both.segments == (("gp-wadv", 0), ("global", 0))
    _assert_clear(problem, both)


def test_where_gp_wadv_is_hit_the_global_planner_takes_over_before_the_hit() -> None:
    """Fresh seed 2's panda-cluttered-0019: a sphere crossing at 0.09 m/s pins a link against a
    static one and gp-wadv is hit (with every restart); the global planner, which knows the
    sphere's schedule, plans the rest from before the hit."""
    problem = load_scenario(str(DATA / "panda-cluttered-seed2-0019.yaml")).problem
    local = plan_one(problem, "gp-wadv")
    assert local.status == "collision", local.reason
    hit = len(local.t) - 1
    both = plan(problem, "gp-wadv+global")
    assert both.status == "reached", both.reason
    (first, _), (second, switch) = both.segments
    assert (first, second) == ("gp-wadv", "global")
    assert 0 < switch < hit
    assert switch in {int(share * hit) for share in fallback.COLLISION_RETREATS}
    np.testing.assert_array_equal(both.q[: switch + 1], local.q[: switch + 1])
    assert "gp-wadv alone: link" in both.reason and "hit sphere" in both.reason
    dt, limits = problem.path.dt, problem.chain.acceleration_limits
    accelerations = np.abs(np.diff(both.q[:-1], n=2, axis=0)) / dt**2
    assert np.all(accelerations <= limits * (1 + 1e-9))
    _assert_clear(problem, both)
