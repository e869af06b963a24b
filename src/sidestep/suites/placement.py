"""Spheres placed where the plain pseudo-inverse motion passes, and the checks they must pass.

Each sphere (a circle for a planar arm) is centred on or next to a collision capsule of the arm
at a random state of the obstacle-free plain motion, so that motion meets it; a moving sphere
travels in a straight line across that spot and is there just when the arm is. Then, with
sidestep's own geometry: the start is clear of it by a margin (a moving sphere starts outside its
safety zone), and its safety zone, along its whole motion, reaches neither the start tip, a
waypoint nor the arm's fixed base, so the target stays reachable by a method that avoids.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.geometry.distance import point_segment_distance
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments, clearances
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.chain import Chain
from sidestep.suites.common import Document, SuiteKind, task_points_3d

#: Attempts at placing one sphere against the plain motion before the scenario is redrawn.
MAX_PLACEMENTS = 60

#: Most spheres in a scenario (at least 1).
MAX_SPHERES = 4


@dataclass(frozen=True)
class Placement:
    """A sphere placed against the plain motion, its numbers as the document writes them.

    Attributes:
        start: centre at t = 0, shape (3,) (z = 0 for a planar arm).
        end: centre where it comes to rest (``start`` for a static sphere), shape (3,).
        duration: s, how long it moves (0 for a static sphere).
        radius: its radius.
        wait: s, how long it rests at ``start`` before it sets off (0: it moves from t = 0).
    """

    start: FloatArray
    end: FloatArray
    duration: float
    radius: float
    wait: float = 0.0

    @property
    def moving(self) -> bool:
        """True for a sphere that moves."""
        return self.duration > 0

    def rounded(self, digits: int) -> Placement:
        """The same placement with every number rounded to ``digits`` decimals."""
        return Placement(
            np.round(self.start, digits),
            np.round(self.end, digits),
            round(self.duration, digits),
            round(self.radius, digits),
            round(self.wait, digits),
        )

    def motion(self) -> Motion:
        """The `Motion` it loads as."""
        if not self.moving:
            return Motion.static(self.start)
        if self.wait > 0:
            # the end time is a sum of two rounded numbers: drop its float noise (1e-15 s)
            times = np.array([0.0, self.wait, round(self.wait + self.duration, 9)])
            return Motion(times, np.array([self.start, self.start, self.end]))
        return Motion.linear(self.start, self.end, self.duration)

    def sphere(self, kind: SuiteKind) -> Sphere:
        """The `Sphere` it loads as."""
        return Sphere(self.motion(), self.radius, *kind.zones(self.radius))

    def spec(self, kind: SuiteKind, dim: int) -> Document:
        """The document's obstacle entry (coordinates: the first ``dim``)."""
        safety, full = kind.zones(self.radius)
        spec: Document = {
            "center": [float(v) for v in self.start[:dim]],
            "radius": self.radius,
            "safety_radius": safety,
            "full_priority_radius": full,
        }
        if self.moving and self.wait > 0:
            motion = self.motion()
            spec["motion"] = {
                "points": [
                    {"t": float(t), "center": [float(v) for v in point[:dim]]}
                    for t, point in zip(motion.times, motion.points, strict=True)
                ]
            }
        elif self.moving:
            spec["motion"] = {"to": [float(v) for v in self.end[:dim]], "duration": self.duration}
        return spec


@dataclass(frozen=True)
class AlongMotion:
    """The `PlacementStrategy` of the ``planar`` and ``panda`` kinds (1 to `MAX_SPHERES`
    spheres) and of the ``-cluttered`` kinds (more of them): `place_all`.

    Attributes:
        count: (low, high) of the number of spheres.
    """

    phrase: str = "where the plain pseudo-inverse motion passes"
    count: tuple[int, int] = (1, MAX_SPHERES)

    def place(
        self, kind: SuiteKind, rng: np.random.Generator, problem: Problem, free: Trajectory
    ) -> list[Placement] | None:
        """`place_all` with `count`."""
        return place_all(kind, rng, problem, free, self.count)


def place_all(
    kind: SuiteKind,
    rng: np.random.Generator,
    problem: Problem,
    free: Trajectory,
    count_range: tuple[int, int] = (1, MAX_SPHERES),
) -> list[Placement] | None:
    """``count_range[0]`` to ``count_range[1]`` spheres against the obstacle-free plain motion
    ``free`` of ``problem`` (the first one moving in a ``kind.moving_share`` of the scenarios),
    or None when one cannot be placed."""
    count = int(rng.integers(count_range[0], count_range[1] + 1))
    moving = bool(rng.random() < kind.moving_share)
    out: list[Placement] = []
    for k in range(count):
        placement = _place_one(kind, rng, problem, free, moving and k == 0)
        if placement is None:
            return None
        out.append(placement)
    return out


def _place_one(
    kind: SuiteKind, rng: np.random.Generator, problem: Problem, free: Trajectory, moving: bool
) -> Placement | None:
    """One sphere on or next to a capsule of ``kind.links`` at a random state of ``free`` that
    passes `acceptable`, or None after `MAX_PLACEMENTS` tries."""
    chain = problem.chain
    bodies = carried_by(chain, kind.links)
    dim = len(chain.position_rows)
    for _ in range(MAX_PLACEMENTS):
        state, body, axis, point, radius = draw_on_capsule(kind, rng, chain, free, bodies)
        reach = radius + float(chain.collision.radii[body])
        center = point + random_normal(rng, axis, dim) * rng.uniform(0.0, kind.offset) * reach
        if moving:
            placement = _crossing(kind, rng, center, axis, dim, radius, float(free.t[state]))
        else:
            placement = Placement(center, center, 0.0, radius)
        placement = placement.rounded(kind.digits)
        if acceptable(kind, problem, free, placement):
            return placement
    return None


def carried_by(chain: Chain, links: tuple[int, ...]) -> IntArray:
    """The collision capsules (indices into ``chain.collision``) carried by ``links``."""
    return np.flatnonzero(np.isin(chain.collision.links, links))


class OnCapsule(NamedTuple):
    """A point drawn on a capsule of the plain motion (`draw_on_capsule`).

    Fields:
        state: the row of the plain motion.
        body: the capsule (index into ``chain.collision``).
        axis: the capsule's axis there, start to end, shape (3,).
        point: a point on the axis, shape (3,).
        radius: a sphere radius drawn from ``kind.radius``.
    """

    state: int
    body: int
    axis: FloatArray
    point: FloatArray
    radius: float


def draw_on_capsule(
    kind: SuiteKind, rng: np.random.Generator, chain: Chain, free: Trajectory, bodies: IntArray
) -> OnCapsule:
    """A random state of ``free`` after the start, a random capsule of ``bodies``, a point
    uniform along its axis there and a sphere radius, drawn from ``rng`` in that order."""
    state = int(rng.integers(1, len(free.t)))
    body = int(rng.choice(bodies))
    starts, ends = capsule_segments(chain, free.q[state])
    axis = ends[body] - starts[body]
    point = starts[body] + rng.uniform(0.0, 1.0) * axis
    radius = float(rng.uniform(*kind.radius))
    return OnCapsule(state, body, axis, point, radius)


def random_normal(rng: np.random.Generator, direction: FloatArray, dim: int) -> FloatArray:
    """A random unit vector perpendicular to ``direction`` (shape (3,)), shape (3,); in the x-y
    plane for a planar arm (``dim`` 2)."""
    axis = direction / max(float(np.linalg.norm(direction)), 1e-12)
    while True:
        v = rng.normal(size=3)
        v[dim:] = 0.0
        v -= axis * float(v @ axis)
        norm = float(np.linalg.norm(v))
        if norm > 1e-6:
            return v / norm


def _crossing(
    kind: SuiteKind,
    rng: np.random.Generator,
    center: FloatArray,
    link: FloatArray,
    dim: int,
    radius: float,
    t_meet: float,
) -> Placement:
    """A sphere moving in a straight line across the capsule axis ``link`` (shape (3,)) at a
    random speed in ``kind.speed``, at ``center`` (shape (3,)) at time ``t_meet`` (s): it starts
    that far back and comes to rest once it has passed by two zone radii."""
    heading = random_normal(rng, link, dim)
    speed = float(rng.uniform(*kind.speed))
    beyond = 2.0 * (radius + kind.safety_gap)
    start = center - heading * speed * t_meet
    return Placement(start, center + heading * beyond, t_meet + beyond / speed, radius)


def acceptable(
    kind: SuiteKind,
    problem: Problem,
    free: Trajectory,
    placement: Placement,
    least: float | None = None,
) -> bool:
    """The module docstring's checks for one sphere, and `SuiteKind.tip_clear` along the plain
    motion ``free``; ``least`` replaces the least start clearance (default: ``kind.margin``, or
    ``kind.safety_gap`` for a moving sphere)."""
    p = placement
    sphere = p.sphere(kind)
    if least is None:
        least = kind.safety_gap if p.moving else kind.margin
    start_clearance = float(clearances(problem.chain, problem.q0, Obstacles((sphere,)), 0.0).min())
    if start_clearance < least:
        return False
    if kind.floor is not None and min(p.start[2], p.end[2]) < kind.floor + p.radius:
        return False
    zone = sphere.safety_radius + kind.margin
    keep_off = [*task_points_3d(problem.chain, problem.path.points), *np.array(kind.anchors)]
    if any(point_segment_distance(p.start, p.end, x) < zone for x in keep_off):
        return False
    return not kind.tip_clear or tip_distance(problem, free, sphere) >= (
        zone + problem.chain.tip_radius
    )


def tip_distance(problem: Problem, trajectory: Trajectory, sphere: Sphere) -> float:
    """Least distance between the sphere's centre and the tip over the states of
    ``trajectory``."""
    motion = sphere.motion
    centers = np.column_stack(
        [np.interp(trajectory.t, motion.times, motion.points[:, k]) for k in range(3)]
    )
    tips = task_points_3d(problem.chain, trajectory.tip)
    return float(np.linalg.norm(centers - tips, axis=1).min())
