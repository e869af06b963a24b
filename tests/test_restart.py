"""The paper's Remark 1, "started again from the first step" (`sidestep.planning.restart`), and the
null-space criteria the restarts use (`sidestep.control.criteria`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sidestep.control.criteria import add_criteria, manipulability_gradient
from sidestep.control.methods import AvoidanceParams, get_method
from sidestep.control.pinv import pinv_and_projector
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere
from sidestep.planning.metrics import summarize
from sidestep.planning.planner import plan
from sidestep.planning.problem import Problem
from sidestep.planning.restart import RESTARTS, restart_laws
from sidestep.robots import panda, planar
from sidestep.robots.chain import Chain
from sidestep.robots.kinematics import joint_poses, tip_jacobian
from sidestep.scenario import Scenario
from sidestep.suites.generate import generate_scenario
from sidestep.suites.panda import PANDA

PANDA_ARM = panda()
PLANAR_ARM = planar([1.0] * 7)
DAMPING = 1e-3


def _scaled_jacobian(chain: Chain, q: np.ndarray, scales: np.ndarray) -> np.ndarray:
    arrays = chain.arrays()
    _, origins, axes = joint_poses(arrays, q)
    return tip_jacobian(arrays, origins, axes) * scales


def _log_manipulability(chain: Chain, q: np.ndarray, scales: np.ndarray) -> float:
    J = _scaled_jacobian(chain, q, scales)
    A = J @ J.T + DAMPING**2 * np.eye(J.shape[0])
    return 0.5 * float(np.linalg.slogdet(A)[1])


def _configuration(chain: Chain, shares: list[float]) -> np.ndarray:
    """A configuration inside the limits (or within +-pi where there are none)."""
    lower = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    upper = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    return lower + np.array(shares) * (upper - lower)


@settings(max_examples=25, deadline=None)
@given(
    arm=st.sampled_from(["panda", "planar"]),
    shares=st.lists(st.floats(0.05, 0.95), min_size=7, max_size=7),
    scale=st.floats(0.5, 2.0),
)
def test_the_manipulability_gradient_is_the_gradient_of_log_manipulability(
    arm: str, shares: list[float], scale: float
) -> None:
    """Against central differences of log sqrt(det(J J^T + d^2 I)) itself (the kernel
    differentiates the analytic Jacobian instead), in a joint metric that is not the identity."""
    chain = PANDA_ARM if arm == "panda" else PLANAR_ARM
    q = _configuration(chain, shares)
    scales = np.full(7, scale)
    J = _scaled_jacobian(chain, q, scales)
    gradient = manipulability_gradient(chain.arrays(), q, J, scales, DAMPING)
    h = 1e-6
    expected = np.empty(7)
    for i in range(7):
        step = np.zeros(7)
        step[i] = h * scales[i]  # du_i = h
        expected[i] = (
            _log_manipulability(chain, q + step, scales)
            - _log_manipulability(chain, q - step, scales)
        ) / (2 * h)
    np.testing.assert_allclose(gradient, expected, rtol=1e-4, atol=1e-6)


@settings(max_examples=25, deadline=None)
@given(
    shares=st.lists(st.floats(0.02, 0.98), min_size=7, max_size=7),
    manipulability=st.booleans(),
)
def test_a_criterion_moves_the_arm_through_the_null_space_and_up_its_criterion(
    shares: list[float], manipulability: bool
) -> None:
    """The criterion's velocity leaves the tip still (J u = 0) and, followed a short time, raises
    its criterion (log manipulability, or the joints' closeness to the middle of their range)."""
    chain = PANDA_ARM
    q = _configuration(chain, shares)
    scales = np.ones(7)
    J = _scaled_jacobian(chain, q, scales)
    _, P = pinv_and_projector(J, DAMPING, DAMPING)
    u = np.zeros(7)
    gains = (0.3, 0.0) if manipulability else (0.0, 0.5)
    add_criteria(chain.arrays(), q, J, P, scales, *gains, DAMPING, u)
    assert np.linalg.norm(J @ u) <= 1e-9 * max(1.0, np.linalg.norm(u))

    def criterion(x: np.ndarray) -> float:
        if manipulability:
            return _log_manipulability(chain, x, scales)
        middle = 0.5 * (chain.lower + chain.upper)
        half = 0.5 * (chain.upper - chain.lower)
        return -0.5 * float(np.sum(((x - middle) / half) ** 2))

    dt = 1e-4
    assert criterion(q + dt * u) >= criterion(q) - 1e-12


def _panda_0100() -> Problem:
    return Scenario.from_dict(generate_scenario(PANDA, 0, 100), "panda-0100").problem


def test_a_plan_that_stalls_is_planned_again_from_the_first_step() -> None:
    """Panda suite scenario 100 (seed 0): gp-wadv walks into a posture from which the dampers leave
    the tip 5 % of its speed and stalls (docs/method-notes.md, "Cluttered scenes"); planned again
    with the manipulability criterion, it reaches. The plan starts at q0, and the summary says
    which restart made it."""
    problem = _panda_0100()
    trajectory = plan(problem)
    assert trajectory.status == "reached", trajectory.reason
    assert trajectory.restart == "manipulability"
    assert "restarted from the first step with manipulability" in trajectory.reason
    np.testing.assert_array_equal(trajectory.q[0], problem.q0)
    assert np.all(trajectory.link_clearance > 0.0)
    assert summarize(problem, trajectory)["restart"] == "manipulability"
    alone = replace(problem, params=replace(problem.params, recovery=False))
    without = plan(alone)
    assert without.status == "stalled"
    assert without.restart == ""
    assert summarize(alone, without)["restart"] is None


def test_restarts_that_fail_leave_the_first_attempt_with_its_reason() -> None:
    """A goal beyond a stretched planar arm's reach, a sphere beside it: no criterion can reach
    it, so the result is the first attempt, stalled, its reason naming the restarts tried."""
    chain = planar([1.0, 1.0, 1.0, 1.0])
    params = AvoidanceParams(safety_radius=0.5, full_priority_radius=0.3, escape_speed=0.5)
    obstacles = Obstacles((Sphere(Motion.static([2.0, 2.0]), 0.2, 0.5, 0.3),))
    problem = Problem.create(
        "beyond", chain, np.zeros(4), np.array([[5.0, 0.0]]), 0.1, obstacles, params
    )
    trajectory = plan(problem)
    assert trajectory.status == "stalled"
    assert trajectory.restart == ""
    assert trajectory.reason.endswith(
        "restarts from the first step (tip-on-path, manipulability) did not reach either"
    )


def test_a_restart_is_tried_only_where_it_changes_the_law() -> None:
    """Joint centring needs joints with both limits (the planar arm has none); tip-on-path needs
    the tip's deviation on."""
    for chain, names in ((PANDA_ARM, list(RESTARTS)), (PLANAR_ARM, list(RESTARTS[:2]))):
        params = AvoidanceParams(safety_radius=0.2, full_priority_radius=0.1, escape_speed=0.1)
        law = get_method("gp-wadv").configure(chain, params, 0.04)
        assert [name for name, _ in restart_laws(law, chain.lower, chain.upper)] == names
        off = law._replace(ee_deviation=False)
        assert "tip-on-path" not in [
            name for name, _ in restart_laws(off, chain.lower, chain.upper)
        ]
