"""One scenario of a suite from (seed, index).

A scenario is drawn in stages from its own random stream, each redrawn until it passes:

1. a start q0 (`SuiteKind.draw_start`) and one target per leg of the path
   (`SuiteKind.draw_target`, `SuiteKind.legs`) that the plain pseudo-inverse (method ``pinv``)
   follows to the end when there are no obstacles (planned, not assumed);
2. the spheres, placed against that plain motion by the kind's `PlacementStrategy`
   (`sidestep.suites.placement`, `sidestep.suites.hard`);
3. the whole scenario: its plain motion enters a safety zone (`meets_zone`).

The document is built from the rounded numbers written to the file, and every check runs on the
problem that document loads as, so what was checked is what ``sidestep run`` plans.
"""

from __future__ import annotations

import copy

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.planning.planner import plan
from sidestep.planning.problem import tip_position
from sidestep.suites.common import Document, SuiteKind, load, meets_zone
from sidestep.suites.placement import Placement

#: Attempts at a whole scenario (start, target and spheres) before giving up.
MAX_ATTEMPTS = 200


def scenario_name(kind: str, index: int) -> str:
    """``planar-0007``: the kind and the scenario's index, four digits at least."""
    return f"{kind}-{index:04d}"


def generate_scenario(kind: SuiteKind, seed: int, index: int) -> Document:
    """Scenario ``index`` of the suite ``(kind, seed)``; it depends on (seed, index) alone: its
    random stream is ``numpy.random.default_rng([seed, index])``.

    Raises:
        RuntimeError: nothing passed the checks in `MAX_ATTEMPTS` attempts (the kind's ranges
            are wrong; a sane kind passes in a few).
    """
    rng = np.random.default_rng([seed, index])
    for _ in range(MAX_ATTEMPTS):
        document = _attempt(kind, rng, seed, index)
        if document is not None:
            return document
    raise RuntimeError(
        f"{kind.name} suite, seed {seed}, scenario {index}: nothing passed the checks in "
        f"{MAX_ATTEMPTS} attempts"
    )


def _attempt(kind: SuiteKind, rng: np.random.Generator, seed: int, index: int) -> Document | None:
    """One draw of the module docstring's stages, or None when one fails."""
    q0 = kind.draw_start(rng)
    if q0 is None:
        return None
    q0 = np.round(q0, kind.digits)
    targets = _targets(kind, rng, tip_position(kind.chain(), q0))
    if targets is None:
        return None
    document = _bare(kind, scenario_name(kind.name, index), q0, targets)
    bare = load(document)
    free = plan(bare, "pinv")
    if free.status != "reached":
        return None
    placements = kind.placement.place(kind, rng, bare, free)
    if placements is None:
        return None
    dim = len(bare.chain.position_rows)
    document["obstacles"] = [p.spec(kind, dim) for p in placements]
    document["description"] = _description(kind, seed, index, placements, bare.path.points)
    return document if meets_zone(load(document), free) else None


def _targets(kind: SuiteKind, rng: np.random.Generator, tip: FloatArray) -> FloatArray | None:
    """The path's waypoints after the start tip ``tip`` (shape (m,)), rounded, shape (k, m):
    one per leg (a number in ``kind.legs``, drawn only when the range holds more than one), each
    drawn from the one before; None when a draw fails."""
    low, high = kind.legs
    count = low if low == high else int(rng.integers(low, high + 1))
    targets = []
    point = tip
    for _ in range(count):
        target = kind.draw_target(rng, point)
        if target is None:
            return None
        point = np.round(target, kind.digits)
        targets.append(point)
    return np.array(targets)


def _bare(kind: SuiteKind, name: str, q0: FloatArray, targets: FloatArray) -> Document:
    """The scenario document without obstacles (q0 shape (n,), targets shape (k, m))."""
    return {
        "name": name,
        "description": "",
        "robot": copy.deepcopy(kind.robot),
        "q0": [float(v) for v in q0],
        "path": {
            "waypoints": [[float(v) for v in target] for target in targets],
            **copy.deepcopy(kind.path),
        },
        "obstacles": [],
        "avoidance": copy.deepcopy(kind.avoidance),
        "max_steps": kind.max_steps,
        "stall_steps": kind.stall_steps,
    }


def _description(
    kind: SuiteKind, seed: int, index: int, placements: list[Placement], points: FloatArray
) -> str:
    """One line on what was generated (``points``: start tip and waypoints, shape (k + 1, m))."""
    count = len(placements)
    moving = sum(p.moving for p in placements)
    nouns = kind.noun if count == 1 else f"{kind.noun}s"
    travel = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    legs = len(points) - 1
    route = "in a straight line" if legs == 1 else f"along {legs} straight segments"
    return (
        f"Generated {kind.name} suite, seed {seed}, scenario {index}: {count} {nouns} "
        f"({moving} moving) placed {kind.placement.phrase}; the tip "
        f"travels {travel:.3g} {route}."
    )
