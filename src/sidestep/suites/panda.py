"""The Panda suite: the Franka Emika Panda (flange, position task) among 1-4 spheres.

The start is the ready pose with every joint moved by up to 0.5 rad (kept 10 % of its range off
its limits); the target is 0.15-0.4 m away; start tip and target are 0.15 m above the floor and
0.25 m off the base's axis. Spheres (radius 0.03-0.08 m) sit on or next to links 3-7 of the plain
motion, above the floor, their zones 0.02 m off the start tip, the target and the shoulder, and
off the tip's envelope all along the plain motion (the null space alone must avoid them). About
30 % of the scenarios have one sphere crossing at 0.05-0.15 m/s.

Parameters follow ``scenarios/robots/panda-moving-sphere.yaml``: step 2 mm at 0.05 m/s, escape
speed 0.1 m/s; every sphere's safety zone reaches 0.13 m beyond its surface and full priority
0.04 m beyond it.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.planning.problem import tip_position
from sidestep.robots.chain import Chain
from sidestep.robots.models import panda
from sidestep.suites.common import SuiteKind
from sidestep.suites.hard import hard_kinds
from sidestep.suites.placement import AlongMotion

#: The ready pose, rad.
READY = np.array([0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398])

#: Largest change of a joint from `READY` at the start, rad.
PERTURBATION = 0.5

#: Share of each joint's range kept clear of its limits at the start.
LIMIT_MARGIN = 0.1

#: (low, high) of the straight tip distance from start to target, m.
TRAVEL = (0.15, 0.4)

#: Start tip and target: at least this high (m) and this far from the base's vertical axis (m).
MIN_HEIGHT = 0.15
MIN_RADIUS = 0.25

#: The shoulder (joint 2's origin, fixed whatever q), m: no safety zone may reach it.
SHOULDER = (0.0, 0.0, 0.333)


@cache
def chain() -> Chain:
    """The Panda the suite's ``robot`` field loads as (URDF capsules)."""
    return panda()


def _sane(point: FloatArray) -> bool:
    """The point (shape (3,), m) is above `MIN_HEIGHT` and `MIN_RADIUS` off the base's axis."""
    return bool(point[2] >= MIN_HEIGHT and np.hypot(point[0], point[1]) >= MIN_RADIUS)


def draw_start(rng: np.random.Generator) -> FloatArray | None:
    """q0, shape (7,) rad: `READY` perturbed by up to `PERTURBATION` per joint, kept within the
    limits less `LIMIT_MARGIN` of the range; None if the tip is not `_sane`."""
    arm = chain()
    band = LIMIT_MARGIN * (arm.upper - arm.lower)
    q = np.clip(
        READY + rng.uniform(-PERTURBATION, PERTURBATION, 7), arm.lower + band, arm.upper - band
    )
    return q if _sane(tip_position(arm, q)) else None


def draw_target(rng: np.random.Generator, tip: FloatArray) -> FloatArray | None:
    """A target `TRAVEL` from the start tip (shape (3,), m) in a random direction, shape (3,);
    None if it is not `_sane`."""
    direction = rng.normal(size=3)
    target = tip + rng.uniform(*TRAVEL) * direction / np.linalg.norm(direction)
    return target if _sane(target) else None


PANDA = SuiteKind(
    name="panda",
    noun="sphere",
    chain=chain,
    robot={"type": "panda"},
    path={"step": 0.002, "speed": 0.05, "tolerance": 0.002},
    # scenario-wide defaults as in panda-moving-sphere.yaml; every sphere states its own zones
    avoidance={"safety_radius": 0.18, "full_priority_radius": 0.09, "escape_speed": 0.1},
    placement=AlongMotion(),
    max_steps=2500,
    stall_steps=400,
    radius=(0.03, 0.08),
    safety_gap=0.13,
    full_gap=0.04,
    margin=0.02,
    links=(2, 3, 4, 5, 6),
    anchors=(SHOULDER,),
    offset=1.25,
    moving_share=0.3,
    speed=(0.05, 0.15),
    floor=0.0,
    tip_clear=True,
    digits=6,
    draw_start=draw_start,
    draw_target=draw_target,
)

#: The hard Panda kinds (`sidestep.suites.hard`). Link indices are 0-based moved links: 2 is
#: panda_link3 (out to the elbow), 3 panda_link4 (the elbow and the forearm up to joint 5), 4
#: panda_link5 (the lower forearm), 5 panda_link6 (the wrist head), 6 panda_link7 (to the
#: flange). Spheres next to links 3-7 at the start, a group beside links 5-7 (the wrist),
#: spheres crossing links 3-4 (the elbow and forearm) at 0.05-0.3 m/s, and spheres beside the
#: tip's path.
PANDA_HARD = hard_kinds(
    PANDA,
    start_links=PANDA.links,
    wrist_links=(4, 5, 6),
    elbow_links=(2, 3),
    crossing_speed=(0.05, 0.3),
)
