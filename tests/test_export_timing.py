"""Time parametrisation, resampling and the collision re-check (sidestep.export), on paths made
here (no planner): the limits checked from the samples, the re-check against dense sampling."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sidestep.errors import ScenarioError
from sidestep.export.check import recheck
from sidestep.export.limits import parse_limits, resolve_limits
from sidestep.export.result import PlannedPath
from sidestep.export.timed import RecheckError, time_plan
from sidestep.export.timing import optimal_timing, planner_timing, sample, sample_times
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere
from sidestep.planning.sweep import clearances
from sidestep.robots import planar, sliding

pytest.importorskip("toppra")

#: Relative tolerance on the limits at every sample: the timing is made to meet them exactly on
#: its 1 kHz check samples, so only rounding is allowed.
LIMIT_TOLERANCE = 1e-9

ARM = planar([1.0, 1.0, 1.0], link_radius=0.05)


def _sphere(center: tuple[float, float], radius: float, motion: Motion | None = None) -> Sphere:
    return Sphere(motion or Motion.static([*center, 0.0]), radius, radius + 0.5, radius + 0.2)


def _path(q: np.ndarray, spheres: tuple[Sphere, ...] = (), dt: float = 0.5) -> PlannedPath:
    return PlannedPath("test", "<test>", ARM, Obstacles(spheres), dt * np.arange(len(q)), q)


def _wavy(rng: np.random.Generator, states: int) -> np.ndarray:
    """A smooth random joint path of the 3-link arm, shape (states, 3)."""
    s = np.linspace(0, 1, states)[:, None]
    a, b, c = rng.uniform(-1.5, 1.5, (3, 1, 3))
    return a + b * s + c * np.sin(3 * np.pi * s)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    states=st.integers(4, 60),
    velocity=st.floats(0.2, 5.0),
    acceleration=st.floats(0.5, 20.0),
)
def test_optimal_timing_keeps_every_sample_within_the_limits(
    seed: int, states: int, velocity: float, acceleration: float
) -> None:
    rng = np.random.default_rng(seed)
    path = _path(_wavy(rng, states))
    scales = rng.uniform(0.5, 2.0, (2, 3))
    limits = resolve_limits(ARM, velocity * scales[0], acceleration * scales[1])
    samples = time_plan(path, limits, 1000.0).samples
    assert np.all(np.abs(samples.qd) <= limits.velocity * (1 + LIMIT_TOLERANCE))
    assert np.all(np.abs(samples.qdd) <= limits.acceleration * (1 + LIMIT_TOLERANCE))
    # rest to rest, through the planned start and end
    np.testing.assert_allclose(samples.q[[0, -1]], path.q[[0, -1]], atol=1e-9)
    np.testing.assert_allclose(samples.qd[[0, -1]], 0.0, atol=1e-6)
    # and time-optimal: some joint uses (nearly) all of one of its limits somewhere
    assert (
        max(
            (np.abs(samples.qd) / limits.velocity).max(),
            (np.abs(samples.qdd) / limits.acceleration).max(),
        )
        > 0.95
    )


def test_samples_are_consistent_derivatives() -> None:
    """Velocities and accelerations are the positions' derivatives (checked by differences).

    The acceleration jumps at toppra's grid points (constant path acceleration between them), so
    a difference straddling a jump differs from both sides: all but a few per cent match."""
    path = _path(_wavy(np.random.default_rng(3), 20))
    timed = optimal_timing(path, resolve_limits(ARM, np.full(3, 2.0), np.full(3, 8.0)))
    s = sample(timed, 1000.0)
    uniform = slice(0, len(s.t) - 1)  # the last sample may be off the grid
    q, qd = s.q[uniform], s.qd[uniform]
    np.testing.assert_allclose(np.gradient(q, 1e-3, axis=0)[1:-1], qd[1:-1], atol=5e-3)
    near = np.isclose(np.diff(qd, axis=0) / 1e-3, s.qdd[uniform][1:], atol=0.1)
    assert near.mean() > 0.97


@given(duration=st.floats(0.01, 50.0), rate=st.floats(1.0, 2000.0))
def test_sample_times_are_uniform_and_end_at_the_end(duration: float, rate: float) -> None:
    t = sample_times(duration, rate)
    assert t[0] == 0.0
    assert t[-1] == pytest.approx(duration, abs=1e-9)
    steps = np.diff(t)
    assert np.all(steps > 0)
    np.testing.assert_allclose(steps[:-1], 1.0 / rate, rtol=1e-9)
    assert steps[-1] <= 1.0 / rate * (1 + 1e-9)


def test_retimed_path_is_rechecked_collision_free_and_a_collision_is_refused() -> None:
    """A path bending round a circle passes; the same path through a second circle is refused:
    the time-optimal timing collides, so does the planner's, so nothing is returned."""
    q = np.column_stack([np.linspace(0.0, 1.2, 30), np.full(30, -0.3), np.full(30, -0.3)])
    clear = _path(q, (_sphere((0.0, 2.6), 0.3),))
    plan = time_plan(clear, resolve_limits(ARM, np.full(3, 1.0), np.full(3, 4.0)), 200.0)
    assert plan.timed.timing == "time-optimal" and plan.check.clear
    # the re-check's verdict agrees with dense sampling of the samples it was given
    dense = sample(plan.timed, 5000.0)
    least = min(clearances(ARM, qk, clear.obstacles, 0.0).min() for qk in dense.q)
    assert least > 0
    assert plan.check.min_clearance == pytest.approx(least, abs=1e-3)
    blocked = _path(q, (_sphere((0.0, 2.6), 0.3), _sphere((1.0, 2.0), 0.2)))
    with pytest.raises(RecheckError, match="collides at t"):
        time_plan(blocked, resolve_limits(ARM, np.full(3, 1.0), np.full(3, 4.0)), 200.0)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_recheck_finds_what_dense_sampling_finds(seed: int) -> None:
    """Between two samples the sweep stands in for dense sampling: a penetration that dense
    sampling of the straight chords finds deeper than a hair is found by the re-check too, and
    a contact the re-check reports is real (negative clearance at its joint positions)."""
    rng = np.random.default_rng(seed)
    q = _wavy(rng, 8)
    center = rng.uniform(-2.0, 2.0, 2)
    path = _path(q, (_sphere((float(center[0]), float(center[1])), 0.25),))
    found = recheck(path, path.t, path.q)
    chords = np.concatenate(
        [np.linspace(q[k], q[k + 1], 400, endpoint=False) for k in range(len(q) - 1)]
    )
    dense = min(clearances(ARM, qk, path.obstacles, 0.0).min() for qk in chords)
    if dense < -1e-3:
        assert not found.clear
    if not found.clear:
        assert found.contact_q is not None
        assert clearances(ARM, found.contact_q, path.obstacles, 0.0).min() <= 1e-9


def test_moving_obstacles_keep_the_planners_timing() -> None:
    q = np.column_stack([np.linspace(0.0, 0.6, 12), np.zeros(12), np.zeros(12)])
    moving = _sphere((0.0, 0.0), 0.2, Motion.linear([4.0, 3.0, 0.0], [4.0, 2.0, 0.0], 5.0))
    path = _path(q, (moving,))
    plan = time_plan(path, None, 100.0)
    assert plan.timed.timing == "planner"
    assert "moving obstacles: the planner's timing kept" in plan.notes
    assert plan.timed.duration == pytest.approx(path.t[-1])
    # the planned states are passed at the planner's times
    at_knots = planner_timing(path).curve(path.t, 0)
    np.testing.assert_allclose(at_knots, q, atol=1e-12)
    assert plan.report()["timing"] == "planner"
    # with limits it is too slow for, the notes say by how much
    tight = resolve_limits(ARM, np.full(3, 1e-3), np.full(3, 1e-3))
    notes = time_plan(path, tight, 100.0).notes
    assert any(
        note.startswith("the planner's timing exceeds joint1's speed limit") for note in notes
    )


def test_limits_from_flags_by_kind_name_or_joint() -> None:
    rail_arm = sliding([1.0, 1.0])
    by_kind = resolve_limits(
        rail_arm,
        parse_limits("prismatic=100,revolute=5", "--max-velocity"),
        parse_limits("rail=500,revolute=20", "--max-acceleration"),
    )
    np.testing.assert_array_equal(by_kind.velocity, [100, 5, 5])
    np.testing.assert_array_equal(by_kind.acceleration, [500, 20, 20])
    capped = resolve_limits(rail_arm, None, np.array([1.0, 2.0, 3.0]), np.array([50, 4, 9.0]))
    np.testing.assert_array_equal(capped.velocity, [50, 4, 9])
    assert capped.sources[0] == "velocity: actuator, acceleration: flag"


@pytest.mark.parametrize(
    ("velocity", "acceleration", "message"),
    [
        (None, "1,1,1", "has no such limit for rail, joint2, joint3"),
        ("5", "1,1,1", "mixes units"),
        ("5,5", "1,1,1", "needs 1 or 3 values"),
        ("elbow=5", "1,1,1", "elbow: not a joint"),
        ("1,1,1", "revolute=2", "no such limit for rail"),
    ],
)
def test_missing_or_ambiguous_limits_are_refused(
    velocity: str | None, acceleration: str, message: str
) -> None:
    rail_arm = sliding([1.0, 1.0])
    with pytest.raises(ScenarioError, match=message):
        resolve_limits(
            rail_arm,
            None if velocity is None else parse_limits(velocity, "--max-velocity"),
            parse_limits(acceleration, "--max-acceleration"),
        )


@pytest.mark.parametrize("text", ["0", "-1", "nan", "inf", "a", "rail=1,2"])
def test_limit_values_must_be_positive_numbers(text: str) -> None:
    with pytest.raises(ScenarioError, match="--max-velocity"):
        parse_limits(text, "--max-velocity")


def test_a_missing_extra_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without toppra the time-optimal timing is refused with the extra to install."""
    from sidestep.errors import ExtraUnavailableError

    monkeypatch.setitem(sys.modules, "toppra", None)  # `import toppra` then fails
    path = _path(_wavy(np.random.default_rng(0), 5))
    with pytest.raises(ExtraUnavailableError, match=r"pip install 'sidestep\[export\]'"):
        optimal_timing(path, resolve_limits(ARM, np.ones(3), np.ones(3)))
