"""The hard suite kinds (`sidestep.suites.hard`): obstacles placed where avoiding was seen to fail,
every scenario still well-posed (start clear, target and base outside every zone)."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest

from sidestep.planning.planner import plan
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments
from sidestep.planning.trajectory import Trajectory
from sidestep.scenario import Scenario
from sidestep.suites import SUITE_KINDS, generate_suite

SEED = 5
COUNT = 4
CLASSES = ("start-near", "wrist-cluster", "elbow-crossing", "beside-path", "cluttered")
ARMS = ("planar", "panda")
HARD = tuple(f"{arm}-{c}" for arm in ARMS for c in CLASSES)

#: What the hard kinds promise, restated here rather than read from their definitions. Links are
#: 0-based moved links (the Panda's 2 is panda_link3, ..., 6 panda_link7).
PROMISES: dict[str, dict[str, Any]] = {
    "planar": {
        "safety_gap": 0.5,
        "full_gap": 0.2,
        "margin": 0.1,
        "start_links": (1, 2, 3, 4, 5, 6),
        "wrist_links": (4, 5, 6),
        "elbow_links": (2, 3),
        "speed": (0.1, 0.5),
        "anchor": (0.0, 0.0, 0.0),
        "floor": None,
    },
    "panda": {
        "safety_gap": 0.13,
        "full_gap": 0.04,
        "margin": 0.02,
        "start_links": (2, 3, 4, 5, 6),
        "wrist_links": (4, 5, 6),
        "elbow_links": (2, 3),
        "speed": (0.05, 0.3),
        "anchor": (0.0, 0.0, 0.333),
        "floor": 0.0,
    },
}

Document = dict[str, Any]


def _arm(kind: str) -> dict[str, Any]:
    return PROMISES[kind.split("-")[0]]


@pytest.fixture(scope="module")
def suites() -> dict[str, list[Document]]:
    return {kind: generate_suite(kind, COUNT, SEED) for kind in HARD}


@pytest.fixture(scope="module")
def nominal(suites: dict[str, list[Document]]) -> dict[str, Trajectory]:
    """The plain pseudo-inverse motion of every scenario without its obstacles."""
    return {
        d["name"]: plan(_problem({**d, "obstacles": []}), "pinv")
        for documents in suites.values()
        for d in documents
    }


def _problem(document: Document) -> Problem:
    return Scenario.from_dict(document).problem


def _segment_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance of points p (shape (k, 3)) to the segments a-b (each shape (s, 3)), (s, k)."""
    ab = (b - a)[:, None, :]
    ap = p[None, :, :] - a[:, None, :]
    length = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    u = np.clip(np.sum(ap * ab, axis=-1) / length, 0.0, 1.0)
    return np.linalg.norm(ap - u[..., None] * ab, axis=-1)


def _clearance(problem: Problem, q: np.ndarray, t: float, links: tuple[int, ...]) -> np.ndarray:
    """Clearance of the capsules of ``links`` to every sphere at q and time t, (capsules, s)."""
    chain = problem.chain
    starts, ends = capsule_segments(chain, q)
    keep = np.isin(chain.collision.links, links)
    spheres = problem.obstacles.spheres
    centers = np.array([s.motion.position(t) for s in spheres])
    radii = np.array([s.radius for s in spheres])
    distance = _segment_distance(starts[keep], ends[keep], centers)
    return distance - radii[None, :] - chain.collision.radii[keep][:, None]


def _along(sphere: Any) -> np.ndarray:
    """Centres along the sphere's whole motion, (k, 3)."""
    points = sphere.motion.points
    u = np.linspace(0.0, 1.0, 101)[:, None]
    return np.concatenate([a + u * (b - a) for a, b in itertools.pairwise(points)] or [points])


def test_the_hard_kinds_are_listed_after_the_ordinary_ones() -> None:
    assert ("planar", "panda", *HARD) == SUITE_KINDS


@pytest.mark.parametrize("kind", HARD)
def test_a_hard_suite_is_reproducible_and_each_scenario_depends_on_its_index_alone(
    suites: dict[str, list[Document]], kind: str
) -> None:
    assert generate_suite(kind, COUNT, SEED) == suites[kind]
    assert generate_suite(kind, 2, SEED) == suites[kind][:2]
    other = generate_suite(kind, 2, SEED + 1)
    for a, b in zip(other, suites[kind], strict=False):
        assert a["obstacles"] != b["obstacles"]
    for index, document in enumerate(suites[kind]):
        assert document["name"] == f"{kind}-{index:04d}"
        assert f"Generated {kind} suite, seed {SEED}, scenario {index}:" in document["description"]


@pytest.mark.parametrize("kind", HARD)
def test_hard_scenarios_are_well_posed(suites: dict[str, list[Document]], kind: str) -> None:
    """Start not in collision (moving spheres outside their zones), and no zone, along a
    sphere's whole motion, reaches the start tip, a waypoint or the base anchor; spheres above
    the floor."""
    arm = _arm(kind)
    for document in suites[kind]:
        problem = _problem(document)
        everything = tuple(range(problem.chain.n_joints))
        clearance = _clearance(problem, problem.q0, 0.0, everything)
        assert clearance.min() > 0.0, document["name"]
        points = np.zeros((len(problem.path.points), 3))
        points[:, problem.chain.position_rows] = problem.path.points
        keep_off = [*points, np.array(arm["anchor"])]
        for k, sphere in enumerate(problem.obstacles.spheres):
            if not sphere.motion.is_static:
                assert clearance[:, k].min() >= arm["safety_gap"] - 1e-9, document["name"]
            centers = _along(sphere)
            for point in keep_off:
                distance = np.linalg.norm(centers - point, axis=1).min()
                assert distance >= sphere.safety_radius, (document["name"], point)
            if arm["floor"] is not None:
                assert centers[:, 2].min() >= arm["floor"] + sphere.radius - 1e-9


@pytest.mark.parametrize("kind", HARD)
def test_the_plain_pseudo_inverse_reaches_the_target_without_the_obstacles(
    suites: dict[str, list[Document]], nominal: dict[str, Trajectory], kind: str
) -> None:
    for document in suites[kind]:
        assert nominal[document["name"]].status == "reached", document["name"]


@pytest.mark.parametrize("arm", ARMS)
def test_start_near_puts_a_link_in_a_full_priority_band_at_the_start(
    suites: dict[str, list[Document]], arm: str
) -> None:
    promise = PROMISES[arm]
    for document in suites[f"{arm}-start-near"]:
        problem = _problem(document)
        spheres = problem.obstacles.spheres
        assert 1 <= len(spheres) <= 2
        assert all(s.motion.is_static for s in spheres)
        clearance = _clearance(problem, problem.q0, 0.0, promise["start_links"])
        least = clearance.min(axis=0)  # per sphere
        assert np.all(least > 0.0), document["name"]
        # every sphere within its full-priority radius of a link (+ margin), and 5-25 % of the
        # safety band: positive but small
        assert np.all(least <= promise["full_gap"] + promise["margin"]), document["name"]
        gap = promise["safety_gap"]
        assert np.all(least >= 0.05 * gap - 1e-5), document["name"]
        assert np.all(least <= 0.25 * gap + 1e-5), document["name"]


@pytest.mark.parametrize("arm", ARMS)
def test_wrist_cluster_groups_static_spheres_beside_the_wrist(
    suites: dict[str, list[Document]], nominal: dict[str, Trajectory], arm: str
) -> None:
    promise = PROMISES[arm]
    for document in suites[f"{arm}-wrist-cluster"]:
        problem = _problem(document)
        spheres = problem.obstacles.spheres
        assert 2 <= len(spheres) <= 3
        assert all(s.motion.is_static for s in spheres)
        free = nominal[document["name"]]
        # at one state of the nominal motion, at least two (here: all) spheres have a wrist
        # capsule in their safety zone
        in_zone = [
            int(
                np.sum(
                    _clearance(problem, q, t, promise["wrist_links"]).min(axis=0)
                    < promise["safety_gap"]
                )
            )
            for t, q in zip(free.t, free.q, strict=True)
        ]
        assert max(in_zone) == len(spheres) >= 2, document["name"]


@pytest.mark.parametrize("arm", ARMS)
def test_elbow_crossing_spheres_cross_the_elbow_when_the_arm_gets_there(
    suites: dict[str, list[Document]], nominal: dict[str, Trajectory], arm: str
) -> None:
    promise = PROMISES[arm]
    low, high = promise["speed"]
    for document in suites[f"{arm}-elbow-crossing"]:
        problem = _problem(document)
        spheres = problem.obstacles.spheres
        assert 1 <= len(spheres) <= 2
        free = nominal[document["name"]]
        for k, sphere in enumerate(spheres):
            motion = sphere.motion
            assert not motion.is_static
            steps = np.linalg.norm(np.diff(motion.points, axis=0), axis=1) / np.diff(motion.times)
            speed = steps[steps > 0]
            assert len(speed) == 1  # one crossing, at one speed (it may rest before it)
            assert low * (1 - 1e-4) <= speed[0] <= high * (1 + 1e-4), document["name"]
            closest = min(
                _clearance(problem, q, t, promise["elbow_links"])[:, k].min()
                for t, q in zip(free.t, free.q, strict=True)
            )
            assert closest < promise["safety_gap"], document["name"]


@pytest.mark.parametrize("arm", ARMS)
def test_beside_path_zones_reach_the_tips_straight_path(
    suites: dict[str, list[Document]], arm: str
) -> None:
    for document in suites[f"{arm}-beside-path"]:
        problem = _problem(document)
        spheres = problem.obstacles.spheres
        assert 1 <= len(spheres) <= 2
        assert all(s.motion.is_static for s in spheres)
        points = np.zeros((2, 3))
        points[:, problem.chain.position_rows] = problem.path.points
        centers = np.array([s.motion.points[0] for s in spheres])
        distance = _segment_distance(points[:1], points[1:], centers)[0]
        reach = np.array([s.safety_radius for s in spheres]) + problem.chain.tip_radius
        radii = np.array([s.radius for s in spheres])
        assert np.all(distance < reach), document["name"]  # the zone covers the path
        assert np.all(distance >= radii + problem.chain.tip_radius - 1e-5)  # beside it


def test_hard_kinds_share_the_ordinary_kinds_parameters(
    suites: dict[str, list[Document]],
) -> None:
    bases = {arm: generate_suite(arm, 1, SEED)[0] for arm in ARMS}
    for kind in HARD:
        base = bases[kind.split("-")[0]]
        for document in suites[kind]:
            for key in ("robot", "path", "avoidance", "max_steps", "stall_steps"):
                if key == "path":
                    assert {**document[key], "waypoints": None} == {**base[key], "waypoints": None}
                else:
                    assert document[key] == base[key]
            gap = _arm(kind)["safety_gap"]
            for spec in document["obstacles"]:
                assert spec["safety_radius"] == pytest.approx(spec["radius"] + gap)


@pytest.mark.parametrize("arm", ARMS)
def test_cluttered_puts_many_spheres_along_a_path_that_turns(
    suites: dict[str, list[Document]], nominal: dict[str, Trajectory], arm: str
) -> None:
    promise = PROMISES[arm]
    for document in suites[f"{arm}-cluttered"]:
        problem = _problem(document)
        spheres = problem.obstacles.spheres
        assert 3 <= len(spheres) <= 6, document["name"]
        assert sum(not s.motion.is_static for s in spheres) <= 1
        points = problem.path.points
        assert 3 <= len(points) <= 4, document["name"]  # the start tip and 2-3 waypoints
        legs = np.diff(points, axis=0)
        cosines = np.sum(legs[1:] * legs[:-1], axis=1) / np.prod(
            np.linalg.norm([legs[1:], legs[:-1]], axis=2), axis=0
        )
        assert np.all(cosines < 1.0 - 1e-6)  # every waypoint is a corner
        free = nominal[document["name"]]
        # every sphere meets the plain motion: some capsule enters its safety zone at some state
        links = tuple(range(problem.chain.n_joints))
        least = np.min(
            [
                _clearance(problem, q, t, links).min(axis=0)
                for t, q in zip(free.t, free.q, strict=True)
            ],
            axis=0,
        )
        gap = np.array([s.safety_radius - s.radius for s in spheres])
        assert np.any(least < gap), document["name"]
        assert promise["safety_gap"] == pytest.approx(float(gap.max()), abs=1e-5)
