"""The global planner: a Panda plan of about 1,000 path points, and the built-in scenarios' labels.

Usage: python benchmarks/global_plan.py [--repeats 5] [--out benchmarks/results/global_plan.md]

1. ``robots/panda-moving-sphere`` with its step cut from 2 mm to 0.3 mm (1,037 path points, the
   sphere crossing at its own speed at the same times): ``plan(problem, "global")`` at 8, 16
   (the default) and 32 samples per path point, after one warm-up plan (kernels compiled or
   loaded); the median and spread of the end-to-end time of ``--repeats`` plans.
2. Every built-in scenario, once at 16 and once at 32 samples: how the plan ended and how long
   it took (the feasibility label and how it changes with the resolution).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from pathlib import Path

from _common import generated_by, machine_info
from sidestep import builtin_scenarios, load_scenario, plan
from sidestep.bench.feasibility import label
from sidestep.planning.problem import Problem

PANDA = "robots/panda-moving-sphere"
PANDA_STEP = 0.0003
RESOLUTIONS = (8, 16, 32)


def _at(problem: Problem, samples: int) -> Problem:
    params = dataclasses.replace(problem.params, global_samples=samples)
    return dataclasses.replace(problem, params=params)


def panda_plan(repeats: int) -> list[str]:
    problem = load_scenario(PANDA).problem
    problem = dataclasses.replace(problem, path=dataclasses.replace(problem.path, step=PANDA_STEP))
    lines = [
        "| samples per point | path points | rows (slowed to the acceleration limits) | status "
        "| median (s) | min-max (s) | planning only, median (s) | min clearance |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for samples in RESOLUTIONS:
        sampled = _at(problem, samples)
        plan(sampled, "global")  # warm-up
        times, planning = [], []
        for _ in range(repeats):
            start = time.perf_counter()
            trajectory = plan(sampled, "global")
            times.append(time.perf_counter() - start)
            planning.append(trajectory.wall_time_s)
        lines.append(
            f"| {samples} | {len(problem.path.nominal_points()[0])} | {len(trajectory.t)} "
            f"({int((trajectory.limit_scale < 1).sum())}) | {trajectory.status} | "
            f"{statistics.median(times):.2f} | {min(times):.2f}-{max(times):.2f} | "
            f"{statistics.median(planning):.2f} | {trajectory.min_clearance.min():.3g} |"
        )
    return lines


def scenario_labels() -> list[str]:
    lines = [
        "| scenario | path points | 16 samples | s | 32 samples | s |",
        "|---|---|---|---|---|---|",
    ]
    unplanned = []
    for name in builtin_scenarios():
        problem = load_scenario(name).problem
        if problem.obstacles.shapes:
            unplanned.append(name)
            continue
        cells = []
        for samples in (16, 32):
            trajectory = plan(_at(problem, samples), "global")
            record = {"status": trajectory.status, "reason": trajectory.reason}
            cells += [label(record), f"{trajectory.wall_time_s:.2f}"]
        points = len(problem.path.nominal_points()[0])
        lines.append(f"| {name} | {points} | " + " | ".join(cells) + " |")
    if unplanned:
        lines += [
            "",
            f"Not planned (boxes or planes, which `global` refuses): {', '.join(unplanned)}.",
        ]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path, default=None, help="write the Markdown here too")
    args = parser.parse_args()
    info = machine_info()
    text = "\n".join(
        [
            "# The global planner",
            "",
            generated_by("global_plan.py", info) + " End-to-end `plan(problem, "
            '"global")` (sampling, the graph, the search, the trajectory and its diagnostics); '
            "'planning only' is the trajectory's `wall_time_s` (the same without the warm-up "
            "of the kernels).",
            "",
            f"## A Panda plan of about 1,000 path points (`{PANDA}`, step {PANDA_STEP} m, "
            f"median of {args.repeats})",
            "",
            *panda_plan(args.repeats),
            "",
            "## The built-in scenarios: the strict label at two resolutions",
            "",
            "*feasible*: a chain found; *infeasible*: the tip's own envelope meets a sphere on "
            "the path (a proof); *not found*: no chain at that resolution.",
            "",
            *scenario_labels(),
            "",
        ]
    )
    print(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
