"""Joint trajectories as servo commands: the map file, the servo models, the unit conversion.

A map file (YAML) says how each joint of the robot is driven::

    servo: ax-18a            # the servo model (optional; `sidestep play --servo` must agree)
    baudrate: 1000000
    joints:
      rail:   {type: stepper, length_per_step: 0.025, zero: 0, direction: 1, range: [-5, 250]}
      joint2: {type: servo, id: 2, zero: 512, direction: -1, gear_ratio: 1.0}
      ...

A ``servo`` joint is a Dynamixel position servo: ``zero`` is its goal position (servo units) at
joint position 0, ``direction`` +1 or -1, and ``gear_ratio`` the servo's radians per joint radian
(revolute joints) or ``length_per_rad`` the joint's travel per servo radian (a prismatic joint on
a rack and pinion or a belt; in the scenario's length unit, mm in the paper's files). A
``stepper`` joint (prismatic only) is a stepper-driven axis: ``length_per_step`` of travel per
step, ``zero`` its step count at joint position 0, an optional ``max_speed`` (length/s) and the
``baudrate`` of its controller's serial port (default 115200).
``range``: the joint positions the mechanism allows (optional, joint units); every target outside
it, or outside the servo's own range, is refused before anything moves.

AX-series servos (AX-12A, AX-18A; Dynamixel protocol 1.0): goal position 0-1023 over 300 degrees,
moving speed in units of 0.111 rpm (1-1023; 0 would mean "as fast as possible" and is never sent).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from sidestep.arrays import FloatArray, IntArray
from sidestep.errors import ScenarioError
from sidestep.export.timing import Samples
from sidestep.robots.chain import PRISMATIC, Chain


@dataclass(frozen=True)
class ServoModel:
    """A Dynamixel servo model of the AX series (protocol 1.0, its control table).

    Attributes:
        name: e.g. ``"ax-18a"``.
        model_number: what the servo answers at address 0.
        rated_rpm: no-load speed at 12 V (datasheet), the fastest any command may ask.
        position_max: goal positions are 0..position_max over ``position_span_deg``.
        rpm_per_speed_unit: one unit of moving speed, rpm.
    """

    name: str
    model_number: int
    rated_rpm: float
    position_max: int = 1023
    position_span_deg: float = 300.0
    rpm_per_speed_unit: float = 0.111
    speed_max: int = 1023
    torque_enable_address: int = 24
    goal_position_address: int = 30  # goal position (2 bytes), then moving speed (2 bytes)
    present_position_address: int = 36

    @property
    def units_per_rad(self) -> float:
        """Goal-position units per servo radian."""
        return self.position_max / math.radians(self.position_span_deg)

    @property
    def rated_speed(self) -> float:
        """`rated_rpm` in rad/s."""
        return self.rated_rpm * 2 * math.pi / 60


SERVOS = {
    "ax-18a": ServoModel("ax-18a", model_number=18, rated_rpm=97.0),
    "ax-12a": ServoModel("ax-12a", model_number=12, rated_rpm=59.0),
}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


Range = tuple[float, float]


class ServoJoint(_Strict):
    """A joint driven by a Dynamixel position servo (see the module)."""

    type: Literal["servo"]
    id: int = Field(ge=0, le=252)
    zero: float = Field(allow_inf_nan=False)
    direction: Literal[1, -1] = 1
    gear_ratio: float | None = Field(default=None, gt=0, allow_inf_nan=False)
    length_per_rad: float | None = Field(default=None, gt=0, allow_inf_nan=False)
    range: Range | None = None


class StepperJoint(_Strict):
    """A prismatic joint driven by a stepper (see the module)."""

    type: Literal["stepper"]
    length_per_step: float = Field(gt=0, allow_inf_nan=False)
    zero: int = 0
    direction: Literal[1, -1] = 1
    max_speed: float | None = Field(default=None, gt=0)
    range: Range | None = None
    baudrate: int = Field(default=115_200, gt=0)


class ServoMapSpec(_Strict):
    """The map file's schema."""

    servo: str | None = None
    baudrate: int = Field(default=1_000_000, gt=0)
    joints: dict[str, Annotated[ServoJoint | StepperJoint, Field(discriminator="type")]]

    @model_validator(mode="after")
    def _ordered_ranges(self) -> ServoMapSpec:
        for name, joint in self.joints.items():
            if joint.range is not None and not joint.range[0] < joint.range[1]:
                raise ValueError(f"joints.{name}.range: the lower end must be below the upper")
        return self


def _validation_error(source: str, error: ValidationError) -> ScenarioError:
    details = error.errors()[0]
    tags = {"servo", "stepper"}
    loc = [str(p) for k, p in enumerate(details["loc"]) if not (k == 2 and p in tags)]
    reason = details["msg"].removeprefix("Value error, ")
    if details["type"] == "extra_forbidden":
        reason = "unknown field"
    elif details["type"] == "missing":
        reason = "required field is missing"
    field = ".".join(loc)
    if ": " in reason and not field:  # a model-level check names its own field
        field, reason = reason.split(": ", 1)
    return ScenarioError(source, field, reason)


@dataclass(frozen=True, eq=False)
class ServoMap:
    """A map file validated against a robot: every joint mapped once, in the chain's order.

    Attributes:
        source: the file.
        model: the servo model.
        baudrate: of the bus, bit/s.
        joints: per joint of the chain, its entry.
        chain: the robot.
    """

    source: str
    model: ServoModel
    baudrate: int
    joints: tuple[ServoJoint | StepperJoint, ...]
    chain: Chain

    @property
    def stepper_baudrate(self) -> int:
        """The first stepper's serial speed, bit/s (115200 without one)."""
        return next((j.baudrate for j in self.joints if isinstance(j, StepperJoint)), 115_200)

    @property
    def servo_ids(self) -> tuple[int, ...]:
        """The servos' ids, in joint order."""
        return tuple(j.id for j in self.joints if isinstance(j, ServoJoint))

    def velocity_cap(self) -> FloatArray:
        """The fastest each joint can be moved, shape (n,) (rad/s or length/s; inf: no cap):
        the servo's rated speed through its gearing, a stepper's ``max_speed``."""
        cap = np.full(len(self.joints), np.inf)
        for i, joint in enumerate(self.joints):
            if isinstance(joint, ServoJoint):
                cap[i] = self.model.rated_speed * _servo_rad_to_joint(joint)
            elif joint.max_speed is not None:
                cap[i] = joint.max_speed
        return cap


def _servo_rad_to_joint(joint: ServoJoint) -> float:
    """Joint units per servo radian."""
    if joint.length_per_rad is not None:
        return joint.length_per_rad
    return 1.0 / (joint.gear_ratio or 1.0)


def load_servo_map(path: Path, chain: Chain, servo: str | None = None) -> ServoMap:
    """Read and validate a map file for ``chain``.

    Args:
        servo: the servo model asked for on the command line (must agree with the file's).

    Raises:
        ScenarioError: unreadable, invalid, or not matching the chain (names file and field).
    """
    source = str(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise ScenarioError(source, "", f"cannot be read ({error.strerror})") from None
    except yaml.YAMLError as error:
        raise ScenarioError(source, "", f"invalid YAML ({error})") from None
    try:
        spec = ServoMapSpec.model_validate(data)
    except ValidationError as error:
        raise _validation_error(source, error) from None
    name = spec.servo or servo
    if name is None or name not in SERVOS:
        raise ScenarioError(source, "servo", f"{name!r} is not a known servo ({', '.join(SERVOS)})")
    if servo is not None and servo != name:
        raise ScenarioError(source, "servo", f"is {name!r}, but --servo asks for {servo!r}")
    known = set(chain.joint_names)
    for joint_name in spec.joints:
        if joint_name not in known:
            raise ScenarioError(
                source, f"joints.{joint_name}", f"the robot has no such joint ({', '.join(known)})"
            )
    entries = []
    for joint_name, kind in zip(chain.joint_names, chain.joint_types, strict=True):
        field = f"joints.{joint_name}"
        if joint_name not in spec.joints:
            raise ScenarioError(source, field, "the joint is not mapped to a servo or stepper")
        entry = spec.joints[joint_name]
        _check_kind(source, field, entry, kind == PRISMATIC)
        entries.append(entry)
    owners: dict[int, str] = {}
    for joint_name, entry in zip(chain.joint_names, entries, strict=True):
        if isinstance(entry, ServoJoint):
            if entry.id in owners:
                raise ScenarioError(
                    source, f"joints.{joint_name}.id", f"{entry.id} is {owners[entry.id]}'s too"
                )
            owners[entry.id] = joint_name
    return ServoMap(source, SERVOS[name], spec.baudrate, tuple(entries), chain)


def _check_kind(source: str, field: str, entry: ServoJoint | StepperJoint, prismatic: bool) -> None:
    if isinstance(entry, StepperJoint):
        if not prismatic:
            raise ScenarioError(source, f"{field}.type", "a stepper drives a prismatic joint only")
        return
    if prismatic and entry.length_per_rad is None:
        raise ScenarioError(
            source,
            f"{field}.length_per_rad",
            "a prismatic joint on a servo needs its travel per rad",
        )
    if prismatic and entry.gear_ratio is not None:
        raise ScenarioError(source, f"{field}.gear_ratio", "is for revolute joints")
    if not prismatic and entry.length_per_rad is not None:
        raise ScenarioError(source, f"{field}.length_per_rad", "is for prismatic joints")


@dataclass(frozen=True, eq=False)
class Commands:
    """What is sent at each tick of a playback.

    Attributes:
        t: tick times from the start of the trajectory, s, shape (K,).
        ids: the servos' ids, shape (s,).
        goals: goal positions, servo units, shape (K, s).
        speeds: moving speeds, servo units (>= 1), shape (K, s): the speed that takes the servo
            from the previous tick's goal to this one in one tick.
        steps: stepper targets, absolute steps, shape (K, r), in the order of ``stepper_joints``.
        stepper_joints: names of the stepper-driven joints.
    """

    t: FloatArray
    ids: IntArray
    goals: IntArray
    speeds: IntArray
    steps: IntArray
    stepper_joints: tuple[str, ...]


def _refuse(
    servo_map: ServoMap, joint: int, what: str, values: FloatArray, bad: np.ndarray, t: FloatArray
) -> ScenarioError:
    k = int(np.argmax(bad))
    name = servo_map.chain.joint_names[joint]
    return ScenarioError(
        servo_map.source,
        f"joints.{name}",
        f"{what} at t = {t[k]:.4g} s: {values[k]:.6g} ({int(bad.sum())} of {len(t)} ticks out "
        "of range); nothing was sent",
    )


def servo_commands(samples: Samples, servo_map: ServoMap) -> Commands:
    """Goal positions, moving speeds and step targets of every tick (one tick per sample).

    Raises:
        ScenarioError: a joint target outside the map's ``range``, a goal outside the servo's
            0..1023, a speed beyond its rated speed or a stepper's ``max_speed`` (naming the
            joint, the time and the value).
    """
    model, t = servo_map.model, samples.t
    dt = np.diff(t, prepend=t[0] - (t[1] - t[0] if len(t) > 1 else 1.0))
    goals, speeds, steps = [], [], []
    for i, joint in enumerate(servo_map.joints):
        q = samples.q[:, i]
        if joint.range is not None:
            outside = (q < joint.range[0] - 1e-9) | (q > joint.range[1] + 1e-9)
            if outside.any():
                raise _refuse(servo_map, i, f"outside the map's range {joint.range}", q, outside, t)
        if isinstance(joint, StepperJoint):
            speed = np.abs(np.diff(q, prepend=q[0])) / dt
            fast = speed > (joint.max_speed or np.inf) * (1 + 1e-9)
            if fast.any():
                raise _refuse(
                    servo_map, i, f"speed beyond max_speed {joint.max_speed}", speed, fast, t
                )
            steps.append(np.rint(joint.zero + joint.direction * q / joint.length_per_step))
            continue
        units = joint.zero + joint.direction * q / _servo_rad_to_joint(joint) * model.units_per_rad
        goal = np.rint(units)
        outside = (goal < 0) | (goal > model.position_max)
        if outside.any():
            raise _refuse(
                servo_map,
                i,
                f"goal position outside the servo's 0..{model.position_max}",
                units,
                outside,
                t,
            )
        travel = np.abs(np.diff(q, prepend=q[0] - samples.qd[0, i] * dt[0]))
        rpm = travel / dt / _servo_rad_to_joint(joint) * 60 / (2 * math.pi)
        fast = rpm > model.rated_rpm * (1 + 1e-9)
        if fast.any():
            raise _refuse(
                servo_map,
                i,
                f"speed beyond the {model.name}'s rated {model.rated_rpm:g} rpm",
                rpm,
                fast,
                t,
            )
        speeds.append(np.clip(np.ceil(rpm / model.rpm_per_speed_unit - 1e-9), 1, model.speed_max))
        goals.append(goal)
    stepper_joints = tuple(
        name
        for name, joint in zip(servo_map.chain.joint_names, servo_map.joints, strict=True)
        if isinstance(joint, StepperJoint)
    )

    def table(columns: list[FloatArray]) -> IntArray:
        return np.column_stack(columns).astype(np.int64) if columns else np.zeros((len(t), 0), int)

    return Commands(
        t,
        np.array(servo_map.servo_ids, dtype=np.int64),
        table(goals),
        table(speeds),
        table(steps),
        stepper_joints,
    )
