"""2-D snapshots of a moving case: the arm and the moving obstacle at one instant share a colour."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import to_rgb
from matplotlib.patches import Circle

from sidestep.planning.planner import plan
from sidestep.report.snapshots import snapshots_figure
from sidestep.scenario import load_scenario


def _colours(problem_name: str) -> tuple[list[tuple[float, ...]], list[tuple[float, ...]]]:
    """(arm colours, obstacle body colours) of the snapshot figure, in drawing order."""
    scenario = load_scenario(problem_name)
    figure = snapshots_figure(scenario.problem, plan(scenario.problem))
    ax = figure.axes[0]
    # the arm at each drawn step, first (then the nominal path's start, also a dot)
    arms = [to_rgb(line.get_color()) for line in ax.lines if line.get_marker() == "o"]
    bodies = [
        tuple(np.round(p.get_facecolor()[:3], 6))
        for p in ax.patches
        if isinstance(p, Circle) and p.get_fill()
    ]
    return [tuple(np.round(c, 6)) for c in arms], bodies


def test_moving_obstacle_takes_the_arms_colour_per_instant() -> None:
    arms, bodies = _colours("paper/dynamic")
    steps = len(bodies)
    assert steps >= 5
    # every drawn instant: the same colour on the arm and on the sphere, and instants differ
    assert bodies == arms[:steps]
    assert len(set(bodies)) == steps


def test_static_obstacle_stays_red() -> None:
    arms, bodies = _colours("paper/case1")
    assert len(bodies) == 1 and bodies[0] not in arms
    red, green, blue = bodies[0]
    assert red > 2 * max(green, blue)
