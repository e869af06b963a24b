"""What makes gp-wadv reach (issue 10): the joint metric (the same scene in mm and in m plans the
same motion, and the rail moves), the directional blend and the recovery from stalls."""

from __future__ import annotations

import copy
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from sidestep.errors import ScenarioError
from sidestep.planning.metrics import chatter_report
from sidestep.planning.planner import plan
from sidestep.scenario import Scenario, load_scenario
from sidestep.suites.generate import generate_scenario
from sidestep.suites.panda import PANDA

SLIDING = Path(__file__).parents[1] / "src/sidestep/scenarios/paper/sliding-two-holes.yaml"
DATA = Path(__file__).parent / "data"


def _in_metres(document: dict[str, Any]) -> dict[str, Any]:
    """The sliding arm's scenario (mm) with every length in metres."""
    out = copy.deepcopy(document)
    k = 1e-3
    out["robot"]["link_lengths"] = [k * v for v in out["robot"]["link_lengths"]]
    out["robot"]["link_radius"] *= k
    out["q0"][0] *= k  # the rail
    path = out["path"]
    path["waypoints"] = [[k * v for v in w] for w in path["waypoints"]]
    for key in ("step", "speed", "tolerance"):
        path[key] *= k
    for obstacle in out["obstacles"]:
        ring = obstacle["ring"]
        ring["center"] = [k * v for v in ring["center"]]
        ring["ring_radius"] *= k
        ring["sphere_radius"] *= k
    for key in ("safety_radius", "full_priority_radius", "escape_speed"):
        out["avoidance"][key] *= k
    return out


def test_the_same_scene_in_mm_and_in_metres_plans_the_same_motion() -> None:
    document = yaml.safe_load(SLIDING.read_text())
    in_mm = plan(Scenario.from_dict(document, "mm").problem)
    in_m = plan(Scenario.from_dict(_in_metres(document), "m").problem)
    assert in_mm.status == in_m.status == "reached"
    assert len(in_mm.t) == len(in_m.t)
    np.testing.assert_allclose(in_m.q[:, 0] * 1e3, in_mm.q[:, 0], atol=1e-6)  # rail, mm
    np.testing.assert_allclose(in_m.q[:, 1:], in_mm.q[:, 1:], atol=1e-9)  # angles, rad
    np.testing.assert_allclose(in_m.t, in_mm.t, rtol=1e-12)


def test_the_sliding_arm_uses_its_rail() -> None:
    """METHOD.md section 7: with a unit-invariant metric the rail takes part (the plain
    Moore-Penrose metric moved it 0.03 mm over the whole task, in mm)."""
    trajectory = plan(load_scenario("paper/sliding-two-holes").problem)
    assert trajectory.status == "reached"
    assert np.ptp(trajectory.q[:, 0]) > 50.0  # mm


def test_joint_weights_must_have_one_weight_per_joint() -> None:
    document = yaml.safe_load(SLIDING.read_text())
    document["avoidance"]["joint_weights"] = [1.0, 1.0]
    with pytest.raises(ScenarioError, match=r"avoidance\.joint_weights"):
        _ = Scenario.from_dict(document, "weights.yaml").problem


def test_joint_weights_change_the_motion() -> None:
    """A heavy rail (weight 1e4 per mm^2 against 1 per rad^2) barely moves."""
    document = yaml.safe_load(SLIDING.read_text())
    document["avoidance"]["joint_weights"] = [1e4, 1, 1, 1, 1, 1, 1]
    heavy = plan(Scenario.from_dict(document, "heavy.yaml").problem)
    assert np.ptp(heavy.q[:, 0]) < 5.0


def test_recovery_finds_a_way_on_where_the_law_alone_stalls() -> None:
    """Panda suite scenario 196 (seed 0): the law alone stalls with a link held at the damper's
    distance; the self-motion search of `sidestep.planning.recovery` gets it to the target."""
    problem = Scenario.from_dict(generate_scenario(PANDA, 0, 196), "panda-0196").problem
    assert plan(problem).status == "reached"
    alone = replace(problem, params=replace(problem.params, recovery=False))
    assert plan(alone).status == "stalled"


def test_a_self_motion_longer_than_the_stall_window_is_not_a_stall() -> None:
    """`robots/panda-spheres` stalls without recovery; its self-motions take longer than the
    stall window (the tip is held, so no progress by design), and the loop once declared every
    candidate stalled half-way through its self-motion, so none was ever kept."""
    from sidestep.control.methods import get_method
    from sidestep.planning.planner import _recovery_plan

    problem = load_scenario("robots/panda-spheres").problem
    law = get_method("gp-wadv").configure(problem.chain, problem.params, problem.path.dt)
    recovery = _recovery_plan(problem, "gp-wadv", law)
    assert recovery is not None and recovery.motion_steps > problem.stall_steps
    assert plan(problem).status == "reached"
    alone = replace(problem, params=replace(problem.params, recovery=False))
    assert plan(alone).status == "stalled"


def test_a_row_short_against_its_gradient_drives_no_flapping_self_motion() -> None:
    """planar-0283 (suite seed 0): near the goal, a link inside its zone whose escape the null space
    can hardly produce (|J_d P| = 0.12 against |J_d| of several) was pushed at 1 rad/s through a
    projector that turned under it, reversing the joint velocity 72 steps in a row. Damped
    relative to |J_d| (`RELATIVE_DAMPING`), the plan reaches without chatter."""
    problem = load_scenario(Path(__file__).parent / "data" / "planar-0283.yaml").problem
    trajectory = plan(problem)
    assert trajectory.status == "reached", trajectory.reason
    longest, _ = chatter_report(trajectory)
    assert longest < 3


def test_a_link_at_the_stopping_distance_slides_on_along_its_sphere() -> None:
    """Seed 4's panda-cluttered-0053: from t = 12 s two capsules sit at the damper's stopping
    distance d_s of static spheres and the path needs them to slide along. The filter's answer
    holds every row at first order, but closes on a sphere by 3.6 um at second order, and with no
    give in the one-period check every trial but standing still failed it: the arm froze at
    d_s and stalled 0.245 short (with every restart). With `DISCRETE_GIVE` it slides on and
    reaches, never inside the static floor."""
    from sidestep.control.law import DAMPER_MARGIN, STATIC_FLOOR
    from sidestep.planning.sweep import clearances

    problem = load_scenario(str(DATA / "panda-cluttered-seed4-0053.yaml")).problem
    trajectory = plan(problem)
    assert trajectory.status == "reached", trajectory.reason
    assert trajectory.restart == ""  # the first plan, no restart
    obstacles = problem.obstacles
    # the static floor: STATIC_FLOOR of the damper's margin, of the smallest zone band
    spheres = obstacles.at(0.0)
    band = float(np.min(spheres.safety_radii - spheres.radii))
    floor = STATIC_FLOOR * DAMPER_MARGIN * band
    least = min(
        float(clearances(problem.chain, q, obstacles, t).min())
        for q, t in zip(trajectory.q, trajectory.t, strict=True)
    )
    assert least > floor
