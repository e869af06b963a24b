"""Writes reference_stepwise.npz: trajectories of the step-by-step Python planning loop
(`plan_stepwise`), for tests/test_compiled_loop.py, which checks the compiled loop against them.

Recorded after issue 10 changed the law (the safety filter, the directional blend, the joint
metric, the tip deviation); the first reference (reference_75e6748.npz, the Python loop before the
compiled one existed) matched the compiled loop bit for bit until then. Re-recorded after issue 13
changed the sweep (the spheres followed along their whole path within a step, advances down to
`CONTACT` instead of 1 / 256 of a step): the three plans that collide between steps now end at
the first contact, and paper-literal on sliding-two-holes-r100 ends in a collision, not a stall.
Re-recorded on 2026-12-18 (on an AMD EPYC) after the law's changes of issues 10 and 13: the
one-period check within the joints' box and keeping the full step against moving spheres, a^+
damped relative to |J_d|, the fold out of a stretched start.
Re-recorded on 2026-12-22 at c7d2198 (an AMD EPYC again: the eleven plans above came out bit for
bit), before the self-collision pairs got damper rows in the safety filter (issue 12), with four
robot plans added: three with their self-collision pairs off, as the comparison suites plan
(where those rows must change nothing), and the iiwa's with them on (no pair comes inside its
zone there, so no row either); all four end before any stall (`plan` would recover from one,
this loop does not).
Re-run after a change of the law or the sweep: ``python tests/data/planner/make_reference.py``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from sidestep.planning.planner import plan_stepwise
from sidestep.scenario import load_scenario

CASES = [
    ("paper/case1", "gp-wadv"),
    ("paper/case1", "pinv"),
    ("paper/case1", "paper-literal"),
    ("paper/case1", "mk85"),
    ("paper/dynamic", "gp-wadv"),
    ("paper/dynamic", "pinv"),
    ("paper/case2", "paper-literal"),
    ("robustness/fast-obstacle", "gp-wadv"),
    ("robustness/fast-obstacle", "pinv"),
    ("paper/sliding-two-holes-r100", "paper-literal"),
    ("paper/multiple", "mk85"),
    ("robots/panda-table-shelf", "gp-wadv"),
    ("robots/panda-spheres", "pinv"),
    ("robots/panda-rail-cluster", "gp-wadv"),
    ("robots/iiwa-rail-hole", "gp-wadv"),
]
#: The cases planned with the scenario's self-collision pairs left out (``Problem.self_collision``
#: None, stored as ``k/pairs_off``); the rest as their files say.
PAIRS_OFF = {
    ("robots/panda-table-shelf", "gp-wadv"),
    ("robots/panda-spheres", "pinv"),
    ("robots/panda-rail-cluster", "gp-wadv"),
}
FIELDS = (
    "t",
    "q",
    "qd",
    "tip",
    "link_clearance",
    "closest_sphere",
    "priority",
    "n_active",
    "target",
    "limit_scale",
)


def main() -> None:
    out = {}
    for k, (name, method) in enumerate(CASES):
        problem = load_scenario(name).problem
        if (name, method) in PAIRS_OFF:
            problem = dataclasses.replace(problem, self_collision=None)
        trajectory = plan_stepwise(problem, method)
        out[f"{k}/case"] = np.array([name, method, trajectory.status, trajectory.reason])
        out[f"{k}/pairs_off"] = np.array((name, method) in PAIRS_OFF)
        out[f"{k}/ints"] = np.array([trajectory.steps, trajectory.waypoints_reached])
        for field in FIELDS:
            out[f"{k}/{field}"] = getattr(trajectory, field)
    np.savez_compressed(Path(__file__).with_name("reference_stepwise.npz"), **out)


if __name__ == "__main__":
    main()
