"""How the GP-WADV step time grows with the number of obstacles and of joints, with a plot.

Usage: python benchmarks/scaling.py [--repeats 5] [--out benchmarks/results/scaling]

Two sweeps, both planar arms of total reach 7 with `AvoidanceParams(1.5, 1.0, 0.5)` and obstacles
placed as in benchmarks/step_time.py (a point of the arm moved 1.0-2.0 away, radius 0.3-0.8,
seeded; a smaller set is the start of a larger one):

* obstacles: the planar 7R arm with 1 to 1,000 obstacles;
* joints: planar arms of 3 to 50 equal links with 10 obstacles.

Each point times `Controller.evaluate` (what a caller pays) and the kernel called from a compiled
loop (the work alone), median of ``--repeats`` loops of at least 0.2 s each. Writes OUT.md,
OUT.json and OUT.png (log-log, with a line of slope 1 for reference).
"""

from __future__ import annotations

import argparse
import json
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from _common import machine_info
from sidestep.control.methods import Controller
from sidestep.robots.models import planar
from step_time import (
    PARAMS,
    compiled_runner,
    evaluate_runner,
    make_scene,
    measure,
)

OBSTACLES = (1, 3, 10, 30, 100, 300, 1000)
JOINTS = (3, 5, 7, 10, 20, 30, 50)
REACH = 7.0


def point(controller: Controller, count: int, repeats: int) -> dict[str, object]:
    """Time both levels for ``count`` obstacles; the record of one plotted point."""
    scene = make_scene(controller, seed=0, count=count)
    spheres = scene.obstacles(count)
    command = controller.evaluate(scene.q, scene.xd_ee, spheres)
    runners = [
        make(controller, scene.q, scene.xd_ee, spheres)
        for make in (evaluate_runner, compiled_runner)
    ]
    evaluate, compiled = measure(runners, repeats)
    return {
        "joints": controller.chain.n_joints,
        "obstacles": count,
        "n_active": command.n_active,
        "evaluate": evaluate.to_dict(),
        "compiled": compiled.to_dict(),
    }


def sweep_obstacles(repeats: int) -> list[dict[str, object]]:
    controller = Controller(planar([REACH / 7] * 7), PARAMS)
    return [point(controller, count, repeats) for count in OBSTACLES]


def sweep_joints(repeats: int) -> list[dict[str, object]]:
    return [point(Controller(planar([REACH / n] * n), PARAMS), 10, repeats) for n in JOINTS]


def _median(record: dict[str, object], level: str) -> float:
    timing = record[level]
    assert isinstance(timing, dict)
    return float(timing["median_us"])


def table(records: list[dict[str, object]], key: str) -> list[str]:
    lines = [
        f"| {key} | active pairs | evaluate (us) | kernel, compiled loop (us) | "
        f"kernel per {key[:-1]} (us) |",
        "|---|---|---|---|---|",
    ]
    for r in records:
        count = int(r[key])  # type: ignore[call-overload]
        kernel = _median(r, "compiled")
        lines.append(
            f"| {count} | {r['n_active']} | {_median(r, 'evaluate'):.1f} | {kernel:.1f} | "
            f"{kernel / count:.3f} |"
        )
    return lines


def slope(records: list[dict[str, object]], key: str, level: str) -> float:
    """Log-log slope of the time against ``key`` over the larger half of the sweep."""
    half = records[len(records) // 2 :]
    x = np.log([float(r[key]) for r in half])  # type: ignore[arg-type]
    y = np.log([_median(r, level) for r in half])
    return float(np.polyfit(x, y, 1)[0])


def plot(obstacles: list[dict[str, object]], joints: list[dict[str, object]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for ax, records, key, title in (
        (axes[0], obstacles, "obstacles", "planar 7R, obstacles 1 to 1,000"),
        (axes[1], joints, "joints", "planar nR, 10 obstacles"),
    ):
        x = np.array([float(r[key]) for r in records])  # type: ignore[arg-type]
        for level, label, style in (
            ("evaluate", "Controller.evaluate", "o-"),
            ("compiled", "kernel (compiled loop)", "s-"),
        ):
            ax.plot(x, [_median(r, level) for r in records], style, label=label)
        y0 = _median(records[-1], "compiled")
        ax.plot(x, y0 * x / x[-1], "k:", label="slope 1 (linear)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(key)
        ax.set_ylabel("time per step (us)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/scaling"))
    args = parser.parse_args()
    obstacles = sweep_obstacles(args.repeats)
    joints = sweep_joints(args.repeats)
    info = machine_info()
    lines = [
        "# Step time against obstacles and joints",
        "",
        f"Generated by `python benchmarks/scaling.py` on {datetime.now(UTC):%Y-%m-%dT%H:%MZ}; "
        f"machine: {info.get('cpu_model')}, {info.get('cpu_count')} CPUs; Python "
        f"{info.get('python')}, NumPy {info.get('numpy')}, numba {info.get('numba')}. Median of "
        f"{args.repeats} loops of at least 0.2 s.",
        "",
        "![step time against obstacles and joints](scaling.png)",
        "",
        *table(obstacles, "obstacles"),
        "",
        f"Log-log slope of the kernel time over 30-1,000 obstacles: "
        f"{slope(obstacles, 'obstacles', 'compiled'):.2f} (1 is linear).",
        "",
        *table(joints, "joints"),
        "",
        f"Log-log slope of the kernel time over 10-50 joints: "
        f"{slope(joints, 'joints', 'compiled'):.2f}.",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".md").write_text(text, encoding="utf-8")
    args.out.with_suffix(".json").write_text(
        json.dumps({"machine": info, "obstacles": obstacles, "joints": joints}, indent=1),
        encoding="utf-8",
    )
    plot(obstacles, joints, args.out.with_suffix(".png"))


if __name__ == "__main__":
    main()
