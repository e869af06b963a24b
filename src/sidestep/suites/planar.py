"""The planar suite: the paper's 7R arm (seven unit links, relative angles) among 1-4 circles.

The start has any base angle and the other joints within +-1.2 rad, no two links that share no
joint closer than 0.3; the target is 1.5-4 away. Circles (radius 0.2-0.8) sit on or next to links
2-7 of the plain motion; their zones keep 0.1 off the start tip, the target and the base, but the
tip's straight path may cross one (as in the paper's case 2). A quarter of the scenarios have one
circle crossing at 0.1-0.3 per s (the paper's dynamic case moves at about 0.14).

Parameters follow the paper's planar scenarios (METHOD.md section 7): step 0.1, v0 = 0.5, k = 6;
every circle's safety zone reaches 0.5 beyond its surface and full priority 0.2 beyond it
(safety_radius = radius + 0.5, full_priority_radius = radius + 0.2).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.geometry.distance import link_point_distances
from sidestep.planning.sweep import capsule_segments
from sidestep.robots.chain import Chain
from sidestep.robots.models import planar
from sidestep.suites.common import SuiteKind
from sidestep.suites.hard import hard_kinds
from sidestep.suites.placement import AlongMotion

#: Links of the arm (unit length each).
N_LINKS = 7

#: Largest |relative angle| of a joint after the first at the start, rad.
MAX_BEND = 1.2

#: Least distance between two links that do not share a joint at the start (not folded).
FOLD_GAP = 0.3

#: (low, high) of the straight tip distance from start to target.
TRAVEL = (1.5, 4.0)

#: The target lies this far from the base at least and this far at most (reach is 7).
TARGET_RADII = (1.0, 6.5)

#: Points sampled along each link for the fold check (spacing 1 / (SAMPLES - 1)).
SAMPLES = 11


@cache
def chain() -> Chain:
    """The 7R arm the suite's ``robot`` field loads as."""
    return planar([1.0] * N_LINKS)


def folded(q: FloatArray, gap: float = FOLD_GAP) -> bool:
    """True when two links that share no joint come closer than ``gap`` at q (shape (7,))."""
    starts, ends = capsule_segments(chain(), q)
    u = np.linspace(0.0, 1.0, SAMPLES)[:, None]
    for i in range(N_LINKS - 2):
        points = starts[i] + u * (ends[i] - starts[i])
        distances = link_point_distances(starts[i + 2 :], ends[i + 2 :], points)
        if float(distances.min()) < gap:
            return True
    return False


def draw_start(rng: np.random.Generator) -> FloatArray | None:
    """q0, shape (7,) rad: any base angle, the others within `MAX_BEND`; None if folded."""
    q = np.concatenate([[rng.uniform(-np.pi, np.pi)], rng.uniform(-MAX_BEND, MAX_BEND, 6)])
    return None if folded(q) else q


def draw_target(rng: np.random.Generator, tip: FloatArray) -> FloatArray | None:
    """A target `TRAVEL` from the start tip (shape (2,)) in a random direction, shape (2,);
    None outside `TARGET_RADII` of the base."""
    angle = rng.uniform(-np.pi, np.pi)
    target = tip + rng.uniform(*TRAVEL) * np.array([np.cos(angle), np.sin(angle)])
    radius = float(np.linalg.norm(target))
    return target if TARGET_RADII[0] <= radius <= TARGET_RADII[1] else None


PLANAR = SuiteKind(
    name="planar",
    noun="circle",
    chain=chain,
    robot={"type": "planar", "link_lengths": [1.0] * N_LINKS, "link_radius": 0.0},
    path={"step": 0.1, "speed": 0.5, "tolerance": 0.001},
    # scenario-wide defaults for a circle of radius 0.5; every circle states its own zones
    avoidance={
        "safety_radius": 1.0,
        "full_priority_radius": 0.7,
        "escape_speed": 0.5,
        "nullspace_gain": 6.0,
    },
    placement=AlongMotion(),
    max_steps=600,
    stall_steps=150,
    radius=(0.2, 0.8),
    safety_gap=0.5,
    full_gap=0.2,
    margin=0.1,
    links=tuple(range(1, N_LINKS)),
    anchors=((0.0, 0.0, 0.0),),
    offset=1.25,
    moving_share=0.25,
    speed=(0.1, 0.3),
    floor=None,
    tip_clear=False,
    digits=6,
    draw_start=draw_start,
    draw_target=draw_target,
)

#: The hard planar kinds (`sidestep.suites.hard`): circles next to links 2-7 at the start, a
#: group beside the last three links (the "wrist"), circles crossing the middle links 3-4 (the
#: "elbow") at 0.1-0.5 per s, and circles beside the tip's path.
PLANAR_HARD = hard_kinds(
    PLANAR,
    start_links=PLANAR.links,
    wrist_links=(4, 5, 6),
    elbow_links=(2, 3),
    crossing_speed=(0.1, 0.5),
)
