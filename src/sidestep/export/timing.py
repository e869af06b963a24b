"""Time parametrisation of a planned joint path, and its resampling at a fixed rate.

Two timings of the same planned states:

- **time-optimal** (`optimal_timing`): the joint path is a C² cubic spline through the planned
  states (SciPy's not-a-knot `CubicSpline`, through toppra's `SplineInterpolator`, parametrised by
  the planner's time scaled to [0, 1]), traversed as fast as the joint speed and acceleration
  limits allow by TOPP-RA (toppra), from rest to rest. toppra meets the limits at its grid points
  and keeps the path acceleration constant between them (``ParametrizeConstAccel``), so between
  grid points a joint can exceed a limit slightly; the timing is therefore checked on samples at
  `CHECK_RATE` (or the export rate, if higher) and recomputed with the offending joints' limits
  shrunk by what they exceeded, until every sample is within. Positions are C², velocities
  continuous, accelerations piecewise continuous.
- **planner** (`planner_timing`): the planner's own times kept, the states joined by a C² cubic
  spline with zero velocity at both ends (SciPy's clamped `CubicSpline`), for scenes with moving
  obstacles, where the timing is part of what keeps the arm clear.

Both evaluate exactly (no finite differences): positions, velocities and accelerations per sample.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.errors import ExtraUnavailableError, SidestepError
from sidestep.export.limits import JointLimits
from sidestep.export.result import PlannedPath

#: Samples per second on which the time-optimal timing is checked against the limits.
CHECK_RATE = 1000.0

#: The time-optimal timing is recomputed at most this many times to bring every sample within.
MAX_ROUNDS = 12

#: Grid points of TOPP-RA: 4 per planned state, within these bounds.
GRID_BOUNDS = (1000, 10000)

#: The pip requirement of time parametrisation, resampling to ROS formats and servo playback.
EXPORT_EXTRA = "sidestep[export]"

Curve = Callable[[FloatArray, int], FloatArray]


class TimingError(SidestepError):
    """A path that cannot be timed within the limits (toppra found no feasible timing)."""


@dataclass(frozen=True, eq=False)
class TimedPath:
    """A joint path as a function of time.

    Attributes:
        timing: ``"time-optimal"`` or ``"planner"``.
        duration: s; the path runs over [0, duration].
        interpolation: how positions between the planned states are made, in words.
        curve: ``curve(t, order)``: positions (order 0), velocities (1) or accelerations (2) at
            times ``t`` (s, shape (K,)), shape (K, n).
    """

    timing: Literal["time-optimal", "planner"]
    duration: float
    interpolation: str
    curve: Curve


@dataclass(frozen=True, eq=False)
class Samples:
    """A timed path sampled at a fixed rate (the last sample at the end, if off the grid).

    Attributes:
        rate: samples per second.
        t: s, shape (K,): 0, 1/rate, 2/rate, ..., duration.
        q, qd, qdd: positions, velocities and accelerations, each shape (K, n).
    """

    rate: float
    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray


def sample_times(duration: float, rate: float) -> FloatArray:
    """0, 1/rate, ... up to ``duration``, and ``duration`` itself last, shape (K,)."""
    count = int(np.floor(duration * rate + 1e-9)) + 1
    t = np.arange(count) / rate
    return t if duration - t[-1] <= 1e-9 / rate else np.append(t, duration)


def sample(timed: TimedPath, rate: float) -> Samples:
    """``timed`` at ``rate`` samples per second (positions, velocities, accelerations)."""
    t = sample_times(timed.duration, rate)
    return Samples(rate, t, timed.curve(t, 0), timed.curve(t, 1), timed.curve(t, 2))


def limit_ratios(samples: Samples, limits: JointLimits) -> tuple[FloatArray, FloatArray]:
    """Per joint, the largest sampled speed and acceleration over its limit, each shape (n,)."""
    return (
        np.abs(samples.qd).max(axis=0) / limits.velocity,
        np.abs(samples.qdd).max(axis=0) / limits.acceleration,
    )


def planner_timing(path: PlannedPath) -> TimedPath:
    """The planner's own times, the states joined by a clamped cubic spline (rest to rest)."""
    from scipy.interpolate import CubicSpline

    spline = CubicSpline(path.t - path.t[0], path.q, bc_type="clamped")
    return TimedPath(
        "planner",
        float(path.t[-1] - path.t[0]),
        "planner's times kept; C2 cubic spline through the planned states, zero velocity at "
        "both ends (scipy CubicSpline, clamped)",
        lambda t, order: spline(t, order),
    )


def _toppra() -> Any:
    try:
        import toppra
    except ImportError as error:
        raise ExtraUnavailableError("time-optimal timing", str(error), EXPORT_EXTRA) from None
    toppra.setup_logging("WARNING")
    return toppra


def _toppra_curve(path: PlannedPath, velocity: FloatArray, acceleration: FloatArray) -> Any:
    """toppra's rest-to-rest time-optimal trajectory within ``velocity`` and ``acceleration``."""
    ta = _toppra()
    from toppra import algorithm, constraint

    s = (path.t - path.t[0]) / (path.t[-1] - path.t[0])
    geometric = ta.SplineInterpolator(s, path.q)
    grid = np.linspace(0.0, 1.0, int(np.clip(4 * len(s), *GRID_BOUNDS)))
    instance = algorithm.TOPPRA(
        [
            constraint.JointVelocityConstraint(np.column_stack([-velocity, velocity])),
            constraint.JointAccelerationConstraint(
                np.column_stack([-acceleration, acceleration]),
                discretization_scheme=constraint.DiscretizationType.Interpolation,
            ),
        ],
        geometric,
        gridpoints=grid,
        parametrizer="ParametrizeConstAccel",
    )
    curve = instance.compute_trajectory(0.0, 0.0)
    if curve is None:
        raise TimingError(f"{path.source}: toppra found no timing within the joint limits")
    return curve


def _shrink(ratio: FloatArray) -> FloatArray:
    """Per joint, the factor that brings a sampled peak of ``ratio`` times its limit just below
    it (1 where it is within)."""
    return np.where(ratio > 1.0, (1 - 1e-3) / np.maximum(ratio, 1.0), 1.0)


def optimal_timing(
    path: PlannedPath, limits: JointLimits, check_rate: float = CHECK_RATE
) -> TimedPath:
    """The time-optimal timing of the planned path within ``limits``, every sample at
    ``check_rate`` within them (see the module).

    Raises:
        ExtraUnavailableError: toppra is not installed.
        TimingError: no feasible timing, or the samples still exceed a limit after
            `MAX_ROUNDS` recomputations.
    """
    scale_v = np.ones(path.chain.n_joints)
    scale_a = np.ones(path.chain.n_joints)
    for rounds in range(1, MAX_ROUNDS + 1):
        curve = _toppra_curve(path, limits.velocity * scale_v, limits.acceleration * scale_a)
        timed = TimedPath(
            "time-optimal",
            float(curve.duration),
            f"C2 cubic spline through the planned states (scipy CubicSpline, not-a-knot, "
            f"over the planner's time), timed by TOPP-RA (toppra) rest to rest, constant path "
            f"acceleration between its grid points; limits met on {check_rate:g} Hz samples "
            f"after {rounds} round(s)",
            curve,
        )
        ratio_v, ratio_a = limit_ratios(sample(timed, check_rate), limits)
        if ratio_v.max() <= 1.0 and ratio_a.max() <= 1.0:
            return timed
        # shrink just below what the samples showed, for the joints that exceeded
        scale_v = scale_v * _shrink(ratio_v)
        scale_a = scale_a * _shrink(ratio_a)
    raise TimingError(
        f"{path.source}: the time-optimal timing still exceeds the limits after {MAX_ROUNDS} "
        f"rounds (speed x{ratio_v.max():.4f}, acceleration x{ratio_a.max():.4f})"
    )
