"""Self-collision: the capsule-capsule kernel against coal, the pair choice, and the robots'
plans re-checked for self-collision by Pinocchio's collision placements and coal's distances
(not sidestep's own kinematics or distance code) at every step and sub-step."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from sidestep import load_scenario, plan
from sidestep.geometry.capsule_distance import segment_segment
from sidestep.planning.metrics import self_clearance
from sidestep.robots.models import BUILTIN_ARMS, iiwa14, panda
from sidestep.robots.self_collision import _compute, self_collision
from sidestep.scenario import Scenario

coal = pytest.importorskip("coal")
pin = pytest.importorskip("pinocchio")

SUBSAMPLES = 4

coordinate = st.floats(-2.0, 2.0, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate).map(np.array)


def coal_capsule(a: np.ndarray, b: np.ndarray, radius: float):  # type: ignore[no-untyped-def]
    """coal's capsule along a-b (its axis is its frame's z) and its pose."""
    length = float(np.linalg.norm(b - a))
    axis = (b - a) / length if length > 0 else np.array([0.0, 0.0, 1.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, axis)
    x /= np.linalg.norm(x)
    frame = np.column_stack([x, np.cross(axis, x), axis])
    return coal.Capsule(radius, length), coal.Transform3s(frame, 0.5 * (a + b))


def coal_distance(a0, a1, ra, b0, b1, rb) -> float:  # type: ignore[no-untyped-def]
    one, pose_one = coal_capsule(a0, a1, ra)
    two, pose_two = coal_capsule(b0, b1, rb)
    return float(
        coal.distance(one, pose_one, two, pose_two, coal.DistanceRequest(), coal.DistanceResult())
    )


_PARALLEL = (np.zeros(3), np.array([1.0, 0, 0]), np.array([0.5, 0.3, 0]), np.array([2.0, 0.3, 0]))
_POINT = (np.ones(3), np.ones(3), np.zeros(3), np.array([0, 0, 1.0]))
_CROSSED = (
    np.array([-1.0, 0, 0]),
    np.array([1.0, 0, 0]),
    np.array([0, -1.0, 0.4]),
    np.array([0, 1.0, 0.4]),
)


@settings(derandomize=True, max_examples=300, deadline=None)
@given(point, point, point, point, st.floats(0.01, 0.3), st.floats(0.01, 0.3))
@example(*_PARALLEL, 0.05, 0.05)  # parallel, overlapping along x
@example(*_POINT, 0.1, 0.1)  # a zero-length segment (a sphere)
@example(*_CROSSED, 0.1, 0.1)  # crossing, closest points inside both
@example(np.zeros(3), np.zeros(3), np.ones(3), np.ones(3), 0.1, 0.2)  # two points
def test_capsule_distance_is_coal_s(p0, p1, q0, q1, ra, rb) -> None:  # type: ignore[no-untyped-def]
    on_p, on_q = np.empty(3), np.empty(3)
    d = segment_segment(p0, p1, q0, q1, on_p, on_q)
    # the points are on their segments and as far apart as the distance says
    assert np.linalg.norm(on_p - on_q) == pytest.approx(d, abs=1e-12)
    expected = coal_distance(p0, p1, ra, q0, q1, rb)
    if expected > 1e-6:  # coal gives penetrations as a signed depth of its own: compare apart
        assert d - ra - rb == pytest.approx(expected, abs=1e-6)
    else:
        assert d - ra - rb <= 1e-6


def test_pairs_skip_adjacent_links_and_are_the_same_every_time() -> None:
    chain = panda()
    pairs = self_collision(chain)
    assert len(pairs.pairs) > 0
    links = pairs.links
    assert np.all(np.abs(links[pairs.pairs[:, 0]] - links[pairs.pairs[:, 1]]) > 1)
    again = _compute(chain, pairs.safety_margin, pairs.full_priority_margin, set())
    assert np.array_equal(pairs.pairs, again.pairs)
    assert pairs.candidates > len(pairs.pairs)  # some never came close
    # the base (panda_link0) is checked against the wrist
    assert any("panda_link0" in pairs.pair_label(k) for k in range(len(pairs.pairs)))


def test_disabled_link_pairs_are_not_checked() -> None:
    chain = iiwa14()
    some = self_collision(chain)
    label = some.names[some.pairs[0, 0]], some.names[some.pairs[0, 1]]
    fewer = self_collision(chain, disabled=(label,))
    names = {frozenset((fewer.names[a], fewer.names[b])) for a, b in fewer.pairs}
    assert frozenset(label) not in names
    assert len(fewer.pairs) < len(some.pairs)


def _scenario(name: str, on: bool) -> Scenario:
    data = load_scenario(name).spec.model_dump(exclude_none=True)
    data["self_collision"] = on
    return Scenario.from_dict(data, f"{name} (self_collision: {on})")


def test_a_start_in_self_collision_is_refused() -> None:
    data = load_scenario("robots/panda-spheres").spec.model_dump(exclude_none=True)
    data["self_collision"] = True
    data["q0"] = [0.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.0]  # the forearm folded onto the upper arm
    data["obstacles"] = []
    from sidestep.errors import ScenarioError

    with pytest.raises(ScenarioError, match="self-collision: panda_link"):
        Scenario.from_dict(data, "folded.yaml").problem  # noqa: B018


class PinocchioCapsules:
    """Every collision capsule of a built-in arm, base included, as Pinocchio places them,
    named by URDF link and index within the link (``panda_link3_1``)."""

    def __init__(self, robot_type: str) -> None:
        path = Path(str(resources.files("sidestep.robots") / "data" / BUILTIN_ARMS[robot_type][0]))
        self.model = pin.buildModelFromUrdf(str(path))
        self.geometry = pin.buildGeomFromUrdf(self.model, str(path), pin.GeometryType.COLLISION)
        self.data = self.model.createData()
        self.geometry_data = pin.GeometryData(self.geometry)
        self.index = {g.name: k for k, g in enumerate(self.geometry.geometryObjects)}

    def capsule(self, name: str) -> tuple[np.ndarray, np.ndarray, float]:
        k = self.index[name]
        shape = self.geometry.geometryObjects[k].geometry
        placement = self.geometry_data.oMg[k]
        half = getattr(shape, "halfLength", 0.0) * placement.rotation[:, 2]
        return placement.translation - half, placement.translation + half, float(shape.radius)

    def place(self, q: np.ndarray) -> None:
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.geometry, self.geometry_data)


def _pinocchio_names(names: tuple[str, ...]) -> list[str]:
    """sidestep's capsules by Pinocchio's names: the i-th capsule of a link is ``link_i``."""
    seen: dict[str, int] = {}
    out = []
    for name in names:
        out.append(f"{name}_{seen.get(name, 0)}")
        seen[name] = seen.get(name, 0) + 1
    return out


@pytest.fixture(scope="module")
def panda_spheres():  # type: ignore[no-untyped-def]
    off = _scenario("robots/panda-spheres", False)
    on = _scenario("robots/panda-spheres", True)
    return off, plan(off.problem, "gp-wadv"), on, plan(on.problem, "gp-wadv")


def test_without_self_collision_the_spheres_fold_the_panda_into_itself(panda_spheres) -> None:  # type: ignore[no-untyped-def]
    _, planned_off, on, _ = panda_spheres
    assert planned_off.status == "reached"  # obstacles alone: clear
    assert self_clearance(on.problem, planned_off) < 0.0  # yet two capsules of the arm overlap


def test_with_self_collision_no_two_capsules_meet_by_pinocchio_and_coal(panda_spheres) -> None:  # type: ignore[no-untyped-def]
    _, _, on, trajectory = panda_spheres
    assert trajectory.status == "reached", trajectory.reason
    pairs = on.problem.self_collision
    assert pairs is not None
    arm = PinocchioCapsules("panda")
    names = _pinocchio_names(pairs.names)
    worst = np.inf
    for k in range(trajectory.steps):
        for f in np.linspace(0.0, 1.0, SUBSAMPLES + 1)[:-1]:
            arm.place((1 - f) * trajectory.q[k] + f * trajectory.q[k + 1])
            for a, b in pairs.pairs:
                worst = min(worst, coal_distance(*arm.capsule(names[a]), *arm.capsule(names[b])))
    assert worst > 0.0
    assert self_clearance(on.problem, trajectory) == pytest.approx(worst, abs=5e-3)
