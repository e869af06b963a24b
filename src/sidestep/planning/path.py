"""The end-effector path: straight segments through waypoints, followed a fixed step at a time."""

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
    """

    points: FloatArray
    step: float
    speed: float
    tolerance: float

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=float)
        if points.ndim != 2 or len(points) < 2:
            raise ValueError("a path needs a start and at least one waypoint")
        if not (self.step > 0 and self.speed > 0 and self.tolerance > 0):
            raise ValueError("step, speed and tolerance must be > 0")
        object.__setattr__(self, "points", points)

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

    def command(self, tip: FloatArray, target: int) -> FloatArray:
        """Tip velocity toward waypoint ``target`` (1-based index into ``points``), shape (m,).

        Aims at the point one ``step`` ahead of the tip's projection on the segment that ends at
        the waypoint (never past it), at most at ``speed``: on the path this advances one step per
        time step along the segment; off it (after a deviation) it steers back to the segment.
        """
        a = self.points[target - 1]
        b = self.points[target]
        ab = b - a
        length = float(np.linalg.norm(ab))
        if length > 0:
            s = float(np.clip(np.dot(tip - a, ab) / length, 0.0, length))
            aim = a + ab * (min(s + self.step, length) / length)
        else:
            aim = b
        offset = aim - tip
        distance = float(np.linalg.norm(offset))
        if distance <= 0:
            return np.zeros_like(tip)
        return offset * (min(self.speed, distance / self.dt) / distance)

    def remaining(self, tip: FloatArray, target: int) -> float:
        """Distance still to go: tip to waypoint ``target``, then along the rest of the polyline."""
        rest = float(self.segment_lengths()[target:].sum())
        return float(np.linalg.norm(self.points[target] - tip)) + rest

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
