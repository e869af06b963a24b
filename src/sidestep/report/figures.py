"""PNG figures of a planned trajectory (the kinds of plot of the paper's Fig. 7, 9 and 11).

`write_figures` writes four files into a folder:

* ``joint_angles.png``: q_i(t), one stacked panel per unit (rad for revolute joints, the length
  unit for prismatic ones), so that angles and lengths never share an axis;
* ``joint_velocities.png``: qd_i(t), the same layout;
* ``clearance.png``: every link's minimum clearance d - r - r_link over time (a link with several
  capsules: its nearest one), with the zone edges as clearances (d_m - r and d_i - r) and the
  collision line at 0;
* ``snapshots.png``: the arm at evenly spaced steps (light to dark), the obstacles with their
  zones, the nominal path and the path taken. In 2-D for a planar arm (its x-y plane) and for a
  spatial arm whose motion keeps to a plane normal to a world axis, such as the paper's sliding
  manipulator (a side view in that plane). Any other spatial arm in an orthographic 3-D view at
  equal scale: each drawn step as its collision capsules, the spheres shaded with wireframe
  safety zones, the closest approach of the plan marked, and for a full-pose path the tip's
  frames.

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
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sidestep.geometry.obstacles import Sphere
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments, clearances
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.chain import PRISMATIC, REVOLUTE, FloatArray, IntArray
from sidestep.robots.kinematics import joint_frames

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.colors import Colormap
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.axes3d import Axes3D

_DPI = 150
_SNAPSHOTS = 10
_SHADES = (0.3, 1.0)  # colormap range used from the first drawn step (light) to the last (dark)
_ARM_COLORS = "Blues"
_OBSTACLE_COLORS = "Reds"
_AXIS_NAMES = "xyz"
_UNIT_IN_TEXT = re.compile(r"\b(mm|cm)\b")
_METRES_IN_TEXT = re.compile(r"\d\s?m\b|\bmet(?:re|er)s?\b")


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
    manipulator: "mm"; a length in metres, "0.6 m", or the word "metres" make it "m"). The
    built-in arms (`sidestep.robots.BUILTIN_ARMS`, on a rail or not) are in metres. Else it is the
    generic "length unit" (the paper's planar cases are dimensionless).
    """
    from sidestep.robots.models import BUILTIN_ARMS

    found = _UNIT_IN_TEXT.search(problem.description)
    if found:
        return found.group(1)
    builtin = problem.chain.name.removesuffix("-on-rail") in BUILTIN_ARMS
    if builtin or _METRES_IN_TEXT.search(problem.description):
        return "m"
    return "length unit"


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


def _link_labels(problem: Problem) -> tuple[list[str], str]:
    """Legend label of every link and the clearance axis label (without unit).

    Link i is carried by joint i: a chain whose joints have their own names (a URDF's, the
    rail) shows them. When some link carries several capsules, its clearance is that of the
    nearest of them, and the axis label says so. (A link without capsules has no clearance,
    inf throughout; `_clearance_figure` leaves it out.)
    """
    chain = problem.chain
    names = chain.joint_names
    generic = all(name == f"joint{i + 1}" for i, name in enumerate(names))
    links = [
        f"link {i + 1}" if name == f"joint{i + 1}" or generic else f"link {i + 1} ({name})"
        for i, name in enumerate(names)
    ]
    counts = np.bincount(chain.collision.links, minlength=chain.n_joints)
    if counts.max(initial=0) > 1:
        return links, "clearance $d - r - r_{capsule}$, nearest capsule of each link"
    return links, "clearance $d - r - r_{link}$"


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
    links, ylabel = _link_labels(problem)
    shown = np.flatnonzero(np.isfinite(trajectory.link_clearance).any(axis=0))
    _plot_series(
        ax,
        trajectory.t,
        trajectory.link_clearance[:, shown],
        [links[i] for i in shown],
        f"{ylabel} [{unit}]",
    )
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


def _is_planar(problem: Problem) -> bool:
    """Whether the task's tip position is 2-D (a planar arm in its x-y plane)."""
    return len(problem.chain.position_rows) == 2


def _to_world(problem: Problem, points: FloatArray) -> FloatArray:
    """Tip positions of the task, shape (k, m_p) (`Chain.position_rows`), as world points,
    shape (k, 3) (untracked axes at 0)."""
    world = np.zeros((len(points), 3))
    world[:, problem.chain.position_rows] = points
    return world


def _view(problem: Problem, positions: FloatArray) -> tuple[int, int, int]:
    """World axes (a, b, c): draw axis a across, b up; c is the axis looked along.

    A planar arm is drawn in its task plane (x-y). A spatial arm in the plane of the two axes
    along which its joint positions (shape (N, n + 1, 3)) vary most, in x, y, z order.
    """
    if _is_planar(problem):
        a, b = (int(k) for k in problem.chain.position_rows)
    else:
        spread = positions.reshape(-1, 3).var(axis=0)
        a, b = sorted(int(k) for k in np.argsort(spread, kind="stable")[-2:])
    (c,) = {0, 1, 2} - {a, b}
    return a, b, c


def _snapshot_steps(count: int, most: int = _SNAPSHOTS) -> IntArray:
    """About ``most`` evenly spaced row indices out of ``count``, first and last included."""
    return np.unique(np.linspace(0, count - 1, min(most, count)).round().astype(np.int64))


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
    """The arm at evenly spaced steps with the obstacles and paths, at equal axis scale.

    In 2-D (`_snapshots_figure_2d`) for a planar arm and for a spatial arm whose motion keeps to
    a plane normal to a world axis (`_fixed_axis`), else in 3-D (`_snapshots_figure_3d`).
    """
    positions = _joint_positions(problem, trajectory)
    if _is_planar(problem) or _fixed_axis(problem, trajectory, positions) is not None:
        return _snapshots_figure_2d(problem, trajectory, positions)
    return _snapshots_figure_3d(problem, trajectory, positions)


def _snapshots_figure_2d(problem: Problem, trajectory: Trajectory, positions: FloatArray) -> Figure:
    """The snapshots in the plane of `_view`: the task plane of a planar arm, the side view of a
    spatial one; ``positions`` from `_joint_positions`."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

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
    what = "Arm snapshots" if _is_planar(problem) else "Arm snapshots (side view)"
    figure.suptitle(_title(problem, trajectory, what))
    return figure


# --- snapshots in 3-D ----------------------------------------------------------------------------


_SNAPSHOTS_3D = 6
_ELEVATION = 24.0  # deg, of the eye above the x-y plane
_REACH_ANGLE = 50.0  # deg between the eye and the arm's reach (the base-to-path direction)
_OUTLINE = 0.9  # points of dark outline around each capsule
_WIDTH = 0.35  # capsules are drawn at this fraction of their true width, so that poses show
_MIN_WIDTH = 2.0  # points: the narrowest capsule drawn (a capsule of radius 0 is a line)
_ZONES_ALL = 8  # with more spheres than this, only the zones the arm entered are drawn
_FRAME_COLORS = ("tab:red", "tab:green", "tab:blue")  # x, y, z axes of a tip frame
_FRAME_LENGTH = 0.07  # of the box's longest side
_SPHERE_TONES = (0.1, 0.75)  # of the obstacle colormap: not its darkest, so that shading shows
# zorders (computed_zorder is off: bodies are painted far to near by `_Depth`)
_BACK, _BODIES, _FRONT, _ON_TOP = 1.0, 10.0, 30.0, 40.0


def _fixed_axis(problem: Problem, trajectory: Trajectory, positions: FloatArray) -> int | None:
    """The world axis along which a spatial arm never moves, None if there is none.

    The paper's sliding manipulator (a rail along x, revolute axes along y) keeps to the x-z
    plane: every joint origin at every step (``positions``, from `_joint_positions`) and every
    capsule end at the drawn steps keep their y (to 1e-9 of the arm's extent). Such a motion is
    drawn in 2-D (the side view), any other in 3-D.
    """
    steps = _snapshot_steps(len(trajectory.t))
    capsules = [np.vstack(capsule_segments(problem.chain, trajectory.q[k])) for k in steps]
    extent = np.ptp(np.vstack([positions.reshape(-1, 3), *capsules]), axis=0)
    flat = np.flatnonzero(extent <= 1e-9 * float(extent.max()))
    return int(flat[0]) if len(flat) else None


def _eye(elevation: float, azimuth: float) -> FloatArray:
    """Unit vector from the scene towards the eye of `Axes3D.view_init` (angles in degrees)."""
    e, a = np.radians(elevation), np.radians(azimuth)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def _azimuth(
    nominal: FloatArray, base: FloatArray, spheres: Sequence[tuple[FloatArray, float]] = ()
) -> float:
    """Azimuth, deg, of the view: from the front, about `_REACH_ANGLE` to one side of the arm's
    reach (the direction from the ``base`` to the nominal path, world points shape (k, 3)), so
    that the arm is neither foreshortened nor seen from behind; to the side from which the path
    runs most across the image (the first, clockwise, on a tie); and turned by up to 20 deg more
    or less if that hides fewer of the ``spheres`` ((centre, radius) pairs) behind one another.

    The path's direction is its start-to-end chord in the x-y plane, else (a closed path) its
    main x-y direction; a path with little horizontal extent (mostly up or down) has none. A path
    centred over the base is seen as if it reached square-on to it.
    """
    flat = nominal[:, :2]
    reach = flat.mean(axis=0) - base[:2]
    size = float(np.ptp(flat, axis=0).max())
    across = flat[-1] - flat[0]
    if size > 0 and np.linalg.norm(across) < 0.2 * size:
        across = np.linalg.svd(flat - flat.mean(axis=0))[2][0]
    if size < 0.2 * float(np.ptp(nominal, axis=0).max()):
        across = np.zeros(2)
    if np.linalg.norm(reach) <= 1e-9 * size:
        if not np.linalg.norm(across) > 0:
            return -60.0  # matplotlib's default
        reach = np.array([across[1], -across[0]])  # square-on to the path

    def crossing(azimuth: float) -> float:
        """|sin| of the angle between the eye and the path: 1 when the path runs across."""
        if not np.linalg.norm(across) > 0:
            return 0.0
        eye = _eye(0.0, azimuth)[:2]
        sine = abs(float(eye[0] * across[1] - eye[1] * across[0])) / float(np.linalg.norm(across))
        return round(sine, 9)

    front = float(np.degrees(np.arctan2(reach[1], reach[0])))
    candidates: list[float] = []
    for turn in (0.0, -10.0, 10.0, -20.0, 20.0):  # in order of preference
        pair = (front - _REACH_ANGLE - turn, front + _REACH_ANGLE + turn)
        candidates += sorted(pair, key=crossing, reverse=True)
    best = min(candidates, key=lambda a: _hidden(spheres, _eye(_ELEVATION, a)))
    return (best + 180.0) % 360.0 - 180.0


def _hidden(spheres: Sequence[tuple[FloatArray, float]], eye: FloatArray) -> int:
    """How many of the ``spheres`` ((centre, radius) pairs) are mostly hidden behind a nearer
    one when seen from the direction ``eye`` (orthographic): their centres, projected, are less
    than half their radius inside the nearer one's outline."""
    if len(spheres) < 2:
        return 0
    centres = np.array([c for c, _ in spheres])
    radii = np.array([r for _, r in spheres])
    depth = centres @ eye
    flat = centres - np.outer(depth, eye)
    apart = np.linalg.norm(flat[:, None, :] - flat[None, :, :], axis=2)  # [front, back]
    behind = depth[:, None] > depth[None, :]
    covered = apart < radii[:, None] - 0.5 * radii[None, :]
    return int(np.any(behind & covered, axis=0).sum())


class _Depth:
    """zorders that paint bodies far to near: ``_BODIES`` (farthest) to ``_BODIES + 10``."""

    def __init__(self, eye: FloatArray, lower: FloatArray, upper: FloatArray) -> None:
        corners = np.array(np.meshgrid(*zip(lower, upper, strict=True))).reshape(3, -1).T
        along = corners @ eye
        self.eye = eye
        self.near, self.span = float(along.min()), float(np.ptp(along)) or 1.0

    def __call__(self, point: FloatArray) -> float:
        return _BODIES + 10.0 * (float(point @ self.eye) - self.near) / self.span


class _Box:
    """The data box of the 3-D view: grown by points (with a pad each), then made roomy."""

    def __init__(self) -> None:
        self.lower = np.full(3, np.inf)
        self.upper = np.full(3, -np.inf)

    def add(self, points: FloatArray, pad: float | FloatArray = 0.0) -> None:
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        pads = np.broadcast_to(np.asarray(pad, dtype=float).reshape(-1, 1), (len(points), 1))
        self.lower = np.minimum(self.lower, (points - pads).min(axis=0))
        self.upper = np.maximum(self.upper, (points + pads).max(axis=0))

    def limits(self) -> tuple[FloatArray, FloatArray]:
        """(lower, upper) with a 4 % margin, no side shorter than a quarter of the longest."""
        centre = 0.5 * (self.lower + self.upper)
        half = 0.5 * (self.upper - self.lower) * 1.04
        half = np.maximum(half, 0.25 * float(half.max()) or 1.0)
        return centre - half, centre + half


def _sphere_surface(
    centre: FloatArray, radius: float, resolution: int = 16
) -> tuple[FloatArray, ...]:
    """x, y, z grids of a sphere for `Axes3D.plot_surface`, ``resolution`` faces pole to pole."""
    u = np.linspace(0.0, 2.0 * np.pi, 2 * resolution + 1)
    v = np.linspace(0.0, np.pi, resolution + 1)
    return (
        centre[0] + radius * np.outer(np.cos(u), np.sin(v)),
        centre[1] + radius * np.outer(np.sin(u), np.sin(v)),
        centre[2] + radius * np.outer(np.ones_like(u), np.cos(v)),
    )


def _wire_sphere(
    centre: FloatArray, radius: float, eye: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """A wireframe sphere (6 meridians, 5 parallels) as short segments, shape (k, 2, 3) each:
    those on the far half from the eye, and those on the near half."""
    t = np.linspace(0.0, 2.0 * np.pi, 73)
    circles = []
    for phi in np.linspace(0.0, np.pi, 6, endpoint=False):
        direction = np.array([np.cos(phi), np.sin(phi), 0.0])
        circles.append(np.outer(np.cos(t), direction) + np.outer(np.sin(t), [0.0, 0.0, 1.0]))
    for latitude in np.radians([-60.0, -30.0, 0.0, 30.0, 60.0]):
        ring = np.column_stack([np.cos(t), np.sin(t), np.zeros_like(t)]) * np.cos(latitude)
        circles.append(ring + np.array([0.0, 0.0, np.sin(latitude)]))
    unit = np.concatenate([np.stack([c[:-1], c[1:]], axis=1) for c in circles])
    near = unit.mean(axis=1) @ eye > 0
    segments = centre + radius * unit
    return segments[~near], segments[near]


def _darker(color: tuple[float, ...], factor: float = 0.55) -> tuple[float, ...]:
    """``color`` (RGBA) with its RGB scaled by ``factor``."""
    return (*(factor * c for c in color[:3]), *color[3:])


class _Capsule(NamedTuple):
    """A drawn capsule: its body and outline (None for none) artists, the width to draw it at
    (length unit) and whether it is a sphere (a marker: a capsule of zero length)."""

    body: Line2D
    outline: Line2D | None
    width: float
    dot: bool


def _draw_capsules_3d(
    ax: Axes3D,
    problem: Problem,
    trajectory: Trajectory,
    steps: IntArray,
    tones: FloatArray,
    depth: _Depth,
) -> list[_Capsule]:
    """Draw every collision capsule at each of ``steps`` (thick round-capped lines, widths set
    later by `_set_capsule_widths`) and the joint-origin polyline over each link, thin."""
    chain = problem.chain
    arrays = chain.arrays()
    bodies = chain.collision
    colors = _shaded(_ARM_COLORS)
    drawn: list[_Capsule] = []
    for k, tone in zip(steps, tones, strict=True):
        fill = colors(float(tone))
        edge = _darker(fill)
        starts, ends = capsule_segments(chain, trajectory.q[k])
        origins = joint_frames(arrays, np.asarray(trajectory.q[k], dtype=float))[0]
        link_order: dict[int, float] = {}
        for link, start, end, radius in zip(bodies.links, starts, ends, bodies.radii, strict=True):
            order = depth(0.5 * (start + end))
            link_order[int(link)] = max(order, link_order.get(int(link), -np.inf))
            segment = np.stack([start, end])
            dot = bool(np.array_equal(start, end))
            style = {"marker": "o", "linestyle": "none"} if dot else {"solid_capstyle": "round"}
            (outline,) = ax.plot(*segment.T, color=edge, zorder=order, **style)
            (body,) = ax.plot(*segment.T, color=fill, zorder=order + 1e-4, **style)
            drawn.append(_Capsule(body, outline, _WIDTH * 2.0 * float(radius), dot))
        for link in range(chain.n_joints):
            segment = origins[link : link + 2]
            order = link_order.get(link, depth(segment.mean(axis=0))) + 2e-4
            ax.plot(
                *segment.T,
                color="0.1",
                linewidth=0.8,
                marker="o",
                markersize=2.6,
                markerfacecolor="white",
                markeredgewidth=0.6,
                markevery=[0, 1] if link == chain.n_joints - 1 else [0],
                zorder=order,
            )
    return drawn


def _points_per_unit(ax: Axes3D, centre: FloatArray, eye: FloatArray, length: float) -> float:
    """Points per length unit across the view at ``centre`` (an orthographic view, drawn once)."""
    from mpl_toolkits.mplot3d import proj3d

    across = np.cross(eye, [0.0, 0.0, 1.0])
    across = across / np.linalg.norm(across) if np.linalg.norm(across) > 1e-9 else np.eye(3)[0]
    ends = np.stack([centre, centre + length * across])
    x, y, _ = proj3d.proj_transform(ends[:, 0], ends[:, 1], ends[:, 2], ax.get_proj())
    pixels = ax.transData.transform(np.column_stack([x, y]))
    dpi = float(ax.figure.dpi)
    return float(np.linalg.norm(pixels[1] - pixels[0])) * 72.0 / dpi / length


def _set_capsule_widths(capsules: Sequence[_Capsule], points_per_unit: float) -> None:
    """Line widths (marker sizes for a sphere) that draw each capsule at its ``width``."""
    for capsule in capsules:
        width = max(capsule.width * points_per_unit, _MIN_WIDTH)
        artists = [(capsule.body, width)]
        if capsule.outline is not None:
            artists.append((capsule.outline, width + 2 * _OUTLINE))
        for artist, size in artists:
            if capsule.dot:
                artist.set_markersize(size)
                artist.set_markeredgewidth(0.0)
            else:
                artist.set_linewidth(size)


def _sphere_times(
    sphere: Sphere, times: FloatArray, tones: FloatArray
) -> list[tuple[float, float]]:
    """(time, tone) pairs at which a sphere is drawn: each drawn time at which it is somewhere
    new (the latest there; a static sphere once, at the last)."""
    pairs: dict[tuple[float, ...], tuple[float, float]] = {}
    for t, tone in zip(times, tones, strict=True):
        pairs[tuple(sphere.motion.position(float(t)))] = (float(t), float(tone))
    return sorted(pairs.values())


def _zoned_spheres(problem: Problem, trajectory: Trajectory) -> list[int]:
    """Indices of the spheres whose safety zones are drawn in 3-D.

    All of them when there are at most `_ZONES_ALL`; else (rings of spheres: their zones blur
    into a haze) only those that were some link's nearest sphere while it was in their zone.
    """
    spheres = problem.obstacles.spheres
    if len(spheres) <= _ZONES_ALL:
        return list(range(len(spheres)))
    edges = np.array([s.safety_radius - s.radius for s in spheres])
    nearest = trajectory.closest_sphere
    inside = (nearest >= 0) & (trajectory.link_clearance < edges[np.maximum(nearest, 0)])
    return sorted({int(k) for k in nearest[inside]})


def _draw_spheres_3d(
    ax: Axes3D,
    problem: Problem,
    trajectory: Trajectory,
    times: FloatArray,
    tones: FloatArray,
    depth: _Depth,
) -> None:
    """Every sphere as a shaded surface (a moving one at each drawn time where it is somewhere
    new, light to dark, with the track of its centre dotted), and the safety zones of
    `_zoned_spheres` as faint wireframes, each split into the half behind everything else and
    the half in front."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    colors = _shaded(_OBSTACLE_COLORS)
    spheres = problem.obstacles.spheres
    resolution = 16 if len(spheres) <= _ZONES_ALL else 8
    zoned = set(_zoned_spheres(problem, trajectory))
    halves: tuple[list[FloatArray], list[FloatArray]] = ([], [])
    shades: tuple[list[tuple[float, ...]], list[tuple[float, ...]]] = ([], [])
    zones = 0
    for index, sphere in enumerate(spheres):
        drawn = _sphere_times(sphere, times, tones)
        for t, tone in drawn:
            centre = sphere.motion.position(t)
            color = colors(_SPHERE_TONES[0] + (_SPHERE_TONES[1] - _SPHERE_TONES[0]) * tone)
            ax.plot_surface(
                *_sphere_surface(centre, sphere.radius, resolution),
                color=color,
                shade=True,
                linewidth=0,
                antialiased=False,
                zorder=depth(centre),
            )
            if index not in zoned:
                continue
            zones += 1
            fade = 1.0 if len(drawn) == 1 else 0.5
            for half, segments, share in zip(
                (0, 1),
                _wire_sphere(centre, sphere.safety_radius, depth.eye),
                (0.6, 1.0),
                strict=True,
            ):
                halves[half].append(segments)
                shades[half].extend([(*color[:3], fade * share)] * len(segments))
        if not sphere.motion.is_static:
            track = np.array([sphere.motion.position(float(t)) for t in trajectory.t])
            ax.plot(*track.T, ":", color="tab:red", linewidth=1.2, zorder=_ON_TOP)
    alpha = 0.45 / np.sqrt(max(1.0, zones / 4.0))  # many zones overlap: each fainter
    for half, order in ((0, _BACK), (1, _FRONT)):
        if not halves[half]:
            continue
        colours = np.array(shades[half])
        colours[:, 3] *= alpha
        ax.add_collection3d(
            Line3DCollection(
                list(np.concatenate(halves[half])),
                colors=colours,
                linewidths=0.5,
                zorder=order,
                axlim_clip=True,
            )
        )


class _Approach(NamedTuple):
    """The closest approach of the plan: at step ``step``, capsule ``capsule`` and sphere
    ``sphere`` are ``clearance`` apart, between the points ``on_arm`` and ``on_sphere`` (their
    surfaces; swapped over when they overlap)."""

    step: int
    capsule: int
    sphere: int
    clearance: float
    on_arm: FloatArray
    on_sphere: FloatArray


def _closest_approach(problem: Problem, trajectory: Trajectory) -> _Approach | None:
    """The step with the smallest clearance and where it is, None without obstacles."""
    if not len(problem.obstacles) or not np.isfinite(trajectory.min_clearance).any():
        return None
    step = int(
        np.nanargmin(
            np.where(np.isfinite(trajectory.min_clearance), trajectory.min_clearance, np.nan)
        )
    )
    chain = problem.chain
    t = float(trajectory.t[step])
    q = trajectory.q[step]
    table = clearances(chain, q, problem.obstacles, t)
    capsule, sphere = (int(i) for i in np.unravel_index(np.argmin(table), table.shape))
    starts, ends = capsule_segments(chain, q)
    start, along = starts[capsule], ends[capsule] - starts[capsule]
    centre = problem.obstacles.spheres[sphere].motion.position(t)
    length2 = float(along @ along)
    f = 0.0 if length2 == 0 else float(np.clip((centre - start) @ along / length2, 0.0, 1.0))
    axis = start + f * along
    gap = centre - axis
    distance = float(np.linalg.norm(gap))
    unit = gap / distance if distance > 0 else np.array([0.0, 0.0, 1.0])
    on_arm = axis + float(chain.collision.radii[capsule]) * unit
    on_sphere = centre - problem.obstacles.spheres[sphere].radius * unit
    return _Approach(step, capsule, sphere, float(table[capsule, sphere]), on_arm, on_sphere)


def _with_step(steps: IntArray, step: int) -> IntArray:
    """``steps`` with ``step`` in place of the nearest inner one (or added if none is nearer
    than the first and last, which stay)."""
    if step in steps:
        return steps
    inner = np.arange(1, len(steps) - 1)
    if len(inner):
        nearest = inner[np.argmin(np.abs(steps[inner] - step))]
        if abs(int(steps[nearest]) - step) < min(step - int(steps[0]), int(steps[-1]) - step):
            steps = np.delete(steps, nearest)
    return np.unique(np.append(steps, step))


def _draw_approach_3d(
    ax: Axes3D, problem: Problem, trajectory: Trajectory, approach: _Approach, unit: str
) -> _Capsule:
    """The closest approach: the capsule concerned at its true width (a translucent ghost) and
    the shortest segment between it and the sphere; the clearance, time, link and sphere in the
    top left corner."""
    chain = problem.chain
    starts, ends = capsule_segments(chain, trajectory.q[approach.step])
    segment = np.stack([starts[approach.capsule], ends[approach.capsule]])
    dot = bool(np.array_equal(segment[0], segment[1]))
    style = {"marker": "o", "linestyle": "none"} if dot else {"solid_capstyle": "round"}
    ghost = _shaded(_ARM_COLORS)(1.0)
    (envelope,) = ax.plot(*segment.T, color=ghost, alpha=0.22, zorder=_FRONT + 1, **style)
    gap = np.stack([approach.on_arm, approach.on_sphere])
    color = "tab:red" if approach.clearance < 0 else "black"
    ax.plot(*gap.T, "-", color=color, linewidth=1.6, zorder=_ON_TOP + 4)
    ax.plot(*gap.T, "o", color=color, markersize=3, zorder=_ON_TOP + 4)
    t = float(trajectory.t[approach.step])
    what = "collision" if approach.clearance < 0 else "closest approach"
    link = int(chain.collision.links[approach.capsule]) + 1
    spheres = len(problem.obstacles)
    label = (
        f"{what}: clearance {approach.clearance:.3g} {unit} at t = {t:.3g} s\n"
        f"link {link} and sphere {approach.sphere + 1} of {spheres}"
    )
    ax.text2D(0.0, 1.0, label, transform=ax.transAxes, va="top", fontsize="small", color=color)
    return _Capsule(envelope, None, 2.0 * float(chain.collision.radii[approach.capsule]), dot)


def _draw_base_3d(
    ax: Axes3D,
    problem: Problem,
    trajectory: Trajectory,
    depth: _Depth,
    box: tuple[FloatArray, FloatArray],
) -> None:
    """The base: its frame's origin (a black square) and the post to the first joint; or, for a
    chain whose first joint is prismatic (a rail), the rail over its travel (its ends marked),
    as far as it lies in the drawn ``box`` (lower, upper corners)."""
    chain = problem.chain
    first = chain.T_parent_joint[0]
    mount = first[:3, 3]
    if chain.joint_types[0] != PRISMATIC:
        origin = np.zeros(3)
        post = np.stack([origin, mount])
        ax.plot(*post.T, color="0.3", linewidth=1.2, zorder=depth(mount))
        ax.plot(*origin, "ks", markersize=7, zorder=depth(origin) + 1e-3)
        return
    axis = first[:3, :3] @ chain.joint_axes[0]
    travel = (float(chain.lower[0]), float(chain.upper[0]))
    if not all(np.isfinite(travel)):
        travel = (float(trajectory.q[:, 0].min()), float(trajectory.q[:, 0].max()))
    low, high = travel
    for k in range(3):  # clip s in [low, high] to the box, one slab at a time
        if abs(axis[k]) > 1e-12:
            a, b = sorted(((box[0][k] - mount[k]) / axis[k], (box[1][k] - mount[k]) / axis[k]))
            low, high = max(low, a), min(high, b)
        elif not box[0][k] <= mount[k] <= box[1][k]:
            return
    if low > high:
        return
    rail = np.stack([mount + low * axis, mount + high * axis])
    ax.plot(*rail.T, color="0.35", linewidth=5.0, alpha=0.5, solid_capstyle="butt", zorder=_BACK)
    ends = [mount + s * axis for s in (low, high) if np.isclose(s, travel).any()]
    if ends:
        ax.plot(*np.array(ends).T, "|", color="0.2", markersize=9, zorder=_BACK)


def _draw_paths_3d(ax: Axes3D, nominal: FloatArray, taken: FloatArray) -> None:
    """The nominal path (dashed, start and waypoints marked, waypoints numbered) and the tip's
    path taken (solid), drawn over everything."""
    ax.plot(*nominal.T, "--", color="0.15", linewidth=1.3, zorder=_ON_TOP)
    ax.plot(*taken.T, color="tab:green", linewidth=2.0, zorder=_ON_TOP + 1)
    ax.plot(*nominal[0], "o", color="0.15", markersize=6, zorder=_ON_TOP + 2)
    ax.plot(*nominal[1:].T, "X", color="black", markersize=8, linestyle="none", zorder=_ON_TOP + 2)
    for number, point in enumerate(nominal[1:], start=1):
        ax.text(*point, f"  W{number}", fontsize="small", zorder=_ON_TOP + 3)


def _draw_frames_3d(
    ax: Axes3D, problem: Problem, trajectory: Trajectory, steps: IntArray, length: float
) -> None:
    """For a full-pose path: the tip's frame (x, y, z axes in red, green, blue, ``length`` long)
    at each of ``steps``, and the commanded frames at the waypoints, thin and dashed."""
    from scipy.spatial.transform import Rotation

    rotations = problem.path.rotations
    if rotations is None:
        return
    tips = _to_world(problem, trajectory.tip)
    waypoints = _to_world(problem, problem.path.points)
    drawn = Rotation.from_quat(trajectory.tip_orientation[steps]).as_matrix()
    frames = [(tips[k], R, 1.6, "-") for k, R in zip(steps, drawn, strict=True)]
    frames += [(point, R, 1.0, "--") for point, R in zip(waypoints[1:], rotations[1:], strict=True)]
    for origin, R, width, style in frames:
        for axis, color in zip(R.T, _FRAME_COLORS, strict=True):
            segment = np.stack([origin, origin + length * axis])
            ax.plot(*segment.T, style, color=color, linewidth=width, zorder=_ON_TOP + 3)


def _snapshots_legend_3d(ax: Axes, problem: Problem, zoned: int, approach: bool) -> None:
    """Legend of the 3-D snapshot figure, below the plot; ``zoned`` spheres have their zones
    drawn, ``approach`` whether the closest approach is."""
    from matplotlib.artist import Artist
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    arm = _shaded(_ARM_COLORS)(0.7)
    red = _shaded(_OBSTACLE_COLORS)(_SPHERE_TONES[1])
    spheres = problem.obstacles.spheres
    handles: list[Artist] = [
        Line2D(
            [],
            [],
            color=arm,
            linewidth=6,
            solid_capstyle="round",
            label=f"arm: collision capsules at {_WIDTH:.0%} width (light → dark)",
        ),
        Line2D(
            [],
            [],
            color="0.1",
            linewidth=0.8,
            marker="o",
            markersize=3,
            markerfacecolor="white",
            label="joint origins",
        ),
    ]
    if problem.chain.joint_types[0] == PRISMATIC:
        handles.append(Line2D([], [], color="0.35", linewidth=5, alpha=0.5, label="rail (travel)"))
    else:
        handles.append(Line2D([], [], color="black", marker="s", linestyle="none", label="base"))
    if any(s.motion.is_static for s in spheres):
        handles.append(Patch(facecolor=red, edgecolor=red, label="obstacle (radius $r$)"))
    if problem.obstacles.moving:
        moving = "moving obstacle at each drawn step (light → dark)"
        handles.append(Patch(facecolor=_shaded(_OBSTACLE_COLORS)(0.4), label=moving))
        handles.append(Line2D([], [], color="tab:red", linestyle=":", label="its centre's track"))
    if zoned:
        label = "safety zone ($d_m$)"
        if zoned < len(spheres):
            label += f": the {zoned} of {len(spheres)} spheres whose zone the arm entered"
        handles.append(Line2D([], [], color=red, linewidth=0.8, alpha=0.5, label=label))
    handles += [
        Line2D(
            [], [], color="0.15", linestyle="--", marker="o", markevery=[0], label="nominal path"
        ),
        Line2D([], [], color="black", marker="X", linestyle="none", label="waypoints"),
        Line2D([], [], color="tab:green", linewidth=2.0, label="path taken (tip)"),
    ]
    if problem.path.has_orientation:
        handles.append(
            Line2D(
                [],
                [],
                color="tab:blue",
                linewidth=1.6,
                label="tip frame x, y, z (red, green, blue); waypoints' dashed",
            )
        )
    if approach:
        ghost = _shaded(_ARM_COLORS)(1.0)
        handles += [
            Line2D(
                [],
                [],
                color="black",
                marker="o",
                markersize=3,
                linewidth=1.6,
                label="closest approach (surface to surface)",
            ),
            Line2D(
                [],
                [],
                color=ghost,
                alpha=0.22,
                linewidth=6,
                solid_capstyle="round",
                label="its capsule at true width",
            ),
        ]
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=2,
        fontsize="small",
        frameon=False,
    )


def _snapshots_figure_3d(problem: Problem, trajectory: Trajectory, positions: FloatArray) -> Figure:
    """The snapshots in an orthographic 3-D view at equal scale; ``positions`` from
    `_joint_positions`.

    About `_SNAPSHOTS_3D` evenly spaced steps and the step of the closest approach are drawn,
    each arm as its collision capsules at `_WIDTH` of their true width (outlined, light to dark)
    with the joint origins as a thin polyline; the spheres as shaded surfaces with their safety
    zones as wireframes; the nominal path dashed and the path taken solid; the closest approach
    as the segment between the capsule's true surface and the sphere's. Bodies are painted far to
    near by the depth of their centres (an orthographic view: a capsule at its true width is
    exactly a round-capped line).
    """
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    chain = problem.chain
    steps = _snapshot_steps(len(trajectory.t), _SNAPSHOTS_3D)
    approach = _closest_approach(problem, trajectory)
    if approach is not None:
        steps = _with_step(steps, approach.step)
    times = trajectory.t[steps]
    span = float(trajectory.t[-1] - trajectory.t[0])
    tones = (times - trajectory.t[0]) / span if span > 0 else np.ones(len(steps))
    nominal = _to_world(problem, problem.path.points)
    taken = _to_world(problem, trajectory.tip)

    box = _Box()
    box.add(positions)
    box.add(nominal)
    box.add(np.zeros(3))
    radii = chain.collision.radii
    for k in steps:
        box.add(np.vstack(capsule_segments(chain, trajectory.q[k])), np.tile(radii, 2))
    for sphere in problem.obstacles.spheres:
        for t, _ in _sphere_times(sphere, times, tones):
            box.add(sphere.motion.position(t), sphere.radius)
    lower, upper = box.limits()
    drawn_spheres = [
        (sphere.motion.position(t), sphere.radius)
        for sphere in problem.obstacles.spheres
        for t, _ in _sphere_times(sphere, times, tones)
    ]
    azimuth = _azimuth(nominal, np.zeros(3), drawn_spheres)
    eye = _eye(_ELEVATION, azimuth)
    depth = _Depth(eye, lower, upper)

    figure = _new_figure(9.0, 8.5)
    ax: Axes3D = figure.add_subplot(projection="3d", computed_zorder=False)
    ax.set_proj_type("ortho")
    ax.view_init(elev=_ELEVATION, azim=azimuth)
    _draw_spheres_3d(ax, problem, trajectory, times, tones, depth)
    _draw_base_3d(ax, problem, trajectory, depth, (lower, upper))
    capsules = _draw_capsules_3d(ax, problem, trajectory, steps, tones, depth)
    _draw_paths_3d(ax, nominal, taken)
    _draw_frames_3d(ax, problem, trajectory, steps, _FRAME_LENGTH * float((upper - lower).max()))
    unit = _length_unit(problem)
    if approach is not None:
        capsules.append(_draw_approach_3d(ax, problem, trajectory, approach, unit))
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    ax.set_zlim(lower[2], upper[2])
    ax.set_box_aspect(tuple(upper - lower))
    for name, set_label in zip(
        _AXIS_NAMES, (ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), strict=True
    ):
        set_label(f"{name} [{unit}]")
    ax.tick_params(labelsize="small")
    norm = Normalize(float(trajectory.t[0]), float(trajectory.t[-1]) if span > 0 else 1.0)
    figure.colorbar(
        ScalarMappable(norm, _shaded(_ARM_COLORS)),
        ax=ax,
        shrink=0.55,
        pad=0.1,
        label=f"t [s] of the drawn steps ({len(steps)} of {len(trajectory.t)})",
    )
    _snapshots_legend_3d(
        ax, problem, len(_zoned_spheres(problem, trajectory)), approach is not None
    )
    figure.suptitle(_title(problem, trajectory, "Arm snapshots (3-D view)"))
    figure.draw_without_rendering()  # lays the figure out: the scale is known from here on
    centre = 0.5 * (lower + upper)
    _set_capsule_widths(capsules, _points_per_unit(ax, centre, eye, float((upper - lower).max())))
    return figure
