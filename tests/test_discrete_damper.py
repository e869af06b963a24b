"""The velocity damper holds over the whole control period, not only at its start."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from conftest import reference_pair_distances, reference_segments
from sidestep.control.law import DAMPER_MARGIN, DISCRETE_GIVE, STATIC_FLOOR, SphereArrays
from sidestep.control.methods import AvoidanceParams, Controller
from sidestep.planning.planner import plan
from sidestep.robots import planar
from sidestep.scenario import load_scenario

CHAIN = planar([1.0] * 7)
PARAMS = AvoidanceParams(0.8, 0.5, 0.5)
PERIOD = 0.5  # s: long, so the links turn a lot within one step


def _distances(q: np.ndarray, centers: np.ndarray) -> np.ndarray:
    return reference_pair_distances(CHAIN, q, centers)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 3))
def test_every_pair_keeps_the_discrete_bound_one_period_on(seed: int, k: int) -> None:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-0.9, 0.9, 7)
    starts, ends = reference_segments(CHAIN, q)
    centers = np.zeros((k, 3))
    for j in range(k):
        i = rng.integers(1, 6)
        x = starts[i] + rng.uniform() * (ends[i] - starts[i])
        angle = rng.uniform(0, 2 * np.pi)
        centers[j, :2] = x[:2] + rng.uniform(0.3, 0.7) * np.array([np.cos(angle), np.sin(angle)])
    radius = 0.25
    d0 = _distances(q, centers)
    assume(d0.min() > radius)
    spheres = SphereArrays(
        centers, np.zeros((k, 3)), np.full(k, radius), np.full(k, 0.8), np.full(k, 0.5)
    )
    xd = rng.normal(size=2) * 2.0  # a fast path command: the steps are long
    qd = Controller(CHAIN, PARAMS, "gp-wadv", period=PERIOD).evaluate(q, xd, spheres).qd
    d1 = _distances(q + PERIOD * qd, centers)
    d_stop = radius + DAMPER_MARGIN * (0.8 - radius)
    gamma = min(1.0, PARAMS.escape_speed * PERIOD / (0.8 - d_stop))
    h0, h1 = d0 - d_stop, d1 - d_stop
    active = d0 < 0.8
    allowed = np.where(h0 > 0, (1 - gamma) * h0, h0)
    # the check's give: a share of the band between d_s and the static floor
    give = DISCRETE_GIVE * (1 - STATIC_FLOOR) * DAMPER_MARGIN * (0.8 - radius)
    assert np.all(h1[active] >= allowed[active] - give - 1e-9)
    assert d1.min() > radius  # and so no contact at the end of the step


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_the_step_is_scaled_by_the_largest_admissible_factor(seed: int) -> None:
    """`_damped_step` returns the first of qd, qd / 2, ..., qd / 16, 0 whose middle and end states
    keep the discrete bound (with half the decay at the middle, give or take `DISCRETE_GIVE`) of
    every pair in its zone there or at the start (checked here on independent distances), not
    merely an admissible one."""
    from sidestep.control.law import _damped_step
    from sidestep.robots.kinematics import body_segments, joint_poses

    rng = np.random.default_rng(seed)
    q = rng.uniform(-0.9, 0.9, 7)
    starts, ends = reference_segments(CHAIN, q)
    i = rng.integers(1, 6)
    x = starts[i] + rng.uniform() * (ends[i] - starts[i])
    angle = rng.uniform(0, 2 * np.pi)
    center = np.zeros((1, 3))
    center[0, :2] = x[:2] + rng.uniform(0.3, 0.7) * np.array([np.cos(angle), np.sin(angle)])
    radius = 0.25
    d0 = _distances(q, center)[:, 0]
    assume(d0.min() > radius)
    spheres = SphereArrays(
        center, np.zeros((1, 3)), np.array([radius]), np.full(1, 0.8), np.full(1, 0.5)
    )
    qd = rng.normal(size=7)  # any velocity, as the damper's input may be
    law = Controller(CHAIN, PARAMS, "gp-wadv", period=PERIOD)._law
    arrays = CHAIN.arrays()
    starts, ends = body_segments(arrays, *joint_poses(arrays, q)[:2])
    unbounded = np.full(7, np.inf)
    got = _damped_step(
        arrays, q, qd, spheres, law, starts, ends, _distances(q, center), -unbounded, unbounded
    )
    d_stop = radius + DAMPER_MARGIN * (0.8 - radius)
    gamma = min(1.0, PARAMS.escape_speed * PERIOD / (0.8 - d_stop))
    h0 = d0 - d_stop
    # the check's give: a share of the band between d_s and the static floor
    give = DISCRETE_GIVE * (1 - STATIC_FLOOR) * DAMPER_MARGIN * (0.8 - radius)

    def holds(scale: float) -> bool:
        for part in (0.5, 1.0):
            allowed = np.where(h0 > 0, (1 - part * gamma) * h0, h0) - give
            d1 = _distances(q + part * scale * PERIOD * qd, center)[:, 0]
            counted = (d0 < 0.8) | (d1 < 0.8)  # in the zone at the start or there
            if not np.all(d1[counted] - d_stop >= allowed[counted] - 1e-12):
                return False
        return True

    expected = next((s for s in (1.0, 0.5, 0.25, 0.125, 0.0625) if holds(s)), 0.0)
    assert np.array_equal(got, expected * qd)


def test_a_sphere_coming_faster_than_the_damper_allows_is_not_met_by_slowing_down() -> None:
    """A sphere crossing the upper arm at 0.23 m/s, faster than any slowed step keeps the damper's
    one-period bound: the arm keeps the filter's full escape (slowing down held the arm in the
    sphere's way, which hit it at t = 0.9 s) and reaches, clear at every step."""
    problem = load_scenario(
        Path(__file__).parent / "data" / "panda-elbow-crossing-0081.yaml"  # suite seed 0
    ).problem
    trajectory = plan(problem)
    assert trajectory.status == "reached", trajectory.reason
    assert trajectory.min_clearance.min() > 0.0


def test_a_static_sphere_is_never_given_up_for_a_moving_one() -> None:
    """Cluttered Panda scenario (suite panda-cluttered, seed 0, scenario 49): a sphere moving at
    0.09 m/s drives the forearm toward a static one, and no slowed step keeps both bounds. The
    one-period check once took the step with the largest least slack over all pairs, which gave
    up the static sphere (contact at t = 7.9 s); it now keeps every static sphere out of the inner
    tenth of the damper's margin, and only the moving sphere may reach the arm."""
    from sidestep.planning.sweep import clearances

    problem = load_scenario(Path(__file__).parent / "data" / "panda-cluttered-0049.yaml").problem
    trajectory = plan(problem)
    spheres = problem.obstacles.spheres
    static = [j for j, s in enumerate(spheres) if s.motion.is_static]
    assert static == [1, 2]
    least = min(
        clearances(problem.chain, q, problem.obstacles, float(t))[:, static].min()
        for t, q in zip(trajectory.t, trajectory.q, strict=True)
    )
    assert least > 0.0
    if trajectory.status != "reached":
        hit = re.search(r"hit sphere (\d+)", trajectory.reason)
        assert trajectory.status == "collision" and hit is not None, trajectory.reason
        assert int(hit.group(1)) not in static
