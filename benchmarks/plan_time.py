"""Whole plans: each built-in scenario end to end, a fresh process's start, and batch throughput.

Usage: python benchmarks/plan_time.py [--repeats 7] [--out benchmarks/results/plan_time.md]

1. In one process, after one warm-up plan (kernels compiled or loaded), every paper and robot
   scenario is planned ``--repeats`` times with gp-wadv: median and spread of the wall time, and
   per step.
2. A fresh process running ``sidestep run paper/case1 --no-figures`` three ways: with an empty
   numba cache (import plus first compilation), then again with the cache that run left (what
   every later run pays), and ``python -c "import sidestep"`` alone.
3. Batch throughput: the paper and robot scenarios (all but the slow full-pose one) repeated to
   48 plans, through
   `sidestep.planning.batch.plan_many` with 1 and with 2 worker processes (the pool's start-up
   included), in scenarios per second.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import generated_by, machine_info, report
from sidestep import builtin_scenarios, load_scenario, plan
from sidestep.planning.batch import plan_many

PAPER = [name for name in builtin_scenarios() if name.startswith(("paper/", "robustness/"))]
ROBOTS = [name for name in builtin_scenarios() if name.startswith("robots/")]
BATCH = 48


def whole_plans(repeats: int) -> list[str]:
    lines = [
        "| scenario | steps | median (ms) | min-max (ms) | per step (us) |",
        "|---|---|---|---|---|",
    ]
    for name in PAPER + ROBOTS:
        problem = load_scenario(name).problem
        plan(problem)  # warm-up: compile or load the kernels
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            trajectory = plan(problem)
            times.append(time.perf_counter() - start)
        median = statistics.median(times)
        lines.append(
            f"| {name} | {trajectory.steps} | {median * 1e3:.2f} | "
            f"{min(times) * 1e3:.2f}-{max(times) * 1e3:.2f} | "
            f"{median / trajectory.steps * 1e6:.0f} |"
        )
    return lines


def _seconds(command: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, env=env, check=True, capture_output=True)
    return time.perf_counter() - start


def fresh_process() -> list[str]:
    sidestep = str(Path(sys.executable).with_name("sidestep"))
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        env = os.environ | {"NUMBA_CACHE_DIR": cache}
        run = [sidestep, "run", "paper/case1", "--no-figures", "-q", "-o", out]
        cold = _seconds(run, env)
        warm = [_seconds(run, env) for _ in range(3)]
        imports = [_seconds([sys.executable, "-c", "import sidestep"], env) for _ in range(3)]
    return [
        "| fresh process | seconds |",
        "|---|---|",
        f"| `sidestep run paper/case1 --no-figures`, empty numba cache | {cold:.1f} |",
        f"| the same, cache present (median of 3) | {statistics.median(warm):.2f} |",
        f'| `python -c "import sidestep"` (median of 3) | {statistics.median(imports):.2f} |',
    ]


def throughput() -> list[str]:
    names = [name for name in PAPER + ROBOTS if not name.endswith("-pose")]
    problems = [load_scenario(name).problem for name in names]
    batch = [problems[k % len(problems)] for k in range(BATCH)]
    lines = ["| workers | plans | seconds | scenarios per second |", "|---|---|---|---|"]
    for jobs in (1, 2):
        start = time.perf_counter()
        done = sum(1 for _ in plan_many(batch, jobs=jobs))
        elapsed = time.perf_counter() - start
        lines.append(f"| {jobs} | {done} | {elapsed:.2f} | {done / elapsed:.1f} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--out", type=Path, default=None, help="write the Markdown here too")
    args = parser.parse_args()
    info = machine_info()
    text = "\n".join(
        [
            "# Whole-plan timings",
            "",
            generated_by("plan_time.py", info) + " gp-wadv, figures off.",
            "",
            f"## Each scenario end to end, in one process (median of {args.repeats})",
            "",
            *whole_plans(args.repeats),
            "",
            "## A fresh process",
            "",
            *fresh_process(),
            "",
            "## Batch throughput (`plan_many`, forked workers, start-up included)",
            "",
            *throughput(),
        ]
    )
    report(text, args.out)


if __name__ == "__main__":
    main()
