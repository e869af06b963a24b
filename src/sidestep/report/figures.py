"""PNG figures of a planned trajectory (the kinds of plot of the paper's Fig. 7, 9 and 11).

`write_figures` writes five files into a folder:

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
  frames;
* ``gains.png``: the paper's Fig. 5, the escape gain alpha_v and the priority lambda against the
  distance from an obstacle's centre for the scenario's zones (`sidestep.report.gains`).

The figures are drawn by `sidestep.report.series` (the first three) and
`sidestep.report.snapshots` (2-D; 3-D in `sidestep.report.snapshots3d`), in the shared look of
`sidestep.report.style`. matplotlib is imported inside the drawing functions only, and only
through its Agg canvas (a `matplotlib.figure.Figure` on a `FigureCanvasAgg`: no pyplot, no
global state, no GUI backend). Each file is written under a temporary name in the same folder
and renamed into place, so a half-written PNG is never left behind.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from sidestep.atomic import atomic_file
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.report.gains import gains_figure
from sidestep.report.series import clearance_figure, joint_angles_figure, joint_velocities_figure
from sidestep.report.snapshots import snapshots_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

_BUILDERS: tuple[tuple[str, Callable[[Problem, Trajectory], Figure]], ...] = (
    ("joint_angles.png", joint_angles_figure),
    ("joint_velocities.png", joint_velocities_figure),
    ("clearance.png", clearance_figure),
    ("snapshots.png", snapshots_figure),
    ("gains.png", gains_figure),
)

#: The files `write_figures` writes.
FIGURE_FILES = tuple(name for name, _ in _BUILDERS)


def write_figures(problem: Problem, trajectory: Trajectory, out_dir: Path) -> list[Path]:
    """Write the five figures of a plan into ``out_dir`` (which must exist) and return their paths.

    Files: ``joint_angles.png``, ``joint_velocities.png``, ``clearance.png``, ``snapshots.png``
    and ``gains.png`` (see the module docstring). Each is written atomically: to a temporary file
    in ``out_dir``, then renamed over the final name.
    """
    out_dir = Path(out_dir)
    written: list[Path] = []
    for name, build in _BUILDERS:
        path = out_dir / name
        save_figure(build(problem, trajectory), path)
        written.append(path)
    return written


def save_figure(figure: Figure, path: Path) -> None:
    """Save ``figure`` as a PNG at ``path``, whole or not at all; the figure is cleared."""
    try:
        with atomic_file(path) as handle:
            figure.savefig(handle, format="png")
    finally:
        figure.clear()
