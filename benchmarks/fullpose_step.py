"""Full-pose plans against position plans per step, and what they cost to compile.

Usage: python benchmarks/fullpose_step.py [--repeats 7] [--compile]
       [--out benchmarks/results/fullpose_step.md]

1. ``robots/panda-rail-pose`` (the Panda on a rail, m = 6) and the same scenario with the
   orientations left out of its waypoints (m = 3: the same arm, start, positions, sphere and
   step), planned in one process after a warm-up plan (kernels compiled or loaded), each
   ``--repeats`` times in turn: the plan's own wall time (`Trajectory.wall_time_s`) per recorded
   step, median and spread, and the CPU time of the whole `plan` call (the thread's, so time
   the process waited for a CPU is left out; set-up included) per step, median: on a shared
   machine the ratios are taken from it. The recoveries are off, so every step is one recorded
   row; gp-wadv and pinv (the law without avoidance, where the path's share is largest), in the
   compiled loop (`plan`) and, for the full pose, step by step in Python (`plan_stepwise`, what
   `plan` used for full-pose paths before).
2. With ``--compile``: fresh processes of ``sidestep run NAME --no-figures`` on an empty numba
   cache (a temporary ``NUMBA_CACHE_DIR``), ``paper/case1`` and ``robots/panda-rail-pose``, wall
   and CPU (one run each; `compile_time.timed`). ``PYTHONPATH`` chooses the checkout timed.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from _common import generated_by, load_average, machine_info, report
from compile_time import timed
from sidestep import Problem, Trajectory, load_scenario, plan
from sidestep.planning.planner import plan_stepwise
from sidestep.scenario import Scenario, read_document

POSE = "robots/panda-rail-pose"
METHODS = ("gp-wadv", "pinv")


def _without_recovery(problem: Problem) -> Problem:
    return dataclasses.replace(problem, params=dataclasses.replace(problem.params, recovery=False))


def problems() -> dict[str, Problem]:
    """The full pose and its position-only twin, recoveries off."""
    data = read_document(POSE)[0]
    data["path"]["waypoints"] = [point["position"] for point in data["path"]["waypoints"]]
    return {
        "full pose (m = 6)": _without_recovery(load_scenario(POSE).problem),
        "position (m = 3)": _without_recovery(Scenario.from_dict(data).problem),
    }


Planner = Callable[[Problem, str], Trajectory]


def per_step(repeats: int) -> tuple[list[str], dict[str, float]]:
    """The table of section 1 and the median per-step CPU times, us, by row label."""
    runs: list[tuple[str, str, Problem, Planner]] = []
    for label, problem in problems().items():
        for method in METHODS:
            runs.append((f"{label}, compiled", method, problem, plan))
            if label.startswith("full"):
                runs.append((f"{label}, step by step", method, problem, plan_stepwise))
    for _, method, problem, planner in runs:
        planner(problem, method)  # warm-up: compile or load
    walls: list[list[float]] = [[] for _ in runs]
    cpus: list[list[float]] = [[] for _ in runs]
    steps = [0] * len(runs)
    for _ in range(repeats):
        for k, (_, method, problem, planner) in enumerate(runs):
            started = time.thread_time()
            trajectory = planner(problem, method)
            cpu = time.thread_time() - started
            steps[k] = trajectory.steps
            walls[k].append(trajectory.wall_time_s / trajectory.steps * 1e6)
            cpus[k].append(cpu / trajectory.steps * 1e6)
    lines = [
        "| path | method | steps | wall per step, median (us) | min-max (us) | CPU per step, "
        "median (us) |",
        "|---|---|---|---|---|---|",
    ]
    medians: dict[str, float] = {}
    for (label, method, _, _), count, wall, cpu in zip(runs, steps, walls, cpus, strict=True):
        medians[f"{label} {method}"] = statistics.median(cpu)
        lines.append(
            f"| {label} | {method} | {count} | {statistics.median(wall):.1f} | "
            f"{min(wall):.1f}-{max(wall):.1f} | {statistics.median(cpu):.1f} |"
        )
    return lines, medians


def ratios(medians: dict[str, float]) -> list[str]:
    """Full pose over position per step (CPU), compiled, per method; and step by step over
    compiled."""
    lines = []
    for method in METHODS:
        pose = medians[f"full pose (m = 6), compiled {method}"]
        position = medians[f"position (m = 3), compiled {method}"]
        stepwise = medians[f"full pose (m = 6), step by step {method}"]
        lines.append(
            f"* {method}: full pose / position {pose / position:.2f}x per step; the full pose "
            f"step by step / compiled {stepwise / pose:.0f}x."
        )
    return lines


def cold_compiles() -> list[str]:
    """Section 2's table."""
    lines = ["| command | wall (s) | CPU (s) |", "|---|---|---|"]
    for name in ("paper/case1", POSE):
        with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
            row = timed(["run", name, "--no-figures", "-q", "-o", out], cache)
        lines.append(
            f"| `sidestep run {name} --no-figures`, empty cache | {row['wall_s']:.1f} | "
            f"{row['cpu_s']:.1f} |"
        )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--compile", action="store_true", help="also time cold compiles")
    parser.add_argument("--out", type=Path, default=None, help="write the Markdown here too")
    args = parser.parse_args()
    load_before = load_average()
    table, medians = per_step(args.repeats)
    sections = [
        "# Full-pose plans per step",
        "",
        generated_by("fullpose_step.py", machine_info())
        + f" Load average {load_before:.1f} before the plans.",
        "",
        f"## `{POSE}` and its position-only twin (median of {args.repeats}, recoveries off)",
        "",
        *table,
        "",
        *ratios(medians),
    ]
    if args.compile:
        sections += ["", "## Cold compiles (fresh processes, one run each)", "", *cold_compiles()]
    text = "\n".join(sections)
    report(text, args.out)


if __name__ == "__main__":
    main()
