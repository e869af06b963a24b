"""Self-collision: the capsule-capsule kernel against coal, the pair choice, and the robots'
plans re-checked for self-collision by Pinocchio's collision placements and coal's distances
(not sidestep's own kinematics or distance code) at every step and sub-step."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from sidestep import load_scenario, plan
from sidestep.control import methods
from sidestep.control.law import DAMPER_MARGIN
from sidestep.control.methods import Controller
from sidestep.control.self_avoidance import self_avoidance
from sidestep.geometry.capsule_distance import segment_segment
from sidestep.planning.metrics import self_clearance
from sidestep.planning.planner import plan_stepwise
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.models import iiwa14, panda
from sidestep.robots.self_collision import _compute, self_collision
from sidestep.scenario import Scenario
from test_robot_scenarios import PinocchioArm, coal_capsule, coal_self_clearance

coal = pytest.importorskip("coal")

SUBSAMPLES = 4
#: A path that folds the Panda's hand onto its base (its description says how).
FOLD = Path(__file__).parent / "data" / "panda-fold-to-base.yaml"

coordinate = st.floats(-2.0, 2.0, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate).map(np.array)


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


@pytest.fixture(scope="module")
def panda_spheres():  # type: ignore[no-untyped-def]
    off = _scenario("robots/panda-spheres", False)
    on = _scenario("robots/panda-spheres", True)
    return off, plan(off.problem, "gp-wadv"), on, plan(on.problem, "gp-wadv")


def test_without_self_collision_the_spheres_fold_the_panda_into_itself(panda_spheres) -> None:  # type: ignore[no-untyped-def]
    _, planned_off, on, _ = panda_spheres
    assert planned_off.status == "reached"  # obstacles alone: clear
    assert self_clearance(on.problem, planned_off) < 0.0  # yet two capsules of the arm overlap


def _coal_worst(problem: Problem, trajectory: Trajectory) -> float:
    """The least clearance of the Panda's checked pairs over every recorded state and
    `SUBSAMPLES` states between each two, by Pinocchio's placements and coal's distances."""
    pairs = problem.self_collision
    assert pairs is not None
    arm = PinocchioArm("panda", None)
    worst = np.inf
    for k in range(trajectory.steps):
        for f in np.linspace(0.0, 1.0, SUBSAMPLES + 1)[:-1]:
            q = (1 - f) * trajectory.q[k] + f * trajectory.q[k + 1]
            worst = min(worst, coal_self_clearance(arm, q, pairs))
    return worst


def test_with_self_collision_no_two_capsules_meet_by_pinocchio_and_coal(panda_spheres) -> None:  # type: ignore[no-untyped-def]
    _, _, on, trajectory = panda_spheres
    assert trajectory.status == "reached", trajectory.reason
    worst = _coal_worst(on.problem, trajectory)
    assert worst > 0.0
    assert self_clearance(on.problem, trajectory) == pytest.approx(worst, abs=5e-3)


def _without_damper_rows(*arguments: Any) -> tuple[float, int]:
    """`self_avoidance` as it was before the pairs' damper rows: the escape velocity only."""
    least, _ = self_avoidance(*arguments)
    return least, 0


@pytest.fixture(scope="module")
def fold() -> tuple[Problem, Trajectory]:
    problem = load_scenario(FOLD).problem
    return problem, plan(problem, "gp-wadv")


def test_the_fold_path_folds_the_hand_onto_the_base_without_the_damper_rows(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # the null-space escape alone (as before issue 12): the path pulls the hand onto the base
    monkeypatch.setattr(methods, "self_avoidance", _without_damper_rows)
    trajectory = plan_stepwise(load_scenario(FOLD).problem, "gp-wadv")
    assert trajectory.status == "collision"
    assert trajectory.reason.startswith("self-collision: panda_link7 and panda_link0")


def test_the_damper_rows_stop_the_fold_short_of_contact_by_pinocchio_and_coal(fold) -> None:  # type: ignore[no-untyped-def]
    problem, trajectory = fold
    assert trajectory.status == "stalled", trajectory.reason  # a reported stop, not a collision
    assert problem.self_collision is not None
    stop = DAMPER_MARGIN * problem.self_collision.safety_margin  # where the dampers stop a gap
    worst = _coal_worst(problem, trajectory)
    assert worst > 0.5 * stop
    assert self_clearance(problem, trajectory) == pytest.approx(worst, abs=5e-3)
    # the step-by-step loop (the `Controller`) passes the kernel the same rows
    assert plan_stepwise(problem, "gp-wadv").status == "stalled"


def test_a_self_pair_s_gap_closes_no_faster_than_its_damper_allows(
    fold, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    problem, trajectory = fold
    pairs = problem.self_collision
    assert pairs is not None
    arrays, n = problem.chain.arrays(), problem.chain.n_joints
    v0 = problem.params.escape_speed
    rows, floors = np.empty((len(pairs.pairs), n)), np.empty(len(pairs.pairs))

    def dampers(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        gap, count = self_avoidance(arrays, q, pairs.fields, v0, np.zeros(n), rows, floors)
        return gap, (rows[:count].copy(), floors[:count].copy())

    gaps = [dampers(q)[0] for q in trajectory.q[: trajectory.steps]]
    k = int(np.argmax(np.array(gaps) < 0.3 * pairs.safety_margin))  # well into the zone
    q, target = trajectory.q[k], problem.path.points[-1]
    aim = target - trajectory.tip[k]
    command = problem.path.speed * aim / np.linalg.norm(aim)  # the path's pull on the tip
    gradient, floor = dampers(q)[1]

    def least_slack() -> float:
        controller = Controller(problem.chain, problem.params, "gp-wadv", problem.path.dt, pairs)
        qd = controller.evaluate(q, command, controller.spheres([]), target).qd
        return float(np.min(gradient @ qd - floor))

    assert least_slack() >= -1e-3 * v0  # soft rows: within a thousandth of v0
    monkeypatch.setattr(methods, "self_avoidance", _without_damper_rows)
    assert least_slack() < -0.1 * v0  # the escape alone lets the path close it fast


def _urdf_scenario(tmp_path: Path, srdf: str | None) -> dict:  # type: ignore[type-arg]
    """robots/panda-table-shelf with the built-in Panda given as a URDF file beside it, and
    an SRDF of text ``srdf`` (None: no srdf field)."""
    urdf = tmp_path / "panda.urdf"
    urdf.write_bytes((resources.files("sidestep.robots") / "data" / "panda.urdf").read_bytes())
    data = load_scenario("robots/panda-table-shelf").spec.model_dump(exclude_none=True)
    data["robot"] = {
        "type": "urdf",
        "file": "panda.urdf",
        "base_link": "panda_link0",
        "tip_link": "panda_link8",
    }
    if srdf is not None:
        (tmp_path / "panda.srdf").write_text(srdf)
        data["robot"]["srdf"] = "panda.srdf"
    return data


def _disable(link1: str, link2: str) -> str:
    return f'<robot name="panda"><disable_collisions link1="{link1}" link2="{link2}"/></robot>'


def test_an_srdf_s_disabled_pairs_are_not_checked(tmp_path: Path) -> None:
    plain = Scenario.from_dict(_urdf_scenario(tmp_path, None), "s.yaml", tmp_path)
    srdf = _disable("panda_link7", "panda_link0")
    given = Scenario.from_dict(_urdf_scenario(tmp_path, srdf), "s.yaml", tmp_path)
    before, after = plain.problem.self_collision, given.problem.self_collision
    assert before is not None and after is not None

    def named(pairs) -> set[frozenset[str]]:  # type: ignore[no-untyped-def]
        return {frozenset((pairs.names[a], pairs.names[b])) for a, b in pairs.pairs}

    assert frozenset(("panda_link7", "panda_link0")) in named(before)
    assert named(after) == named(before) - {frozenset(("panda_link7", "panda_link0"))}


@pytest.mark.parametrize(
    ("srdf", "field", "words"),
    [
        ("<robot", "robot.srdf", "is not valid XML"),
        ('<robot><disable_collisions link1="panda_link0"/></robot>', "link2", "missing"),
        (_disable("panda_link0", "panda_lnk7"), "link2", "no link 'panda_lnk7'"),
    ],
)
def test_srdf_errors_name_the_file_and_field(
    tmp_path: Path, srdf: str, field: str, words: str
) -> None:
    from sidestep.errors import ScenarioError

    with pytest.raises(ScenarioError) as error:
        Scenario.from_dict(_urdf_scenario(tmp_path, srdf), "s.yaml", tmp_path).problem  # noqa: B018
    assert field in error.value.field
    assert words in str(error.value)
    assert "panda.srdf" in str(error.value)


def test_a_missing_srdf_is_named(tmp_path: Path) -> None:
    from sidestep.errors import ScenarioError

    data = _urdf_scenario(tmp_path, None)
    data["robot"]["srdf"] = "nowhere.srdf"
    with pytest.raises(ScenarioError, match=r"no such SRDF file: .*nowhere\.srdf"):
        Scenario.from_dict(data, "s.yaml", tmp_path).problem  # noqa: B018


def test_the_self_sweep_never_passes_a_step_with_a_collision_inside() -> None:
    """No tunnelling: a step the sweep passes has no colliding state among 400 evenly spaced
    ones; one it stops has a colliding state there (or contact within the scan's resolution)."""
    from sidestep.geometry.self_pairs import least_self_clearance
    from sidestep.planning.self_sweep import sweep_self
    from sidestep.planning.sweep import levers
    from sidestep.robots.models import planar

    chain = planar([1.0, 1.0, 1.0, 1.0], 0.1)
    pairs = self_collision(chain)
    arrays, (offsets, reach) = chain.arrays(), levers(chain)
    rng = np.random.default_rng(3)
    passed = stopped = 0
    for _ in range(400):
        q0 = rng.uniform(-np.pi, np.pi, 4)
        q1 = q0 + rng.uniform(-1.5, 1.5, 4)
        ends = [least_self_clearance(arrays, q, pairs.fields)[0] for q in (q0, q1)]
        if min(ends) < 0:
            continue
        _, f, q_hit = sweep_self(arrays, offsets, reach, pairs.fields, q0, q1)
        dense = [
            least_self_clearance(arrays, (1 - s) * q0 + s * q1, pairs.fields)[0]
            for s in np.linspace(0, 1, 401)
        ]
        if np.isnan(f):
            passed += 1
            assert min(dense) >= 0.0
        else:
            stopped += 1
            assert least_self_clearance(arrays, q_hit, pairs.fields)[0] < 1e-6
    assert passed > 20 and stopped > 5  # both kinds of step were tried
