"""The snapshot figure: the arm at evenly spaced steps (light to dark), the obstacles with their
zones, the nominal path and the path taken.

Drawn in 2-D here for a planar arm (its x-y plane) and for a spatial arm whose motion keeps to a
plane normal to a world axis, such as the paper's sliding manipulator (a side view in that
plane); any other spatial arm in 3-D by `sidestep.report.snapshots3d`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.geometry.obstacles import Sphere
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments
from sidestep.planning.trajectory import Trajectory
from sidestep.report import style
from sidestep.report.poses import (
    is_planar,
    joint_positions,
    snapshot_steps,
    step_tones,
    to_world,
)
from sidestep.report.shape_draw import DRAWN_POINTS, draw_clouds_2d, draw_shapes_2d
from sidestep.report.snapshots3d import snapshots_figure_3d

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.colors import Colormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle


def snapshots_figure(problem: Problem, trajectory: Trajectory) -> Figure:
    """The arm at evenly spaced steps with the obstacles and paths, at equal axis scale.

    In 2-D for a planar arm and for a spatial arm whose motion keeps to a plane normal to a world
    axis (`fixed_axis`), else in 3-D (`sidestep.report.snapshots3d.snapshots_figure_3d`).
    """
    positions = joint_positions(problem, trajectory)
    if is_planar(problem) or fixed_axis(problem, trajectory, positions) is not None:
        return _snapshots_figure_2d(problem, trajectory, positions)
    return snapshots_figure_3d(problem, trajectory, positions)


def fixed_axis(problem: Problem, trajectory: Trajectory, positions: FloatArray) -> int | None:
    """The world axis along which a spatial arm never moves, None if there is none.

    The paper's sliding manipulator (a rail along x, revolute axes along y) keeps to the x-z
    plane: every joint origin at every step (``positions``, shape (N, n + 1, 3), from
    `joint_positions`) and every capsule end at the drawn steps keep their y (to 1e-9 of the
    arm's extent). Such a motion is drawn in 2-D (the side view), any other in 3-D.
    """
    steps = snapshot_steps(len(trajectory.t))
    capsules = [np.vstack(capsule_segments(problem.chain, trajectory.q[k])) for k in steps]
    extent = np.ptp(np.vstack([positions.reshape(-1, 3), *capsules]), axis=0)
    flat = np.flatnonzero(extent <= 1e-9 * float(extent.max()))
    return int(flat[0]) if len(flat) else None


def plane_view(problem: Problem, positions: FloatArray) -> tuple[int, int, int]:
    """World axes (a, b, c): draw axis a across, b up; c is the axis looked along.

    A planar arm is drawn in its task plane (x-y). A spatial arm in the plane of the two axes
    along which its joint positions (shape (N, n + 1, 3)) vary most, in x, y, z order.
    """
    if is_planar(problem):
        a, b = (int(k) for k in problem.chain.position_rows)
    else:
        spread = positions.reshape(-1, 3).var(axis=0)
        a, b = sorted(int(k) for k in np.argsort(spread, kind="stable")[-2:])
    (c,) = {0, 1, 2} - {a, b}
    return a, b, c


def _snapshots_figure_2d(problem: Problem, trajectory: Trajectory, positions: FloatArray) -> Figure:
    """The snapshots in the plane of `plane_view`: the task plane of a planar arm, the side view
    of a spatial one; ``positions`` (shape (N, n + 1, 3)) from `joint_positions`."""
    view = plane_view(problem, positions)
    a, b, c = view
    level = float(positions[..., c].mean())
    steps = snapshot_steps(len(trajectory.t))
    times, tones = step_tones(trajectory, steps)

    # with a moving obstacle, the arm and the moving spheres at one instant share its colour
    moving = problem.obstacles.moving
    colors = style.instant_colors() if moving else style.shaded(style.ARM_COLORS)

    figure = style.new_figure(8.5, 8.0)
    ax = figure.subplots()
    off_plane = _draw_obstacles(ax, problem, times, tones, view, level, colors)
    draw_shapes_2d(ax, problem, float(times[-1]), view, level)
    draw_clouds_2d(ax, problem, float(times[-1]), view)
    _draw_arm(ax, positions, steps, tones, view, colors)
    _draw_paths(ax, problem, trajectory, view)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.grid(alpha=0.3)
    unit = style.length_unit(problem)
    ax.set_xlabel(f"{style.AXIS_NAMES[a]} [{unit}]")
    ax.set_ylabel(f"{style.AXIS_NAMES[b]} [{unit}]")
    style.time_colorbar(figure, ax, trajectory, len(steps), colors, shrink=0.7)
    note = None
    if off_plane:
        note = f"sphere off the arm's plane {style.AXIS_NAMES[c]} = {level:.3g} (zone misses it)"
    _legend(ax, problem, note, colors)
    what = "Arm snapshots" if is_planar(problem) else "Arm snapshots (side view)"
    figure.suptitle(style.title(problem, trajectory, what))
    return figure


def _draw_obstacles(
    ax: Axes,
    problem: Problem,
    times: FloatArray,
    tones: FloatArray,
    view: tuple[int, int, int],
    level: float,
    instants: Colormap,
) -> bool:
    """Draw every sphere as a circle of its radius, with its safety (dashed) and full-priority
    (dotted) zones, at its centre projected on the view plane.

    Args:
        times: the drawn times, s, shape (k,): a moving sphere is drawn at each, a static one once.
        tones: shade of each drawn time in [0, 1] (start to end), shape (k,).
        view: world axes from `plane_view`.
        level: coordinate of the arm's plane along the viewing axis ``view[2]``, length unit.
        instants: the colours of the drawn times (the arm's): a moving sphere at a drawn time
            takes that time's colour; a static one is red.

    Returns:
        True if some sphere's safety zone does not reach the arm's plane; those are drawn faint,
        without zones (for a ring of spheres only the ones near the plane are the hole's edge).
    """
    from matplotlib.patches import Circle

    red = style.shaded(style.OBSTACLE_COLORS)(1.0)
    a, b, c = view
    off_plane = False
    for sphere in problem.obstacles.spheres:
        static = sphere.motion.is_static
        body_alpha = 0.5 if static else 0.3  # a moving sphere's bodies overlap one another
        drawn = (
            zip(times[-1:], tones[-1:], strict=True) if static else zip(times, tones, strict=True)
        )
        for t, tone in drawn:
            centre = sphere.motion.position(float(t))
            xy = (centre[a], centre[b])
            if abs(centre[c] - level) > sphere.safety_radius:
                off_plane = True
                ax.add_patch(Circle(xy, sphere.radius, fill=False, color="0.8", linewidth=0.6))
                continue
            for patch in sphere_patches(sphere, xy, red if static else instants(float(tone))):
                patch.set_alpha(body_alpha if patch.get_fill() else None)
                ax.add_patch(patch)
        if not static:
            track = np.array([sphere.motion.position(float(t)) for t in times])
            ax.plot(track[:, a], track[:, b], color="tab:red", linewidth=0.8, alpha=0.6)
    return off_plane


def sphere_patches(sphere: Sphere, xy: tuple[float, float], color: Any) -> list[Circle]:
    """A sphere seen in a plane through its centre ``xy``: its body (filled), its safety zone
    (dashed) and its full-priority zone (dotted), in ``color``; not yet added to any axes."""
    from matplotlib.patches import Circle

    body = Circle(xy, sphere.radius, facecolor=color, edgecolor=color)
    rings = [
        Circle(xy, radius, fill=False, color=color, linestyle=dashes, linewidth=0.8)
        for radius, dashes in ((sphere.safety_radius, "--"), (sphere.full_priority_radius, ":"))
    ]
    return [body, *rings]


def _draw_arm(
    ax: Axes,
    positions: FloatArray,
    steps: IntArray,
    tones: FloatArray,
    view: tuple[int, int, int],
    colors: Colormap,
) -> None:
    """Draw the arm (links between joint origins, joints as dots) at each of ``steps``.

    Args:
        positions: joint origins then tip, world frame, shape (N, n + 1, 3).
        steps: the drawn rows, shape (k,).
        tones: shade of each in [0, 1] (start to end), shape (k,).
        view: world axes from `plane_view`.
        colors: the colours of the shades.
    """
    a, b, _ = view
    for k, tone in zip(steps, tones, strict=True):
        points = positions[k]
        ax.plot(
            points[:, a],
            points[:, b],
            "-o",
            color=colors(float(tone)),
            linewidth=2.0,
            markersize=3.0,
            zorder=3,
        )
    base = positions[0, 0]
    ax.plot(base[a], base[b], "ks", markersize=7, zorder=4)


def _draw_paths(
    ax: Axes, problem: Problem, trajectory: Trajectory, view: tuple[int, int, int]
) -> None:
    """Draw the nominal path (dashed, waypoints marked and numbered) and the tip's path taken."""
    a, b, _ = view
    taken = to_world(problem, trajectory.tip)
    ax.plot(taken[:, a], taken[:, b], color="tab:green", linewidth=1.8, zorder=5)
    draw_nominal_path(ax, problem, view)


def draw_nominal_path(ax: Axes, problem: Problem, view: tuple[int, int, int]) -> None:
    """Draw the nominal path, dashed, its start dotted and its waypoints marked and numbered."""
    a, b, _ = view
    nominal = to_world(problem, problem.path.points)
    ax.plot(nominal[:, a], nominal[:, b], "--", color="0.2", linewidth=1.2, zorder=4)
    ax.plot(nominal[0, a], nominal[0, b], "o", color="0.2", markersize=6, zorder=6)
    ax.plot(nominal[1:, a], nominal[1:, b], "X", color="black", markersize=8, zorder=6)
    for number, point in enumerate(nominal[1:], start=1):
        ax.annotate(
            f"W{number}",
            (point[a], point[b]),
            xytext=(6, 6),
            textcoords="offset points",
            fontsize="small",
            zorder=7,
        )


def _legend(ax: Axes, problem: Problem, off_plane: str | None, colors: Colormap) -> None:
    """Legend of the 2-D snapshot figure, below the plot.

    Args:
        off_plane: label of the faint spheres off the drawing plane, None if there are none.
        colors: the arm's colours of time.
    """
    from matplotlib.artist import Artist
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    moving = problem.obstacles.moving
    arm = colors(1.0)
    red = style.shaded(style.OBSTACLE_COLORS)(1.0)
    spheres = problem.obstacles.spheres
    handles: list[Artist] = [
        Line2D(
            [],
            [],
            color=arm,
            marker="o",
            markersize=3,
            linewidth=2,
            label="arm (colour: time)" if moving else "arm (light → dark)",
        ),
        Line2D([], [], color="black", marker="s", linestyle="none", label="base"),
    ]
    if any(s.motion.is_static for s in spheres):
        handles.append(
            Patch(facecolor=red, edgecolor=red, alpha=0.5, label="obstacle (radius $r$)")
        )
    if moving:
        label = "moving obstacle (radius $r$) at the arm's instants, in the arm's colour"
        handles.append(Patch(facecolor=arm, alpha=0.3, label=label))
        handles.append(Line2D([], [], color="tab:red", linewidth=0.8, label="its track"))
    if problem.obstacles.shapes:
        handles.append(Patch(facecolor=red, edgecolor=red, alpha=0.5, label="box / plane"))
    if problem.obstacles.clouds:
        label = f"point cloud (at most {DRAWN_POINTS} points of each drawn; zone not drawn)"
        handles.append(
            Line2D([], [], color=red, marker=".", markersize=3, linestyle="none", label=label)
        )
    if spheres or problem.obstacles.shapes:
        handles.append(Line2D([], [], color=red, linestyle="--", label="safety zone ($d_m$)"))
    if spheres:
        handles.append(Line2D([], [], color=red, linestyle=":", label="full-priority zone ($d_i$)"))
    if off_plane is not None:
        handles.append(Line2D([], [], color="0.8", linewidth=0.8, label=off_plane))
    handles += [
        Line2D(
            [], [], color="0.2", linestyle="--", marker="o", markevery=[0], label="nominal path"
        ),
        Line2D([], [], color="black", marker="X", linestyle="none", label="waypoints"),
        Line2D([], [], color="tab:green", linewidth=1.8, label="path taken (tip)"),
    ]
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.1),
        ncol=2,
        fontsize="small",
        frameon=False,
    )
