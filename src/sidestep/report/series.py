"""The time-series figures: joint angles, joint velocities and per-link clearance over time.

Joint quantities get one stacked panel per unit (rad for revolute joints, the length unit for
prismatic ones), so that angles and lengths never share an axis. The clearance figure shows every
link's minimum clearance d - r - r_link (a link with several capsules: its nearest one) with the
zone edges as clearances (d_m - r and d_i - r) and the collision line at 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.report import style
from sidestep.robots.chain import PRISMATIC, REVOLUTE

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def joint_angles_figure(problem: Problem, trajectory: Trajectory) -> Figure:
    """q_i(t): rad for revolute joints, the length unit for prismatic ones; each joint's finite
    position limits as dotted lines in its colour."""
    figure = _joint_series_figure(problem, trajectory, trajectory.q, "Joint angles", "q")
    chain = problem.chain
    for ax, (_, joints) in zip(figure.axes, _unit_groups(problem), strict=True):
        _draw_limits(ax, chain.lower[joints], chain.upper[joints])
    return figure


def joint_velocities_figure(problem: Problem, trajectory: Trajectory) -> Figure:
    """qd_i(t): rad/s for revolute joints, the length unit per second for prismatic ones."""
    return _joint_series_figure(
        problem, trajectory, trajectory.qd, "Joint velocities", r"$\dot{q}$", per_second=True
    )


def clearance_figure(problem: Problem, trajectory: Trajectory) -> Figure:
    """Per-link minimum clearance over time with the zone edges and the collision line."""
    unit = style.length_unit(problem)
    figure = style.new_figure(9.0, 4.8)
    ax = figure.subplots()
    ax.set_xlabel("t [s]")
    figure.suptitle(style.title(problem, trajectory, "Per-link minimum clearance"))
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
    figure = style.new_figure(9.0, 1.2 + 2.8 * len(groups))
    axes = figure.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    names = problem.chain.joint_names
    for ax, (unit, joints) in zip(axes, groups, strict=True):
        label = f"{symbol} [{unit}/s]" if per_second else f"{symbol} [{unit}]"
        _plot_series(ax, trajectory.t, values[:, joints], [names[i] for i in joints], label)
        _legend_outside(ax)
    axes[-1].set_xlabel("t [s]")
    figure.suptitle(style.title(problem, trajectory, what))
    return figure


def _draw_limits(ax: Axes, lower: FloatArray, upper: FloatArray) -> None:
    """Dotted lines at each curve's finite ``lower`` and ``upper`` limits (shape (k,), one per
    curve of ``ax``, in order), in the curve's colour, with one legend entry for them all."""
    label = "joint limits (dotted)"
    curves = list(ax.get_lines())
    for line, bounds in zip(curves, zip(lower, upper, strict=True), strict=True):
        for bound in bounds:
            if np.isfinite(bound):
                ax.axhline(bound, color=line.get_color(), linestyle=":", linewidth=1.0, label=label)
                label = "_nolegend_"
    if label == "_nolegend_":
        _legend_outside(ax)


def _unit_groups(problem: Problem) -> list[tuple[str, IntArray]]:
    """Joints by unit: ("rad", revolute indices), (length unit, prismatic indices); non-empty."""
    types = problem.chain.joint_types
    groups = [
        ("rad", np.flatnonzero(types == REVOLUTE)),
        (style.length_unit(problem), np.flatnonzero(types == PRISMATIC)),
    ]
    return [(unit, joints) for unit, joints in groups if len(joints)]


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


def _legend_outside(ax: Axes) -> None:
    """The axes' legend, to the right of the plot so it never covers a curve."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)


def _zone_edges(problem: Problem, trajectory: Trajectory) -> tuple[float, float, str]:
    """The zone edges as clearances, length unit: (d_m - r, d_i - r, note).

    Taken from the obstacles that are ever the nearest to some link (a box's, a plane's or a
    point cloud's are its margins). If those disagree, the scenario defaults minus the smallest
    sphere radius (without spheres: the smallest margins), and ``note`` says so (it is ""
    otherwise). A link envelope
    enlarges d_m, d_i and r alike (METHOD.md section 2), so it cancels here.
    """
    obstacles = problem.obstacles
    spheres = obstacles.spheres
    zones = [(s.safety_radius - s.radius, s.full_priority_radius - s.radius) for s in spheres]
    zones += [(s.safety_margin, s.full_priority_margin) for s in obstacles.shapes]
    zones += [(c.safety_margin, c.full_priority_margin) for c in obstacles.clouds]
    nearest = np.unique(trajectory.closest_sphere)
    used = [zones[k] for k in nearest if 0 <= k < len(zones)] or zones
    edges = np.array(used)
    if np.allclose(edges, edges[0]):
        return float(edges[0, 0]), float(edges[0, 1]), ""
    if not spheres:
        note = "\n(the smallest margins: the shapes' and clouds' differ)"
        return float(edges[:, 0].min()), float(edges[:, 1].min()), note
    r_min = min(s.radius for s in spheres)
    params = problem.params
    note = "\n(scenario default minus smallest $r$: spheres differ)"
    return params.safety_radius - r_min, params.full_priority_radius - r_min, note


def _floors_full_priority(problem: Problem, trajectory: Trajectory) -> bool:
    """Whether the trajectory's method raises d_i to the sphere radius (priority_by_contact)."""
    from sidestep.control.methods import METHODS

    method = METHODS.get(trajectory.method)
    if method is None or method.configure is None:
        return False
    return bool(
        method.configure(problem.chain, problem.params, problem.path.dt).priority_by_contact
    )


def _link_labels(problem: Problem) -> tuple[list[str], str]:
    """Legend label of every link and the clearance axis label (without unit).

    Link i is carried by joint i: a chain whose joints have their own names (a URDF's, the
    rail) shows them. When some link carries several capsules, its clearance is that of the
    nearest of them, and the axis label says so. (A link without capsules has no clearance,
    inf throughout; `clearance_figure` leaves it out.)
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
