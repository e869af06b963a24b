"""Frame rate of the HTML replay playing in a headless chromium (software WebGL, no GPU).

Usage: python benchmarks/replay_fps.py [--seconds 5] [--repeats 3] [--out FILE]
(default FILE: benchmarks/results/replay_fps.md)

Each scenario is planned, its replay written, opened at 1280 x 760 and played at 1x for
``--seconds``; the frame rate is the frames the page drew (its ``renderedFrames``) over the wall
time, the median of ``--repeats`` plays, with the resolution the page settled at (it lowers its
resolution, to half at least, while frames take longer than 40 ms). Needs the viz-test extra and
chromium (see `sidestep.viz.headless`).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from playwright.sync_api import sync_playwright

from _common import machine_info
from sidestep import load_scenario, plan, write_results
from sidestep.viz import write_replay
from sidestep.viz.headless import launch

SCENARIOS = ("robots/panda-spheres", "paper/case1", "paper/sliding-two-holes")


def play(page: Any, seconds: float) -> tuple[float, float]:
    """(frames per second, resolution factor) of one play from the start."""
    api = "window.sidestepReplay"
    page.evaluate(f"{api}.setFrame(0)")
    before = page.evaluate(f"{api}.renderedFrames()")
    page.evaluate(f"{api}.play()")
    start = time.perf_counter()
    page.wait_for_timeout(seconds * 1000)
    drawn = page.evaluate(f"{api}.renderedFrames()") - before
    elapsed = time.perf_counter() - start
    return drawn / elapsed, page.evaluate(f"{api}.resolution()")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/replay_fps.md"))
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as out, sync_playwright() as playwright:
        browser = launch(playwright)
        for name in SCENARIOS:
            scenario = load_scenario(name)
            folder = write_results(scenario.problem, plan(scenario.problem), Path(out), False)
            path = write_replay(folder)
            page = browser.new_page(viewport={"width": 1280, "height": 760})
            page.goto(path.resolve().as_uri())
            page.wait_for_function("window.sidestepReplay && window.sidestepReplay.ready")
            software = page.evaluate("window.sidestepReplay.software")
            plays = [play(page, args.seconds) for _ in range(args.repeats)]
            fps = [p[0] for p in plays]
            rows.append(
                f"| {name} | {path.stat().st_size / 1e6:.2f} | {statistics.median(fps):.1f} | "
                f"{min(fps):.1f}-{max(fps):.1f} | {plays[-1][1]:.2f} | {software} |"
            )
            page.close()
        browser.close()
    load = os.getloadavg()
    lines = [
        "# Replay frame rate in a headless chromium",
        "",
        "`python benchmarks/replay_fps.py` (chromium with `--disable-gpu`: WebGL drawn on the CPU",
        "by SwiftShader). Load average (1 / 5 / 15 min) after the run "
        f"{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} on {os.cpu_count()} CPUs.",
        "",
        "| scenario | HTML (MB) | fps, median | fps, min-max | resolution | software WebGL |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        f"Machine: {machine_info()}",
        "",
    ]
    args.out.write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
