"""What every suite kind shares: the definition of a kind, and how a document is checked.

A kind (`SuiteKind`) fixes the robot, the method parameters and the ranges scenarios are drawn
from; `sidestep.suites.generate` draws them and the kind's `PlacementStrategy` puts the obstacles
against the plain motion (`sidestep.suites.placement` where it passes, `sidestep.suites.hard`
where it is known to be hard).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import clearances
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.chain import Chain
from sidestep.scenario import Scenario

if TYPE_CHECKING:
    from sidestep.suites.placement import Placement

Document = dict[str, Any]


def whole_number(value: object, name: str, least: int) -> int:
    """``value`` as an int; ValueError naming ``name`` unless it is an integer (not a bool) >=
    ``least``. The one check of a count or seed, for `sidestep.suites` and the command line.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
        raise ValueError(f"{name} must be a whole number >= {least}, got {value!r}")
    return int(value)


class PlacementStrategy(Protocol):
    """How a kind puts its spheres against the obstacle-free plain motion.

    Attributes:
        phrase: where the spheres are, as the scenario's description says it (after
            "placed").
    """

    @property
    def phrase(self) -> str: ...

    def place(
        self, kind: SuiteKind, rng: np.random.Generator, problem: Problem, free: Trajectory
    ) -> list[Placement] | None:
        """The spheres against ``free`` (the plain motion of ``problem`` without obstacles),
        drawn from ``rng`` alone, or None when they cannot be placed (the scenario is redrawn).
        """
        ...


@dataclass(frozen=True)
class SuiteKind:
    """How one kind of suite draws its scenarios (lengths in the robot's unit, times in s).

    Attributes:
        name: the kind, also the scenario name prefix (``planar`` -> ``planar-0007``).
        noun: what a sphere is called in the description (``circle``, ``sphere``).
        chain: the robot the ``robot`` field loads as (cached by the kind's module).
        robot: the document's ``robot`` field.
        path: the document's ``path`` field without ``waypoints``.
        avoidance: the document's ``avoidance`` field (scenario-wide defaults; every sphere
            states its own zones).
        placement: how the spheres are put against the plain motion.
        max_steps, stall_steps: the document's step limit and stall window.
        radius: (low, high) of a sphere's radius.
        safety_gap: safety_radius - radius of every sphere (the zone's width beyond the surface).
        full_gap: full_priority_radius - radius of every sphere.
        margin: least start clearance of a static sphere, and least distance between a safety
            zone and the start tip, the target or a base anchor.
        links: the links (0-based) whose capsules spheres are placed against.
        anchors: fixed points of the arm no safety zone may reach, each (x, y, z).
        offset: a sphere's centre lies within ``offset * (radius + capsule radius)`` of the
            capsule's axis at the chosen state (below 1 the plain motion collides there; up to
            1 + safety_gap / (radius + capsule radius) it still enters the safety zone).
        moving_share: probability that a scenario has one moving sphere (``AlongMotion``; the
            hard kinds state 0 or 1 for what their placement does).
        speed: (low, high) of a moving sphere's speed, length/s.
        floor: spheres stay above z = floor + radius (None: no floor, a planar arm).
        tip_clear: no safety zone reaches the tip's envelope at any state of the plain motion,
            so avoiding is the null space's job alone (False: the tip's straight path may cross a
            zone away from start and target, as in the paper's case 2).
        digits: decimals every number is rounded to in the document.
        draw_start: a start q0, shape (n,), or None to redraw.
        draw_target: a target for the tip at a point (shape (m,)), shape (m,), or None to
            redraw; drawn from the start tip, then from each target for the next leg.
        legs: (low, high) of the number of straight segments the tip path has (the waypoints
            after the start).
    """

    name: str
    noun: str
    chain: Callable[[], Chain]
    robot: Document
    path: Document
    avoidance: Document
    placement: PlacementStrategy
    max_steps: int
    stall_steps: int
    radius: tuple[float, float]
    safety_gap: float
    full_gap: float
    margin: float
    links: tuple[int, ...]
    anchors: tuple[tuple[float, float, float], ...]
    offset: float
    moving_share: float
    speed: tuple[float, float]
    floor: float | None
    tip_clear: bool
    digits: int
    draw_start: Callable[[np.random.Generator], FloatArray | None]
    draw_target: Callable[[np.random.Generator, FloatArray], FloatArray | None]
    legs: tuple[int, int] = (1, 1)

    def zones(self, radius: float) -> tuple[float, float]:
        """safety_radius and full_priority_radius of a sphere of ``radius``, as written."""
        return (
            round(radius + self.safety_gap, self.digits),
            round(radius + self.full_gap, self.digits),
        )


def load(document: Document) -> Problem:
    """The problem a scenario document loads as (as `sidestep.scenario.load_scenario` builds it).

    Raises:
        ScenarioError: the document is not a valid scenario.
    """
    return Scenario.from_dict(document, f"<{document['name']}>").problem


def meets_zone(problem: Problem, trajectory: Trajectory) -> bool:
    """True when some capsule enters some sphere's safety zone at some state of ``trajectory``.

    A capsule of radius r_c is in the zone of a sphere when its distance to the centre is below
    safety_radius + r_c, i.e. its clearance is below safety_radius - radius (the velocity law's
    test, without the look-ahead of moving spheres).
    """
    spheres = problem.obstacles.spheres
    if not spheres:
        return False
    gap = np.array([s.safety_radius - s.radius for s in spheres])
    return any(
        bool(np.any(clearances(problem.chain, q, problem.obstacles, float(t)) < gap[None, :]))
        for t, q in zip(trajectory.t, trajectory.q, strict=True)
    )


def task_points_3d(chain: Chain, points: FloatArray) -> FloatArray:
    """Task positions, shape (k, m), as 3-D points, shape (k, 3) (z = 0 for a planar arm)."""
    points = np.atleast_2d(points)
    out = np.zeros((len(points), 3))
    out[:, chain.position_rows] = points
    return out
