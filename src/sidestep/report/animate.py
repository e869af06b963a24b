"""The snapshot figure as an animation: ``snapshots.gif`` (pillow) or ``snapshots.mp4`` (ffmpeg).

Drawn in the plane of the 2-D snapshot figure (`sidestep.report.snapshots.plane_view`): the
task plane of a planar arm, the side view of an arm that keeps to a plane; any other spatial arm
projected on the plane of its largest motion (its title says so). Each frame shows the arm and
every obstacle at one instant, in that instant's colour, over the faint earlier snapshots (the
arm and the moving spheres at the same instants, in theirs), the nominal path and the tip's
path so far. About `FRAMES` frames, played in `SECONDS` (at least one frame per row of a short
plan).

matplotlib's `FuncAnimation` on an Agg canvas (no pyplot); the file is written under a
temporary name in the same folder and renamed into place.
"""

from __future__ import annotations

import io
import os
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.errors import OutputError
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.report import style
from sidestep.report.poses import is_planar, joint_positions, snapshot_steps, to_world
from sidestep.report.snapshots import draw_nominal_path, fixed_axis, plane_view, sphere_patches

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

AnimationFormat = Literal["gif", "mp4"]
ANIMATION_FORMATS: tuple[AnimationFormat, ...] = ("gif", "mp4")
FRAMES = 72  # frames of an animation (fewer for a plan of fewer rows)
SECONDS = 6.0  # its playing time
_GHOSTS = 8  # earlier snapshots kept faint
_DPI = 80


def ffmpeg_available() -> bool:
    """Whether matplotlib finds ffmpeg (needed for MP4)."""
    from matplotlib.animation import writers

    return bool(writers.is_available("ffmpeg"))


def check_animation_format(kind: AnimationFormat) -> None:
    """Raise `OutputError` now if ``kind`` cannot be written here (MP4 without ffmpeg)."""
    if kind == "mp4" and not ffmpeg_available():
        raise OutputError("--animate mp4 needs ffmpeg on the PATH (not found); use --animate gif")


def write_animation(
    problem: Problem, trajectory: Trajectory, out_dir: Path, kind: AnimationFormat
) -> Path:
    """Write ``snapshots.gif`` or ``snapshots.mp4`` into ``out_dir`` and return its path.

    Each frame is drawn once on the Agg canvas: into Pillow images for a GIF, through
    matplotlib's `FFMpegWriter` for an MP4.

    Raises:
        OutputError: MP4 without ffmpeg, or the file cannot be written.
    """
    check_animation_format(kind)
    figure, draw, count = animated_figure(problem, trajectory)
    fps = max(1, round(count / SECONDS))
    path = Path(out_dir) / f"snapshots.{kind}"
    temporary = path.with_name(f".{path.stem}.{uuid.uuid4().hex}.tmp.{kind}")
    try:
        if kind == "gif":
            _save_gif(figure, draw, count, fps, temporary)
        else:
            from matplotlib.animation import FFMpegWriter

            writer = FFMpegWriter(fps=fps)
            with writer.saving(figure, str(temporary), figure.dpi):
                for frame in range(count):
                    draw(frame)
                    writer.grab_frame()
        os.replace(temporary, path)
    except OSError as error:
        raise OutputError(f"{path}: cannot write the animation ({error.strerror})") from None
    finally:
        temporary.unlink(missing_ok=True)
        figure.clear()
    return path


def _save_gif(
    figure: Figure, draw: Callable[[int], list[Artist]], count: int, fps: int, path: Path
) -> None:
    """Draw the ``count`` frames and save them as a looping GIF at ``fps`` frames a second."""
    from PIL import Image

    size = figure.canvas.get_width_height()
    images = []
    for frame in range(count):
        draw(frame)
        pixels = io.BytesIO()
        figure.savefig(pixels, format="rgba", dpi=figure.dpi)
        images.append(Image.frombuffer("RGBA", size, pixels.getvalue()).convert("RGB"))
    images[0].save(
        path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0
    )


def animated_figure(
    problem: Problem, trajectory: Trajectory
) -> tuple[Figure, Callable[[int], list[Artist]], int]:
    """The animation's figure, its frame function (frame index -> the artists drawn) and the
    number of frames."""
    positions = joint_positions(problem, trajectory)
    view = plane_view(problem, positions)
    a, b, c = view
    in_plane = is_planar(problem) or fixed_axis(problem, trajectory, positions) is not None
    level = float(positions[..., c].mean())
    rows = snapshot_steps(len(trajectory.t), FRAMES)
    ghosts = snapshot_steps(len(trajectory.t), _GHOSTS)
    span = max(float(trajectory.t[-1] - trajectory.t[0]), 1e-12)
    colors = style.instant_colors()

    def tone(row: int) -> float:
        return float((trajectory.t[row] - trajectory.t[0]) / span)

    figure = style.new_figure(6.4, 6.0)
    figure.set_dpi(_DPI)
    ax = figure.subplots()
    _set_limits(ax, problem, trajectory, positions, view)
    ax.grid(alpha=0.3)
    unit = style.length_unit(problem)
    ax.set_xlabel(f"{style.AXIS_NAMES[a]} [{unit}]")
    ax.set_ylabel(f"{style.AXIS_NAMES[b]} [{unit}]")
    draw_nominal_path(ax, problem, view)
    style.time_colorbar(figure, ax, trajectory, len(rows), colors, shrink=0.7)
    what = (
        "Plan" if in_plane else f"Plan (projected on {style.AXIS_NAMES[a]}-{style.AXIS_NAMES[b]})"
    )
    taken = to_world(problem, trajectory.tip)
    drawn: list[Artist] = []

    def visible(centre: FloatArray, radius: float) -> bool:
        return not in_plane or abs(centre[c] - level) <= radius

    def draw(frame: int) -> list[Artist]:
        for artist in drawn:
            artist.remove()
        drawn.clear()
        row = int(rows[frame])
        for ghost in (int(g) for g in ghosts[ghosts < row]):
            color = colors(tone(ghost))
            drawn.extend(ax.plot(*positions[ghost][:, [a, b]].T, color=color, alpha=0.3, lw=1.5))
            for sphere in problem.obstacles.spheres:
                centre = sphere.motion.position(float(trajectory.t[ghost]))
                if not sphere.motion.is_static and visible(centre, sphere.safety_radius):
                    body = sphere_patches(sphere, (centre[a], centre[b]), color)[0]
                    body.set_alpha(0.12)
                    drawn.append(ax.add_patch(body))
        now = colors(tone(row))
        for sphere in problem.obstacles.spheres:
            centre = sphere.motion.position(float(trajectory.t[row]))
            if not visible(centre, sphere.safety_radius):
                continue
            red = style.shaded(style.OBSTACLE_COLORS)(1.0)
            for patch in sphere_patches(
                sphere, (centre[a], centre[b]), red if sphere.motion.is_static else now
            ):
                patch.set_alpha(0.5 if patch.get_fill() else None)
                drawn.append(ax.add_patch(patch))
        drawn.extend(ax.plot(*taken[: row + 1][:, [a, b]].T, color="tab:green", lw=1.8, zorder=5))
        drawn.extend(ax.plot(*positions[row][:, [a, b]].T, "-o", color=now, lw=2.4, ms=3, zorder=6))
        ax.set_title(f"{what}: {problem.name} · {trajectory.method}\nt = {trajectory.t[row]:.2f} s")
        return drawn

    draw(len(rows) - 1)
    figure.canvas.draw()  # lay the figure out once, for the last frame's extent
    figure.set_layout_engine("none")  # then keep that layout: frames are drawn much faster
    return figure, draw, len(rows)


def _set_limits(
    ax: Axes,
    problem: Problem,
    trajectory: Trajectory,
    positions: FloatArray,
    view: tuple[int, int, int],
) -> None:
    """Fixed axis limits at equal scale around everything any frame draws."""
    a, b, _ = view
    points = [positions.reshape(-1, 3), to_world(problem, problem.path.points)]
    for sphere in problem.obstacles.spheres:
        for t in (trajectory.t[0], trajectory.t[-1], *sphere.motion.times):
            centre = sphere.motion.position(float(t))
            points.append(centre + sphere.safety_radius * np.eye(3))
            points.append(centre - sphere.safety_radius * np.eye(3))
    cloud = np.vstack(points)[:, [a, b]]
    low, high = cloud.min(axis=0), cloud.max(axis=0)
    pad = 0.05 * float((high - low).max())
    ax.set_xlim(low[0] - pad, high[0] + pad)
    ax.set_ylim(low[1] - pad, high[1] + pad)
    ax.set_aspect("equal", adjustable="box")
