"""The shape scenarios: the plain pseudo-inverse collides, gp-wadv passes, re-checked by Pinocchio
and coal (not sidestep's own kinematics or distances) at every step and between steps; the
methods that cannot take shapes refuse them; the scenario file's errors name their field."""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

from sidestep.cli import main
from sidestep.control.methods import Controller
from sidestep.errors import ScenarioError, ShapeUnsupportedError
from sidestep.planning.metrics import summarize
from sidestep.planning.planner import plan, plan_stepwise
from sidestep.scenario import Scenario, load_scenario, read_document

#: States re-checked between two planned states (q interpolated linearly, as the planner moves).
SUBSTEPS = 4


def _coal_scene(scenario: Scenario) -> list[tuple[object, object]]:
    """The scenario's boxes and planes as coal objects with their poses."""
    out: list[tuple[object, object]] = []
    for shape in scenario.problem.obstacles.shapes:
        if shape.kind == "box":
            box = coal.Box(*(2 * shape.half_extents))
            out.append((box, coal.Transform3s(shape.rotation, shape.motion.points[0])))
        else:
            offset = float(shape.normal @ shape.motion.points[0])
            out.append((coal.Halfspace(shape.normal, offset), coal.Transform3s()))
    return out


def _panda_capsules() -> tuple[pin.Model, list[tuple[int, coal.Capsule, pin.SE3]]]:
    """Pinocchio's Panda from the built-in URDF, each moving link's cylinders as the capsules
    sidestep reads them as (same radius and length), placed by Pinocchio."""
    urdf = resources.files("sidestep.robots") / "data" / "panda.urdf"
    model = pin.buildModelFromUrdf(str(urdf))
    geometry = pin.buildGeomFromUrdf(model, str(urdf), pin.COLLISION)
    capsules = []
    for item in geometry.geometryObjects:
        if item.parentJoint == 0:  # the base stands on the table: not a moving link
            continue
        shape = item.geometry
        if isinstance(shape, coal.Cylinder):
            shape = coal.Capsule(shape.radius, 2 * shape.halfLength)
        capsules.append((item.parentJoint, shape, item.placement))
    return model, capsules


def _coal_clearance(model, capsules, scene, q) -> float:  # type: ignore[no-untyped-def]
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    request = coal.DistanceRequest()
    least = np.inf
    for joint, shape, placement in capsules:
        pose = data.oMi[joint] * placement
        transform = coal.Transform3s(pose.rotation, pose.translation)
        for obstacle, obstacle_pose in scene:
            result = coal.DistanceResult()
            least = min(
                least, coal.distance(shape, transform, obstacle, obstacle_pose, request, result)
            )
    return least


def test_panda_table_shelf_pinv_collides_and_gp_wadv_passes() -> None:
    scenario = load_scenario("robots/panda-table-shelf")
    problem = scenario.problem
    hit = plan(problem, "pinv")
    assert hit.status == "collision"
    assert "box 1" in hit.reason  # the upper board
    trajectory = plan(problem, "gp-wadv")
    assert trajectory.reached
    assert np.all(trajectory.min_clearance > 0)
    model, capsules = _panda_capsules()
    scene = _coal_scene(scenario)
    least = np.inf
    for k in range(len(trajectory.q) - 1):
        for f in np.arange(SUBSTEPS) / SUBSTEPS:
            q = (1 - f) * trajectory.q[k] + f * trajectory.q[k + 1]
            least = min(least, _coal_clearance(model, capsules, scene, q))
    least = min(least, _coal_clearance(model, capsules, scene, trajectory.q[-1]))
    assert least > 0
    # sidestep's least clearance over the steps is coal's, to the precision of coal's GJK
    steps = min(_coal_clearance(model, capsules, scene, q) for q in trajectory.q)
    assert float(trajectory.min_clearance.min()) == pytest.approx(steps, abs=1e-5)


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
    scenario = Scenario.from_dict(doc)
    trajectory = plan(scenario.problem, "gp-wadv")
    assert trajectory.status in ("reached", "stalled")
    from sidestep.outputs import write_results

    folder = write_results(scenario.problem, trajectory, tmp_path, figures=True)
    import json

    listed = json.loads((folder / "obstacles.json").read_text())
    assert listed["boxes"][0]["motion"]["type"] == "piecewise_linear"
    assert (folder / "summary.json").exists()
