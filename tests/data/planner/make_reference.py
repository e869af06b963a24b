"""Writes reference_75e6748.npz: trajectories of the Python planning loop as it was at commit
75e6748 (before the compiled loop), for tests/test_compiled_loop.py.

Run at that commit (``git worktree add /tmp/ref 75e6748`` and ``PYTHONPATH=/tmp/ref/src``);
run now, it would record the current planner instead.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sidestep.planning.planner import plan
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
    ("paper/sliding-two-holes", "paper-literal"),
    ("paper/multiple", "mk85"),
]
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
        trajectory = plan(load_scenario(name).problem, method)
        out[f"{k}/case"] = np.array([name, method, trajectory.status, trajectory.reason])
        out[f"{k}/ints"] = np.array([trajectory.steps, trajectory.waypoints_reached])
        for field in FIELDS:
            out[f"{k}/{field}"] = getattr(trajectory, field)
    np.savez_compressed(Path(__file__).with_name("reference_75e6748.npz"), **out)


if __name__ == "__main__":
    main()
