"""PNG figures of a planned trajectory (the kinds of plot of the paper's Fig. 7, 9 and 11).

`write_figures` writes four files into a folder:

* ``joint_angles.png``: q_i(t), one stacked panel per unit (rad for revolute joints, the length
  unit for prismatic ones), so that angles and lengths never share an axis;
* ``joint_velocities.png``: qd_i(t), the same layout;
* ``clearance.png``: every link's minimum clearance d - r - r_link over time, with the zone edges
  as clearances (d_m - r and d_i - r) and the collision line at 0;
* ``snapshots.png``: the arm at evenly spaced steps (light to dark), the obstacles with their
  zones, the nominal path and the path taken; in the x-y plane for a planar arm, and for a spatial
  arm in the plane of the two world axes along which its joints move most (a side view).

matplotlib is imported inside the drawing functions only, and only through its Agg canvas (a
`matplotlib.figure.Figure` on a `FigureCanvasAgg`: no pyplot, no global state, no GUI backend).
Each file is written under a temporary name in the same folder and renamed into place, so a
half-written PNG is never left behind.
"""

from __future__ import annotations

import os
import re
import uuid
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.chain import PRISMATIC, REVOLUTE, FloatArray, IntArray
from sidestep.robots.kinematics import joint_frames

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.colors import Colormap
    from matplotlib.figure import Figure

_DPI = 150
_SNAPSHOTS = 10
_SHADES = (0.3, 1.0)  # colormap range used from the first drawn step (light) to the last (dark)
_ARM_COLORS = "Blues"
_OBSTACLE_COLORS = "Reds"
_AXIS_NAMES = "xyz"
_UNIT_IN_TEXT = re.compile(r"\b(mm|cm)\b")


def write_figures(problem: Problem, trajectory: Trajectory, out_dir: Path) -> list[Path]:
    """Write the four figures of a plan into ``out_dir`` (which must exist) and return their paths.

    Files: ``joint_angles.png``, ``joint_velocities.png``, ``clearance.png`` and
    ``snapshots.png`` (see the module docstring). Each is written atomically: to a temporary file
    in ``out_dir``, then renamed over the final name.
    """
    out_dir = Path(out_dir)
    builders: list[tuple[str, Callable[[], Figure]]] = [
        (
            "joint_angles.png",
            lambda: _joint_series_figure(problem, trajectory, trajectory.q, "Joint angles", "q"),
        ),
        (
            "joint_velocities.png",
            lambda: _joint_series_figure(
                problem,
                trajectory,
                trajectory.qd,
                "Joint velocities",
                r"$\dot{q}$",
                per_second=True,
            ),
        ),
        ("clearance.png", lambda: _clearance_figure(problem, trajectory)),
        ("snapshots.png", lambda: _snapshots_figure(problem, trajectory)),
    ]
    written: list[Path] = []
    for name, build in builders:
        path = out_dir / name
        _save_atomic(build(), path)
        written.append(path)
    return written


# --- shared helpers ----------------------------------------------------------------------------


def _new_figure(width: float, height: float) -> Figure:
    """An empty figure, ``width`` x ``height`` inches, on its own Agg canvas (no pyplot state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height), dpi=_DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _save_atomic(figure: Figure, path: Path) -> None:
    """Save ``figure`` as a PNG at ``path``: into a temporary file beside it, then `os.replace`.

    The temporary file is removed if saving fails; the figure is cleared either way.
    """
    temporary = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex}.tmp")
    try:
        with temporary.open("xb") as handle:  # a new file: mode 0o666 minus the umask
            figure.savefig(handle, format="png")
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    finally:
        figure.clear()


def _title(problem: Problem, trajectory: Trajectory, what: str) -> str:
    """Figure title: what is shown, then scenario, method and status."""
    return f"{what}\n{problem.name} · method {trajectory.method} · status: {trajectory.status}"


def _length_unit(problem: Problem) -> str:
    """Name of the problem's length unit.

    A chain carries no unit; the scenario files name it in their description (the paper's sliding
    manipulator: "mm"). Without one it is the generic "length unit" (the paper's planar cases are
    dimensionless).
    """
    found = _UNIT_IN_TEXT.search(problem.description)
    return found.group(1) if found else "length unit"


def _shaded(name: str) -> Colormap:
    """The colormap ``name`` cut to the `_SHADES` range: light at 0, dark at 1."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap

    return ListedColormap(colormaps[name](np.linspace(*_SHADES, 256)), name=f"{name}_shaded")


def _legend_outside(ax: Axes) -> None:
    """The axes' legend, to the right of the plot so it never covers a curve."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)


# --- time series: joint angles, joint velocities, clearance --------------------------------------


def _plot_series(
    ax: Axes, t: FloatArray, values: FloatArray, names: Sequence[str], ylabel: str
) -> None:
    """Draw one time-series panel: a labelled line per column of ``values``.

    Args:
        ax: the panel.
        t: time, s, shape (N,).
        values: shape (N, k), one column per curve.
        names: k legend labels.
        ylabel: the y-axis label, unit included.
    """
    for column, name in zip(values.T, names, strict=True):
        ax.plot(t, column, label=name, linewidth=1.4)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _unit_groups(problem: Problem) -> list[tuple[str, IntArray]]:
    """Joints by unit: ("rad", revolute indices), (length unit, prismatic indices); non-empty."""
    types = problem.chain.joint_types
    groups = [
        ("rad", np.flatnonzero(types == REVOLUTE)),
        (_length_unit(problem), np.flatnonzero(types == PRISMATIC)),
    ]
    return [(unit, joints) for unit, joints in groups if len(joints)]


def _joint_series_figure(
    problem: Problem,
    trajectory: Trajectory,
    values: FloatArray,
    what: str,
    symbol: str,
    per_second: bool = False,
) -> Figure:
    """A joint quantity over time, one stacked panel per unit (revolute, then prismatic joints).

    Args:
        values: shape (N, n): rad for revolute joints, the length unit for prismatic ones
            (per second if ``per_second``).
        what: the figure's subject, for its title.
        symbol: the quantity's symbol on the y axes (mathtext allowed).
    """
    groups = _unit_groups(problem)
    figure = _new_figure(9.0, 1.2 + 2.8 * len(groups))
    axes = figure.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    names = problem.chain.joint_names
    for ax, (unit, joints) in zip(axes, groups, strict=True):
        label = f"{symbol} [{unit}/s]" if per_second else f"{symbol} [{unit}]"
        _plot_series(ax, trajectory.t, values[:, joints], [names[i] for i in joints], label)
        _legend_outside(ax)
    axes[-1].set_xlabel("t [s]")
    figure.suptitle(_title(problem, trajectory, what))
    return figure


def _zone_edges(problem: Problem, trajectory: Trajectory) -> tuple[float, float, str]:
    """The zone edges as clearances, length unit: (d_m - r, d_i - r, note).

    Taken from the spheres that are ever the nearest to some link. If those disagree, the scenario
    defaults minus the smallest sphere radius, and ``note`` says so (it is "" otherwise). A link
    envelope enlarges d_m, d_i and r alike (METHOD.md section 2), so it cancels here.
    """
    spheres = problem.obstacles.spheres
    nearest = np.unique(trajectory.closest_sphere)
    used = [spheres[k] for k in nearest if 0 <= k < len(spheres)] or list(spheres)
    edges = np.array(
        [(s.safety_radius - s.radius, s.full_priority_radius - s.radius) for s in used]
    )
    if np.allclose(edges, edges[0]):
        return float(edges[0, 0]), float(edges[0, 1]), ""
    r_min = min(s.radius for s in spheres)
    params = problem.params
    note = "\n(scenario default minus smallest $r$: spheres differ)"
    return params.safety_radius - r_min, params.full_priority_radius - r_min, note


def _floors_full_priority(problem: Problem, trajectory: Trajectory) -> bool:
    """Whether the trajectory's method raises d_i to the sphere radius (priority_by_contact)."""
    from sidestep.control.methods import METHODS

    method = METHODS.get(trajectory.method)
    if method is None:
        return False
    return bool(
        method.configure(problem.chain, problem.params, problem.path.dt).priority_by_contact
    )


def _clearance_figure(problem: Problem, trajectory: Trajectory) -> Figure:
    """Per-link minimum clearance over time with the zone edges and the collision line."""
    unit = _length_unit(problem)
    figure = _new_figure(9.0, 4.8)
    ax = figure.subplots()
    ax.set_xlabel("t [s]")
    figure.suptitle(_title(problem, trajectory, "Per-link minimum clearance"))
    if not len(problem.obstacles):
        ax.text(0.5, 0.5, "no obstacles", transform=ax.transAxes, ha="center", va="center")
        return figure
    n = problem.chain.n_joints
    links = [f"link {i + 1}" for i in range(n)]
    ylabel = f"clearance $d - r - r_{{link}}$ [{unit}]"
    _plot_series(ax, trajectory.t, trajectory.link_clearance, links, ylabel)
    safety, full, note = _zone_edges(problem, trajectory)
    where = ""
    if np.isclose(full, 0.0, atol=1e-9 * max(abs(safety), 1.0)):
        where = "\n(on the collision line)"
    elif full < 0:
        where = "\n(inside the obstacle: $d_i < r$)"
        if _floors_full_priority(problem, trajectory):
            where += f"\n{trajectory.method} raises $d_i$ to $r$: full priority at 0"
    ax.axhline(0.0, color="black", linewidth=1.2, zorder=1.5, label="collision (clearance 0)")
    ax.axhline(
        safety,
        color="tab:gray",
        linestyle="--",
        linewidth=1.4,
        zorder=2.5,
        label=f"safety-zone edge $d_m - r$ = {safety:.3g}{note}",
    )
    ax.axhline(
        full,
        color="tab:olive",
        linestyle=":",
        linewidth=2.2,
        zorder=2.5,
        label=f"full-priority edge $d_i - r$ = {full:.3g}{note}{where}",
    )
    bottom, top = ax.get_ylim()
    ax.axhspan(bottom, 0.0, color="tab:red", alpha=0.08, linewidth=0)
    ax.set_ylim(bottom, top)
    if trajectory.t[-1] > trajectory.t[0]:
        ax.set_xlim(trajectory.t[0], trajectory.t[-1])
    _legend_outside(ax)
    return figure


# --- snapshots -----------------------------------------------------------------------------------


def _joint_positions(problem: Problem, trajectory: Trajectory) -> FloatArray:
    """Joint origins then the tip at every step, world frame, shape (N, n + 1, 3)."""
    arrays = problem.chain.arrays()
    return np.array([joint_frames(arrays, np.asarray(q, dtype=float))[0] for q in trajectory.q])


def _to_world(problem: Problem, points: FloatArray) -> FloatArray:
    """Task-space points, shape (k, m), as world points, shape (k, 3) (untracked axes at 0)."""
    world = np.zeros((len(points), 3))
    world[:, problem.chain.task_rows] = points
    return world


def _view(problem: Problem, positions: FloatArray) -> tuple[int, int, int]:
    """World axes (a, b, c): draw axis a across, b up; c is the axis looked along.

    A planar arm is drawn in its task plane (x-y). A spatial arm in the plane of the two axes
    along which its joint positions (shape (N, n + 1, 3)) vary most, in x, y, z order.
    """
    if problem.chain.task_dim == 2:
        a, b = (int(k) for k in problem.chain.task_rows)
    else:
        spread = positions.reshape(-1, 3).var(axis=0)
        a, b = sorted(int(k) for k in np.argsort(spread, kind="stable")[-2:])
    (c,) = {0, 1, 2} - {a, b}
    return a, b, c


def _snapshot_steps(count: int) -> IntArray:
    """About `_SNAPSHOTS` evenly spaced row indices out of ``count``, first and last included."""
    return np.unique(np.linspace(0, count - 1, min(_SNAPSHOTS, count)).round().astype(np.int64))


def _draw_obstacles(
    ax: Axes,
    problem: Problem,
    times: FloatArray,
    tones: FloatArray,
    view: tuple[int, int, int],
    level: float,
) -> bool:
    """Draw every sphere as a circle of its radius, with its safety (dashed) and full-priority
    (dotted) zones, at its centre projected on the view plane.

    Args:
        times: the drawn times, s, shape (k,): a moving sphere is drawn at each, a static one once.
        tones: shade of each drawn time in [0, 1] (light to dark), shape (k,).
        view: world axes from `_view`.
        level: coordinate of the arm's plane along the viewing axis ``view[2]``.

    Returns:
        True if some sphere's safety zone does not reach the arm's plane; those are drawn faint,
        without zones (for a ring of spheres only the ones near the plane are the hole's edge).
    """
    from matplotlib.patches import Circle

    colors = _shaded(_OBSTACLE_COLORS)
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
            color = colors(float(tone))
            body = Circle(xy, sphere.radius, facecolor=color, edgecolor=color, alpha=body_alpha)
            ax.add_patch(body)
            for radius, style in ((sphere.safety_radius, "--"), (sphere.full_priority_radius, ":")):
                ring = Circle(xy, radius, fill=False, color=color, linestyle=style, linewidth=0.8)
                ax.add_patch(ring)
        if not static:
            track = np.array([sphere.motion.position(float(t)) for t in times])
            ax.plot(track[:, a], track[:, b], color="tab:red", linewidth=0.8, alpha=0.6)
    return off_plane


def _draw_arm(
    ax: Axes,
    positions: FloatArray,
    steps: IntArray,
    tones: FloatArray,
    view: tuple[int, int, int],
) -> None:
    """Draw the arm (links between joint origins, joints as dots) at each of ``steps``.

    Args:
        positions: joint origins then tip, world frame, shape (N, n + 1, 3).
        steps: the drawn rows, shape (k,).
        tones: shade of each in [0, 1] (light to dark), shape (k,).
        view: world axes from `_view`.
    """
    colors = _shaded(_ARM_COLORS)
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
    nominal = _to_world(problem, problem.path.points)
    taken = _to_world(problem, trajectory.tip)
    ax.plot(nominal[:, a], nominal[:, b], "--", color="0.2", linewidth=1.2, zorder=4)
    ax.plot(taken[:, a], taken[:, b], color="tab:green", linewidth=1.8, zorder=5)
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


def _snapshots_legend(ax: Axes, problem: Problem, off_plane: str | None) -> None:
    """Legend of the snapshot figure, below the plot.

    Args:
        off_plane: label of the faint spheres off the drawing plane, None if there are none.
    """
    from matplotlib.artist import Artist
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    arm = _shaded(_ARM_COLORS)(1.0)
    red = _shaded(_OBSTACLE_COLORS)(1.0)
    spheres = problem.obstacles.spheres
    handles: list[Artist] = [
        Line2D(
            [], [], color=arm, marker="o", markersize=3, linewidth=2, label="arm (light → dark)"
        ),
        Line2D([], [], color="black", marker="s", linestyle="none", label="base"),
    ]
    if any(s.motion.is_static for s in spheres):
        handles.append(
            Patch(facecolor=red, edgecolor=red, alpha=0.5, label="obstacle (radius $r$)")
        )
    if problem.obstacles.moving:
        moving = "moving obstacle (radius $r$) at each drawn step (light → dark)"
        handles.append(Patch(facecolor=red, alpha=0.3, label=moving))
        handles.append(Line2D([], [], color="tab:red", linewidth=0.8, label="its track"))
    if spheres:
        handles.append(Line2D([], [], color=red, linestyle="--", label="safety zone ($d_m$)"))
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


def _snapshots_figure(problem: Problem, trajectory: Trajectory) -> Figure:
    """The arm at evenly spaced steps with the obstacles and paths, at equal axis scale."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    positions = _joint_positions(problem, trajectory)
    view = _view(problem, positions)
    a, b, c = view
    level = float(positions[..., c].mean())
    steps = _snapshot_steps(len(trajectory.t))
    times = trajectory.t[steps]
    span = float(trajectory.t[-1] - trajectory.t[0])
    tones = (times - trajectory.t[0]) / span if span > 0 else np.ones(len(steps))

    figure = _new_figure(8.5, 8.0)
    ax = figure.subplots()
    off_plane = _draw_obstacles(ax, problem, times, tones, view, level)
    _draw_arm(ax, positions, steps, tones, view)
    _draw_paths(ax, problem, trajectory, view)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.grid(alpha=0.3)
    unit = _length_unit(problem)
    ax.set_xlabel(f"{_AXIS_NAMES[a]} [{unit}]")
    ax.set_ylabel(f"{_AXIS_NAMES[b]} [{unit}]")
    norm = Normalize(float(trajectory.t[0]), float(trajectory.t[-1]) if span > 0 else 1.0)
    figure.colorbar(
        ScalarMappable(norm, _shaded(_ARM_COLORS)),
        ax=ax,
        shrink=0.7,
        label=f"t [s] of the drawn steps ({len(steps)} of {len(trajectory.t)})",
    )
    note = None
    if off_plane:
        note = f"sphere off the arm's plane {_AXIS_NAMES[c]} = {level:.3g} (zone misses it)"
    _snapshots_legend(ax, problem, note)
    what = "Arm snapshots" if problem.chain.task_dim == 2 else "Arm snapshots (side view)"
    figure.suptitle(_title(problem, trajectory, what))
    return figure
