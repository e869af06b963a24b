"""The bounds on scenario input (`sidestep.limits`), each with the reproduction that broke it.

Every case runs the command line in-process and expects exit 2 with one line naming the file
and the field, quickly, and nothing written; or, for input that is odd but valid, a plan and a
summary of finite numbers. The last tests check that the recorded rows grow with the plan
instead of being preallocated to ``max_steps`` (a billion-step limit must not allocate for a
billion steps) and that growing them changes no result.
"""

from __future__ import annotations

import json
import os
import time
import tracemalloc
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from sidestep import Scenario, limits, load_scenario, yamldoc
from sidestep.cli import EXIT_BAD_INPUT, main
from sidestep.errors import ScenarioError
from sidestep.limits import MAX_FILE_BYTES, MAX_NAME_LENGTH, MAX_STEPS
from sidestep.planning import planner
from sidestep.planning.planner import plan, plan_stepwise

CASE1 = yaml.safe_load(
    """
name: mini
robot: {type: planar, link_lengths: [1, 1, 1, 1, 1, 1, 1]}
q0: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
path: {waypoints: [[2.2, 4.0]], step: 0.1, speed: 0.5}
obstacles:
  - {center: [2.0, 2.0], radius: 1.0}
avoidance: {safety_radius: 1.5, full_priority_radius: 1.0, escape_speed: 0.5}
"""
)
CASE1_TEXT = yaml.safe_dump(CASE1, sort_keys=False)


def _run(tmp_path: Path, text: str, capsys: pytest.CaptureFixture[str]) -> tuple[int, str, Path]:
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    code = main(["run", str(path), "--no-figures", "-o", str(tmp_path / "out")])
    return code, capsys.readouterr().err, path


def _refused(
    tmp_path: Path, text: str, capsys: pytest.CaptureFixture[str], field: str, words: str
) -> str:
    started = time.perf_counter()
    code, err, path = _run(tmp_path, text, capsys)
    assert time.perf_counter() - started < 10.0
    assert code == EXIT_BAD_INPUT, err
    assert err.count("\n") == 1, err
    assert f"{path}: {field}" in err, err
    assert words in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists()
    return err


def _with(**fields: Any) -> str:
    return yaml.safe_dump(dict(CASE1, **fields), sort_keys=False)


def _bomb(levels: int = 9) -> str:
    """A billion-laughs document under ``junk:``: level k holds 9 copies of level k - 1."""
    lines = ['  l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for k in range(1, levels):
        lines.append(f"  l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 9) + "]")
    return "junk:\n" + "\n".join(lines) + "\n"


def test_an_alias_bomb_is_refused_at_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A 1 KB document whose aliases expand to 9^9 values, used in a Literal field whose error
    message once printed the whole expansion (88 s, 3.5 GB, a MemoryError)."""
    text = _bomb() + CASE1_TEXT.replace(
        "escape_speed: 0.5", "escape_speed: 0.5, nullspace_form: *l8"
    )
    assert len(text) < 2000
    _refused(tmp_path, text, capsys, "junk", "more than 1,000,000 values with aliases expanded")


def test_an_alias_inside_what_it_names(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = CASE1_TEXT + "max_steps: &a [1, {b: *a}]\n"
    _refused(tmp_path, text, capsys, "max_steps", "alias *a inside what it names")


def test_a_few_aliases_are_fine(tmp_path: Path) -> None:
    text = CASE1_TEXT.replace("obstacles:", "zones: &zone {safety_radius: 1.4}\nobstacles:")
    text = text.replace("zones: &zone {safety_radius: 1.4}\n", "")
    text = text.split("obstacles:")[0] + (
        "obstacles:\n"
        "  - &first {center: [2.0, 2.0], radius: 1.0, safety_radius: 1.4}\n"
        "  - {center: [9.0, 9.0], radius: 1.0, safety_radius: 1.4}\n"
        "  - *first\n"
        "avoidance: {safety_radius: 1.5, full_priority_radius: 1.0, escape_speed: 0.5}\n"
    )
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    obstacles = load_scenario(str(path)).spec.obstacles
    assert obstacles[2] == obstacles[0] != obstacles[1]


def test_deep_nesting(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """500 levels of ``[`` in 1 KB: a RecursionError traceback before."""
    text = CASE1_TEXT + "max_steps: " + "[" * 500 + "]" * 500 + "\n"
    _refused(tmp_path, text, capsys, "max_steps", "nested deeper than 32 levels at line")


def test_file_size_is_checked_before_parsing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def never(*args: Any) -> None:
        raise AssertionError("parsed")

    monkeypatch.setattr("sidestep.scenario.load_yaml", never)
    text = CASE1_TEXT + "#" * MAX_FILE_BYTES + "\n"
    _refused(tmp_path, text, capsys, "", f"is larger than {MAX_FILE_BYTES:,} bytes")


def test_a_large_file_within_the_limit_loads(tmp_path: Path) -> None:
    """Half the limit: 12,000 spheres (0.5 MB)."""
    far = [{"center": [100.0 + k, 100.0], "radius": 0.1} for k in range(12_000)]
    text = yaml.safe_dump(dict(CASE1, obstacles=far), default_flow_style=None)
    assert 0.4 * MAX_FILE_BYTES < len(text) < MAX_FILE_BYTES
    path = tmp_path / "big.yaml"
    path.write_text(text, encoding="utf-8")
    assert len(load_scenario(str(path)).problem.obstacles) == 12_000


def test_the_c_parser_reads_scenarios() -> None:
    """libyaml's parser where PyYAML has it (about 4x faster than the pure-Python one)."""
    if not yaml.__with_libyaml__:
        pytest.skip("PyYAML built without libyaml")
    assert issubclass(yamldoc._Loader, yaml.cyaml.CParser)


@pytest.mark.parametrize("kind", ["fifo", "folder"])
def test_a_scenario_that_is_not_a_regular_file(
    kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A FIFO was reported as "no such file" (and would block a reader)."""
    path = tmp_path / "s.yaml"
    os.mkfifo(path) if kind == "fifo" else path.mkdir()
    assert main(["run", str(path), "-o", str(tmp_path / "out")]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    words = "is not a regular file" if kind == "fifo" else "is a folder"
    assert f"{path}: {words}" in err, err


def test_duplicate_keys_are_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """PyYAML keeps the last of two equal keys; YAML says keys are unique."""
    text = CASE1_TEXT.replace("name: mini", "name: mini\nname: other")
    _refused(tmp_path, text, capsys, "", "duplicate key 'name'")
    nested = CASE1_TEXT.replace("step: 0.1", "step: 0.1\n  step: 0.2")
    _refused(tmp_path, nested, capsys, "", "duplicate key 'step'")


@pytest.mark.parametrize(
    ("fields", "field", "words"),
    [
        ({"max_steps": 10**30}, "max_steps", f"must be at most {MAX_STEPS:g}"),
        ({"stall_steps": 10**30}, "stall_steps", f"must be at most {MAX_STEPS:g}"),
        ({"max_steps": 0}, "max_steps", "must be at least 1"),
        ({"path": {"waypoints": [[2.2, 4.0]], "step": 1e300}}, "path.step", "at most 1e+09"),
        (
            {"robot": {"type": "planar", "link_lengths": [1e300] * 7}},
            "robot.link_lengths[0]",
            "must be at most 1e+09 (got 1e+300)",
        ),
        ({"q0": [-1e300] + [0.1] * 6}, "q0[0]", "must be at least -1e+09"),
        ({"name": "a" * 250}, "name", f"is 250 characters long, at most {MAX_NAME_LENGTH}"),
        ({"robot": {"link_lengths": [1.0] * 7}}, "robot", "needs a type (one of: iiwa14, panda"),
        ({"robot": "planar"}, "robot", "must be a mapping of fields, got 'planar'"),
    ],
    ids=[
        "max_steps 1e30",
        "stall_steps 1e30",
        "max_steps 0",
        "step 1e300",
        "link lengths 1e300",
        "q0 -1e300",
        "name of 250 characters",
        "robot without a type",
        "robot not a mapping",
    ],
)
def test_out_of_range_fields(
    fields: dict[str, Any],
    field: str,
    words: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """Each once a traceback (numba's TypingError, OverflowError, ENAMETOOLONG after planning)
    or pydantic's own words ("Unable to extract tag using discriminator 'type'")."""
    _refused(tmp_path, _with(**fields), capsys, field, words)


@pytest.mark.parametrize("length", [MAX_NAME_LENGTH, MAX_NAME_LENGTH + 1, 256, 4000])
def test_name_length_checked_before_anything_is_planned(
    length: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A name of 242-256 characters failed with ENAMETOOLONG in different places, some only
    after earlier scenarios' results were written."""
    first = tmp_path / "first.yaml"
    first.write_text(CASE1_TEXT, encoding="utf-8")
    second = tmp_path / "second.yaml"
    second.write_text(_with(name="n" * length), encoding="utf-8")
    out = tmp_path / "out"
    code = main(["run", str(first), str(second), "--no-figures", "-q", "-o", str(out)])
    err = capsys.readouterr().err
    if length <= MAX_NAME_LENGTH:
        assert code == 0, err
        assert (out / ("n" * length) / "summary.json").is_file()
    else:
        assert code == EXIT_BAD_INPUT
        assert f"{second}: name: is {length} characters long" in err, err
        assert not out.exists()


def test_huge_input_is_never_echoed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    huge = "x" * 100_000
    err = _refused(tmp_path, _with(robot={"type": huge}), capsys, "robot", "unknown type 'xxx")
    assert len(err) < 400
    form = dict(CASE1["avoidance"], nullspace_form=[huge[:10_000]] * 50)
    err = _refused(tmp_path, _with(avoidance=form), capsys, "avoidance.nullspace_form", "got [")
    assert len(err) < 400
    key = _with().replace("name: mini", f"name: mini\n{huge[:1000]}: 1")
    err = _refused(tmp_path, key, capsys, "xxxx", "unknown field")
    assert len(err) < 400


def test_plain_spheres_count_toward_the_sphere_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    """The limit held for rings only (checked here with a limit of 10, not 100,000)."""
    monkeypatch.setattr("sidestep.scenario.MAX_SPHERES", 10)
    far = {"center": [100.0, 100.0], "radius": 0.1}
    assert len(Scenario.from_dict(dict(CASE1, obstacles=[far] * 10)).problem.obstacles) == 10
    with pytest.raises(ScenarioError) as info:
        Scenario.from_dict(dict(CASE1, obstacles=[far] * 11))
    assert info.value.field == "obstacles[10]"
    assert "at most 10 spheres" in info.value.reason


def test_a_tiny_speed_plans_with_a_finite_summary(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``speed: 1e-300`` makes dt = 1e299 s, and dt^2 overflowed into an OverflowError
    traceback in the summary; now a plan, a summary of finite numbers or nulls, and no numpy
    warning."""
    text = _with(path={"waypoints": [[2.2, 4.0]], "step": 0.1, "speed": 1e-300})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, err, _ = _run(tmp_path, text, capsys)
    assert code in (0, 1), err
    assert err == ""
    summary = json.loads((tmp_path / "out" / "mini" / "summary.json").read_text())
    assert summary["status"] in ("reached", "collision", "stalled", "step_limit", "diverged")
    assert summary["max_joint_jerk"] is None or np.isfinite(summary["max_joint_jerk"])


def test_a_billion_step_limit_allocates_for_the_steps_taken() -> None:
    """``max_steps: 1e9`` preallocated rows for a billion steps (52 GiB) for a plan of 45."""
    scenario = Scenario.from_dict(dict(CASE1, max_steps=MAX_STEPS, stall_steps=MAX_STEPS))
    plan(scenario.problem)  # compiled and cached before measuring
    tracemalloc.start()
    try:
        trajectory = plan(scenario.problem)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert trajectory.status == "reached"
    assert peak < 50e6, peak


def _same(a: Any, b: Any) -> None:
    assert a.status == b.status and a.reason == b.reason
    for name in ("t", "q", "qd", "link_clearance", "priority", "n_active", "limit_scale"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.mark.parametrize("scenario", ["paper/case2", "paper/multiple", "robots/panda-rail-pose"])
def test_rows_growing_in_small_chunks_change_nothing(
    scenario: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With chunks of 7 steps the rows are regrown many times (and the compiled loop returns
    every 7 steps): the trajectory is the same bit for bit, recoveries included."""
    problem = load_scenario(scenario).problem
    stepwise = scenario.startswith("robots/")
    planned = plan_stepwise if stepwise else plan
    reference = planned(problem)
    monkeypatch.setattr(planner, "CHUNK_STEPS", 7)
    chunked = planned(problem)
    assert len(chunked.t) > 3 * 7
    _same(reference, chunked)


def test_the_readme_states_the_limits_as_implemented() -> None:
    readme = (Path(__file__).parents[1] / "README.md").read_text(encoding="utf-8")
    section = readme.split("### Limits", 1)[1].split("\n## ", 1)[0]
    for stated in (
        f"{MAX_FILE_BYTES:,} bytes",
        f"nesting at most {limits.MAX_DEPTH} deep",
        f"at most {limits.MAX_NODES:,} values",
        f"1 to {MAX_NAME_LENGTH} characters",
        f"at most {limits.MAX_SPHERES:,} spheres",
        f"1 to {MAX_STEPS:,}",
        f"{limits.MAX_URDF_BYTES >> 20} MiB",
    ):
        assert stated in section, stated
    assert limits.MAX_MAGNITUDE == 1e9 and "at most 10⁹ in magnitude" in section
