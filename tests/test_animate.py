"""The snapshot figure as an animation (GIF with pillow, MP4 where ffmpeg is)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
from PIL import Image

from sidestep.cli import main
from sidestep.planning.planner import plan
from sidestep.report.animate import FRAMES, animated_figure, ffmpeg_available
from sidestep.report.poses import joint_positions, snapshot_steps
from sidestep.scenario import load_scenario


def test_frames_show_arm_and_moving_obstacle_at_one_instant() -> None:
    scenario = load_scenario("paper/dynamic")
    problem = scenario.problem
    trajectory = plan(problem)
    _figure, draw, count = animated_figure(problem, trajectory)
    rows = snapshot_steps(len(trajectory.t), FRAMES)
    assert count == len(rows)
    positions = joint_positions(problem, trajectory)
    (sphere,) = problem.obstacles.spheres
    for frame in (0, count // 2, count - 1):
        artists = draw(frame)
        row = rows[frame]
        arm = [a for a in artists if isinstance(a, Line2D) and a.get_marker() == "o"]
        assert len(arm) == 1
        np.testing.assert_allclose(np.column_stack(arm[0].get_data()), positions[row][:, :2])
        now = [
            a for a in artists if isinstance(a, Circle) and a.get_fill() and a.get_alpha() == 0.5
        ]
        assert len(now) == 1
        centre = sphere.motion.position(float(trajectory.t[row]))
        np.testing.assert_allclose(now[0].get_center(), centre[:2])
        # the obstacle now takes the arm's colour now
        assert np.allclose(now[0].get_facecolor()[:3], arm[0].get_color()[:3])


def test_run_animate_gif(tmp_path: Path) -> None:
    assert (
        main(["run", "paper/case1", "-o", str(tmp_path), "-q", "--no-figures", "--animate", "gif"])
        == 0
    )
    path = tmp_path / "paper-case1" / "snapshots.gif"
    assert path.stat().st_size < 2_000_000
    with Image.open(path) as gif:
        rows = len(np.load(tmp_path / "paper-case1" / "trajectory.npz")["t"])
        assert gif.n_frames == min(FRAMES, rows)
        first = np.asarray(gif.convert("RGB"))
        gif.seek(gif.n_frames - 1)
        last = np.asarray(gif.convert("RGB"))
    assert (np.abs(first.astype(int) - last).sum(axis=2) > 30).mean() > 0.005


@pytest.mark.skipif(ffmpeg_available(), reason="ffmpeg is installed here")
def test_mp4_without_ffmpeg_is_refused_before_planning(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", "paper/case1", "-o", str(tmp_path), "--animate", "mp4"]) == 2
    err = capsys.readouterr().err
    assert "ffmpeg" in err and "Traceback" not in err
    assert not (tmp_path / "paper-case1").exists()


@pytest.mark.skipif(not ffmpeg_available(), reason="needs ffmpeg")
def test_run_animate_mp4(tmp_path: Path) -> None:
    assert (
        main(["run", "paper/case1", "-o", str(tmp_path), "-q", "--no-figures", "--animate", "mp4"])
        == 0
    )
    assert (tmp_path / "paper-case1" / "snapshots.mp4").stat().st_size > 1000
