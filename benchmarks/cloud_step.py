"""Per-step cost of point clouds (their grid queries and proxy spheres) against spheres.

Usage: python benchmarks/cloud_step.py [--runs 5] [--out benchmarks/results/cloud_step.md]

The scene is `robots/panda-cloud`'s: a Panda sweeping its flange sideways past a post (a
cylinder of radius 0.05 m up to 0.42 m) beside and below its path, with its stall recovery off
(`avoidance.recovery: false`, so that every step counted is a recorded one). The post is given

* as **spheres**: a stack of 9 spheres of radius 0.05 m along its axis (z = 0.025 ... 0.425 m),
  each with the cloud's zones (safety radius = radius + the cloud's 0.10 m margin, full-priority
  radius = radius + 0.03 m);
* as **point clouds** of 10,000 and 100,000 points sampled on its surface with 2 mm noise
  (`tools/make_panda_cloud.py`'s sampler; the shipped file has 20,000): every point is within
  about 0.3 m of the arm's path, so all of them are "near the arm".

Measured, each the median (and min-max) of ``--runs`` runs after a warm-up:

* **planning**: `plan(problem, method)`'s ``wall_time_s / steps`` (the compiled loop with the
  sweep between steps) for ``gp-wadv`` and for ``pinv`` (no avoidance: what is left is the
  proxies' queries and the sweep); pinv's plan ends at its collision;
* **rebuild**: making a `PointCloud` from an N x 3 array (the checks, the counting sort into the
  grid and the far field), what the online `Controller` pays for a new cloud each cycle;
* **controller**: one `Controller.evaluate` call at a state near the post (pinv's 20th row before
  its collision), with the cloud given as `Obstacles.clouds_at` (grid built once), and with the
  spheres.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from shapes_step import _per_call, _row, write_report
from sidestep import Controller, PointCloud, Scenario, plan
from sidestep.scenario import read_document

_TOOL = Path(__file__).resolve().parents[1] / "tools" / "make_panda_cloud.py"


def _sampler() -> Any:
    """tools/make_panda_cloud.py as a module (its ``post_surface`` sampler)."""
    spec = importlib.util.spec_from_file_location("make_panda_cloud", _TOOL)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _scenarios(folder: Path, counts: tuple[int, ...]) -> dict[str, Scenario]:
    """The post as 9 spheres and as clouds of ``counts`` points, recovery off."""
    document, _, _ = read_document("robots/panda-cloud")
    document["avoidance"] = {**document["avoidance"], "recovery": False}
    tool = _sampler()
    spheres = dict(document)
    del spheres["point_clouds"]
    spheres["obstacles"] = [
        {
            "center": [*tool.CENTER.tolist(), 0.025 + 0.05 * k],
            "radius": tool.RADIUS,
            "safety_radius": tool.RADIUS + 0.10,
            "full_priority_radius": tool.RADIUS + 0.03,
        }
        for k in range(9)
    ]
    out = {"9 spheres": Scenario.from_dict(spheres, "spheres", folder)}
    for count in counts:
        np.save(folder / f"post-{count}.npy", tool.post_surface(np.random.default_rng(1), count))
        cloud = dict(document)
        cloud["point_clouds"] = [
            {**document["point_clouds"][0], "file": f"post-{count}.npy"}  # same zones
        ]
        out[f"cloud of {count:,} points"] = Scenario.from_dict(cloud, f"cloud-{count}", folder)
    return out


def _per_step(scenario: Scenario, method: str, runs: int) -> tuple[list[float], str]:
    plan(scenario.problem, method)  # compile (or load) and warm up
    times, note = [], ""
    for _ in range(runs):
        trajectory = plan(scenario.problem, method)
        times.append(trajectory.wall_time_s / trajectory.steps * 1e6)
        note = (
            f"{trajectory.status}, {trajectory.steps} steps, {trajectory.min_clearance.min():.4f} m"
        )
    return times, note


def _build_times(points: np.ndarray, runs: int) -> list[float]:
    PointCloud(points, safety_margin=0.10)
    out = []
    for _ in range(runs):
        started = time.perf_counter()
        PointCloud(points, safety_margin=0.10)
        out.append((time.perf_counter() - started) * 1e3)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/cloud_step.md"))
    parser.add_argument("--scratch", type=Path, default=Path("/tmp/sidestep-cloud-bench"))
    args = parser.parse_args()
    args.scratch.mkdir(parents=True, exist_ok=True)
    counts = (10_000, 100_000)
    scenarios = _scenarios(args.scratch, counts)
    rows = ["| case | median µs/step | min-max | result |", "|---|---|---|---|"]
    medians: dict[tuple[str, str], float] = {}
    for method in ("gp-wadv", "pinv"):
        for label, scenario in scenarios.items():
            values, note = _per_step(scenario, method, args.runs)
            medians[method, label] = statistics.median(values)
            rows.append(_row(f"{method}, post as {label}", values, note))
    for method in ("gp-wadv", "pinv"):
        base = medians[method, "9 spheres"]
        ratios = ", ".join(
            f"{label}: {medians[method, label] / base:.2f}x" for label in list(scenarios)[1:]
        )
        rows.append(f"| {method}: cloud / spheres | | | {ratios} |")
    rows.append("| **rebuild** `PointCloud(points)` | ms | min-max | |")
    tool = _sampler()
    for count in counts:
        points = tool.post_surface(np.random.default_rng(2), count)
        rows.append(_row(f"{count:,} points", _build_times(points, args.runs)))
    rows.append("| **controller** `evaluate` near the post | µs/call | min-max | |")
    spheres_scene = scenarios["9 spheres"].problem
    near = plan(spheres_scene, "pinv").q[-20]
    xd = np.array([0.0, 0.1, 0.0])
    for label, scenario in scenarios.items():
        problem = scenario.problem
        controller = Controller(problem.chain, problem.params, period=problem.path.dt)
        spheres_now, clouds_now = problem.obstacles.at(0.0), problem.obstacles.clouds_at(0.0)
        rows.append(
            _row(
                label,
                _per_call(
                    lambda c=controller, s=spheres_now, k=clouds_now: c.evaluate(
                        near, xd, s, clouds=k
                    ),
                    args.runs,
                    calls=500,
                ),
            )
        )
    command = f"python benchmarks/cloud_step.py --runs {args.runs}"
    write_report(args.out, "Per-step cost of point clouds", __doc__ or "", command, rows)


if __name__ == "__main__":
    main()
