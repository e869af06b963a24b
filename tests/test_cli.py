"""The command line: outputs, exit codes and bad input."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sidestep.cli import EXIT_BAD_INPUT, EXIT_OK, EXIT_PLAN_FAILED, main

CASE1 = {
    "name": "mini",
    "robot": {"type": "planar", "link_lengths": [1, 1, 1, 1, 1, 1, 1], "link_radius": 0.0},
    "q0": [0.1] * 7,
    "path": {"waypoints": [[2.2, 4.0]], "step": 0.1, "speed": 0.5, "tolerance": 0.001},
    "obstacles": [{"center": [2.0, 2.0], "radius": 1.0}],
    "avoidance": {
        "safety_radius": 1.5,
        "full_priority_radius": 1.0,
        "escape_speed": 0.5,
        "nullspace_gain": 6,
    },
    "max_steps": 5000,
}

SUMMARY_KEYS = {
    "scenario",
    "method",
    "status",
    "reached",
    "steps",
    "duration",
    "min_clearance",
    "min_clearance_link",
    "max_joint_speed",
    "max_joint_accel",
    "max_path_deviation",
    "waypoints_reached",
    "wall_time_s",
}


def write_yaml(path: Path, data: object) -> Path:
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_run_writes_every_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "paper/case1", "-o", str(tmp_path)])
    assert code == EXIT_OK
    folder = tmp_path / "paper-case1"
    names = {p.name for p in folder.iterdir()}
    assert {"trajectory.csv", "summary.json", "obstacles.json"} <= names
    assert {"joint_angles.png", "joint_velocities.png", "clearance.png", "snapshots.png"} <= names
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")], "staging left behind"
    with (folder / "trajectory.csv").open() as handle:
        rows = list(csv.reader(handle))
    expected = ["step", "t", *(f"q{i}" for i in range(1, 8)), *(f"qd{i}" for i in range(1, 8))]
    assert rows[0] == [*expected, "ee_x", "ee_y", "min_clearance"]
    summary = json.loads((folder / "summary.json").read_text())
    assert set(summary) >= SUMMARY_KEYS
    assert summary["status"] == "reached" and summary["reached"] is True
    assert len(rows) == summary["steps"] + 2  # header + step 0 .. steps
    assert [int(r[0]) for r in rows[1:]] == list(range(summary["steps"] + 1))
    assert min(float(r[-1]) for r in rows[1:]) == pytest.approx(summary["min_clearance"])
    obstacles = json.loads((folder / "obstacles.json").read_text())
    assert obstacles["spheres"][0]["center"] == [2.0, 2.0]
    assert obstacles["spheres"][0]["safety_radius"] == 1.5
    assert "paper/case1: reached" in capsys.readouterr().out


def test_ring_expanded_and_3d_columns(tmp_path: Path) -> None:
    code = main(["run", "paper/sliding-two-holes", "--no-figures", "-o", str(tmp_path)])
    assert code == EXIT_OK
    folder = tmp_path / "paper-sliding-two-holes"
    assert not list(folder.glob("*.png"))
    header = (folder / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[-4:] == ["ee_x", "ee_y", "ee_z", "min_clearance"]
    spheres = json.loads((folder / "obstacles.json").read_text())["spheres"]
    assert len(spheres) == 64  # two rings of 32
    assert all(len(s["center"]) == 3 for s in spheres)


def test_failed_plan_exits_1_and_still_writes(tmp_path: Path) -> None:
    code = main(["run", "paper/multiple", "--method", "pinv", "--no-figures", "-o", str(tmp_path)])
    assert code == EXIT_PLAN_FAILED
    summary = json.loads((tmp_path / "paper-multiple" / "summary.json").read_text())
    assert summary["status"] == "collision" and summary["reached"] is False
    assert "hit sphere" in summary["reason"]


def test_stall_is_a_status(tmp_path: Path) -> None:
    data = dict(CASE1, name="stall", stall_steps=5, max_steps=5000)
    # a target beyond reach: the arm stretches and stops making progress
    data["path"] = dict(CASE1["path"], waypoints=[[20.0, 0.0]])
    data["obstacles"] = []
    code = main(
        ["run", str(write_yaml(tmp_path / "s.yaml", data)), "--no-figures", "-o", str(tmp_path)]
    )
    assert code == EXIT_PLAN_FAILED
    summary = json.loads((tmp_path / "stall" / "summary.json").read_text())
    assert summary["status"] == "stalled"


def test_step_limit_is_a_status(tmp_path: Path) -> None:
    data = dict(CASE1, name="limit", max_steps=3)
    code = main(
        ["run", str(write_yaml(tmp_path / "s.yaml", data)), "--no-figures", "-o", str(tmp_path)]
    )
    assert code == EXIT_PLAN_FAILED
    summary = json.loads((tmp_path / "limit" / "summary.json").read_text())
    assert summary["status"] == "step_limit" and summary["steps"] == 3


def test_scenarios_lists_the_paper(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios"]) == EXIT_OK
    out = capsys.readouterr().out
    for name in ("paper/case1", "paper/case2", "paper/multiple", "paper/dynamic"):
        assert name in out
    assert "paper/sliding-two-holes" in out


def _without(data: dict, *keys: str) -> dict:
    out = dict(data)
    for key in keys:
        out.pop(key)
    return out


BAD = {
    "missing path": (_without(CASE1, "path"), "path", "required"),
    "missing obstacle radius": (
        dict(CASE1, obstacles=[{"center": [2.0, 2.0]}]),
        "obstacles[0].radius",
        "required",
    ),
    "waypoint of wrong length": (
        dict(CASE1, path=dict(CASE1["path"], waypoints=[[2.2, 4.0, 1.0]])),
        "path.waypoints[0]",
        "2 coordinates",
    ),
    "negative radius": (
        dict(CASE1, obstacles=[{"center": [2.0, 2.0], "radius": -1.0}]),
        "obstacles[0].radius",
        "greater than 0",
    ),
    "negative link radius": (
        dict(CASE1, robot=dict(CASE1["robot"], link_radius=-0.1)),
        "robot.link_radius",
        "must be at least 0 (got -0.1)",
    ),
    "q0 of the wrong size": (dict(CASE1, q0=[0.1] * 6), "q0", "7 joint values"),
    "start in collision": (
        dict(CASE1, obstacles=[{"center": [3.0, 0.3], "radius": 0.5}]),
        "q0",
        "collision",
    ),
    "unknown method in file": (dict(CASE1, method="magic"), "method", "unknown method"),
    "unknown field": (dict(CASE1, colour="red"), "colour", "unknown field"),
    "unknown robot type": (
        dict(CASE1, robot={"type": "hexapod", "link_lengths": [1.0]}),
        "robot",
        "hexapod",
    ),
    "zones out of order": (
        dict(CASE1, avoidance=dict(CASE1["avoidance"], full_priority_radius=2.0)),
        "avoidance",
        "smaller than safety_radius",
    ),
    "safety zone inside obstacle": (
        dict(CASE1, obstacles=[{"center": [2.0, 2.0], "radius": 1.6}]),
        "obstacles[0].safety_radius",
        "larger than the radius",
    ),
    "bad motion": (
        dict(CASE1, obstacles=[{"center": [2.0, 2.0], "radius": 1.0, "motion": {"to": [1, 1]}}]),
        "obstacles[0].motion",
        "both to and duration",
    ),
    "infinite step": (
        dict(CASE1, path=dict(CASE1["path"], step=float("inf"))),
        "path.step",
        "finite number",
    ),
    "bool where a count goes": (dict(CASE1, max_steps=True), "max_steps", "integer"),
    "motion start disagrees with centre": (
        dict(
            CASE1,
            obstacles=[
                {
                    "center": [2.0, 2.0],
                    "radius": 1.0,
                    "motion": {"points": [{"t": 0, "center": [5, 5]}, {"t": 1, "center": [6, 6]}]},
                }
            ],
        ),
        "obstacles[0].motion.points[0].center",
        "must equal the centre",
    ),
    "misspelt required key": (
        dict(CASE1, robot={"type": "planar", "link_lenghts": [1.0] * 7}),
        "robot.link_lenghts",
        "did you mean 'link_lengths'",
    ),
    "waypoint inside an obstacle": (
        dict(CASE1, path=dict(CASE1["path"], waypoints=[[2.1, 2.1]])),
        "path.waypoints[0]",
        "lies inside obstacles[0]",
    ),
    "ring on a planar arm": (
        dict(
            CASE1,
            obstacles=[
                {
                    "ring": {
                        "center": [0, 0, 5],
                        "normal": [0, 0, 1],
                        "ring_radius": 1,
                        "sphere_radius": 0.1,
                        "count": 8,
                    }
                }
            ],
        ),
        "obstacles[0].ring",
        "3-D robot",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_exits_2_naming_the_field(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data, field, words = BAD[case]
    path = write_yaml(tmp_path / "bad.yaml", data)
    code = main(["run", str(path), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert f"{path}: {field}" in err, err
    assert words in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists(), "nothing is written for bad input"


def test_bad_yaml_and_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: [unclosed\n", encoding="utf-8")
    assert main(["run", str(broken)]) == EXIT_BAD_INPUT
    assert "invalid YAML at line" in capsys.readouterr().err
    assert main(["run", str(tmp_path / "nope.yaml")]) == EXIT_BAD_INPUT
    assert "no such file or built-in scenario" in capsys.readouterr().err
    not_mapping = write_yaml(tmp_path / "list.yaml", [1, 2])
    assert main(["run", str(not_mapping)]) == EXIT_BAD_INPUT
    assert "must be a mapping" in capsys.readouterr().err


def test_unknown_method_option_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["run", "paper/case1", "--method", "magic"])
    assert exit_info.value.code == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "--method" in err and "magic" in err


def test_console_script_bad_input_has_no_traceback(tmp_path: Path) -> None:
    path = write_yaml(tmp_path / "bad.yaml", dict(CASE1, q0=[0.1] * 3))
    result = subprocess.run(
        [sys.executable, "-m", "sidestep.cli", "run", str(path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == EXIT_BAD_INPUT
    assert f"{path}: q0: needs 7 joint values" in result.stderr
    assert "Traceback" not in result.stderr


def test_public_api_star_import() -> None:
    namespace: dict[str, object] = {}
    exec("from sidestep import *", namespace)
    import sidestep

    for name in sidestep.__all__:
        assert name in namespace, name


SLIDING_RING = {
    "name": "ring",
    "robot": {"type": "sliding"},
    "q0": [0.0, -2.82, 0.3, 0.8, 0.8, 0.8, 0.8],
    "path": {"waypoints": [[70.0, 0.0, 60.0]], "step": 5.0},
    "avoidance": {"safety_radius": 40.0, "full_priority_radius": 30.0, "escape_speed": 0.5},
}


@pytest.mark.parametrize(
    ("ring", "field", "words"),
    [
        ({"count": 2}, "obstacles[0].ring.count", "must be at least 3"),
        ({"spacing": 1e-3}, "obstacles[0].ring.spacing", "at most 100000"),
        ({"spacing": 1.0e-320}, "obstacles[0].ring.spacing", "spacing gives more than"),
        ({"count": 8, "sphere": 1}, "obstacles[0].ring.sphere", "unknown field"),
    ],
)
def test_bad_ring_fields_are_named(
    ring: dict, field: str, words: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    geometry = {
        "center": [100, 0, 60],
        "normal": [1, 0, 0],
        "ring_radius": 100,
        "sphere_radius": 10,
    }
    data = dict(SLIDING_RING, obstacles=[{"ring": {**geometry, **ring}}])
    path = write_yaml(tmp_path / "ring.yaml", data)
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert f"{path}: {field}" in err and words in err, err


def test_not_utf8(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: caf\xe9\n".encode("latin-1"))
    assert main(["run", str(path)]) == EXIT_BAD_INPUT
    assert "not a UTF-8 text file" in capsys.readouterr().err


def test_foreign_output_folder_is_never_deleted(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mine = tmp_path / "paper-case1" / "mine.txt"
    mine.parent.mkdir()
    mine.write_text("keep me")
    assert main(["run", "paper/case1", "--no-figures", "-o", str(tmp_path)]) == EXIT_BAD_INPUT
    assert "does not hold sidestep results" in capsys.readouterr().err
    assert mine.read_text() == "keep me"
    # a folder sidestep wrote is replaced
    out = tmp_path / "ours"
    assert main(["run", "paper/case1", "--no-figures", "-o", str(out)]) == EXIT_OK
    assert main(["run", "paper/case1", "--no-figures", "-o", str(out)]) == EXIT_OK
    assert sorted(p.name for p in out.iterdir()) == ["paper-case1"]


def test_unusable_output_and_duplicate_names(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("")
    assert main(["run", "paper/case1", "-o", str(a_file)]) == EXIT_BAD_INPUT
    assert "exists and is not a folder" in capsys.readouterr().err
    code = main(["run", "paper/case1", "paper/case1", "-o", str(tmp_path / "o")])
    assert code == EXIT_BAD_INPUT
    assert "would overwrite each other" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_yaml_exponent_numbers_are_numbers(tmp_path: Path) -> None:
    """PyYAML reads 1e-3 as text; sidestep reads it as the number YAML 1.2 says it is."""
    text = yaml.safe_dump(dict(CASE1, name="exp")).replace("tolerance: 0.001", "tolerance: 1e-3")
    assert "1e-3" in text
    path = tmp_path / "exp.yaml"
    path.write_text(text, encoding="utf-8")
    assert main(["run", str(path), "--no-figures", "-o", str(tmp_path)]) == EXIT_OK
    summary = json.loads((tmp_path / "exp" / "summary.json").read_text())
    assert summary["parameters"]["tolerance"] == 0.001
