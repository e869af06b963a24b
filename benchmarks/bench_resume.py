"""The no-op bench: `sidestep bench` run again when every run is already in ``runs.jsonl``.

Usage: python benchmarks/bench_resume.py [--count 100] [--repeats 3] [--work /tmp/nb]
[--out benchmarks/results/bench_resume.md]

1. ``sidestep suite panda-cluttered --count COUNT --seed 0`` into WORK/suite (kept if there).
2. ``sidestep bench WORK/suite -o WORK/out --methods pinv,gp-wadv --no-figures`` once, which
   plans every run not already there (a changed sidestep plans them all again), then once more
   with figures, so the figures exist.
3. The same command, nothing left to plan, timed ``--repeats`` times in turns with and without
   ``--no-figures``: median wall and CPU time (user + system of the child process).

Each command is a fresh ``python -m sidestep.cli`` with this process's environment, so
``PYTHONPATH`` chooses the sidestep measured and ``NUMBA_CACHE_DIR`` its kernel cache.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _common import generated_by, load_average, machine_info, report

METHODS = "pinv,gp-wadv"


def _cli(*args: str) -> tuple[float, float]:
    """Run ``python -m sidestep.cli ARGS`` (quiet, output checked); its wall and CPU seconds."""
    before = os.times()
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "sidestep.cli", *args], check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = os.times()
    cpu = (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )
    return wall, cpu


def _load(value: float | None) -> str:
    return "unknown" if value is None else f"{value:.1f}"


def noop_times(work: Path, count: int, repeats: int) -> dict[str, list[tuple[float, float]]]:
    """``(wall, cpu)`` of every no-op resume, with and without figures, by variant."""
    suite, out = work / "suite", work / "out"
    if not (suite / "suite.json").exists():
        _cli("suite", "panda-cluttered", "--count", str(count), "--seed", "0", "-o", str(suite))
    bench = ("bench", str(suite), "-o", str(out), "--methods", METHODS, "-q")
    _cli(*bench, "--no-figures")
    _cli(*bench)
    variants = {"--no-figures": (*bench, "--no-figures"), "with figures": bench}
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in variants}
    for _ in range(repeats):
        for name, command in variants.items():
            times[name].append(_cli(*command))
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--work", type=Path, default=Path("/tmp/nb"))
    parser.add_argument("--out", type=Path, default=None, help="write the Markdown here too")
    args = parser.parse_args()
    info = machine_info()
    load_before = load_average()
    times = noop_times(args.work, args.count, args.repeats)
    load_after = load_average()
    lines = [
        "# The no-op bench",
        "",
        generated_by("bench_resume.py", info)
        + f" 1-minute load average {_load(load_before)} before, {_load(load_after)} after.",
        "",
        f"`sidestep bench SUITE -o OUT --methods {METHODS} -q` with every run of "
        f"{args.count} generated panda-cluttered scenarios (seed 0) already in runs.jsonl, "
        f"a fresh process each time, median of {args.repeats} (taken in turns):",
        "",
        "| variant | wall (s) | CPU (s) | wall, every run (s) |",
        "|---|---:|---:|---|",
    ]
    for name, runs in times.items():
        walls = [wall for wall, _ in runs]
        cpus = [cpu for _, cpu in runs]
        lines.append(
            f"| {name} | {statistics.median(walls):.2f} | {statistics.median(cpus):.2f} | "
            + ", ".join(f"{w:.2f}" for w in walls)
            + " |"
        )
    text = "\n".join(lines)
    report(text, args.out)


if __name__ == "__main__":
    main()
