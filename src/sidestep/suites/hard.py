"""Suites that try to break an avoiding method: spheres placed where avoiding was seen to fail.

Each class is a `PlacementStrategy` over the same generator as the ``planar`` and ``panda`` kinds
(`sidestep.suites.generate`: a start, a target, and the obstacle-free motion of the plain
pseudo-inverse, the "nominal motion"), and each sphere passes the same checks
(`sidestep.suites.placement.acceptable`): the start is not in collision, no safety zone along the
sphere's whole motion reaches the start tip, the target or a base anchor (the Panda's shoulder),
and spheres stay above the floor. Nothing is kept or dropped by whether any avoiding method
succeeds: some scenarios may have no solution at all.

1. `StartNear` (``-start-near``): 1-2 static spheres next to a link of the start pose, their
   clearance 5-25 % of the safety band (inside the full-priority band), on the side that point
   of the link moves to along the nominal motion (its displacement from start to end), so the
   link has to get past them at once.
2. `WristCluster` (``-wrist-cluster``): 2-3 static spheres beside the wrist capsules at one state
   of the nominal motion, all on one side (a common direction, jittered), each touching the
   capsule's surface give or take a quarter of its reach.
3. `ElbowCrossing` (``-elbow-crossing``): 1-2 spheres that cross an elbow or forearm capsule at
   the kind's crossing speed just when the nominal motion brings it there: each rests until it
   must set off, crosses in a straight line and stops on the arm's sweep or up to two safety
   radii beyond it.
4. `BesidePath` (``-beside-path``): 1-2 static spheres beside the tip's straight path, their
   surface off the tip's envelope by 0-90 % of the safety band, so their zones cover the path
   (away from the start tip and the target): the tip must leave the path, or the arm bend round.
5. Cluttered (``-cluttered``): 3-6 spheres placed as the ordinary kind places them (against the
   capsules along the plain motion, the first moving in the same share of scenarios), on a tip
   path of 2-3 straight segments with corners: several constraints at once, and a path that
   turns while the arm is among them.

`hard_kinds` makes the five kinds of one arm from its ordinary kind.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.chain import Chain
from sidestep.suites.common import SuiteKind, task_points_3d
from sidestep.suites.placement import (
    MAX_PLACEMENTS,
    AlongMotion,
    Placement,
    acceptable,
    carried_by,
    draw_on_capsule,
    random_normal,
)

#: Attempts at a whole wrist cluster (a state and a side) before the scenario is redrawn.
MAX_CLUSTERS = 20

#: Class names, the suffix of a hard kind's name (``panda-start-near``).
CLASSES = ("start-near", "wrist-cluster", "elbow-crossing", "beside-path", "cluttered")

#: Class 5's placement: more spheres than the ordinary kinds, along the same plain motion.
CLUTTER = AlongMotion(
    phrase="where the plain pseudo-inverse motion passes, among many", count=(3, 6)
)

#: Class 5's path: this many straight segments (low, high).
CLUTTER_LEGS = (2, 3)


def _count(rng: np.random.Generator, count: tuple[int, int]) -> int:
    """A whole number in [low, high] of ``count``."""
    return int(rng.integers(count[0], count[1] + 1))


def _search(
    kind: SuiteKind,
    problem: Problem,
    free: Trajectory,
    draw: Callable[[], Placement | None],
    least: float | None = None,
) -> Placement | None:
    """The first of `MAX_PLACEMENTS` draws that, rounded, is `acceptable` (with ``least``)."""
    for _ in range(MAX_PLACEMENTS):
        placement = draw()
        if placement is None:
            continue
        placement = placement.rounded(kind.digits)
        if acceptable(kind, problem, free, placement, least):
            return placement
    return None


def _several(count: int, one: Callable[[], Placement | None]) -> list[Placement] | None:
    """``count`` placements from ``one``, or None as soon as one fails."""
    out = []
    for _ in range(count):
        placement = one()
        if placement is None:
            return None
        out.append(placement)
    return out


@dataclass(frozen=True)
class StartNear:
    """Class 1: static spheres next to a link at the start (module docstring).

    Attributes:
        share: (low, high) of the start clearance, as shares of the safety band
            (``kind.safety_gap``); every capsule keeps at least the low share.
        count: (low, high) of the number of spheres.
    """

    share: tuple[float, float] = (0.05, 0.25)
    count: tuple[int, int] = (1, 2)
    phrase: str = (
        "next to a link at the start, within its full-priority band, on the side it moves to"
    )

    def place(
        self, kind: SuiteKind, rng: np.random.Generator, problem: Problem, free: Trajectory
    ) -> list[Placement] | None:
        """`count` spheres, each drawn as the class docstring says."""
        chain = problem.chain
        bodies = carried_by(chain, kind.links)
        dim = len(chain.position_rows)
        starts, ends = capsule_segments(chain, problem.q0)
        last_starts, last_ends = capsule_segments(chain, free.q[-1])

        def draw() -> Placement:
            body = int(rng.choice(bodies))
            along = rng.uniform(0.0, 1.0)
            axis = ends[body] - starts[body]
            point = starts[body] + along * axis
            moved = last_starts[body] + along * (last_ends[body] - last_starts[body]) - point
            side = random_normal(rng, axis, dim)
            if float(side @ moved) < 0.0:
                side = -side
            radius = float(rng.uniform(*kind.radius))
            clearance = float(rng.uniform(*self.share)) * kind.safety_gap
            center = point + side * (radius + float(chain.collision.radii[body]) + clearance)
            return Placement(center, center, 0.0, radius)

        least = self.share[0] * kind.safety_gap
        return _several(_count(rng, self.count), partial(_search, kind, problem, free, draw, least))


@dataclass(frozen=True)
class WristCluster:
    """Class 2: a group of static spheres beside the wrist (module docstring).

    Attributes:
        count: (low, high) of the number of spheres.
        spread: how far each sphere's side may turn from the group's (the jitter's standard
            deviation, relative to the unit side).
        beside: (low, high) of a centre's distance from the capsule's axis, in units of
            radius + capsule radius (1: touching).
    """

    count: tuple[int, int] = (2, 3)
    spread: float = 0.5
    beside: tuple[float, float] = (0.75, 1.25)
    phrase: str = "in a group beside the wrist at one state of the plain pseudo-inverse motion"

    def place(
        self, kind: SuiteKind, rng: np.random.Generator, problem: Problem, free: Trajectory
    ) -> list[Placement] | None:
        """`count` spheres at one state and on one side, redrawn (state, side) up to
        `MAX_CLUSTERS` times; each sphere has `MAX_PLACEMENTS` tries."""
        chain = problem.chain
        bodies = carried_by(chain, kind.links)
        dim = len(chain.position_rows)
        count = _count(rng, self.count)
        for _ in range(MAX_CLUSTERS):
            starts, ends = capsule_segments(chain, free.q[int(rng.integers(1, len(free.t)))])
            side = rng.normal(size=3)
            side[dim:] = 0.0
            draw = partial(self._draw, kind, rng, chain, bodies, starts, ends, side)
            group = _several(count, partial(_search, kind, problem, free, draw))
            if group is not None:
                return group
        return None

    def _draw(
        self,
        kind: SuiteKind,
        rng: np.random.Generator,
        chain: Chain,
        bodies: IntArray,
        starts: FloatArray,
        ends: FloatArray,
        side: FloatArray,
    ) -> Placement | None:
        """One sphere beside a capsule of ``bodies`` (world ends ``starts``, ``ends``, each
        shape (k, 3)) towards ``side`` (shape (3,), jittered by `spread`), or None if the
        jittered side runs along the capsule."""
        dim = len(chain.position_rows)
        body = int(rng.choice(bodies))
        axis = ends[body] - starts[body]
        point = starts[body] + rng.uniform(0.0, 1.0) * axis
        unit = axis / max(float(np.linalg.norm(axis)), 1e-12)
        turn = side + self.spread * float(np.linalg.norm(side)) * rng.normal(size=3)
        turn[dim:] = 0.0
        turn -= unit * float(turn @ unit)
        norm = float(np.linalg.norm(turn))
        if norm < 1e-9:
            return None
        radius = float(rng.uniform(*kind.radius))
        reach = radius + float(chain.collision.radii[body])
        center = point + turn / norm * float(rng.uniform(*self.beside)) * reach
        return Placement(center, center, 0.0, radius)


@dataclass(frozen=True)
class ElbowCrossing:
    """Class 3: spheres crossing the elbow or forearm at ``kind.speed`` (module docstring).

    Attributes:
        count: (low, high) of the number of spheres.
        lead: (low, high) of the distance a sphere runs before it meets the arm, in units of
            safety_radius + capsule radius (less when the arm gets there sooner).
        beyond: (low, high) of the distance it runs on after, in units of safety_radius.
    """

    count: tuple[int, int] = (1, 2)
    lead: tuple[float, float] = (1.0, 2.0)
    beyond: tuple[float, float] = (0.0, 2.0)
    phrase: str = "crossing the elbow or forearm when the plain pseudo-inverse motion gets there"

    def place(
        self, kind: SuiteKind, rng: np.random.Generator, problem: Problem, free: Trajectory
    ) -> list[Placement] | None:
        """`count` spheres, each at its own state of ``free``."""
        chain = problem.chain
        bodies = carried_by(chain, kind.links)
        dim = len(chain.position_rows)

        def draw() -> Placement:
            state, body, axis, point, radius = draw_on_capsule(kind, rng, chain, free, bodies)
            capsule = float(chain.collision.radii[body])
            offset = float(rng.uniform(0.0, kind.offset)) * (radius + capsule)
            center = point + random_normal(rng, axis, dim) * offset
            heading = random_normal(rng, axis, dim)
            speed = float(rng.uniform(*kind.speed))
            t_meet = float(free.t[state])
            zone = radius + kind.safety_gap
            lead = min(float(rng.uniform(*self.lead)) * (zone + capsule), speed * t_meet)
            beyond = float(rng.uniform(*self.beyond)) * zone
            return Placement(
                center - heading * lead,
                center + heading * beyond,
                (lead + beyond) / speed,
                radius,
                max(0.0, t_meet - lead / speed),
            )

        return _several(_count(rng, self.count), partial(_search, kind, problem, free, draw))


@dataclass(frozen=True)
class BesidePath:
    """Class 4: static spheres beside the tip's straight path (module docstring).

    Attributes:
        count: (low, high) of the number of spheres.
        gap: (low, high) of the distance between a sphere's surface and the tip's envelope on
            the path, as shares of the safety band (below 1 the zone covers the path).
    """

    count: tuple[int, int] = (1, 2)
    gap: tuple[float, float] = (0.0, 0.9)
    phrase: str = "beside the tip's straight path, their safety zones over it"

    def place(
        self, kind: SuiteKind, rng: np.random.Generator, problem: Problem, free: Trajectory
    ) -> list[Placement] | None:
        """`count` spheres, each beside a random point of the path."""
        chain = problem.chain
        dim = len(chain.position_rows)
        tip, target = task_points_3d(chain, problem.path.points)

        def draw() -> Placement:
            point = tip + rng.uniform(0.0, 1.0) * (target - tip)
            side = random_normal(rng, target - tip, dim)
            radius = float(rng.uniform(*kind.radius))
            gap = float(rng.uniform(*self.gap)) * kind.safety_gap
            center = point + side * (radius + chain.tip_radius + gap)
            return Placement(center, center, 0.0, radius)

        return _several(_count(rng, self.count), partial(_search, kind, problem, free, draw))


def hard_kinds(
    base: SuiteKind,
    *,
    start_links: tuple[int, ...],
    wrist_links: tuple[int, ...],
    elbow_links: tuple[int, ...],
    crossing_speed: tuple[float, float],
) -> tuple[SuiteKind, ...]:
    """The five hard kinds of ``base``'s arm, named ``<base>-<class>`` (`CLASSES`): everything
    as ``base`` but the placement, the links it uses, for the crossing the speed and for the
    clutter the path's legs. The
    wrist cluster and the path's neighbours may reach the tip's envelope (``tip_clear`` False:
    the wrist is next to the tip, and the path is the point of class 4)."""
    return (
        replace(
            base,
            name=f"{base.name}-start-near",
            placement=StartNear(),
            links=start_links,
            moving_share=0.0,
        ),
        replace(
            base,
            name=f"{base.name}-wrist-cluster",
            placement=WristCluster(),
            links=wrist_links,
            moving_share=0.0,
            tip_clear=False,
        ),
        replace(
            base,
            name=f"{base.name}-elbow-crossing",
            placement=ElbowCrossing(),
            links=elbow_links,
            moving_share=1.0,
            speed=crossing_speed,
        ),
        replace(
            base,
            name=f"{base.name}-beside-path",
            placement=BesidePath(),
            moving_share=0.0,
            tip_clear=False,
        ),
        replace(base, name=f"{base.name}-cluttered", placement=CLUTTER, legs=CLUTTER_LEGS),
    )
