"""The paper's Fig. 5 (`sidestep.report.gains`): the law's own alpha_v and lambda against d."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sidestep.planning.planner import plan
from sidestep.report.gains import gain_curves, gains_figure, zone_sets
from sidestep.scenario import load_scenario


@settings(deadline=None)  # the first call loads the compiled kernels
@given(
    d_m=st.floats(0.1, 10.0),
    inner=st.floats(0.0, 0.95),
    d=st.lists(st.floats(0.01, 20.0), min_size=1, max_size=20),
)
def test_curves_are_eq_14_and_17(d_m: float, inner: float, d: list[float]) -> None:
    d_i = inner * d_m
    alpha, lam = gain_curves(np.array(d), d_i, d_m)
    x = np.array(d)
    # eq 14 and eq 17 as the paper prints them (an independent reference of the law's kernels)
    np.testing.assert_allclose(alpha, np.where(x < d_m, (d_m / x) ** 2 - 1.0, 0.0), rtol=1e-12)
    half_cosine = 0.5 * (1.0 + np.cos(np.pi * (x - d_i) / (d_m - d_i)))
    expected = np.where(x <= d_i, 1.0, np.where(x >= d_m, 0.0, half_cosine))
    np.testing.assert_allclose(lam, expected, rtol=1e-12, atol=1e-15)


def test_figure_draws_one_curve_per_zone() -> None:
    problem = load_scenario("robots/panda-spheres").problem
    sets = zone_sets(problem)
    assert sum(len(radii) for radii in sets.values()) == len(
        {(s.full_priority_radius, s.safety_radius, s.radius) for s in problem.obstacles.spheres}
    )
    figure = gains_figure(problem, plan(problem))
    ax_alpha, ax_lambda = figure.axes
    curves = [line for line in ax_lambda.lines if len(line.get_xdata()) > 2]
    assert len(curves) == len(sets)
    (d_i, d_m), radii = next(iter(sets.items()))
    d, lam = (np.asarray(v) for v in curves[0].get_data())
    assert d[0] == pytest.approx(0.5 * min(radii)) and d[-1] > d_m
    assert np.all(lam[d <= d_i] == 1.0) and np.all(lam[d >= d_m] == 0.0)
    assert ax_alpha.get_ylim()[1] > 0
