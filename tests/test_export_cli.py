"""`sidestep export` and `sidestep play` end to end, on the paper's sliding-two-holes plan: the
formats read back (the rosbag with rosbags), playback against a simulated Dynamixel bus on a
pseudo-terminal (tests/fake_dynamixel.py), refusals before anything is written."""

from __future__ import annotations

import csv
import json
import math
import os
import select
import statistics
from pathlib import Path

import numpy as np
import pytest
import yaml

from fake_dynamixel import GOAL_POSITION, PRESENT_POSITION, READ, SYNC_WRITE, FakeBus
from sidestep.cli import EXIT_BAD_INPUT, EXIT_OK, main
from sidestep.export.bus import DynamixelBus, play
from sidestep.export.run import TimingRequest, _timed
from sidestep.export.servo import load_servo_map, servo_commands
from sidestep.outputs import write_results
from sidestep.planning.planner import plan
from sidestep.scenario import load_scenario

pytest.importorskip("toppra")
pytest.importorskip("rosbags")
pytest.importorskip("dynamixel_sdk")

DOCS = Path(__file__).resolve().parents[1] / "docs" / "playback"
LIMITS = [
    "--max-velocity",
    "prismatic=100,revolute=5",
    "--max-acceleration",
    "prismatic=500,revolute=20",
]
REQUEST = TimingRequest(
    1000.0,
    velocity={"prismatic": 100.0, "revolute": 5.0},
    acceleration={"prismatic": 500.0, "revolute": 20.0},
)
PLAY_ACCELERATION = ["--max-acceleration", "prismatic=500,revolute=20"]
PLAY_REQUEST = TimingRequest(50.0, acceleration={"prismatic": 500.0, "revolute": 20.0})

#: Playback timing, stated: every tick reaches the bus within this of its schedule (relative to
#: the first tick), and the mean period is within 1 % of 1 / rate.
TICK_TOLERANCE_S = 0.025


@pytest.fixture(scope="module")
def result(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The result folder of paper/sliding-two-holes, as `sidestep run` writes it."""
    problem = load_scenario("paper/sliding-two-holes").problem
    trajectory = plan(problem)
    assert trajectory.reached
    return write_results(problem, trajectory, tmp_path_factory.mktemp("out"), figures=False)


@pytest.fixture
def bus():
    fake = FakeBus(ids=(1, 2, 3, 4, 5, 6, 7))
    yield fake
    fake.close()


def test_rosbag_reads_back_as_the_trajectory(result: Path, tmp_path: Path) -> None:
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    bag = tmp_path / "bag"
    assert main(["export", str(result), "--format", "rosbag2", "-o", str(bag), *LIMITS]) == 0
    samples = _timed(result, REQUEST).samples
    store = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(bag) as reader:
        topics = {c.topic: c for c in reader.connections}
        assert topics["/joint_trajectory"].msgtype == "trajectory_msgs/msg/JointTrajectory"
        assert topics["/joint_states"].msgtype == "sensor_msgs/msg/JointState"
        messages = [
            (c.topic, stamp, store.deserialize_cdr(raw, c.msgtype))
            for c, stamp, raw in reader.messages()
        ]
    (trajectory,) = [m for topic, _, m in messages if topic == "/joint_trajectory"]
    states = [(stamp, m) for topic, stamp, m in messages if topic == "/joint_states"]
    names = ["rail", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7"]
    assert trajectory.joint_names == names
    assert len(trajectory.points) == len(samples.t) == len(states)
    for k in (0, 1, len(samples.t) // 2, len(samples.t) - 1):
        point = trajectory.points[k]
        np.testing.assert_array_equal(point.positions, samples.q[k])
        np.testing.assert_array_equal(point.velocities, samples.qd[k])
        np.testing.assert_array_equal(point.accelerations, samples.qdd[k])
        elapsed = point.time_from_start.sec + point.time_from_start.nanosec * 1e-9
        assert elapsed == pytest.approx(samples.t[k], abs=1e-9)
    stamps = np.array([stamp for stamp, _ in states]) * 1e-9
    np.testing.assert_allclose(stamps, samples.t, atol=1e-9)
    np.testing.assert_array_equal(np.array([m.position for _, m in states]), samples.q)
    np.testing.assert_array_equal(np.array([m.velocity for _, m in states]), samples.qd)
    assert all(m.name == names for _, m in states)
    # written again over itself: the old bag is replaced
    assert main(["export", str(result), "--format", "rosbag2", "-o", str(bag), *LIMITS]) == 0


def test_json_yaml_and_csv_hold_the_samples(result: Path, tmp_path: Path) -> None:
    samples = _timed(result, REQUEST).samples
    for fmt, name in (("json-trajectory", "t.json"), ("yaml-trajectory", "t.yaml")):
        out = tmp_path / name
        assert main(["export", str(result), "--format", fmt, "-o", str(out), *LIMITS]) == 0
        message = (
            yaml.safe_load(out.read_text())
            if fmt.startswith("yaml")
            else json.loads(out.read_text())
        )
        assert message["joint_names"][0] == "rail"
        points = message["points"]
        assert len(points) == len(samples.t)
        np.testing.assert_array_equal([p["positions"] for p in points], samples.q)
        np.testing.assert_array_equal([p["accelerations"] for p in points], samples.qdd)
        last = points[-1]["time_from_start"]
        assert last["sec"] + last["nanosec"] * 1e-9 == pytest.approx(samples.t[-1], abs=1e-9)
    out = tmp_path / "t.csv"
    assert main(["export", str(result), "--format", "csv", "-o", str(out), *LIMITS]) == 0
    with out.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0][:3] == ["t", "q_rail", "q_joint2"] and rows[0][-1] == "qdd_joint7"
    table = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(table[:, 0], samples.t)
    np.testing.assert_array_equal(table[:, 1:8], samples.q)
    report = json.loads((tmp_path / "t.csv.timing.json").read_text())
    assert report["timing"] == "time-optimal" and report["collision_free"] is True
    assert max(report["limits"]["peak_velocity_ratio"]) <= 1.0
    assert max(report["limits"]["peak_acceleration_ratio"]) <= 1.0
    assert report["duration"] < report["planner_duration"] / 10


def test_default_output_goes_into_the_result_folder(result: Path) -> None:
    assert main(["export", str(result), "--format", "json-trajectory", *LIMITS]) == EXIT_OK
    assert (result / "joint_trajectory.json").is_file()
    assert (result / "joint_trajectory.json.timing.json").is_file()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ([], "--max-velocity: the robot 'sliding-P6R' has no such limit for rail"),
        ([*LIMITS, "--scenario", "paper/case1"], "robot: has joints"),
        ([*LIMITS, "--rate", "0"], "--rate"),
    ],
)
def test_bad_export_input_exits_2(
    result: Path, extra: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    try:
        code = main(["export", str(result), "--format", "csv", "-o", "/nonexistent/x.csv", *extra])
    except SystemExit as stop:  # argparse's own checks exit
        code = stop.code
    assert code == EXIT_BAD_INPUT
    assert message in capsys.readouterr().err


def test_a_folder_that_is_not_a_result_or_a_bag_is_refused(
    result: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["export", str(tmp_path), "--format", "csv", *LIMITS]) == EXIT_BAD_INPUT
    assert "summary.json: cannot be read" in capsys.readouterr().err
    (tmp_path / "keep").mkdir()
    (tmp_path / "keep" / "mine.txt").write_text("mine")
    out = ["-o", str(tmp_path / "keep")]
    assert main(["export", str(result), "--format", "rosbag2", *out, *LIMITS]) == EXIT_BAD_INPUT
    assert "is not a rosbag2 folder" in capsys.readouterr().err
    assert (tmp_path / "keep" / "mine.txt").read_text() == "mine"


def _servo_rail_map(tmp_path: Path, **changes: dict[str, object]) -> Path:
    data = yaml.safe_load((DOCS / "sliding-ax18a-servo-rail.yaml").read_text())
    for joint, fields in changes.items():
        data["joints"][joint].update(fields)
    path = tmp_path / "servos.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _expected_goals(q: np.ndarray, servo_map_path: Path) -> np.ndarray:
    """Goal units computed here from the map's numbers: zero + direction * servo angle in
    degrees * 1023 / 300, the servo angle the joint's through its gear ratio or lever."""
    data = yaml.safe_load(servo_map_path.read_text())["joints"]
    columns = []
    for i, name in enumerate(_chain().joint_names):
        joint = data[name]
        servo_rad = (
            q[:, i] / joint["length_per_rad"]
            if "length_per_rad" in joint
            else (q[:, i] * joint.get("gear_ratio", 1.0))
        )
        columns.append(joint["zero"] + joint["direction"] * np.degrees(servo_rad) * 1023 / 300)
    return np.column_stack(columns)


def test_play_streams_the_trajectory_to_the_servos(
    result: Path, tmp_path: Path, bus: FakeBus, capsys: pytest.CaptureFixture[str]
) -> None:
    servo_map = _servo_rail_map(tmp_path)
    args = ["play", str(result), "--servo", "ax-18a", "--map", str(servo_map)]
    args += ["--port", bus.port, "--rate", "50", "--settle", "0", *PLAY_ACCELERATION]
    # timed here first: compiled work after the playback would hold the GIL while the fake's
    # thread has packets to read and stamp
    samples = _timed(result, PLAY_REQUEST, load_servo_map(servo_map, _chain()).velocity_cap())
    samples = samples.samples
    code = main(args)
    out, err = capsys.readouterr()
    assert code == EXIT_OK, err
    assert f"{len(samples.t)} of {len(samples.t)} ticks sent, done" in out
    writes = bus.goal_writes()
    assert bus.bad_checksums == 0
    pings = [p.servo_id for p in bus.packets() if p.instruction == 0x01]
    assert pings == [1, 2, 3, 4, 5, 6, 7]
    torque = [p for p in bus.packets() if p.instruction == SYNC_WRITE and p.parameters[0] == 24]
    assert len(torque) == 1
    ticks = writes[1:]  # the first goal write takes the arm to the start pose
    assert len(ticks) == len(samples.t)
    received = np.array([[entries[i][0] for i in range(1, 8)] for _, entries in ticks])
    expected = _expected_goals(samples.q, servo_map)
    assert np.abs(received - expected).max() <= 1.0  # within one servo unit, in order
    speeds = np.array([[entries[i][1] for i in range(1, 8)] for _, entries in ticks])
    assert speeds.min() >= 1 and speeds.max() <= 1023
    arrival = np.array([time for time, _ in ticks])
    lateness = (arrival - arrival[0]) - (samples.t - samples.t[0])
    assert np.abs(lateness).max() <= TICK_TOLERANCE_S
    periods = np.diff(arrival[:-1])  # the last tick is at the end time, off the 50 Hz grid
    assert statistics.mean(periods) == pytest.approx(1 / 50, rel=0.01)


def _chain():
    return load_scenario("paper/sliding-two-holes").problem.chain


def test_play_refuses_an_out_of_range_plan_before_any_write(
    result: Path, tmp_path: Path, bus: FakeBus, capsys: pytest.CaptureFixture[str]
) -> None:
    # joint2 works around -pi: with its zero at the servo's centre it would need goals below 0
    servo_map = _servo_rail_map(tmp_path, joint2={"zero": 512})
    args = ["play", str(result), "--servo", "ax-18a", "--map", str(servo_map)]
    args += ["--port", bus.port, "--settle", "0", *PLAY_ACCELERATION]
    assert main(args) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "joints.joint2: goal position outside the servo's 0..1023 at t = 0 s" in err
    assert "nothing was sent" in err
    assert bus.packets() == []
    limited = _servo_rail_map(tmp_path, rail={"range": [0.0, 50.0]})
    args[5] = str(limited)
    assert main(args) == EXIT_BAD_INPUT
    assert "joints.rail: outside the map's range (0.0, 50.0)" in capsys.readouterr().err
    assert bus.packets() == []


def test_a_missing_servo_stops_playback_before_any_write(
    result: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fake = FakeBus(ids=(1, 2, 3, 4, 5, 6))  # servo 7 is not on the bus
    try:
        args = ["play", str(result), "--servo", "ax-18a", "--map", str(_servo_rail_map(tmp_path))]
        assert main([*args, "--port", fake.port, *PLAY_ACCELERATION]) == EXIT_BAD_INPUT
        assert "servo 7 does not answer" in capsys.readouterr().err
        assert {p.instruction for p in fake.packets()} <= {0x01, READ}  # pings only
    finally:
        fake.close()


def test_play_needs_a_port_or_a_dry_run(result: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["play", str(result), "--servo", "ax-18a", "--map", str(DOCS / "sliding-ax18a.yaml")]
    assert main(args) == EXIT_BAD_INPUT
    assert "--port: give the bus's port, or --dry-run" in capsys.readouterr().err


def test_from_a_trajectory_in_memory() -> None:
    """The same timing from a plan in memory, without a result folder."""
    from sidestep.export import from_trajectory, resolve_limits, time_plan

    problem = load_scenario("paper/sliding-two-holes").problem
    path = from_trajectory(problem, plan(problem))
    limits = resolve_limits(path.chain, REQUEST.velocity, REQUEST.acceleration)
    timed = time_plan(path, limits, 100.0)
    assert timed.timed.timing == "time-optimal" and timed.check.clear


def test_ctrl_c_holds_the_arm_where_it_is(result: Path, tmp_path: Path, bus: FakeBus) -> None:
    servo_map = load_servo_map(_servo_rail_map(tmp_path), _chain(), "ax-18a")
    samples = _timed(result, PLAY_REQUEST, servo_map.velocity_cap()).samples
    commands = servo_commands(samples, servo_map)
    calls = []

    def sleep(seconds: float) -> None:
        calls.append(seconds)
        if len(calls) == 12:
            raise KeyboardInterrupt

    dynamixel = DynamixelBus(servo_map.model, servo_map.servo_ids, bus.port, 1_000_000)
    try:
        report = play(commands, dynamixel, None, settle=0.0, sleep=sleep)
    finally:
        dynamixel.close()
    assert report.interrupted and report.ticks < report.total
    reads = [p for p in bus.packets() if p.instruction == READ]
    # dynamixel-sdk's ping reads the model number (address 0); the hold, the present positions
    assert [(p.servo_id, p.parameters[0]) for p in reads] == [(i, 0) for i in range(1, 8)] + [
        (i, PRESENT_POSITION) for i in range(1, 8)
    ]
    writes = bus.goal_writes()
    last_tick, hold = writes[-2][1], writes[-1][1]
    assert {i: g for i, (g, _) in hold.items()} == {i: g for i, (g, _) in last_tick.items()}
    assert len(writes) == 1 + report.ticks + 1  # start pose, the ticks sent, the hold


def _packet(line: str) -> bytes:
    return bytes.fromhex(line.split(": ", 1)[1])


def test_dry_run_prints_the_packets_and_moves_nothing(
    result: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    servo_map = DOCS / "sliding-ax18a.yaml"  # the rail on a stepper
    args = ["play", str(result), "--servo", "ax-18a", "--map", str(servo_map), "--dry-run"]
    assert main([*args, *PLAY_ACCELERATION]) == EXIT_OK
    lines = capsys.readouterr().out.splitlines()
    packets = [_packet(line) for line in lines if line.startswith("t = ") and "STEP" not in line]
    steps = [int(line.rsplit(" ", 1)[1]) for line in lines if "STEP" in line]
    chain_map = load_servo_map(servo_map, _chain(), "ax-18a")
    samples = _timed(result, PLAY_REQUEST, chain_map.velocity_cap()).samples
    commands = servo_commands(samples, chain_map)
    assert len(packets) == len(samples.t) and len(steps) == len(samples.t) + 1
    for k, packet in enumerate(packets):
        assert packet[:5] == bytes([0xFF, 0xFF, 0xFE, len(packet) - 4, SYNC_WRITE])
        assert packet[5:7] == bytes([GOAL_POSITION, 4])
        assert (~sum(packet[2:-1])) & 0xFF == packet[-1]
        body = packet[7:-1]
        goals = [int.from_bytes(body[j + 1 : j + 3], "little") for j in range(0, len(body), 5)]
        assert goals == commands.goals[k].tolist()
    assert steps[1:] == commands.steps[:, 0].tolist()
    expected_steps = np.rint(samples.q[:, 0] / 0.00125)
    np.testing.assert_array_equal(steps[1:], expected_steps)


def test_a_stepper_rail_gets_its_step_lines(result: Path, bus: FakeBus) -> None:
    master, slave = os.openpty()
    try:
        import tty

        tty.setraw(slave)
        args = ["play", str(result), "--servo", "ax-18a", "--map", str(DOCS / "sliding-ax18a.yaml")]
        args += ["--port", bus.port, "--rail-port", os.ttyname(slave), "--settle", "0"]
        args += ["--rate", "20", *PLAY_ACCELERATION]
        assert main(args) == EXIT_OK
        text = b""
        while select.select([master], [], [], 0.2)[0]:
            text += os.read(master, 65536)
    finally:
        os.close(master)
        os.close(slave)
    lines = text.decode().splitlines()
    assert lines[0] == "STEP 0" and all(line.startswith("STEP ") for line in lines)
    assert len(lines) == len(bus.goal_writes())  # the start pose, then one per tick
    assert int(lines[-1].split()[1]) == round(_chain_end_rail(result) / 0.00125)


def _chain_end_rail(result: Path) -> float:
    return float(np.load(result / "trajectory.npz")["q"][-1, 0])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"joints": {"joint9": {"type": "servo", "id": 9, "zero": 512}}},
            "joints.joint9: the robot has no such joint",
        ),
        (
            {"joints": {"joint2": {"type": "servo", "id": 2, "zero": 512, "gera_ratio": 1}}},
            "joints.joint2.gera_ratio: unknown field",
        ),
        (
            {"joints": {"joint2": {"type": "stepper", "length_per_step": 0.1}}},
            "joints.joint2.type: a stepper drives a prismatic joint only",
        ),
        (
            {
                "joints": {
                    "rail": {
                        "type": "servo",
                        "id": 1,
                        "zero": 0,
                        "gear_ratio": 2.0,
                        "length_per_rad": 1.0,
                    }
                }
            },
            "joints.rail.gear_ratio: is for revolute joints",
        ),
        (
            {"joints": {"rail": {"type": "servo", "id": 1, "zero": 0}}},
            "joints.rail.length_per_rad: a prismatic joint on a servo needs",
        ),
        (
            {"joints": {"joint3": {"type": "servo", "id": 2, "zero": 512}}},
            "joints.joint3.id: 2 is joint2's too",
        ),
        (
            {"joints": {"joint2": {"type": "servo", "id": 300, "zero": 512}}},
            "joints.joint2.id: Input should be less than or equal to 252",
        ),
        (
            {"joints": {"joint2": {"type": "servo", "id": 2, "zero": 512, "range": [1, -1]}}},
            "joints.joint2.range: the lower end must be below the upper",
        ),
        ({"servo": "ax-12a"}, "servo: is 'ax-12a', but --servo asks for 'ax-18a'"),
        ({"servo": "mx-28"}, "servo: 'mx-28' is not a known servo"),
    ],
)
def test_bad_maps_are_refused_naming_the_field(
    tmp_path: Path, change: dict[str, object], message: str
) -> None:
    from sidestep.errors import ScenarioError

    data = yaml.safe_load((DOCS / "sliding-ax18a-servo-rail.yaml").read_text())
    for key, value in change.items():
        if key == "joints":
            data["joints"].update(value)  # type: ignore[arg-type]
        else:
            data[key] = value
    path = tmp_path / "servos.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError) as error:
        load_servo_map(path, _chain(), "ax-18a")
    assert str(error.value).startswith(f"{path}: {message}")


def test_unmapped_joint_is_refused(tmp_path: Path) -> None:
    from sidestep.errors import ScenarioError

    data = yaml.safe_load((DOCS / "sliding-ax18a.yaml").read_text())
    del data["joints"]["joint5"]
    path = tmp_path / "servos.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError, match=r"joints\.joint5: the joint is not mapped"):
        load_servo_map(path, _chain(), None)


def test_servo_units_of_the_ax_series() -> None:
    from sidestep.cli import SERVO_MODELS
    from sidestep.export.servo import SERVOS

    assert tuple(SERVOS) == SERVO_MODELS
    ax = SERVOS["ax-18a"]
    assert ax.units_per_rad == pytest.approx(1023 / math.radians(300))
    assert ax.rated_speed == pytest.approx(97 * 2 * math.pi / 60)


def test_the_planners_timing_too_fast_for_a_stepper_is_refused(
    result: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A speed cap the timing did not see (the planner's timing) is still enforced per tick."""
    data = yaml.safe_load((DOCS / "sliding-ax18a.yaml").read_text())
    data["joints"]["rail"]["max_speed"] = 0.01  # mm/s: slower than the plan's 0.5 mm/s
    path = tmp_path / "servos.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    args = ["play", str(result), "--servo", "ax-18a", "--map", str(path), "--dry-run"]
    assert main([*args, "--timing", "planner", "--rate", "1"]) == EXIT_BAD_INPUT
    assert "joints.rail: speed beyond max_speed 0.01" in capsys.readouterr().err
