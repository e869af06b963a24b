"""Per-step cost of boxes and planes (their proxy spheres) against spheres alone.

Usage: python benchmarks/shapes_step.py [--runs 7] [--out benchmarks/results/shapes_step.md]

Two measurements, each the median (and min-max) of ``--runs`` runs after a warm-up:

* **planning**: `plan(problem, "gp-wadv")`'s ``wall_time_s / steps`` (the compiled loop, the sweep
  between steps included) on `robots/panda-spheres` (3 spheres) with its stall recovery off
  (`avoidance.recovery: false`: a recovery runs many trial steps that are not recorded, which
  would multiply any per-step cost), as shipped and with 1, 2, 4 and 8 boxes and a table plane
  added far below the arm (out of every zone: the trajectory is bit for bit the same, so the
  difference is the shapes' own cost), and on `robots/panda-table-shelf` (3 boxes and a plane
  the arm works between, as shipped) against the same path with no obstacles.
* **controller**: one `Controller.evaluate` call at `panda-table-shelf`'s start, with its shapes
  and without them.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from _common import cpu_model
from sidestep import Controller, Scenario, plan
from sidestep.scenario import read_document


def _far_boxes(count: int) -> list[dict[str, object]]:
    """``count`` boxes 0.3 m below the table, out of every zone."""
    return [{"center": [0.3 + 0.2 * k, 0.0, -0.4], "size": [0.1, 0.1, 0.1]} for k in range(count)]


def _scenario(name: str, **changes: object) -> Scenario:
    document, _, _ = read_document(name)
    document.update(changes)
    return Scenario.from_dict(document, name)


def _per_step(scenario: Scenario, runs: int) -> tuple[list[float], int, float]:
    plan(scenario.problem, "gp-wadv")  # compile (or load) and warm up
    times, steps, clearance = [], 0, 0.0
    for _ in range(runs):
        trajectory = plan(scenario.problem, "gp-wadv")
        times.append(trajectory.wall_time_s / trajectory.steps * 1e6)
        steps, clearance = trajectory.steps, float(trajectory.min_clearance.min())
    return times, steps, clearance


def _per_call(call: Callable[[], object], runs: int, calls: int = 2000) -> list[float]:
    call()
    out = []
    for _ in range(runs):
        started = time.perf_counter()
        for _ in range(calls):
            call()
        out.append((time.perf_counter() - started) / calls * 1e6)
    return out


def _row(label: str, values: list[float], extra: str = "") -> str:
    median = statistics.median(values)
    return f"| {label} | {median:.1f} | {min(values):.1f}-{max(values):.1f} | {extra} |"


def _machine() -> str:
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    return (
        f"{cpu_model()}, {os.cpu_count()} vCPUs, {platform.system()} {platform.release()}; "
        f"load {load}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/shapes_step.md"))
    args = parser.parse_args()
    rows = ["| case | median µs/step | min-max | steps, least clearance |", "|---|---|---|---|"]
    table = {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}
    margins = {"safety_margin": 0.06, "full_priority_margin": 0.02}
    spheres = {**read_document("robots/panda-spheres")[0]["avoidance"], "recovery": False}
    for count in (0, 1, 2, 4, 8):
        changes: dict[str, object] = {"avoidance": spheres}
        if count:
            changes = {
                "boxes": _far_boxes(count),
                "planes": [table],
                "avoidance": {**spheres, **margins},
            }
        values, steps, clearance = _per_step(
            _scenario("robots/panda-spheres", **changes), args.runs
        )
        label = "panda-spheres, no recovery" + (f", + {count} far boxes + plane" if count else "")
        rows.append(_row(label, values, f"{steps}, {clearance:.4f} m"))
    shelf = _scenario("robots/panda-table-shelf")
    values, steps, clearance = _per_step(shelf, args.runs)
    rows.append(
        _row("panda-table-shelf (3 boxes + plane, in use)", values, f"{steps}, {clearance:.4f} m")
    )
    bare = _scenario("robots/panda-table-shelf", boxes=[], planes=[])
    values, steps, _ = _per_step(bare, args.runs)
    rows.append(_row("panda-table-shelf's path, no obstacles", values, f"{steps}"))
    problem = shelf.problem
    controller = Controller(problem.chain, problem.params, period=problem.path.dt)
    spheres_now, shapes_now = problem.obstacles.at(0.0), problem.obstacles.shapes_at(0.0)
    xd = np.array([0.05, 0.0, -0.05])
    rows.append("| **controller** `evaluate` at the shelf's start | µs/call | min-max | |")
    with_shapes = _per_call(
        lambda: controller.evaluate(problem.q0, xd, spheres_now, shapes=shapes_now), args.runs
    )
    rows.append(_row("3 boxes + plane (68 proxy slots, the near ones passed on)", with_shapes))
    rows.append(
        _row(
            "no obstacles",
            _per_call(lambda: controller.evaluate(problem.q0, xd, spheres_now), args.runs),
        )
    )
    command = f"python benchmarks/shapes_step.py --runs {args.runs}"
    write_report(args.out, "Per-step cost of boxes and planes", __doc__ or "", command, rows)


def write_report(out: Path, title: str, doc: str, command: str, rows: list[str]) -> None:
    """Write (and print) a result page: the title, the script's docstring after its first
    paragraph, the command, the date, commit and machine, then ``rows`` (a markdown table)."""
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=False
    ).stdout.strip()
    text = "\n".join(
        [
            f"# {title}",
            "",
            doc.split("\n\n", 1)[1].strip(),
            "",
            "```",
            command,
            "```",
            "",
            f"* Date: {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())}; commit `{commit}`.",
            f"* Machine: {_machine()} (shared with other work while measured).",
            "",
            *rows,
            "",
        ]
    )
    out.write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
