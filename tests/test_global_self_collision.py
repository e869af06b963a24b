"""The global planner and ``gp-wadv+global`` with self-collision checked: the samples, the
motions between layers and the handed-over rest of a plan keep the arm's own capsule pairs apart
(docs/global-plan.md, docs/self-collision.md)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from sidestep import load_scenario, plan, summarize
from sidestep.geometry.self_pairs import least_self_clearance
from sidestep.planning.global_kernels import first_blocked_row, motion_clear
from sidestep.planning.problem import Problem
from sidestep.planning.self_sweep import sweep_self
from sidestep.planning.sweep import levers
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.self_collision import no_self_fields, self_collision

DATA = Path(__file__).parent / "data"
#: A path that folds the Panda's hand onto its base (its description says how).
FOLD = DATA / "panda-fold-to-base.yaml"

#: States checked inside every step of a plan, besides the sweep.
SUB_STEPS = 8


@pytest.fixture(scope="module")
def fold() -> Problem:
    problem = load_scenario(str(FOLD)).problem
    assert problem.self_collision is not None and len(problem.self_collision.pairs)
    return problem


def _least_self_clearance_between(problem: Problem, trajectory: Trajectory) -> float:
    """The least clearance of the problem's checked pairs at every recorded state and
    `SUB_STEPS` - 1 states inside each step; and every step proved clear by the self sweep."""
    pairs = problem.self_collision
    assert pairs is not None
    arrays = problem.chain.arrays()
    offsets, reach = levers(problem.chain)
    worst = np.inf
    for q0, q1 in zip(trajectory.q[:-1], trajectory.q[1:], strict=True):
        for f in np.linspace(0.0, 1.0, SUB_STEPS + 1):
            q = np.ascontiguousarray((1 - f) * q0 + f * q1)
            worst = min(worst, least_self_clearance(arrays, q, pairs.fields)[0])
        _, hit, _ = sweep_self(
            arrays, offsets, reach, pairs.fields, np.ascontiguousarray(q0), q1.copy()
        )
        assert np.isnan(hit)
    return float(worst)


def test_without_the_self_check_the_cheapest_chain_folds_the_hand_into_the_base(
    fold: Problem,
) -> None:
    """The scenario is one the check matters for: planned without it, the chain the search
    finds puts two of the arm's capsules into each other."""
    unchecked = plan(dataclasses.replace(fold, self_collision=None), "global")
    assert unchecked.status == "reached", unchecked.reason
    assert summarize(fold, unchecked)["min_clearance_by_kind"]["self"] < 0.0


def test_the_global_plan_keeps_the_self_pairs_apart_or_says_not_found(fold: Problem) -> None:
    trajectory = plan(fold, "global")
    assert trajectory.status in ("reached", "no_plan"), trajectory.reason
    if trajectory.status == "no_plan":
        assert "without self-collision" in trajectory.reason
    # whatever the search ends with, every row it hands back and every state between is apart
    assert summarize(fold, trajectory)["min_clearance_by_kind"]["self"] > 0.0
    assert _least_self_clearance_between(fold, trajectory) > 0.0


def test_gp_wadv_global_never_hands_back_a_self_colliding_plan(fold: Problem) -> None:
    """gp-wadv stops short of the fold (its damper rows) and hands the rest to the global
    planner, which before the check planned it through the base."""
    trajectory = plan(fold, "gp-wadv+global")
    assert trajectory.status != "collision", trajectory.reason
    assert summarize(fold, trajectory)["min_clearance_by_kind"]["self"] > 0.0
    assert _least_self_clearance_between(fold, trajectory) > 0.0


def test_a_rest_planned_with_self_collision_on_keeps_the_pairs_apart() -> None:
    """Held-out seed 7's panda-start-near-0099 with self-collision turned on: gp-wadv stalls, the
    global planner plans the rest from the handover, checking the pairs. (It was fresh seed 2's
    panda-cluttered-0003 until gp-wadv reached that one alone, with the joint-limit damper's
    smaller stopping distance.)"""
    problem = load_scenario(str(DATA / "panda-start-near-seed7-0099.yaml")).problem
    problem = dataclasses.replace(problem, self_collision=self_collision(problem.chain))
    trajectory = plan(problem, "gp-wadv+global")
    assert trajectory.status == "reached", trajectory.reason
    (_, _), (second, switch) = trajectory.segments
    assert second == "global" and switch > 0
    assert _least_self_clearance_between(problem, trajectory) > 0.0


#: Two Panda configurations within the joint limits, every checked pair 0.02 m apart at both,
#: whose straight motion swings the hand (panda_link7) through the base (panda_link0), 0.015 m
#: deep halfway (found by a seeded search over random motions of 1.5 rad).
THROUGH_THE_BASE = (
    np.array([-2.65, 1.75, -0.93, -2.54, 1.77, 1.18, -0.23]),
    np.array([-2.66, 1.16, -1.16, -2.65, 0.96, 0.28, 0.37]),
)


def test_a_motion_between_two_apart_states_through_a_fold_is_not_a_link(fold: Problem) -> None:
    """The edge check sweeps the pairs along the motion: its ends alone do not make it clear."""
    pairs = fold.self_collision
    assert pairs is not None
    q0, q1 = THROUGH_THE_BASE
    arrays, motions = fold.chain.arrays(), fold.obstacles.motion_arrays()
    radii = fold.obstacles.at(0.0).radii
    gap = least_self_clearance(arrays, q0, pairs.fields)[0]
    middle = least_self_clearance(arrays, 0.5 * (q0 + q1), pairs.fields)
    assert gap > 0.0 and least_self_clearance(arrays, q1, pairs.fields)[0] > 0.0
    assert middle[0] < 0.0 and pairs.pair_label(middle[1]) == "panda_link7 and panda_link0"
    shape = (arrays, levers(fold.chain), motions, radii)
    assert not motion_clear(*shape, (pairs.fields, gap), q0, q1, (0.0, 0.1))
    assert motion_clear(*shape, (no_self_fields(), np.inf), q0, q1, (0.0, 0.1))
    # and a slowed plan's rows are re-checked the same way
    rows = np.ascontiguousarray(np.stack([q0, q1]))
    fields = (tuple(arrays), levers(fold.chain), tuple(motions), radii)
    assert first_blocked_row(*fields, pairs.fields, rows, np.array([0.0, 0.1])) == 0
    assert first_blocked_row(*fields, no_self_fields(), rows, np.array([0.0, 0.1])) == -1
