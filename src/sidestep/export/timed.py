"""Choosing a plan's timing, sampling it and re-checking it: what export and playback send.

``timing="auto"``: a scene whose spheres all stand still is re-timed time-optimally within the
joint limits (`optimal_timing`); a scene with a moving sphere keeps the planner's timing, which is
part of how the arm kept clear. Either way the samples are re-checked for collision
(`recheck`); a time-optimal timing that fails it falls back to the planner's timing, which is
re-checked in turn. ``"optimal"`` re-times even with moving spheres (re-checked against them at
the new times, refused if it collides); ``"planner"`` keeps the planner's timing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.errors import ScenarioError, SidestepError
from sidestep.export.check import Recheck, recheck
from sidestep.export.limits import GivenLimits, JointLimits, resolve_limits
from sidestep.export.result import PlannedPath
from sidestep.export.timing import (
    CHECK_RATE,
    Samples,
    TimedPath,
    limit_ratios,
    optimal_timing,
    planner_timing,
    sample,
)

TimingChoice = Literal["auto", "optimal", "planner"]
TIMING_CHOICES: tuple[TimingChoice, ...] = ("auto", "optimal", "planner")


class RecheckError(SidestepError):
    """A timed path that collides: nothing is exported or played."""


@dataclass(frozen=True, eq=False)
class TimedPlan:
    """A plan timed, sampled at the output rate and re-checked collision-free.

    Attributes:
        path: the planned path it was made from.
        timed: the timing chosen.
        samples: at the output rate.
        limits: the limits it was timed within (None for the planner's timing without limits).
        check: the re-check of the samples (clear).
        notes: why this timing, and any fallback, in words.
    """

    path: PlannedPath
    timed: TimedPath
    samples: Samples
    limits: JointLimits | None
    check: Recheck
    notes: tuple[str, ...]

    def report(self) -> dict[str, Any]:
        """The timing's summary, as JSON-ready data."""
        names = list(self.path.chain.joint_names)
        out: dict[str, Any] = {
            "scenario": self.path.name,
            "source": self.path.source,
            "timing": self.timed.timing,
            "notes": list(self.notes),
            "interpolation": self.timed.interpolation,
            "moving_obstacles": self.path.moving_obstacles,
            "planner_duration": float(self.path.t[-1] - self.path.t[0]),
            "duration": self.timed.duration,
            "rate": self.samples.rate,
            "samples": len(self.samples.t),
            "joints": names,
            "collision_free": self.check.clear,
            "min_clearance": _finite(self.check.min_clearance),
            "peak_velocity": np.abs(self.samples.qd).max(axis=0).tolist(),
            "peak_acceleration": np.abs(self.samples.qdd).max(axis=0).tolist(),
        }
        if self.limits is not None:
            ratio_v, ratio_a = limit_ratios(self.samples, self.limits)
            out["limits"] = {
                "velocity": self.limits.velocity.tolist(),
                "acceleration": self.limits.acceleration.tolist(),
                "source": list(self.limits.sources),
                "peak_velocity_ratio": ratio_v.tolist(),
                "peak_acceleration_ratio": ratio_a.tolist(),
            }
        return out


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def limits_for(
    path: PlannedPath,
    timing: TimingChoice,
    velocity: GivenLimits | None = None,
    acceleration: GivenLimits | None = None,
    velocity_cap: FloatArray | None = None,
) -> JointLimits | None:
    """The limits the timing needs: required for a time-optimal timing (an error naming the
    missing flag otherwise), reported when available for the planner's timing."""
    needed = timing == "optimal" or (timing == "auto" and not path.moving_obstacles)
    try:
        return resolve_limits(path.chain, velocity, acceleration, velocity_cap)
    except ScenarioError:
        if needed:
            raise
        return None


#: The planner's timing is re-checked on at least this many samples per planner step.
SUBSTEPS = 20


def _checked(path: PlannedPath, timed: TimedPath, rate: float) -> tuple[Samples, Recheck]:
    """The output samples and the re-check of the timing on samples at least as fine: the sweep
    between two samples follows their straight chord, so the curve between coarse output
    samples is checked on finer ones (`CHECK_RATE` for a time-optimal timing; `SUBSTEPS` per
    planner step, at most `CHECK_RATE`, for the planner's, whose steps can last seconds)."""
    samples = sample(timed, rate)
    target = CHECK_RATE
    if timed.timing == "planner":
        target = min(CHECK_RATE, SUBSTEPS / float(np.diff(path.t).min()))
    fine = samples if rate >= target else sample(timed, _check_rate(rate, target))
    return samples, recheck(path, fine.t, fine.q)


def _check_rate(rate: float, target: float = CHECK_RATE) -> float:
    """A multiple of ``rate`` of at least ``target``: its samples include the output's."""
    return rate * math.ceil(target / rate)


def time_plan(
    path: PlannedPath,
    limits: JointLimits | None,
    rate: float,
    timing: TimingChoice = "auto",
) -> TimedPlan:
    """Time ``path`` (see the module), sample it at ``rate`` Hz and re-check it.

    Raises:
        ScenarioError: a time-optimal timing asked for without limits.
        RecheckError: every timing tried collides.
        TimingError, ExtraUnavailableError: see `optimal_timing`.
    """
    notes: list[str] = []
    optimal = timing == "optimal" or (timing == "auto" and not path.moving_obstacles)
    if timing == "auto":
        notes.append(
            "moving obstacles: the planner's timing kept"
            if path.moving_obstacles
            else "static scene: re-timed time-optimally within the joint limits"
        )
    if optimal:
        if limits is None:
            raise ScenarioError("<command line>", "--max-velocity", "limits are needed")
        timed = optimal_timing(path, limits, _check_rate(rate))
        samples, check = _checked(path, timed, rate)
        if check.clear:
            return TimedPlan(path, timed, samples, limits, check, tuple(notes))
        notes.append(
            f"the time-optimal timing collides at t = {check.contact_t:.4g} s"
            + ("; the planner's timing kept instead" if timing == "auto" else "")
        )
        if timing != "auto":
            raise RecheckError(f"{path.source}: {notes[-1]}")
    timed = planner_timing(path)
    samples, check = _checked(path, timed, rate)
    if not check.clear:
        raise RecheckError(
            f"{path.source}: the planner's timing, interpolated, collides at "
            f"t = {check.contact_t:.4g} s"
        )
    if limits is not None:
        names = path.chain.joint_names
        for kind, ratios in zip(
            ("speed", "acceleration"), limit_ratios(samples, limits), strict=True
        ):
            worst = int(np.argmax(ratios))
            if ratios[worst] > 1.0:
                notes.append(
                    f"the planner's timing exceeds {names[worst]}'s {kind} limit "
                    f"{ratios[worst]:.3g} times"
                )
    return TimedPlan(path, timed, samples, limits, check, tuple(notes))
