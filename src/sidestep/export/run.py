"""`sidestep export` and `sidestep play` as functions: read a result folder, time it, write or
play it, and say what was done."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from sidestep.arrays import FloatArray
from sidestep.atomic import write_atomically
from sidestep.errors import OutputError, ScenarioError
from sidestep.export.formats import write_csv, write_json, write_yaml
from sidestep.export.limits import GivenLimits
from sidestep.export.result import load_result
from sidestep.export.ros import write_rosbag2
from sidestep.export.timed import TimedPlan, TimingChoice, limits_for, time_plan
from sidestep.export.timing import Samples

Writer = Callable[[Samples, tuple[str, ...], Path], None]

#: Export formats: their writer and the default output name in the result folder.
FORMATS: dict[str, tuple[Writer, str]] = {
    "csv": (write_csv, "joint_trajectory.csv"),
    "json-trajectory": (write_json, "joint_trajectory.json"),
    "yaml-trajectory": (write_yaml, "joint_trajectory.yaml"),
    "rosbag2": (write_rosbag2, "rosbag2"),
}


@dataclass(frozen=True)
class TimingRequest:
    """How to time a plan (see `sidestep.export.timed`).

    Attributes:
        rate: output samples per second.
        timing: ``auto``, ``optimal`` or ``planner``.
        velocity, acceleration: limits for joints the chain has none for (see
            `sidestep.export.limits`), or None.
        scenario: the scenario the folder was planned from (None: the built-in of its name).
    """

    rate: float
    timing: TimingChoice = "auto"
    velocity: GivenLimits | None = None
    acceleration: GivenLimits | None = None
    scenario: str | None = None


def describe(plan: TimedPlan) -> str:
    """One paragraph on the timing: which, why, how long, the limits and the re-check."""
    r = plan.report()
    lines = [
        f"{r['scenario']}: {r['timing']} timing, {r['duration']:.4g} s (planner: "
        f"{r['planner_duration']:.4g} s), {r['samples']} samples at {r['rate']:g} Hz",
        *(f"  {note}" for note in r["notes"]),
        f"  interpolation: {r['interpolation']}",
        "  re-checked collision-free"
        + ("" if r["min_clearance"] is None else f", min clearance {r['min_clearance']:.4g}"),
    ]
    if "limits" in r:
        limits = r["limits"]
        sources = set(limits["source"])
        origin = (
            f"every joint's {sources.pop()}"
            if len(sources) == 1
            else "; ".join(f"{j}: {s}" for j, s in zip(r["joints"], limits["source"], strict=True))
        )
        lines.append(
            f"  peak speed / limit {max(limits['peak_velocity_ratio']):.4f}, peak acceleration "
            f"/ limit {max(limits['peak_acceleration_ratio']):.4f} (limits: {origin})"
        )
    else:
        lines.append("  no joint limits known: the samples are not checked against any")
    return "\n".join(lines)


def _timed(
    folder: Path, request: TimingRequest, velocity_cap: FloatArray | None = None
) -> TimedPlan:
    path = load_result(folder, request.scenario)
    limits = limits_for(path, request.timing, request.velocity, request.acceleration, velocity_cap)
    return time_plan(path, limits, request.rate, request.timing)


def export_result(
    folder: Path, fmt: str, request: TimingRequest, out: Path | None = None
) -> tuple[Path, TimedPlan]:
    """Write the timed plan of a result folder as ``fmt`` (a key of `FORMATS`) to ``out``
    (default: ``folder / <format's name>``), its timing report beside it as
    ``<out>.timing.json``; return the path written and the plan."""
    writer, default = FORMATS[fmt]
    plan = _timed(folder, request)
    target = out if out is not None else folder / default
    try:
        writer(plan.samples, plan.path.chain.joint_names, target)
        report = json.dumps(plan.report(), indent=2, allow_nan=False) + "\n"
        write_atomically(target.with_name(target.name + ".timing.json"), report.encode())
    except OSError as error:
        raise OutputError(f"{target}: cannot write ({error.strerror or error})") from None
    return target, plan


@dataclass(frozen=True)
class PlayRequest:
    """Where and how to play (see `sidestep.export.bus`).

    Attributes:
        servo: the servo model's name.
        map_path: the map file.
        port: the servo bus's serial device (None: a dry run, printing the packets).
        rail_port: a stepper-driven joint's serial device (None: none, or a dry run).
        settle: s at the start pose before the first tick.
    """

    servo: str
    map_path: Path
    port: str | None
    rail_port: str | None = None
    settle: float = 2.0


def play_result(
    folder: Path, request: TimingRequest, where: PlayRequest, log: TextIO | None = None
) -> int:
    """Play a result folder on servos (or print the packets to ``log``, default stdout); the
    exit code (130 if stopped by Ctrl-C). Every target is checked before the port is opened."""
    log = sys.stdout if log is None else log
    from sidestep.export.bus import DynamixelBus, StepperLine, play
    from sidestep.export.servo import load_servo_map, servo_commands

    path = load_result(folder, request.scenario)
    servo_map = load_servo_map(where.map_path, path.chain, where.servo)
    limits = limits_for(
        path, request.timing, request.velocity, request.acceleration, servo_map.velocity_cap()
    )
    plan = time_plan(path, limits, request.rate, request.timing)
    commands = servo_commands(plan.samples, servo_map)
    dry = where.port is None
    if commands.steps.shape[1] and not dry and where.rail_port is None:
        raise ScenarioError(
            "<command line>",
            "--rail-port",
            f"the map drives {', '.join(commands.stepper_joints)} with a stepper: give its port",
        )
    print(describe(plan), file=log)
    bus = DynamixelBus(servo_map.model, servo_map.servo_ids, where.port, servo_map.baudrate, log)
    stepper = None
    try:
        stepper = StepperLine(None if dry else where.rail_port, servo_map.stepper_baudrate, log)
        report = play(commands, bus, stepper, where.settle)
    finally:
        bus.close()
        if stepper is not None:
            stepper.close()
    state = "stopped by Ctrl-C, holding position" if report.interrupted else "done"
    print(
        f"{'dry run' if dry else where.port}: {report.ticks} of {report.total} ticks sent, "
        f"{state}" + ("" if dry else f"; latest tick {report.max_late * 1e3:.1f} ms late"),
        file=log,
    )
    return 130 if report.interrupted else 0
