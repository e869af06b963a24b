"""The shape scenarios: the plain pseudo-inverse collides, gp-wadv passes (the Panda's plan is
re-checked by Pinocchio and coal in tests/test_robot_scenarios.py); the methods that cannot take
shapes refuse them; the scenario file's errors name their field."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from sidestep.cli import main
from sidestep.control.methods import Controller
from sidestep.errors import ScenarioError, ShapeUnsupportedError
from sidestep.outputs import write_results
from sidestep.planning.metrics import summarize
from sidestep.planning.planner import plan, plan_stepwise
from sidestep.scenario import Scenario, load_scenario, read_document


def test_panda_table_shelf_pinv_collides_and_gp_wadv_passes() -> None:
    scenario = load_scenario("robots/panda-table-shelf")
    problem = scenario.problem
    hit = plan(problem, "pinv")
    assert hit.status == "collision"
    assert "box 1" in hit.reason  # the upper board
    trajectory = plan(problem, "gp-wadv")
    assert trajectory.reached
    assert np.all(trajectory.min_clearance > 0)
    # re-checked by Pinocchio and coal at every step and between steps:
    # tests/test_robot_scenarios.py (every robots/ scenario)


def test_planar_box_pinv_collides_and_gp_wadv_passes() -> None:
    scenario = load_scenario("paper/case1-box")
    assert plan(scenario.problem, "pinv").status == "collision"
    trajectory = plan(scenario.problem, "gp-wadv")
    assert trajectory.reached
    assert np.all(trajectory.min_clearance > 0)
    summary = summarize(scenario.problem, trajectory)
    assert summary["min_clearance_by_kind"]["box"] == pytest.approx(
        float(trajectory.min_clearance.min())
    )


def test_stepwise_and_compiled_loops_agree_with_shapes() -> None:
    problem = load_scenario("paper/case1-box").problem
    # the step-by-step loop does not recover from stalls (`sidestep.planning.recovery`)
    problem = dataclasses.replace(
        problem, params=dataclasses.replace(problem.params, recovery=False)
    )
    compiled, stepwise = plan(problem, "gp-wadv"), plan_stepwise(problem, "gp-wadv")
    assert np.array_equal(compiled.q, stepwise.q)
    assert np.array_equal(compiled.closest_sphere, stepwise.closest_sphere)


def test_controller_takes_shapes_and_names_them_after_the_spheres() -> None:
    problem = load_scenario("robots/panda-table-shelf").problem
    controller = Controller(problem.chain, problem.params)
    obstacles = problem.obstacles
    command = controller.evaluate(
        problem.q0, np.zeros(3), obstacles.at(0.0), shapes=obstacles.shapes_at(0.0)
    )
    assert np.all(command.closest_sphere < len(obstacles))
    plain = controller.evaluate(problem.q0, np.zeros(3), obstacles.at(0.0))
    assert np.all(plain.closest_sphere == -1)


@pytest.mark.parametrize("method", ["neo", "mink", "global", "gp-wadv+global"])
def test_methods_without_shapes_refuse_them(method: str) -> None:
    problem = load_scenario("robots/panda-table-shelf").problem
    with pytest.raises(ShapeUnsupportedError, match=f"method '{re.escape(method)}'.*box 0"):
        plan(problem, method)


def test_the_command_line_refuses_a_peer_on_shapes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "paper/case1-box", "--method", "neo", "--no-figures", "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "method 'neo'" in err[0] and "box 0" in err[0]


def _document(**changes: object) -> dict[str, object]:
    doc, _, _ = read_document("robots/panda-table-shelf")
    doc.update(changes)
    return dict(doc)


@pytest.mark.parametrize(
    ("changes", "field", "words"),
    [
        (
            {
                "avoidance": {
                    "safety_radius": 0.16,
                    "full_priority_radius": 0.08,
                    "escape_speed": 0.1,
                }
            },
            "boxes[0].safety_margin",
            "avoidance.safety_margin",
        ),
        ({"boxes": [{"center": [0.3, 0.0, 0.6], "size": [0.1, 0.1, 0.1]}]}, "q0", "boxes[0]"),
        (
            {"boxes": [{"center": [0.7, 0.0, 0.38], "size": [0.1, 0.1, 0.1]}]},
            "path.waypoints[1]",
            "boxes[0]",
        ),
        (
            {"boxes": [{"center": [0.7, 0.0, 0.9], "size": [0.1, 0.1]}]},
            "boxes[0].size",
            "3 coordinates",
        ),
        (
            {"boxes": [{"center": [0.7, 0.0, 0.9], "size": [1, 1, 1], "angle": 0.1}]},
            "boxes[0].angle",
            "rpy",
        ),
        (
            {"boxes": [{"center": [0.7, 0.0, 0.9], "size": [1, 1, 1], "half_extents": [1, 1, 1]}]},
            "boxes[0]",
            "exactly one",
        ),
        ({"planes": [{"point": [0, 0, 0], "normal": [0, 0, 0]}]}, "planes[0].normal", "non-zero"),
        ({"planes": [{"point": [0, 0, 0.2], "normal": [0, 0, 1]}]}, "q0", "planes[0]"),
    ],
)
def test_scenario_errors_name_the_field(changes: dict[str, object], field: str, words: str) -> None:
    with pytest.raises(ScenarioError) as error:
        Scenario.from_dict(_document(**changes), "shelf.yaml")
    assert error.value.source == "shelf.yaml"
    assert error.value.field == field
    assert words in error.value.reason


def test_a_moving_box_and_its_outputs(tmp_path: Path) -> None:
    """A box moving through the planar scene: planned, written, listed in obstacles.json."""
    doc, _, _ = read_document("paper/case1-box")
    doc["boxes"][0]["motion"] = {"to": [2.0, 1.5], "duration": 5.0}
    doc["planes"] = [{"point": [0.0, -1.5], "normal": [0.0, 1.0]}]  # a floor line below the arm
    scenario = Scenario.from_dict(doc)
    trajectory = plan(scenario.problem, "gp-wadv")
    assert trajectory.status in ("reached", "stalled")
    folder = write_results(scenario.problem, trajectory, tmp_path, figures=True)
    listed = json.loads((folder / "obstacles.json").read_text())
    assert listed["boxes"][0]["motion"]["type"] == "piecewise_linear"
    assert listed["planes"][0] == {
        "index": 1,
        "kind": "plane",
        "point": [0.0, -1.5],
        "normal": [0.0, 1.0],
        "safety_margin": 0.5,
        "full_priority_margin": 0.1,
        "motion": {"type": "static"},
    }
    assert (folder / "snapshots.png").exists()
    assert (folder / "summary.json").exists()


def test_a_bench_refuses_a_peer_on_shapes_up_front() -> None:
    from sidestep.bench.tasks import collect_tasks

    with pytest.raises(ScenarioError, match="method 'neo' cannot avoid box 0"):
        collect_tasks(["paper/case1-box"], ["gp-wadv", "neo"])
    assert len(collect_tasks(["paper/case1-box"], ["gp-wadv", "pinv"])) == 2
