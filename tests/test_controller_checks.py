"""The online Controller refuses every number it cannot use, naming it (never a NaN velocity)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sidestep import AvoidanceParams, Controller, planar
from sidestep.errors import ControllerInputError

PARAMS = AvoidanceParams(safety_radius=1.5, full_priority_radius=1.0, escape_speed=0.5)
Q = np.full(7, 0.1)
XD = np.array([-0.5, 0.1])
SPHERES = [[2.0, 2.0, 1.0]]
BAD = (math.nan, math.inf, -math.inf)


@pytest.fixture(scope="module")
def controller() -> Controller:
    return Controller(planar([1.0] * 7), PARAMS, period=0.2)


def test_good_input_still_plans(controller: Controller) -> None:
    qd = controller.velocity(Q, XD, SPHERES, [[0.1, 0.0]])
    assert qd.shape == (7,) and np.all(np.isfinite(qd))


@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize(
    ("where", "message"),
    [
        ("q", "q is not finite (element 3)"),
        ("xd", "xd_ee is not finite (element 1)"),
        ("center", "spheres: a centre is not finite (sphere 1)"),
        ("velocity", "spheres: a velocity is not finite (sphere 1)"),
        ("radius", "spheres: a radius is not a finite number > 0 (sphere 1)"),
        ("waypoint", "waypoint is not finite (element 1)"),
    ],
)
def test_nan_and_inf_are_refused(
    controller: Controller, where: str, message: str, bad: float
) -> None:
    q, xd = Q.copy(), XD.copy()
    spheres = [[2.0, 2.0, 1.0], [-2.0, 3.0, 0.5]]
    velocities = np.zeros((2, 2))
    waypoint = None
    if where == "q":
        q[3] = bad
    elif where == "xd":
        xd[1] = bad
    elif where == "center":
        spheres[1][0] = bad
    elif where == "velocity":
        velocities[1, 1] = bad
    elif where == "radius":
        spheres[1][2] = bad
    else:
        waypoint = np.array([1.0, bad])
    rows = controller.spheres(spheres, velocities)
    with pytest.raises(ControllerInputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        controller.evaluate(q, xd, rows, waypoint)


@pytest.mark.parametrize("radius", [-0.5, 0.0])
def test_radii_must_be_positive(controller: Controller, radius: float) -> None:
    with pytest.raises(ControllerInputError, match="a radius is not a finite number > 0"):
        controller.velocity(Q, XD, [[2.0, 2.0, radius]])


def test_zones_must_be_in_order(controller: Controller) -> None:
    rows = controller.spheres(SPHERES)
    bad_safety = rows._replace(safety_radii=np.array([0.5]))
    with pytest.raises(ControllerInputError, match="safety radius"):
        controller.evaluate(Q, XD, bad_safety)
    bad_full = rows._replace(full_priority_radii=np.array([math.nan]))
    with pytest.raises(ControllerInputError, match="full-priority radius"):
        controller.evaluate(Q, XD, bad_full)


@pytest.mark.parametrize("period", [math.nan, -1.0, math.inf, "0.2"])
def test_a_bad_period_is_refused(period: object) -> None:
    with pytest.raises(ControllerInputError, match="period must be a finite number"):
        Controller(planar([1.0] * 7), PARAMS, period=period)  # type: ignore[arg-type]


def test_the_error_is_a_value_error(controller: Controller) -> None:
    with pytest.raises(ValueError):
        controller.velocity(np.full(7, math.nan), XD, SPHERES)


@settings(max_examples=60, deadline=None)
@given(
    values=st.lists(
        st.one_of(st.floats(-5, 5), st.sampled_from(BAD)), min_size=7 + 2 + 3, max_size=7 + 2 + 3
    )
)
def test_the_velocity_is_finite_or_refused(controller: Controller, values: list[float]) -> None:
    """Any mix of finite and non-finite numbers: a finite velocity, or the error (and the error
    only for a value that cannot be used)."""
    q, xd, sphere = values[:7], values[7:9], values[9:]
    try:
        qd = controller.velocity(np.array(q), np.array(xd), [sphere])
    except ControllerInputError:  # the default zones: a radius must be inside the safety zone
        assert not all(map(math.isfinite, values)) or not 0 < sphere[2] < PARAMS.safety_radius
        return
    assert np.all(np.isfinite(qd))
    assert all(map(math.isfinite, values)) and 0 < sphere[2] < PARAMS.safety_radius
