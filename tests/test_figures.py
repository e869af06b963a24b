"""The PNG figures of `sidestep.report.figures`."""

from __future__ import annotations

import subprocess
import sys
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from sidestep.planning.planner import plan
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.report import figures
from sidestep.report.figures import write_figures
from sidestep.scenario import Scenario, load_scenario

NAMES = ["joint_angles.png", "joint_velocities.png", "clearance.png", "snapshots.png"]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

_plans: dict[str, tuple[Problem, Trajectory]] = {}


def planned(name: str, method: str = "gp-wadv") -> tuple[Problem, Trajectory]:
    """The problem of a built-in scenario and its plan (planned once per test session)."""
    key = f"{name}:{method}"
    if key not in _plans:
        problem = load_scenario(name).problem
        _plans[key] = (problem, plan(problem, method))
    return _plans[key]


def case1_data(**changes: Any) -> dict[str, Any]:
    """The paper/case1 scenario file as a mapping, with ``changes`` applied."""
    text = (resources.files("sidestep") / "scenarios" / "paper" / "case1.yaml").read_text("utf-8")
    return {**yaml.safe_load(text), **changes}


def assert_figures(paths: list[Path], out_dir: Path) -> None:
    """The four figures, in order, valid non-trivial PNGs, and nothing else in ``out_dir``."""
    from matplotlib.image import imread

    assert paths == [out_dir / name for name in NAMES]
    assert sorted(p.name for p in out_dir.iterdir()) == sorted(NAMES)  # no temporary files
    for path in paths:
        data = path.read_bytes()
        assert data[:8] == PNG_SIGNATURE, path.name
        assert len(data) > 20_000, path.name
        image = imread(path)  # decodes the whole file: a truncated PNG fails here
        assert image.shape[0] > 400 and image.shape[1] > 800, path.name
        assert float(image[..., :3].std()) > 0.05, path.name  # not a blank canvas


@pytest.mark.parametrize(
    "name", ["paper/case1", "paper/sliding-two-holes", "paper/dynamic", "paper/multiple"]
)
def test_write_figures_writes_four_valid_pngs(name: str, tmp_path: Path) -> None:
    problem, trajectory = planned(name)
    assert_figures(write_figures(problem, trajectory, tmp_path), tmp_path)


def test_a_failed_plan_is_drawn_too(tmp_path: Path) -> None:
    problem, trajectory = planned("paper/multiple", "pinv")
    assert trajectory.status == "collision"
    assert_figures(write_figures(problem, trajectory, tmp_path), tmp_path)


def test_a_problem_without_obstacles_is_drawn(tmp_path: Path) -> None:
    problem = Scenario.from_dict(case1_data(name="free", obstacles=[])).problem
    trajectory = plan(problem)
    assert np.isinf(trajectory.link_clearance).all()
    assert_figures(write_figures(problem, trajectory, tmp_path), tmp_path)


def test_existing_figures_are_replaced(tmp_path: Path) -> None:
    problem, trajectory = planned("paper/case1")
    (tmp_path / "clearance.png").write_bytes(b"old")
    assert_figures(write_figures(problem, trajectory, tmp_path), tmp_path)


def test_a_failed_save_leaves_no_partial_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from matplotlib.figure import Figure

    problem, trajectory = planned("paper/case1")
    old = b"an older complete file"
    (tmp_path / "joint_angles.png").write_bytes(old)

    def broken_savefig(self: Figure, handle: Any, **kwargs: Any) -> None:
        handle.write(PNG_SIGNATURE + b"half a picture")
        raise OSError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(OSError, match="disk full"):
        write_figures(problem, trajectory, tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["joint_angles.png"]
    assert (tmp_path / "joint_angles.png").read_bytes() == old


def test_matplotlib_is_imported_lazily_and_pyplot_never() -> None:
    code = (
        "import sys\n"
        "import sidestep.report.figures\n"
        "assert 'matplotlib' not in sys.modules, 'imported at module import'\n"
        "import tempfile, pathlib\n"
        "from sidestep.scenario import load_scenario\n"
        "from sidestep.planning.planner import plan\n"
        "problem = load_scenario('paper/case1').problem\n"
        "with tempfile.TemporaryDirectory() as out:\n"
        "    sidestep.report.figures.write_figures(problem, plan(problem), pathlib.Path(out))\n"
        "assert 'matplotlib' in sys.modules\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_mixed_joints_get_one_panel_per_unit() -> None:
    sliding, _ = planned("paper/sliding-two-holes")
    groups = figures._unit_groups(sliding)
    assert [unit for unit, _ in groups] == ["rad", "mm"]
    assert [joints.tolist() for _, joints in groups] == [[1, 2, 3, 4, 5, 6], [0]]
    planar, _ = planned("paper/case1")
    assert [unit for unit, _ in figures._unit_groups(planar)] == ["rad"]


def test_side_view_of_the_sliding_arm_is_x_z() -> None:
    problem, trajectory = planned("paper/sliding-two-holes")
    positions = figures._joint_positions(problem, trajectory)
    assert positions.shape == (len(trajectory.t), problem.chain.n_joints + 1, 3)
    assert figures._view(problem, positions) == (0, 2, 1)
    planar, planar_trajectory = planned("paper/case1")
    assert figures._view(planar, figures._joint_positions(planar, planar_trajectory)) == (0, 1, 2)


def test_zone_edges_of_one_sphere_and_of_differing_spheres() -> None:
    problem, trajectory = planned("paper/case1")  # d_m 1.5, d_i 1, r 1
    assert figures._zone_edges(problem, trajectory) == pytest.approx((0.5, 0.0, ""))
    spheres = [{"center": [2.0, 2.0], "radius": 1.0}, {"center": [4.5, 4.5], "radius": 0.5}]
    two = Scenario.from_dict(case1_data(name="two", obstacles=spheres)).problem
    two_trajectory = plan(two)
    assert set(two_trajectory.closest_sphere.ravel().tolist()) == {0, 1}
    safety, full, note = figures._zone_edges(two, two_trajectory)
    assert (safety, full) == pytest.approx((1.5 - 0.5, 1.0 - 0.5))
    assert "spheres differ" in note


def test_snapshot_steps_are_evenly_spaced_and_include_both_ends() -> None:
    steps = figures._snapshot_steps(114)
    assert 8 <= len(steps) <= 12
    assert steps[0] == 0 and steps[-1] == 113
    assert np.ptp(np.diff(steps)) <= 1
    assert figures._snapshot_steps(3).tolist() == [0, 1, 2]
