"""The paper's Fig. 5: the escape gain alpha_v (eq 14) and the priority lambda (eq 17) against the
distance d from an obstacle's centre, for the scenario's parameters.

The curves are the velocity law's own functions, `sidestep.control.law.escape_gain` and
`sidestep.control.law.priority` (numba kernels, called here from Python), so the figure cannot
drift from the law.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.control.law import escape_gain, priority
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.report import style

if TYPE_CHECKING:
    from matplotlib.figure import Figure

_SAMPLES = 400


def zone_sets(problem: Problem) -> dict[tuple[float, float], list[float]]:
    """The distinct zones (d_i, d_m) of the scenario's spheres, smallest d_m first, each with the
    radii r of its spheres (the gains depend on d_i and d_m only); without obstacles, the
    scenario's zones with no radius."""
    spheres = problem.obstacles.spheres
    if not spheres:
        params = problem.params
        return {(params.full_priority_radius, params.safety_radius): []}
    sets: dict[tuple[float, float], set[float]] = {}
    for s in spheres:
        sets.setdefault((s.full_priority_radius, s.safety_radius), set()).add(s.radius)
    return {key: sorted(sets[key]) for key in sorted(sets, key=lambda key: (key[1], key[0]))}


def gain_curves(d: FloatArray, d_full: float, d_safe: float) -> tuple[FloatArray, FloatArray]:
    """alpha_v(d) and lambda(d) at the distances ``d`` (shape (k,), > 0), each shape (k,)."""
    alpha = np.array([escape_gain(float(x), d_safe) for x in d])
    lam = np.array([priority(float(x), d_full, d_safe) for x in d])
    return alpha, lam


def gains_figure(problem: Problem, trajectory: Trajectory) -> Figure:
    """alpha_v and lambda against d, one curve per distinct zone (d_i, d_m) of the spheres, with
    d_i and d_m marked and the inside of each obstacle radius (d < r) shaded."""
    sets = zone_sets(problem)
    unit = style.length_unit(problem)
    figure = style.new_figure(9.0, 6.0)
    ax_alpha, ax_lambda = figure.subplots(2, 1, sharex=True)
    top = 1.15 * max(d_m for _, d_m in sets)
    radii = sorted({r for rs in sets.values() for r in rs})
    # from half the smallest obstacle radius (a tenth of d_m without obstacles) to past d_m
    least = radii[0] if radii else 0.2 * min(d_m for _, d_m in sets)
    d = np.linspace(0.5 * least, top, _SAMPLES)
    for k, ((d_i, d_m), rs) in enumerate(sets.items()):
        alpha, lam = gain_curves(d, d_i, d_m)
        color = f"C{k}"
        label = f"$d_i$ = {d_i:.3g}, $d_m$ = {d_m:.3g}"
        if rs:
            label += f" (spheres of $r$ = {', '.join(f'{r:.3g}' for r in rs)})"
        ax_alpha.plot(d, alpha, color=color, linewidth=1.8, label=label)
        ax_lambda.plot(d, lam, color=color, linewidth=1.8, label=label)
        for ax in (ax_alpha, ax_lambda):
            for x, dashes in ((d_i, ":"), (d_m, "--")):
                ax.axvline(x, color=color, linestyle=dashes, linewidth=0.9)
    for ax in (ax_alpha, ax_lambda):
        for r in radii:  # inside an obstacle: overlapping shades for several radii
            ax.axvspan(d[0], r, color="tab:red", alpha=0.06, linewidth=0)
    # alpha_v grows as 1/d^2: the axis ends a little above its value at contact (d = r)
    ax_alpha.set_ylim(0.0, 1.1 * max(escape_gain(least, d_m) for _, d_m in sets))
    ax_alpha.set_ylabel(r"escape gain $\alpha_v = (d_m/d)^2 - 1$")
    ax_lambda.set_ylabel(r"priority $\lambda$")
    ax_lambda.set_ylim(-0.05, 1.05)
    ax_lambda.set_xlabel(
        f"distance $d$ from the obstacle's centre [{unit}]  (dotted $d_i$, "
        "dashed $d_m$, shaded inside the obstacle)"
    )
    for ax in (ax_alpha, ax_lambda):
        ax.grid(alpha=0.3)
        ax.set_xlim(d[0], d[-1])
    ax_alpha.legend(fontsize="small", frameon=False)
    figure.suptitle(style.title(problem, trajectory, "Gains against distance (Fig. 5)"))
    return figure
