"""The end-effector path: straight segments through waypoints, followed a fixed step at a time.

A path may also carry an orientation at every point (a full-pose task): along each segment the
commanded orientation is interpolated (slerp) in proportion to the progress along the segment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sidestep.robots.chain import FloatArray


@dataclass(frozen=True, eq=False)
class TipPath:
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

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=float)
        if points.ndim != 2 or len(points) < 2:
            raise ValueError("a path needs a start and at least one waypoint")
        if not (self.step > 0 and self.speed > 0 and self.tolerance > 0):
            raise ValueError("step, speed and tolerance must be > 0")
        if not (self.angular_speed > 0 and self.angular_tolerance > 0):
            raise ValueError("angular_speed and angular_tolerance must be > 0")
        object.__setattr__(self, "points", points)
        if self.rotations is not None:
            rotations = np.asarray(self.rotations, dtype=float)
            if rotations.shape != (len(points), 3, 3):
                raise ValueError(f"rotations must have shape ({len(points)}, 3, 3)")
            object.__setattr__(self, "rotations", rotations)

    @property
    def has_orientation(self) -> bool:
        """True for a full-pose path."""
        return self.rotations is not None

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

    def _aim(self, tip: FloatArray, target: int) -> tuple[FloatArray, float]:
        """The point one ``step`` ahead of the tip's projection on the segment ending at waypoint
        ``target`` (never past it), and its fraction of the segment in [0, 1]."""
        a = self.points[target - 1]
        b = self.points[target]
        ab = b - a
        length = float(np.linalg.norm(ab))
        if length <= 0:
            return b, 1.0
        s = float(np.clip(np.dot(tip - a, ab) / length, 0.0, length))
        fraction = min(s + self.step, length) / length
        return a + ab * fraction, fraction

    def command(self, tip: FloatArray, target: int) -> FloatArray:
        """Tip velocity toward waypoint ``target`` (1-based index into ``points``), shape (m,).

        Aims at the point one ``step`` ahead of the tip's projection on the segment that ends at
        the waypoint (never past it), at most at ``speed``: on the path this advances one step per
        time step along the segment; off it (after a deviation) it steers back to the segment.
        """
        aim, _ = self._aim(tip, target)
        offset = aim - tip
        distance = float(np.linalg.norm(offset))
        if distance <= 0:
            return np.zeros_like(tip)
        return offset * (min(self.speed, distance / self.dt) / distance)

    def orientation_at(self, tip: FloatArray, target: int) -> FloatArray:
        """Commanded orientation, shape (3, 3): the slerp between the segment's end orientations
        at the fraction of the aim point (`command`'s), toward waypoint ``target``."""
        from scipy.spatial.transform import Rotation, Slerp  # slow to import: pose paths only

        assert self.rotations is not None
        ends = Rotation.from_matrix(self.rotations[target - 1 : target + 1])
        _, fraction = self._aim(tip, target)
        return Slerp([0.0, 1.0], ends)(fraction).as_matrix()

    def angular_command(self, tip: FloatArray, R_world_tip: FloatArray, target: int) -> FloatArray:
        """Tip angular velocity toward the commanded orientation, shape (3,), rad/s (world frame):
        the rotation still to make in one time step, at most ``angular_speed``."""
        from scipy.spatial.transform import Rotation

        error = Rotation.from_matrix(
            self.orientation_at(tip, target) @ np.asarray(R_world_tip).T
        ).as_rotvec()
        angle = float(np.linalg.norm(error))
        if angle <= 0:
            return np.zeros(3)
        return error * (min(self.angular_speed, angle / self.dt) / angle)

    def at_waypoint(self, tip: FloatArray, R_world_tip: FloatArray | None, target: int) -> bool:
        """True when the tip is within the tolerances of waypoint ``target``'s position (and,
        for a full-pose path, orientation)."""
        if np.linalg.norm(tip - self.points[target]) > self.tolerance:
            return False
        if self.rotations is None or R_world_tip is None:
            return True
        return self._angle_to(target, R_world_tip) <= self.angular_tolerance

    def remaining(
        self, tip: FloatArray, target: int, R_world_tip: FloatArray | None = None
    ) -> float:
        """Distance still to go: tip to waypoint ``target``, then along the rest of the polyline.

        For a full-pose path the angle still to turn toward the waypoint's orientation counts too,
        as the length the tip travels in the time it takes (angle x speed / angular_speed), so a
        tip turning in place is making progress.
        """
        rest = float(self.segment_lengths()[target:].sum())
        distance = float(np.linalg.norm(self.points[target] - tip)) + rest
        if self.rotations is None or R_world_tip is None:
            return distance
        return distance + self._angle_to(target, R_world_tip) * self.speed / self.angular_speed

    def _angle_to(self, target: int, R_world_tip: FloatArray) -> float:
        """Angle, rad, still to turn from the tip's orientation to waypoint ``target``'s."""
        from scipy.spatial.transform import Rotation

        assert self.rotations is not None
        error = Rotation.from_matrix(self.rotations[target] @ np.asarray(R_world_tip).T)
        return float(error.magnitude())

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
