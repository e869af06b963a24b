"""Playing servo commands on a Dynamixel bus (protocol 1.0, through dynamixel-sdk).

Per tick, one sync-write instruction sets every servo's goal position and moving speed (the
control table's addresses 30-33, four bytes per servo); a stepper-driven joint gets one ASCII
line ``STEP <absolute steps>\\n`` on its own serial port (what a small stepper controller, e.g.
AccelStepper's ``moveTo``, takes). Ticks follow an absolute schedule (tick k at start + t[k]),
so lateness never accumulates. A dry run writes every packet, as hexadecimal bytes, to a text
stream instead of a port and never sleeps.

Before the first tick every servo is pinged (and must answer with the map's model number), its
torque switched on, and the arm sent to the trajectory's start at `APPROACH_RPM`, then given
``settle`` seconds to get there. Ctrl-C stops the ticks and holds the arm where it is: each
servo's present position is read back and sent as its goal.
"""

from __future__ import annotations

import io
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TextIO

import numpy as np

from sidestep.errors import ExtraUnavailableError, OutputError
from sidestep.export.servo import Commands, ServoModel
from sidestep.export.timing import EXPORT_EXTRA

#: Moving speed of the approach to the start, rpm at the servo.
APPROACH_RPM = 10.0

#: A servo is pinged up to this many times before it counts as absent.
PING_TRIES = 3


def _sdk() -> Any:
    try:
        import dynamixel_sdk
    except ImportError as error:
        raise ExtraUnavailableError("servo playback", str(error), EXPORT_EXTRA) from None
    return dynamixel_sdk


def _words(*values: int) -> list[int]:
    """Little-endian 2-byte words, as protocol 1.0 sends them."""
    return [byte for v in values for byte in (int(v) & 0xFF, (int(v) >> 8) & 0xFF)]


class _PacketLog:
    """A stand-in for dynamixel-sdk's `PortHandler` that prints what would be written."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.is_using = False
        self.label = ""

    def clearPort(self) -> None:  # noqa: N802 (dynamixel-sdk's name)
        """Nothing to clear."""

    def writePort(self, packet: list[int]) -> int:  # noqa: N802
        self.stream.write(f"{self.label}: {' '.join(f'{b:02X}' for b in packet)}\n")
        return len(packet)


class DynamixelBus:
    """The servos of one map on one port (or, for a dry run, on a text stream).

    Args:
        model: the servo model.
        ids: the servos' ids.
        port: the serial device, e.g. ``/dev/ttyUSB0``; None for a dry run.
        baudrate: bit/s.
        log: where a dry run writes its packets.
    """

    def __init__(
        self,
        model: ServoModel,
        ids: tuple[int, ...],
        port: str | None,
        baudrate: int,
        log: TextIO | None = None,
    ) -> None:
        sdk = _sdk()
        self.sdk, self.model, self.ids = sdk, model, ids
        self.packets = sdk.PacketHandler(1.0)
        self.dry = port is None
        if port is None:
            self.port: Any = _PacketLog(log if log is not None else io.StringIO())
        else:
            self.port = sdk.PortHandler(port)
            try:
                opened = self.port.openPort() and self.port.setBaudRate(baudrate)
            except Exception as error:  # pyserial's SerialException, OSError
                raise OutputError(f"{port}: cannot open the servo bus ({error})") from None
            if not opened:
                raise OutputError(f"{port}: cannot open the servo bus at {baudrate} bit/s")

    def label(self, text: str) -> None:
        """Name the next packets in a dry run's log."""
        if self.dry:
            self.port.label = text

    def check(self) -> None:
        """Ping every servo (up to `PING_TRIES` times); each must answer with the model's
        number.

        Raises:
            OutputError: a servo that does not answer or is another model.
        """
        if self.dry:
            return
        for servo_id in self.ids:
            for _ in range(PING_TRIES):  # a status packet lost on the half-duplex bus
                number, result, _ = self.packets.ping(self.port, servo_id)
                if result == self.sdk.COMM_SUCCESS:
                    break
            if result != self.sdk.COMM_SUCCESS:
                raise OutputError(
                    f"{self.port.getPortName()}: servo {servo_id} does not answer "
                    f"({self.packets.getTxRxResult(result)}); nothing was moved"
                )
            if number != self.model.model_number:
                raise OutputError(
                    f"{self.port.getPortName()}: servo {servo_id} is model {number}, not the "
                    f"{self.model.name} ({self.model.model_number}); nothing was moved"
                )

    def torque_on(self) -> None:
        """Switch every servo's torque on (one sync-write)."""
        self._sync(self.model.torque_enable_address, 1, [[1] for _ in self.ids])

    def send(self, goals: np.ndarray, speeds: np.ndarray) -> None:
        """One sync-write of every servo's goal position and moving speed, shapes (s,)."""
        self._sync(
            self.model.goal_position_address,
            4,
            [_words(g, v) for g, v in zip(goals, speeds, strict=True)],
        )

    def hold(self) -> None:
        """Read every servo's present position and send it as its goal."""
        if self.dry:
            return
        present = []
        for servo_id in self.ids:
            value, result, _ = self.packets.read2ByteTxRx(
                self.port, servo_id, self.model.present_position_address
            )
            present.append(value if result == self.sdk.COMM_SUCCESS else None)
        known = [(i, p) for i, p in zip(self.ids, present, strict=True) if p is not None]
        speed = _approach_speed(self.model)
        self._sync(
            self.model.goal_position_address,
            4,
            [_words(position, speed) for _, position in known],
            tuple(i for i, _ in known),
        )

    def _sync(
        self, address: int, length: int, data: list[list[int]], ids: tuple[int, ...] | None = None
    ) -> None:
        """One sync-write of ``data[k]`` to servo ``ids[k]`` (default: every servo)."""
        ids = self.ids if ids is None else ids
        if not ids:
            return
        writer = self.sdk.GroupSyncWrite(self.port, self.packets, address, length)
        for servo_id, values in zip(ids, data, strict=True):
            writer.addParam(servo_id, values)
        result = writer.txPacket()
        if result != self.sdk.COMM_SUCCESS:
            raise OutputError(
                f"servo bus: sync-write failed ({self.packets.getTxRxResult(result)})"
            )

    def close(self) -> None:
        if not self.dry:
            self.port.closePort()


def _approach_speed(model: ServoModel) -> int:
    return max(1, round(APPROACH_RPM / model.rpm_per_speed_unit))


class StepperLine:
    """A stepper's targets as ``STEP <n>`` lines on a serial port (or a dry run's log)."""

    def __init__(self, port: str | None, baudrate: int, log: TextIO | None = None) -> None:
        self.log = log
        self.serial: Any = None
        if port is not None:
            try:
                import serial
            except ImportError as error:
                raise ExtraUnavailableError("stepper playback", str(error), EXPORT_EXTRA) from None
            try:
                self.serial = serial.Serial(port, baudrate, timeout=0)
            except (serial.SerialException, OSError) as error:
                raise OutputError(f"{port}: cannot open the stepper port ({error})") from None

    def send(self, label: str, steps: np.ndarray) -> None:
        """The targets of one tick, shape (r,)."""
        line = "".join(f"STEP {int(s)}\n" for s in steps).encode("ascii")
        if self.serial is not None:
            self.serial.write(line)
        elif self.log is not None:
            self.log.write(f"{label}: {line.decode('ascii').strip()}\n")

    def close(self) -> None:
        if self.serial is not None:
            self.serial.close()


@dataclass(frozen=True)
class PlayReport:
    """How a playback went.

    Attributes:
        ticks: ticks sent.
        total: ticks planned.
        interrupted: stopped by Ctrl-C (the arm held where it was).
        max_late: the latest a tick was sent after its scheduled time, s.
    """

    ticks: int
    total: int
    interrupted: bool
    max_late: float


def play(
    commands: Commands,
    bus: DynamixelBus,
    stepper: StepperLine | None,
    settle: float,
    clock: Callable[[], float] = time.perf_counter,
    sleep: Callable[[float], None] = time.sleep,
) -> PlayReport:
    """Send the commands tick by tick (see the module); Ctrl-C holds the arm and returns.

    Args:
        settle: s to wait at the start pose before the first tick.
    """
    bus.check()
    bus.label("torque on")
    bus.torque_on()
    approach = np.full(len(commands.ids), _approach_speed(bus.model))
    bus.label("start pose")
    bus.send(commands.goals[0], approach)
    if stepper is not None and commands.steps.shape[1]:
        stepper.send("start pose", commands.steps[0])
    sent, late = 0, 0.0
    try:
        if not bus.dry:
            sleep(settle)
        start = clock()
        for k in range(len(commands.t)):
            if not bus.dry:
                wait = start + commands.t[k] - clock()
                if wait > 0:
                    sleep(wait)
                late = max(late, clock() - start - commands.t[k])
            label = f"t = {commands.t[k]:.3f} s"
            bus.label(label)
            bus.send(commands.goals[k], commands.speeds[k])
            if stepper is not None and commands.steps.shape[1]:
                stepper.send(label, commands.steps[k])
            sent += 1
    except KeyboardInterrupt:
        bus.hold()
        return PlayReport(sent, len(commands.t), True, late)
    return PlayReport(sent, len(commands.t), False, late)
