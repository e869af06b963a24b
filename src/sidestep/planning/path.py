"""The end-effector path: straight segments through waypoints, followed a fixed step at a time.

A path may also carry an orientation at every point (a full-pose task): along each segment the
commanded orientation is interpolated (slerp) in proportion to the progress along the segment.

Both parts are numba kernels over the path's arrays, the position's (`aim_point`,
`position_command`, `next_target`, `position_remaining`) and the orientation's over its unit
quaternions (`sidestep.geometry.rotations`: `orientation_command`, `angular_command`,
`angle_to`, and `next_pose_target`, `pose_remaining` for both): `TipPath` calls them, and so does
the compiled planning loop (`sidestep.planning.loop`), so both follow the path with the same code.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, cast

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from sidestep.arrays import FloatArray, IntArray
from sidestep.frozen import KeepsArraysReadOnly
from sidestep.geometry.rotations import (
    Quaternion,
    RotationVector,
    angle,
    conjugate,
    from_matrix,
    multiply,
    quaternions_of,
    rotation_vector,
    row,
    slerp,
    to_matrix,
)


def _fma_intrinsic(typingctx: Any, a: Any, b: Any, c: Any) -> tuple[Any, Any]:
    """a b + c rounded once (LLVM's fma), for kernels."""
    signature = types.float64(types.float64, types.float64, types.float64)

    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        double = ir.DoubleType()
        fma = ir.FunctionType(double, [double, double, double])
        return builder.call(builder.module.declare_intrinsic("llvm.fma", [double], fma), args)

    return signature, codegen


def _fma_python(a: float, b: float, c: float) -> float:
    """a b + c for ``NUMBA_DISABLE_JIT=1`` (an intrinsic cannot run as Python; rounded twice)."""
    return a * b + c


_fma = cast(
    Callable[[float, float, float], float],
    _fma_python if getattr(numba.config, "DISABLE_JIT", False) else intrinsic(_fma_intrinsic),
)


@njit(cache=True)
def _dot(a: FloatArray, b: FloatArray) -> float:
    """a . b of short vectors as a chain of fused multiply-adds, in order: what numpy's ``dot``
    (OpenBLAS's kernel for fewer than 16 elements) computes, so the path follows, bit for bit,
    what it did when it was numpy code."""
    total = 0.0
    for i in range(a.shape[0]):
        total = _fma(a[i], b[i], total)
    return total


@njit(cache=True)
def _norm(v: FloatArray) -> float:
    """Euclidean length of a short vector (as ``np.linalg.norm``: the square root of `_dot`)."""
    return float(np.sqrt(_dot(v, v)))


@njit(cache=True)
def aim_point(
    points: FloatArray, step: float, tip: FloatArray, target: int
) -> tuple[FloatArray, float]:
    """The point one ``step`` ahead of the tip's projection on the segment of ``points``
    (shape (k + 1, m)) ending at waypoint ``target`` (never past it), and its fraction of the
    segment in [0, 1]."""
    a = points[target - 1]
    b = points[target]
    ab = b - a
    length = _norm(ab)
    if length <= 0.0:
        return b.copy(), 1.0
    s = min(max(_dot(tip - a, ab) / length, 0.0), length)
    fraction = min(s + step, length) / length
    return a + ab * fraction, fraction


@njit(cache=True)
def position_command(
    points: FloatArray, step: float, speed: float, dt: float, tip: FloatArray, target: int
) -> FloatArray:
    """`TipPath.command` over the path's arrays: tip velocity toward the `aim_point`, at most
    ``speed``, at most the distance to it in one ``dt``."""
    aim, _ = aim_point(points, step, tip, target)
    offset = aim - tip
    distance = _norm(offset)
    if distance <= 0.0:
        return np.zeros_like(tip)
    return offset * (min(speed, distance / dt) / distance)


@njit(cache=True)
def near_waypoint(points: FloatArray, tolerance: float, tip: FloatArray, target: int) -> bool:
    """The tip is within ``tolerance`` of waypoint ``target``'s position."""
    return _norm(tip - points[target]) <= tolerance


@njit(cache=True)
def next_target(points: FloatArray, tolerance: float, tip: FloatArray, target: int) -> int:
    """The waypoint pursued from ``target`` on: the first whose position the tip is not within
    ``tolerance`` of (k + 1 once it is within every one left)."""
    while target < points.shape[0] and near_waypoint(points, tolerance, tip, target):
        target += 1
    return target


@njit(cache=True)
def position_remaining(points: FloatArray, rest: FloatArray, tip: FloatArray, target: int) -> float:
    """Distance still to go: tip to waypoint ``target``, then ``rest[target]``, the length of the
    polyline beyond it."""
    return _norm(points[target] - tip) + rest[target]


@njit(cache=True)
def angle_to(quaternions: FloatArray, R_world_tip: FloatArray, target: int) -> float:
    """Angle, rad, still to turn from the tip's orientation R_world_tip (3, 3) to waypoint
    ``target``'s (``quaternions``: the path's, shape (k + 1, 4))."""
    return angle(multiply(row(quaternions, target), conjugate(from_matrix(R_world_tip))))


@njit(cache=True)
def orientation_command(
    points: FloatArray, quaternions: FloatArray, step: float, tip: FloatArray, target: int
) -> Quaternion:
    """The commanded orientation toward waypoint ``target``: the slerp between the segment's end
    orientations at the fraction of the `aim_point` (`position_command`'s)."""
    _, fraction = aim_point(points, step, tip, target)
    return slerp(row(quaternions, target - 1), row(quaternions, target), fraction)


@njit(cache=True)
def angular_command(
    points: FloatArray,
    quaternions: FloatArray,
    step: float,
    angular_speed: float,
    dt: float,
    tip: FloatArray,
    R_world_tip: FloatArray,
    target: int,
) -> RotationVector:
    """Tip angular velocity toward the `orientation_command` (world frame, rad/s): the rotation
    from R_world_tip (3, 3) to it, to make in one ``dt``, at most ``angular_speed``."""
    command = orientation_command(points, quaternions, step, tip, target)
    x, y, z = rotation_vector(multiply(command, conjugate(from_matrix(R_world_tip))))
    turn = float(np.sqrt(x * x + y * y + z * z))
    if turn <= 0.0:
        return 0.0, 0.0, 0.0
    scale = min(angular_speed, turn / dt) / turn
    return x * scale, y * scale, z * scale


@njit(cache=True)
def path_command(
    points: FloatArray,
    quaternions: FloatArray,
    motion: tuple[float, float, float, float],
    tip: FloatArray,
    R_world_tip: FloatArray,
    target: int,
) -> FloatArray:
    """The task command toward waypoint ``target``, shape (m_p,) for a position path
    (`position_command`), (m_p + 3,) for a full pose (``quaternions`` not empty: then the
    `angular_command` after it); ``motion``: step, speed, angular_speed and dt."""
    step, speed, angular_speed, dt = motion
    xd = position_command(points, step, speed, dt, tip, target)
    if quaternions.shape[0] == 0:
        return xd
    m_p = xd.shape[0]
    out = np.empty(m_p + 3)
    out[:m_p] = xd
    out[m_p:] = angular_command(
        points, quaternions, step, angular_speed, dt, tip, R_world_tip, target
    )
    return out


@njit(cache=True)
def next_pose_target(
    points: FloatArray,
    quaternions: FloatArray,
    tolerances: tuple[float, float],
    tip: FloatArray,
    R_world_tip: FloatArray,
    target: int,
) -> int:
    """`next_target` for a path that may carry orientations (``quaternions``, shape (k + 1, 4),
    or (0, 4) for none): a waypoint is reached within ``tolerances`` (length, rad) of its
    position and, if it has one, of its orientation."""
    tolerance, angular_tolerance = tolerances
    if quaternions.shape[0] == 0:
        return next_target(points, tolerance, tip, target)
    while (
        target < points.shape[0]
        and near_waypoint(points, tolerance, tip, target)
        and angle_to(quaternions, R_world_tip, target) <= angular_tolerance
    ):
        target += 1
    return target


@njit(cache=True)
def pose_remaining(
    points: FloatArray,
    rest: FloatArray,
    quaternions: FloatArray,
    speeds: tuple[float, float],
    tip: FloatArray,
    R_world_tip: FloatArray,
    target: int,
) -> float:
    """`position_remaining`, plus for a path with orientations (``quaternions`` not empty) the
    angle still to turn toward waypoint ``target``'s orientation as the length the tip travels
    in the time it takes (angle x speed / angular_speed; ``speeds``: speed, angular_speed)."""
    distance = position_remaining(points, rest, tip, target)
    if quaternions.shape[0] == 0:
        return distance
    speed, angular_speed = speeds
    return distance + angle_to(quaternions, R_world_tip, target) * speed / angular_speed


@dataclass(frozen=True, eq=False)
class TipPath(KeepsArraysReadOnly):
    """A polyline from the start position through the waypoints.

    Attributes:
        points: shape (k + 1, m): the start tip position, then the k waypoints.
        step: advance per planning step along the path (length unit).
        speed: nominal tip speed, length/s; the planning time step is ``step / speed``.
        tolerance: a waypoint is reached when the tip is within this distance of it.
        rotations: for a full-pose task, the tip orientation (world from tip) at every point,
            shape (k + 1, 3, 3); None for a position task.
        angular_speed: rad/s, the fastest the commanded orientation turns.
        angular_tolerance: rad, a waypoint's orientation is reached within this angle.
    """

    points: FloatArray
    step: float
    speed: float
    tolerance: float
    rotations: FloatArray | None = None
    angular_speed: float = 0.5
    angular_tolerance: float = 0.01
    _rest: FloatArray = field(init=False, repr=False)
    _quaternions: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        points = np.ascontiguousarray(self.points, dtype=float)
        if points.ndim != 2 or len(points) < 2:
            raise ValueError("a path needs a start and at least one waypoint")
        if not (self.step > 0 and self.speed > 0 and self.tolerance > 0):
            raise ValueError("step, speed and tolerance must be > 0")
        if not (self.angular_speed > 0 and self.angular_tolerance > 0):
            raise ValueError("angular_speed and angular_tolerance must be > 0")
        object.__setattr__(self, "points", points)
        lengths = self.segment_lengths()
        rest = np.array([float(lengths[k:].sum()) for k in range(len(points))])
        rest.setflags(write=False)
        object.__setattr__(self, "_rest", rest)
        if self.rotations is not None:
            rotations = np.asarray(self.rotations, dtype=float)
            if rotations.shape != (len(points), 3, 3):
                raise ValueError(f"rotations must have shape ({len(points)}, 3, 3)")
            object.__setattr__(self, "rotations", rotations)
        rotations = np.empty((0, 3, 3)) if self.rotations is None else self.rotations
        object.__setattr__(self, "_quaternions", quaternions_of(rotations))

    @property
    def has_orientation(self) -> bool:
        """True for a full-pose path."""
        return self.rotations is not None

    @property
    def quaternions(self) -> FloatArray:
        """The orientation at every point as a unit quaternion (x, y, z, w), shape (k + 1, 4),
        read-only; shape (0, 4) for a position path (the form the kernels take)."""
        return self._quaternions

    @property
    def dt(self) -> float:
        """Planning time step, s."""
        return self.step / self.speed

    @property
    def n_waypoints(self) -> int:
        """Number of waypoints (the start excluded)."""
        return len(self.points) - 1

    def segment_lengths(self) -> FloatArray:
        """Length of each segment, shape (k,)."""
        return np.linalg.norm(np.diff(self.points, axis=0), axis=1)

    @property
    def rest(self) -> FloatArray:
        """Length of the polyline beyond each point, shape (k + 1,) (0 at the last waypoint)."""
        return self._rest

    def command(self, tip: FloatArray, target: int) -> FloatArray:
        """Tip velocity toward waypoint ``target`` (1-based index into ``points``), shape (m,).

        Aims at the point one ``step`` ahead of the tip's projection on the segment that ends at
        the waypoint (never past it), at most at ``speed``: on the path this advances one step per
        time step along the segment; off it (after a deviation) it steers back to the segment.
        """
        return position_command(
            self.points, float(self.step), float(self.speed), self.dt, _vector(tip), int(target)
        )

    def orientation_at(self, tip: FloatArray, target: int) -> FloatArray:
        """Commanded orientation, shape (3, 3): the slerp between the segment's end orientations
        at the fraction of the aim point (`command`'s), toward waypoint ``target``
        (`orientation_command`)."""
        self._need_orientation()
        return _matrix(
            orientation_command(
                self.points, self._quaternions, float(self.step), _vector(tip), int(target)
            )
        )

    def angular_command(self, tip: FloatArray, R_world_tip: FloatArray, target: int) -> FloatArray:
        """Tip angular velocity toward the commanded orientation, shape (3,), rad/s (world frame):
        the rotation still to make in one time step, at most ``angular_speed``
        (`angular_command`)."""
        self._need_orientation()
        return np.array(
            angular_command(
                self.points,
                self._quaternions,
                float(self.step),
                float(self.angular_speed),
                self.dt,
                _vector(tip),
                _vector(R_world_tip),
                int(target),
            )
        )

    def at_waypoint(self, tip: FloatArray, R_world_tip: FloatArray | None, target: int) -> bool:
        """True when the tip is within the tolerances of waypoint ``target``'s position (and,
        for a full-pose path, orientation): `next_pose_target` would pass it."""
        if self.rotations is None or R_world_tip is None:
            return bool(near_waypoint(self.points, float(self.tolerance), _vector(tip), target))
        tolerances = (float(self.tolerance), float(self.angular_tolerance))
        passed = next_pose_target(
            self.points,
            self._quaternions,
            tolerances,
            _vector(tip),
            _vector(R_world_tip),
            int(target),
        )
        return bool(passed > target)

    def remaining(
        self, tip: FloatArray, target: int, R_world_tip: FloatArray | None = None
    ) -> float:
        """Distance still to go: tip to waypoint ``target``, then along the rest of the polyline.

        For a full-pose path the angle still to turn toward the waypoint's orientation counts too,
        as the length the tip travels in the time it takes (angle x speed / angular_speed), so a
        tip turning in place is making progress (`pose_remaining`).
        """
        if self.rotations is None or R_world_tip is None:
            return float(position_remaining(self.points, self._rest, _vector(tip), int(target)))
        return float(
            pose_remaining(
                self.points,
                self._rest,
                self._quaternions,
                (float(self.speed), float(self.angular_speed)),
                _vector(tip),
                _vector(R_world_tip),
                int(target),
            )
        )

    def _angle_to(self, target: int, R_world_tip: FloatArray) -> float:
        """Angle, rad, still to turn from the tip's orientation to waypoint ``target``'s."""
        self._need_orientation()
        return float(angle_to(self._quaternions, _vector(R_world_tip), int(target)))

    def _need_orientation(self) -> None:
        """ValueError for a position path."""
        if self.rotations is None:
            raise ValueError("a position path has no orientations")

    def nominal_points(self) -> tuple[FloatArray, IntArray]:
        """Where a tip that follows the path exactly is at each step: the start, then along every
        segment one ``step`` at a time, the segment's last point its waypoint (as `command` aims,
        never past a waypoint), at times 0, dt, 2 dt, ... On a full-pose path a segment whose
        turn takes longer at ``angular_speed`` than its length at ``speed`` is cut into as many
        equal parts as the turn needs.

        Returns:
            points: shape (L, m); targets: the waypoint (1-based) pursued there, shape (L,)
            (the last point's is the last waypoint).
        """
        points = [self.points[0]]
        targets = [1]
        for target, fractions in enumerate(self._nominal_fractions(), start=1):
            a, b = self.points[target - 1], self.points[target]
            for f in fractions:
                points.append(b.copy() if f == 1.0 else a + (b - a) * f)
                targets.append(target)
        return np.array(points), np.array(targets, dtype=np.int64)

    def nominal_rotations(self) -> FloatArray:
        """The orientation (world from tip) at each of `nominal_points`, shape (L, 3, 3): along
        each segment the slerp between its ends at the point's fraction (`orientation_at`'s)."""
        self._need_orientation()
        assert self.rotations is not None
        rotations = [self.rotations[0]]
        quaternions = self._quaternions
        for target, fractions in enumerate(self._nominal_fractions(), start=1):
            ends = row(quaternions, target - 1), row(quaternions, target)
            rotations += [_matrix(slerp(*ends, fraction)) for fraction in fractions]
        return np.array(rotations)

    def _nominal_fractions(self) -> list[list[float]]:
        """Per segment, the fractions of it at which the nominal points lie (1 last)."""
        out = []
        for target, length in enumerate(self.segment_lengths(), start=1):
            count = max(1, int(np.ceil(length / self.step - 1e-9))) if length > 0 else 0
            turns = 0
            if self.rotations is not None:
                angle = self._angle_between(target)
                turns = int(np.ceil(angle / (self.angular_speed * self.dt) - 1e-9))
            if turns > count:
                out.append([i / turns if i < turns else 1.0 for i in range(1, turns + 1)])
            else:
                step = self.step / length if length > 0 else 1.0
                out.append([i * step if i < count else 1.0 for i in range(1, count + 1)])
        return out

    def _angle_between(self, target: int) -> float:
        """Angle, rad, between the orientations at the ends of the segment to ``target``."""
        assert self.rotations is not None
        return self._angle_to(target, self.rotations[target - 1])

    def deviation(self, tips: FloatArray) -> FloatArray:
        """Distance of each tip position (shape (N, m)) from the nominal polyline, shape (N,)."""
        best = np.full(len(tips), np.inf)
        for a, b in zip(self.points[:-1], self.points[1:], strict=True):
            ab = b - a
            length_sq = float(ab @ ab)
            t = np.zeros(len(tips)) if length_sq == 0 else (tips - a) @ ab / length_sq
            closest = a + np.clip(t, 0.0, 1.0)[:, None] * ab
            best = np.minimum(best, np.linalg.norm(tips - closest, axis=1))
        return best


def _vector(value: FloatArray) -> FloatArray:
    """A tip position, or orientation (3, 3), as the kernels take it: contiguous float64."""
    return np.ascontiguousarray(value, dtype=np.float64)


def _matrix(quaternion: Quaternion) -> FloatArray:
    """The rotation matrix (3, 3) of a unit quaternion (`to_matrix`)."""
    out = np.empty((3, 3))
    to_matrix(quaternion, out)
    return out
