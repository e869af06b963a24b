"""`Controller.evaluate(..., posture=)`: a preferred posture followed through the null space."""

from __future__ import annotations

import numpy as np
import pytest

from sidestep.control.methods import AvoidanceParams, Controller
from sidestep.errors import ControllerInputError
from sidestep.robots import panda

CHAIN = panda()
PARAMS = AvoidanceParams(0.18, 0.09, 0.1)
PERIOD = 0.02
Q0 = np.array([0.0, -0.4, 0.0, -2.2, 0.0, 1.9, 0.8])


def _controller() -> Controller:
    return Controller(CHAIN, PARAMS, period=PERIOD)


def _tip(q: np.ndarray) -> np.ndarray:
    return CHAIN.tip_pose(q)[:3, 3]


def _null_error(q: np.ndarray, posture: np.ndarray) -> float:
    """|P (posture - q)|, the part of the posture error the null space can close, with J by
    central differences of the tip position (independent of the kernel's Jacobian)."""
    h = 1e-6
    J = np.column_stack(
        [(_tip(q + h * e) - _tip(q - h * e)) / (2 * h) for e in np.eye(CHAIN.n_joints)]
    )
    P = np.eye(CHAIN.n_joints) - np.linalg.pinv(J) @ J
    return float(np.linalg.norm(P @ (posture - q)))


def test_the_arm_drifts_to_the_posture_and_the_tip_stays() -> None:
    controller = _controller()
    spheres = controller.spheres(np.empty((0, 4)))
    posture = Q0 + np.array([0.5, 0.0, -0.6, 0.0, 0.4, 0.0, -0.5])
    q = Q0.copy()
    tip0 = _tip(q)
    before = _null_error(q, posture)
    for _ in range(300):
        q = q + PERIOD * controller.evaluate(q, np.zeros(3), spheres, posture=posture).qd
    assert np.linalg.norm(_tip(q) - tip0) < 2e-3  # second order only
    assert _null_error(q, posture) < 0.2 * before


def test_no_posture_is_no_bias() -> None:
    spheres = _controller().spheres([[0.4, 0.2, 0.5, 0.05]])
    xd = np.array([0.02, 0.0, 0.0])
    plain = _controller().evaluate(Q0, xd, spheres).qd
    none = _controller().evaluate(Q0, xd, spheres, posture=None).qd
    zero_gain = _controller().evaluate(Q0, xd, spheres, posture=Q0 + 1.0, posture_gain=0.0).qd
    np.testing.assert_array_equal(plain, none)
    np.testing.assert_array_equal(plain, zero_gain)
    moved = _controller().evaluate(Q0, xd, spheres, posture=Q0 + 0.3).qd
    assert not np.allclose(plain, moved)


@pytest.mark.parametrize(
    ("posture", "gain"),
    [(np.zeros(6), 1.0), (np.full(7, np.nan), 1.0), (np.zeros(7), -1.0), (np.zeros(7), np.inf)],
)
def test_a_bad_posture_is_refused(posture: np.ndarray, gain: float) -> None:
    controller = _controller()
    with pytest.raises(ControllerInputError, match="posture"):
        controller.evaluate(
            Q0,
            np.zeros(3),
            controller.spheres(np.empty((0, 4))),
            posture=posture,
            posture_gain=gain,
        )
