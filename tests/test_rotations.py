"""The quaternion kernels (`sidestep.geometry.rotations`) and the path's orientation command
(`sidestep.planning.path`) against SciPy's `Rotation` and `Slerp`, an independent library (and
what the path used before its orientation maths became kernels)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from sidestep.geometry import rotations
from sidestep.planning.path import TipPath

#: SciPy and the kernels take different but equally accurate routes (SciPy's from_matrix picks
#: its branch on ties the other way, its slerp goes through matrices): a few ulp of 1.
ATOL = 1e-13


def _unit(values: list[float]) -> np.ndarray:
    v = np.array(values)
    return v / np.linalg.norm(v)


def _special() -> list[Rotation]:
    """Rotations where the formulas switch: the identity, half turns about each axis and a
    diagonal, angles about SMALL_ANGLE and near pi."""
    out = [Rotation.identity()]
    for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, -2, 0.5]):
        unit = _unit(axis)
        for turn in (np.pi, np.pi - 1e-9, np.pi - 1e-4, 1e-3, 1e-3 + 1e-12, 5e-4, 1e-8, 0.7):
            out.append(Rotation.from_rotvec(turn * unit))
    return out


def _rotations(seed: int, count: int) -> list[Rotation]:
    return list(Rotation.random(count, rng=np.random.default_rng(seed))) + _special()


def _same_rotation(quaternion: tuple[float, ...], expected: Rotation) -> None:
    """``quaternion`` is ``expected``'s, up to the sign (q and -q are one rotation)."""
    q = np.array(quaternion)
    target = expected.as_quat()
    sign = 1.0 if q @ target >= 0 else -1.0
    np.testing.assert_allclose(sign * q, target, atol=ATOL)


def test_from_matrix_and_to_matrix_are_scipys() -> None:
    for rotation in _rotations(0, 200):
        quaternion = rotations.from_matrix(rotation.as_matrix())
        _same_rotation(quaternion, rotation)
        assert abs(np.linalg.norm(quaternion) - 1.0) < 1e-15
        matrix = np.empty((3, 3))
        rotations.to_matrix(quaternion, matrix)
        np.testing.assert_allclose(matrix, rotation.as_matrix(), atol=ATOL)


def test_products_angles_and_rotation_vectors_are_scipys() -> None:
    items = _rotations(1, 100)
    for a, b in zip(items, items[::-1], strict=True):
        qa, qb = rotations.from_matrix(a.as_matrix()), rotations.from_matrix(b.as_matrix())
        _same_rotation(rotations.multiply(qa, qb), a * b)
        _same_rotation(rotations.conjugate(qa), a.inv())
        assert abs(rotations.angle(qa) - a.magnitude()) < ATOL
        vector = np.array(rotations.rotation_vector(qa))
        expected = a.as_rotvec()
        if a.magnitude() > np.pi - 1e-6:  # a half turn: v and -v are the same rotation
            expected *= np.sign(vector @ expected)
        np.testing.assert_allclose(vector, expected, atol=1e-12)
        _same_rotation(rotations.from_rotation_vector(tuple(expected)), a)


@settings(max_examples=300, derandomize=True, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 1.0),
)
@example(0, 0.0)
@example(0, 1.0)
@example(7, 0.5)
def test_slerp_is_scipys(seed: int, fraction: float) -> None:
    a, b = Rotation.random(2, rng=np.random.default_rng(seed))
    expected = Slerp([0.0, 1.0], Rotation.concatenate([a, b]))(fraction)
    qa, qb = rotations.from_matrix(a.as_matrix()), rotations.from_matrix(b.as_matrix())
    _same_rotation(rotations.slerp(qa, qb, fraction), expected)


def test_slerp_across_a_near_half_turn_and_a_tiny_one() -> None:
    for turn in (np.pi - 1e-7, 1e-9, 1e-3):
        a = Rotation.from_euler("xyz", [0.3, -0.2, 1.0])
        b = a * Rotation.from_rotvec(turn * _unit([1.0, 2.0, -0.5]))
        for fraction in (0.0, 0.25, 0.5, 1.0):
            expected = Slerp([0.0, 1.0], Rotation.concatenate([a, b]))(fraction)
            qa, qb = rotations.from_matrix(a.as_matrix()), rotations.from_matrix(b.as_matrix())
            _same_rotation(rotations.slerp(qa, qb, fraction), expected)


# The path's orientation methods, written with SciPy as they were before the kernels.


def _scipy_orientation_at(path: TipPath, tip: np.ndarray, target: int) -> np.ndarray:
    assert path.rotations is not None
    a, b = path.points[target - 1], path.points[target]
    ab = b - a
    length = float(np.linalg.norm(ab))
    s = min(max(float((tip - a) @ ab) / length, 0.0), length)
    fraction = min(s + path.step, length) / length
    ends = Rotation.from_matrix(path.rotations[target - 1 : target + 1])
    return np.asarray(Slerp([0.0, 1.0], ends)(fraction).as_matrix())


def _scipy_angular_command(
    path: TipPath, tip: np.ndarray, R_world_tip: np.ndarray, target: int
) -> np.ndarray:
    error = Rotation.from_matrix(_scipy_orientation_at(path, tip, target) @ R_world_tip.T)
    vector = error.as_rotvec()
    turn = float(np.linalg.norm(vector))
    if turn <= 0:
        return np.zeros(3)
    return np.asarray(vector * (min(path.angular_speed, turn / path.dt) / turn))


@pytest.mark.parametrize("seed", range(4))
def test_the_orientation_command_is_the_scipy_one(seed: int) -> None:
    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.normal(size=(4, 3)), axis=0)
    ends = Rotation.random(4, rng=rng)
    path = TipPath(points, 0.1, 0.5, 1e-3, ends.as_matrix(), angular_speed=0.4)
    for _ in range(100):
        target = int(rng.integers(1, 4))
        tip = points[target] + rng.normal(size=3) * rng.choice([1e-3, 0.05, 1.0])
        R = (Rotation.from_matrix(path.rotations[target]) * Rotation.random(rng=rng)).as_matrix()
        np.testing.assert_allclose(
            path.orientation_at(tip, target), _scipy_orientation_at(path, tip, target), atol=ATOL
        )
        np.testing.assert_allclose(
            path.angular_command(tip, R, target),
            _scipy_angular_command(path, tip, R, target),
            atol=1e-12,
        )
        turn = (
            Rotation.from_matrix(path.rotations[target]) * Rotation.from_matrix(R).inv()
        ).magnitude()
        expected = float(np.linalg.norm(points[target] - tip)) + path.rest[target]
        expected += turn * path.speed / path.angular_speed
        assert abs(path.remaining(tip, target, R) - expected) < 1e-12
        assert path.at_waypoint(points[target], path.rotations[target], target)
