"""The snapshot figure of a spatial arm in an orthographic 3-D view at equal scale.

Each drawn step is the arm's collision capsules, the spheres are shaded with wireframe safety
zones, the closest approach of the plan is marked, and for a full-pose path the tip's frames are
drawn. The view's geometry (eye, box, paint order, scale) is `sidestep.report.scene3d`'s.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments
from sidestep.planning.trajectory import Trajectory
from sidestep.report import style
from sidestep.report.poses import snapshot_steps, step_tones, to_world, with_step
from sidestep.report.scene3d import (
    BACK,
    ELEVATION,
    FRONT,
    ON_TOP,
    Approach,
    Box,
    Depth,
    closest_approach,
    eye_direction,
    points_per_unit,
    sphere_surface,
    sphere_times,
    view_azimuth,
    wire_sphere,
)
from sidestep.report.shape_draw import (
    DRAWN_POINTS,
    draw_clouds_3d,
    draw_shapes_3d,
    shape_bounds,
)
from sidestep.robots.chain import PRISMATIC

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.axes3d import Axes3D

_SNAPSHOTS_3D = 6
_OUTLINE = 0.9  # points of dark outline around each capsule
_WIDTH = 0.35  # capsules are drawn at this fraction of their true width, so that poses show
_MIN_WIDTH = 2.0  # points: the narrowest capsule drawn (a capsule of radius 0 is a line)
_ZONES_ALL = 8  # with more spheres than this, only the zones the arm entered are drawn
_FRAME_COLORS = ("tab:red", "tab:green", "tab:blue")  # x, y, z axes of a tip frame
_FRAME_LENGTH = 0.07  # of the box's longest side
_SPHERE_TONES = (0.1, 0.75)  # of the obstacle colormap: not its darkest, so that shading shows


def snapshots_figure_3d(problem: Problem, trajectory: Trajectory, positions: FloatArray) -> Figure:
    """The snapshots in an orthographic 3-D view at equal scale; ``positions``, shape
    (N, n + 1, 3), from `sidestep.report.poses.joint_positions`.

    About `_SNAPSHOTS_3D` evenly spaced steps and the step of the closest approach are drawn,
    each arm as its collision capsules at `_WIDTH` of their true width (outlined, light to dark)
    with the joint origins as a thin polyline; the spheres as shaded surfaces with their safety
    zones as wireframes; the nominal path dashed and the path taken solid; the closest approach
    as the segment between the capsule's true surface and the sphere's. Bodies are painted far to
    near by the depth of their centres (an orthographic view: a capsule at its true width is
    exactly a round-capped line).
    """
    chain = problem.chain
    steps = snapshot_steps(len(trajectory.t), _SNAPSHOTS_3D)
    approach = closest_approach(problem, trajectory)
    if approach is not None:
        steps = with_step(steps, approach.step)
    times, tones = step_tones(trajectory, steps)
    nominal = to_world(problem, problem.path.points)
    taken = to_world(problem, trajectory.tip)
    drawn_spheres = [
        (sphere.motion.position(t), sphere.radius)
        for sphere in problem.obstacles.spheres
        for t, _ in sphere_times(sphere, times, tones)
    ]

    box = Box()
    box.add(positions)
    box.add(nominal)
    box.add(np.zeros(3))
    radii = chain.collision.radii
    for k in steps:
        box.add(np.vstack(capsule_segments(chain, trajectory.q[k])), np.tile(radii, 2))
    for centre, radius in drawn_spheres:
        box.add(centre, radius)
    corners = shape_bounds(problem, float(times[-1]))
    if len(corners):
        box.add(corners)
    lower, upper = box.limits()
    azimuth = view_azimuth(nominal, np.zeros(3), drawn_spheres)
    eye = eye_direction(ELEVATION, azimuth)
    depth = Depth(eye, lower, upper)
    zoned = _zoned_spheres(problem, trajectory)

    figure = style.new_figure(9.0, 8.5)
    ax: Axes3D = figure.add_subplot(projection="3d", computed_zorder=False)
    ax.set_proj_type("ortho")
    ax.view_init(elev=ELEVATION, azim=azimuth)
    _draw_spheres(ax, problem, trajectory, times, tones, depth, zoned)
    draw_shapes_3d(ax, problem, float(times[-1]), (lower, upper), BACK)
    draw_clouds_3d(ax, problem, float(times[-1]), BACK)
    _draw_base(ax, problem, trajectory, depth, (lower, upper))
    capsules = _draw_capsules(ax, problem, trajectory, positions, steps, tones, depth)
    _draw_paths(ax, nominal, taken)
    _draw_frames(ax, problem, trajectory, steps, _FRAME_LENGTH * float((upper - lower).max()))
    unit = style.length_unit(problem)
    if approach is not None:
        capsules.append(_draw_approach(ax, problem, trajectory, approach, unit))
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[1], upper[1])
    ax.set_zlim(lower[2], upper[2])
    ax.set_box_aspect(tuple(upper - lower))
    for name, set_label in zip(
        style.AXIS_NAMES, (ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), strict=True
    ):
        set_label(f"{name} [{unit}]")
    ax.tick_params(labelsize="small")
    style.time_colorbar(figure, ax, trajectory, len(steps), shrink=0.55, pad=0.1)
    _legend(ax, problem, len(zoned), approach is not None)
    figure.suptitle(style.title(problem, trajectory, "Arm snapshots (3-D view)"))
    figure.draw_without_rendering()  # lays the figure out: the scale is known from here on
    centre = 0.5 * (lower + upper)
    _set_capsule_widths(capsules, points_per_unit(ax, centre, eye, float((upper - lower).max())))
    return figure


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


def _draw_spheres(
    ax: Axes3D,
    problem: Problem,
    trajectory: Trajectory,
    times: FloatArray,
    tones: FloatArray,
    depth: Depth,
    zoned: Sequence[int],
) -> None:
    """Every sphere as a shaded surface (a moving one at each drawn time where it is somewhere
    new, light to dark, with the track of its centre dotted), and the safety zones of the
    ``zoned`` spheres (`_zoned_spheres`) as faint wireframes, each split into the half behind
    everything else and the half in front."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    colors = style.shaded(style.OBSTACLE_COLORS)
    spheres = problem.obstacles.spheres
    resolution = 16 if len(spheres) <= _ZONES_ALL else 8
    halves: tuple[list[FloatArray], list[FloatArray]] = ([], [])
    shades: tuple[list[tuple[float, ...]], list[tuple[float, ...]]] = ([], [])
    zones = 0
    for index, sphere in enumerate(spheres):
        drawn = sphere_times(sphere, times, tones)
        for t, tone in drawn:
            centre = sphere.motion.position(t)
            color = colors(_SPHERE_TONES[0] + (_SPHERE_TONES[1] - _SPHERE_TONES[0]) * tone)
            ax.plot_surface(
                *sphere_surface(centre, sphere.radius, resolution),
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
                wire_sphere(centre, sphere.safety_radius, depth.eye),
                (0.6, 1.0),
                strict=True,
            ):
                halves[half].append(segments)
                shades[half].extend([(*color[:3], fade * share)] * len(segments))
        if not sphere.motion.is_static:
            track = np.array([sphere.motion.position(float(t)) for t in trajectory.t])
            ax.plot(*track.T, ":", color="tab:red", linewidth=1.2, zorder=ON_TOP)
    alpha = 0.45 / np.sqrt(max(1.0, zones / 4.0))  # many zones overlap: each fainter
    for half, order in ((0, BACK), (1, FRONT)):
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


def _draw_base(
    ax: Axes3D,
    problem: Problem,
    trajectory: Trajectory,
    depth: Depth,
    box: tuple[FloatArray, FloatArray],
) -> None:
    """The base: its frame's origin (a black square) and the post to the first joint; or, for a
    chain whose first joint is prismatic (a rail), the rail over its travel (its ends marked),
    as far as it lies in the drawn ``box`` (lower, upper corners, shape (3,) each)."""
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
    ax.plot(*rail.T, color="0.35", linewidth=5.0, alpha=0.5, solid_capstyle="butt", zorder=BACK)
    ends = [mount + s * axis for s in (low, high) if np.isclose(s, travel).any()]
    if ends:
        ax.plot(*np.array(ends).T, "|", color="0.2", markersize=9, zorder=BACK)


class _Capsule(NamedTuple):
    """A drawn capsule: its body and outline (None for none) artists, the width to draw it at
    (length unit) and whether it is a sphere (a marker: a capsule of zero length)."""

    body: Line2D
    outline: Line2D | None
    width: float
    dot: bool


def _capsule_shape(segment: FloatArray) -> tuple[bool, dict[str, str]]:
    """Whether a capsule (its axis ``segment``, shape (2, 3)) is a sphere, drawn as a marker, and
    the `Axes3D.plot` keywords that draw it: a dot, else a round-capped line."""
    dot = bool(np.array_equal(segment[0], segment[1]))
    return dot, {"marker": "o", "linestyle": "none"} if dot else {"solid_capstyle": "round"}


def _darker(color: tuple[float, ...], factor: float = 0.55) -> tuple[float, ...]:
    """``color`` (RGBA) with its RGB scaled by ``factor``."""
    return (*(factor * c for c in color[:3]), *color[3:])


def _draw_capsules(
    ax: Axes3D,
    problem: Problem,
    trajectory: Trajectory,
    positions: FloatArray,
    steps: IntArray,
    tones: FloatArray,
    depth: Depth,
) -> list[_Capsule]:
    """Draw every collision capsule at each of ``steps`` (thick round-capped lines, widths set
    later by `_set_capsule_widths`) and the joint-origin polyline over each link, thin
    (``positions``: joint origins then tip, shape (N, n + 1, 3))."""
    chain = problem.chain
    bodies = chain.collision
    colors = style.shaded(style.ARM_COLORS)
    drawn: list[_Capsule] = []
    for k, tone in zip(steps, tones, strict=True):
        fill = colors(float(tone))
        edge = _darker(fill)
        starts, ends = capsule_segments(chain, trajectory.q[k])
        origins = positions[k]
        link_order: dict[int, float] = {}
        for link, start, end, radius in zip(bodies.links, starts, ends, bodies.radii, strict=True):
            order = depth(0.5 * (start + end))
            link_order[int(link)] = max(order, link_order.get(int(link), -np.inf))
            segment = np.stack([start, end])
            dot, shape = _capsule_shape(segment)
            (outline,) = ax.plot(*segment.T, color=edge, zorder=order, **shape)
            (body,) = ax.plot(*segment.T, color=fill, zorder=order + 1e-4, **shape)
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


def _draw_approach(
    ax: Axes3D, problem: Problem, trajectory: Trajectory, approach: Approach, unit: str
) -> _Capsule:
    """The closest approach: the capsule concerned at its true width (a translucent ghost) and
    the shortest segment between it and the sphere; the clearance, time, link and sphere in the
    top left corner."""
    chain = problem.chain
    starts, ends = capsule_segments(chain, trajectory.q[approach.step])
    segment = np.stack([starts[approach.capsule], ends[approach.capsule]])
    dot, shape = _capsule_shape(segment)
    ghost = style.shaded(style.ARM_COLORS)(1.0)
    (envelope,) = ax.plot(*segment.T, color=ghost, alpha=0.22, zorder=FRONT + 1, **shape)
    gap = np.stack([approach.on_arm, approach.on_sphere])
    color = "tab:red" if approach.clearance < 0 else "black"
    ax.plot(*gap.T, "-", color=color, linewidth=1.6, zorder=ON_TOP + 4)
    ax.plot(*gap.T, "o", color=color, markersize=3, zorder=ON_TOP + 4)
    t = float(trajectory.t[approach.step])
    what = "collision" if approach.clearance < 0 else "closest approach"
    link = int(chain.collision.links[approach.capsule]) + 1
    obstacles = problem.obstacles
    which = (
        f"sphere {approach.sphere + 1} of {len(obstacles.spheres)}"
        if approach.sphere < len(obstacles.spheres)
        else obstacles.label(approach.sphere)
    )
    label = (
        f"{what}: clearance {approach.clearance:.3g} {unit} at t = {t:.3g} s\n"
        f"link {link} and {which}"
    )
    ax.text2D(0.0, 1.0, label, transform=ax.transAxes, va="top", fontsize="small", color=color)
    return _Capsule(envelope, None, 2.0 * float(chain.collision.radii[approach.capsule]), dot)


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


def _draw_paths(ax: Axes3D, nominal: FloatArray, taken: FloatArray) -> None:
    """The nominal path (dashed, start and waypoints marked, waypoints numbered) and the tip's
    path taken (solid), world points shape (k, 3) each, drawn over everything."""
    ax.plot(*nominal.T, "--", color="0.15", linewidth=1.3, zorder=ON_TOP)
    ax.plot(*taken.T, color="tab:green", linewidth=2.0, zorder=ON_TOP + 1)
    ax.plot(*nominal[0], "o", color="0.15", markersize=6, zorder=ON_TOP + 2)
    ax.plot(*nominal[1:].T, "X", color="black", markersize=8, linestyle="none", zorder=ON_TOP + 2)
    for number, point in enumerate(nominal[1:], start=1):
        ax.text(*point, f"  W{number}", fontsize="small", zorder=ON_TOP + 3)


def _draw_frames(
    ax: Axes3D, problem: Problem, trajectory: Trajectory, steps: IntArray, length: float
) -> None:
    """For a full-pose path: the tip's frame (x, y, z axes in red, green, blue, ``length`` long)
    at each of ``steps``, and the commanded frames at the waypoints, thin and dashed."""
    rotations = problem.path.rotations
    if rotations is None:
        return
    tips = to_world(problem, trajectory.tip)
    waypoints = to_world(problem, problem.path.points)
    drawn = trajectory.tip_rotation[steps]
    frames = [(tips[k], R, 1.6, "-") for k, R in zip(steps, drawn, strict=True)]
    frames += [(point, R, 1.0, "--") for point, R in zip(waypoints[1:], rotations[1:], strict=True)]
    for origin, R, width, dashes in frames:
        for axis, color in zip(R.T, _FRAME_COLORS, strict=True):
            segment = np.stack([origin, origin + length * axis])
            ax.plot(*segment.T, dashes, color=color, linewidth=width, zorder=ON_TOP + 3)


def _legend(ax: Axes, problem: Problem, zoned: int, approach: bool) -> None:
    """Legend of the 3-D snapshot figure, below the plot; ``zoned`` spheres have their zones
    drawn, ``approach`` whether the closest approach is. Entries in the order arm, obstacles,
    path, closest approach."""
    handles = [*_arm_entries(problem), *_obstacle_entries(problem, zoned), *_path_entries(problem)]
    if approach:
        handles += _approach_entries()
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=2,
        fontsize="small",
        frameon=False,
    )


def _arm_entries(problem: Problem) -> list[Artist]:
    """Legend entries for the arm: its capsules, joint origins, and the base or the rail."""
    from matplotlib.lines import Line2D

    arm = style.shaded(style.ARM_COLORS)(0.7)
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
    return handles


def _obstacle_entries(problem: Problem, zoned: int) -> list[Artist]:
    """Legend entries for the obstacles the problem has: static spheres, boxes and planes,
    moving obstacles and their tracks, and the safety zones of the ``zoned`` spheres drawn."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    red = style.shaded(style.OBSTACLE_COLORS)(_SPHERE_TONES[1])
    spheres = problem.obstacles.spheres
    handles: list[Artist] = []
    if any(s.motion.is_static for s in spheres):
        handles.append(Patch(facecolor=red, edgecolor=red, label="obstacle (radius $r$)"))
    if problem.obstacles.shapes:
        shaded = style.shaded(style.OBSTACLE_COLORS)(0.6)
        label = "box / plane (zones not drawn; a moving one where it ends)"
        handles.append(Patch(facecolor=(*shaded[:3], 0.25), edgecolor=shaded, label=label))
    if problem.obstacles.clouds:
        shaded = style.shaded(style.OBSTACLE_COLORS)(0.8)
        label = f"point cloud (at most {DRAWN_POINTS} points of each drawn; zone not drawn)"
        handles.append(
            Line2D([], [], color=shaded, marker=".", markersize=3, linestyle="none", label=label)
        )
    if problem.obstacles.moving:
        moving = "moving obstacle at each drawn step (light → dark)"
        handles.append(Patch(facecolor=style.shaded(style.OBSTACLE_COLORS)(0.4), label=moving))
        handles.append(Line2D([], [], color="tab:red", linestyle=":", label="its centre's track"))
    if zoned:
        label = "safety zone ($d_m$)"
        if zoned < len(spheres):
            label += f": the {zoned} of {len(spheres)} spheres whose zone the arm entered"
        handles.append(Line2D([], [], color=red, linewidth=0.8, alpha=0.5, label=label))
    return handles


def _path_entries(problem: Problem) -> list[Artist]:
    """Legend entries for the paths: nominal, waypoints, taken, and the tip frames of a
    full-pose path."""
    from matplotlib.lines import Line2D

    handles: list[Artist] = [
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
    return handles


def _approach_entries() -> list[Artist]:
    """Legend entries for the closest approach: its marker line and its capsule."""
    from matplotlib.lines import Line2D

    ghost = style.shaded(style.ARM_COLORS)(1.0)
    return [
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
