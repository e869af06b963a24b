"""Per-step cost of self-collision (its null-space velocity and the self sweep) on the Panda.

Usage: python benchmarks/self_collision_step.py [--runs 5]
    [--out benchmarks/results/self_collision_step.md]

`plan(problem, "gp-wadv")`'s ``wall_time_s / steps`` (the compiled loop, the sweeps between steps
included), the median and min-max of ``--runs`` runs after a warm-up, on the built-in Panda
scenarios with their stall recovery off (a recovery's trial steps are not recorded and would
multiply any per-step cost), with ``self_collision`` off and on; and the one-off cost of choosing
the pairs (`sidestep.robots.self_collision`'s 10,000 draws) for a fresh chain.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from _common import generated_by, machine_info
from sidestep import Scenario, plan
from sidestep.planning.metrics import self_clearance
from sidestep.robots.models import panda
from sidestep.robots.self_collision import _compute, self_collision
from sidestep.scenario import read_document

SCENARIOS = ("robots/panda-spheres", "robots/panda-table-shelf", "robots/panda-rail-cluster")


def _scenario(name: str, on: bool) -> Scenario:
    document, _, _ = read_document(name)
    document["avoidance"] = {**document["avoidance"], "recovery": False}
    document["self_collision"] = on
    return Scenario.from_dict(document, name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument(
        "--out", type=Path, default=Path("benchmarks/results/self_collision_step.md")
    )
    args = parser.parse_args()
    rows = [
        "| scenario | self-collision | median µs/step | min-max"
        " | status, steps, least self clearance |",
        "|---|---|---|---|---|",
    ]
    for name in SCENARIOS:
        for on in (False, True):
            scenario = _scenario(name, on)
            measured = _scenario(name, True).problem  # the same pairs measure both plans
            plan(scenario.problem, "gp-wadv")  # compile (or load) and warm up
            times = []
            for _ in range(args.runs):
                trajectory = plan(scenario.problem, "gp-wadv")
                times.append(trajectory.wall_time_s / trajectory.steps * 1e6)
            gap = self_clearance(measured, trajectory)
            rows.append(
                f"| {name} | {'on' if on else 'off'} | {statistics.median(times):.1f} | "
                f"{min(times):.1f}-{max(times):.1f} | {trajectory.status}, {trajectory.steps}, "
                f"{gap:.4f} m |"
            )
    chain = panda()
    pairs = self_collision(chain)
    started = time.perf_counter()
    _compute(chain, pairs.safety_margin, pairs.full_priority_margin, set())
    choose = time.perf_counter() - started
    text = "\n".join(
        [
            "# Self-collision: cost per step",
            "",
            generated_by("self_collision_step.py", machine_info()),
            "",
            *rows,
            "",
            f"Choosing the Panda's pairs: {pairs.candidates} candidates, {len(pairs.pairs)} kept "
            f"after {pairs.samples} draws, {choose * 1e3:.0f} ms (compiled; once per chain).",
            "",
        ]
    )
    args.out.write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
