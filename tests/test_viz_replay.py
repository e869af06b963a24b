"""The replay's data (no browser): scene arrays, reading a result folder, the payload, the page."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conftest import reference_segments
from sidestep.cli import main
from sidestep.errors import ScenarioError
from sidestep.outputs import write_results
from sidestep.planning.planner import plan
from sidestep.scenario import load_scenario
from sidestep.viz import REPLAY_FILE, replay_html, write_replay
from sidestep.viz.folder import read_folder
from sidestep.viz.payload import closest_approach, packed, scene_payload, shown_rows


@pytest.fixture(scope="module")
def case1(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object, object]:
    """paper/case1 planned and written (without figures): (folder, scenario, trajectory)."""
    scenario = load_scenario("paper/case1")
    trajectory = plan(scenario.problem)
    out = tmp_path_factory.mktemp("replay")
    folder = write_results(scenario.problem, trajectory, out, figures=False)
    return folder, scenario, trajectory


def test_scene_arrays_are_the_independent_kinematics(case1: tuple) -> None:
    folder, scenario, trajectory = case1
    chain = scenario.problem.chain
    with np.load(folder / "trajectory.npz") as npz:
        starts, ends = npz["capsule_starts"], npz["capsule_ends"]
        assert starts.shape == (len(trajectory.t), chain.n_joints, 3)
        for k in (0, len(trajectory.t) // 2, len(trajectory.t) - 1):
            ref_starts, ref_ends = reference_segments(chain, trajectory.q[k])
            np.testing.assert_allclose(starts[k], ref_starts, atol=1e-12)
            np.testing.assert_allclose(ends[k], ref_ends, atol=1e-12)
        assert npz["rail"].shape == (0, 3)  # a planar arm has no rail
        np.testing.assert_array_equal(npz["path_points"][:, :2], scenario.problem.path.points)


def test_sliding_arm_rail_spans_its_travel(tmp_path: Path) -> None:
    scenario = load_scenario("paper/sliding-two-holes")
    trajectory = plan(scenario.problem)
    folder = write_results(scenario.problem, trajectory, tmp_path, figures=False)
    rail = np.load(folder / "trajectory.npz")["rail"]
    chain = scenario.problem.chain
    axis = chain.joint_axes[0] / np.linalg.norm(chain.joint_axes[0])
    # along the rail's axis (x), covering every position the carriage took
    assert np.allclose(np.cross(rail[1] - rail[0], axis), 0.0)
    span = (rail - chain.T_parent_joint[0][:3, 3]) @ axis
    assert span.min() <= trajectory.q[:, 0].min() and span.max() >= trajectory.q[:, 0].max()


@given(
    count=st.integers(1, 5000),
    most=st.integers(3, 400),
    closest=st.one_of(st.none(), st.integers(0, 4999)),
)
def test_shown_rows(count: int, most: int, closest: int | None) -> None:
    closest = None if closest is None else min(closest, count - 1)
    rows = shown_rows(count, closest, most)
    assert len(rows) == count if count <= most else len(rows) <= most
    assert np.all(np.diff(rows) > 0)
    assert rows[0] == 0 and rows[-1] == count - 1
    if closest is not None:
        assert closest in rows


@given(st.lists(st.floats(-1e6, 1e6, width=32), max_size=50))
def test_packed_round_trip(values: list[float]) -> None:
    decoded = np.frombuffer(base64.b64decode(packed(np.array(values))), dtype="<f4")
    np.testing.assert_array_equal(decoded, np.array(values, dtype=np.float32))


def test_closest_approach_points_are_the_clearance_apart(case1: tuple) -> None:
    folder, scenario, trajectory = case1
    result = read_folder(folder)
    closest = closest_approach(result)
    assert closest is not None
    gap = np.linalg.norm(np.subtract(closest["on_arm"], closest["on_sphere"]))
    assert closest["row"] == int(np.argmin(trajectory.min_clearance))
    assert gap == pytest.approx(float(trajectory.min_clearance.min()), rel=1e-9)
    # on the sphere's surface, at that row
    sphere = scenario.problem.obstacles.spheres[closest["sphere"]]
    centre = sphere.motion.position(float(trajectory.t[closest["row"]]))
    assert np.linalg.norm(np.subtract(closest["on_sphere"], centre[:3])) == pytest.approx(
        sphere.radius
    )


def test_payload_is_strict_json_with_every_frame(case1: tuple) -> None:
    folder, scenario, trajectory = case1
    payload = scene_payload([read_folder(folder)])
    json.dumps(payload, allow_nan=False)
    (run,) = payload["runs"]
    assert payload["frames"] == run["frames"] == len(trajectory.t)
    ends = np.frombuffer(base64.b64decode(run["capsules"]["ends"]), dtype="<f4")
    assert ends.shape == (len(trajectory.t) * scenario.problem.chain.n_joints * 2 * 3,)
    assert payload["meta"]["planar"] is True
    assert len(payload["spheres"]) == len(scenario.problem.obstacles)


def test_comparison_needs_one_scenario(case1: tuple, tmp_path: Path) -> None:
    folder, _, _ = case1
    other = write_results(
        load_scenario("paper/case2").problem,
        plan(load_scenario("paper/case2").problem),
        tmp_path,
        figures=False,
    )
    with pytest.raises(ScenarioError) as caught:
        write_replay([folder, other])
    assert caught.value.field == "scenario" and str(other) in caught.value.source


def test_page_is_self_contained(case1: tuple) -> None:
    folder, _, _ = case1
    page = replay_html([folder])
    assert not re.search(r"<(script|link|img)[^>]+(src|href)=", page)
    importmap = json.loads(page.split('<script type="importmap">')[1].split("</script>")[0])
    assert set(importmap["imports"]) == {"three", "three/addons/controls/OrbitControls.js"}
    assert all(
        url.startswith("data:text/javascript;base64,") for url in importmap["imports"].values()
    )
    assert "@@" not in page.split('<script type="module">')[0]  # every marker replaced


def test_view_command_writes_beside_the_results(
    case1: tuple, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder, _, _ = case1
    assert main(["view", str(folder), "-o", str(tmp_path / "r.html")]) == 0
    assert (tmp_path / "r.html").stat().st_size > 100_000
    assert "r.html" in capsys.readouterr().out


def test_run_replay_option(tmp_path: Path) -> None:
    assert main(["run", "paper/case1", "-o", str(tmp_path), "--no-figures", "-q", "--replay"]) == 0
    assert (tmp_path / "paper-case1" / REPLAY_FILE).is_file()


def test_not_a_result_folder_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err
    assert "nothing" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_old_folder_names_the_missing_array(case1: tuple, tmp_path: Path) -> None:
    folder, _, _ = case1
    old = tmp_path / "old"
    old.mkdir()
    for name in ("summary.json", "obstacles.json"):
        (old / name).write_bytes((folder / name).read_bytes())
    with np.load(folder / "trajectory.npz") as npz:
        kept = {key: npz[key] for key in npz.files if key != "capsule_ends"}
    np.savez(old / "trajectory.npz", **kept)
    with pytest.raises(ScenarioError) as caught:
        write_replay(old)
    assert caught.value.field == "capsule_ends" and "trajectory.npz" in caught.value.source
    assert not (old / REPLAY_FILE).exists()


def test_bad_sphere_record_is_named(case1: tuple, tmp_path: Path) -> None:
    folder, _, _ = case1
    bad = tmp_path / "bad"
    bad.mkdir()
    for name in ("summary.json", "trajectory.npz"):
        (bad / name).write_bytes((folder / name).read_bytes())
    record = json.loads((folder / "obstacles.json").read_text())
    record["spheres"][0]["radius"] = -1
    (bad / "obstacles.json").write_text(json.dumps(record))
    with pytest.raises(ScenarioError) as caught:
        read_folder(bad)
    assert caught.value.field == "spheres[0]"


def test_bench_replays_overlay_the_methods(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    args = ["bench", "paper/case1", "--methods", "gp-wadv,pinv", "-o", str(out)]
    assert main([*args, "--no-figures", "-q", "--replays"]) == 0
    page = out / "replays" / "paper" / "paper-case1.html"
    payload = json.loads(
        page.read_text().split('id="scene-data">')[1].split("</script>")[0].replace("<\\/", "</")
    )
    assert [run["method"] for run in payload["runs"]] == ["gp-wadv", "pinv"]
    records = {
        r["method"]: r for r in map(json.loads, (out / "runs.jsonl").read_text().splitlines())
    }
    for run in payload["runs"]:  # the same plans as the benchmark's
        assert run["status"] == records[run["method"]]["status"]
        assert run["rows"] == records[run["method"]]["steps"] + 1


def test_scene_without_obstacles(tmp_path: Path) -> None:
    from importlib import resources

    import yaml

    from sidestep.scenario import Scenario

    text = (resources.files("sidestep") / "scenarios" / "paper" / "case1.yaml").read_text()
    document = {**yaml.safe_load(text), "obstacles": [], "name": "free"}
    problem = Scenario.from_dict(document, "<dict>", tmp_path).problem
    folder = write_results(problem, plan(problem), tmp_path, figures=False)
    payload = scene_payload([read_folder(folder)])
    json.dumps(payload, allow_nan=False)
    assert payload["spheres"] == [] and payload["runs"][0]["closest"] is None
    assert payload["runs"][0]["clearance"]["links"] == []
