"""What checking self-collision costs the global planner, on built-in robot scenarios.

Usage: python benchmarks/global_self_collision.py [--runs 3]
    [--out benchmarks/results/global_self_collision.md]

`plan(problem, "global")`'s ``wall_time_s`` (the search and the timing, compiling excluded), the
median and min-max of ``--runs`` runs after a warm-up (off and on in turns), with the scenario's
self-collision pairs off (``self_collision=None``) and on; the plan's status, rows, least obstacle
clearance and least self clearance (measured on the same pairs either way).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
from pathlib import Path

from _common import generated_by, load_average, machine_info
from sidestep import load_scenario, plan, summarize

SCENARIOS = ("robots/panda-rail-pose", "robots/panda-moving-sphere", "robots/iiwa-rail-hole")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument(
        "--out", type=Path, default=Path("benchmarks/results/global_self_collision.md")
    )
    args = parser.parse_args()
    rows = [
        "| scenario | self-collision | median s | min-max | status, rows, clearance, self (m) |",
        "|---|---|---|---|---|",
    ]
    loads = [load_average()]
    for name in SCENARIOS:
        on = load_scenario(name).problem
        problems = {"off": dataclasses.replace(on, self_collision=None), "on": on}
        times: dict[str, list[float]] = {label: [] for label in problems}
        planned = {label: plan(problem, "global") for label, problem in problems.items()}
        for _ in range(args.runs):  # in turns, so that a change of load falls on both
            for label, problem in problems.items():
                planned[label] = plan(problem, "global")
                times[label].append(planned[label].wall_time_s)
        for label, trajectory in planned.items():
            summary = summarize(on, trajectory)
            rows.append(
                f"| {name} | {label} | {statistics.median(times[label]):.3f} | "
                f"{min(times[label]):.3f}-{max(times[label]):.3f} | {trajectory.status}, "
                f"{len(trajectory.t)}, {summary['min_clearance']:.3g}, "
                f"{summary['min_clearance_by_kind']['self']:.4f} |"
            )
        loads.append(load_average())
    known = [load for load in loads if load is not None]
    load = f"{min(known):.1f}-{max(known):.1f}" if known else "unknown"
    text = "\n".join(
        [
            "# The global planner with self-collision checked: planning time",
            "",
            generated_by("global_self_collision.py", machine_info())
            + f" Load average {load} while it ran.",
            "",
            *rows,
            "",
        ]
    )
    args.out.write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
