"""A simulated Dynamixel protocol-1.0 bus on a pseudo-terminal, for playback tests.

`FakeBus` opens a pty pair: the code under test opens the slave side (``bus.port``) as a serial
port; a thread on the master side parses instruction packets (FF FF ID LENGTH INSTRUCTION
PARAMETERS CHECKSUM, checksum verified), answers PING and READ with status packets from each
servo's control table, applies WRITE and SYNC WRITE to the tables, and records every
instruction with the time it arrived. Written independently of dynamixel-sdk, from the protocol
1.0 description.
"""

from __future__ import annotations

import os
import select
import threading
import time
import tty
from dataclasses import dataclass, field

PING, READ, WRITE, SYNC_WRITE = 0x01, 0x02, 0x03, 0x83
BROADCAST = 0xFE
GOAL_POSITION, MOVING_SPEED, PRESENT_POSITION, TORQUE_ENABLE = 30, 32, 36, 24


@dataclass
class Received:
    """One instruction packet as it arrived."""

    time: float
    servo_id: int
    instruction: int
    parameters: bytes


@dataclass
class FakeBus:
    """Servos of one model number on a pseudo-terminal (see the module)."""

    ids: tuple[int, ...]
    model_number: int = 18
    received: list[Received] = field(default_factory=list)
    bad_checksums: int = 0
    _last_read: float = 0.0

    def __post_init__(self) -> None:
        self.master, slave = os.openpty()
        tty.setraw(slave)
        self.port = os.ttyname(slave)
        self._slave = slave  # kept open so the pty stays alive between opens
        self.tables = {i: bytearray(74) for i in self.ids}
        for table in self.tables.values():
            table[0:2] = self.model_number.to_bytes(2, "little")
            table[3] = 0  # the id byte is not used by the fake
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        os.close(self.master)
        os.close(self._slave)

    def packets(self, quiet: float = 0.2) -> list[Received]:
        """Everything received, once the line has been quiet for ``quiet`` s (what was written
        before the call has been read and handled by then)."""
        while (
            time.perf_counter() - self._last_read < quiet
            or select.select([self.master], [], [], 0)[0]
        ):
            time.sleep(quiet / 4)
        return list(self.received)

    def goal_writes(self) -> list[tuple[float, dict[int, tuple[int, int]]]]:
        """Every SYNC WRITE of goal position + moving speed: (time, {id: (goal, speed)})."""
        out = []
        for packet in self.packets():
            if packet.instruction != SYNC_WRITE or packet.parameters[0] != GOAL_POSITION:
                continue
            length = packet.parameters[1]
            body = packet.parameters[2:]
            entries = {}
            for k in range(0, len(body), length + 1):
                chunk = body[k : k + length + 1]
                entries[chunk[0]] = (
                    int.from_bytes(chunk[1:3], "little"),
                    int.from_bytes(chunk[3:5], "little"),
                )
            out.append((packet.time, entries))
        return out

    def _serve(self) -> None:
        buffer = bytearray()
        while not self._stop.is_set():
            ready, _, _ = select.select([self.master], [], [], 0.05)
            if not ready:
                continue
            try:
                buffer += os.read(self.master, 4096)
            except OSError:
                return
            arrived = time.perf_counter()
            self._last_read = arrived
            while True:
                start = buffer.find(b"\xff\xff")
                if start < 0 or len(buffer) < start + 4:
                    break
                length = buffer[start + 3]
                end = start + 4 + length
                if len(buffer) < end:
                    break
                packet = bytes(buffer[start:end])
                del buffer[:end]
                self._handle(packet, arrived)

    def _handle(self, packet: bytes, arrived: float) -> None:
        servo_id, instruction, parameters = packet[2], packet[4], packet[5:-1]
        if (~sum(packet[2:-1])) & 0xFF != packet[-1]:
            self.bad_checksums += 1
            return
        self.received.append(Received(arrived, servo_id, instruction, parameters))
        if instruction == SYNC_WRITE:
            address, length = parameters[0], parameters[1]
            body = parameters[2:]
            for k in range(0, len(body), length + 1):
                target = body[k]
                if target in self.tables:
                    self._write(target, address, body[k + 1 : k + 1 + length])
        elif servo_id in self.tables:
            if instruction == PING:
                self._status(servo_id, b"")
            elif instruction == READ:
                address, length = parameters[0], parameters[1]
                self._status(servo_id, bytes(self.tables[servo_id][address : address + length]))
            elif instruction == WRITE:
                self._write(servo_id, parameters[0], parameters[1:])
                self._status(servo_id, b"")

    def _write(self, servo_id: int, address: int, data: bytes) -> None:
        table = self.tables[servo_id]
        table[address : address + len(data)] = data
        if address <= GOAL_POSITION < address + len(data):  # the servo gets there at once
            table[PRESENT_POSITION : PRESENT_POSITION + 2] = table[
                GOAL_POSITION : GOAL_POSITION + 2
            ]

    def _status(self, servo_id: int, data: bytes) -> None:
        body = bytes([servo_id, len(data) + 2, 0]) + data
        os.write(self.master, b"\xff\xff" + body + bytes([(~sum(body)) & 0xFF]))
