"""The HTML replay in a real headless browser (Debian's chromium, driven by playwright).

Skipped, with the reason, where playwright (the ``viz-test`` extra) or chromium is missing;
`.ci/run` installs both. Screenshots go to ``$SIDESTEP_SCREENSHOTS`` when it is set.
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sidestep.outputs import write_results
from sidestep.planning.planner import plan
from sidestep.planning.sweep import capsule_segments
from sidestep.robots.chain import PRISMATIC
from sidestep.scenario import load_scenario
from sidestep.viz import write_replay
from sidestep.viz.headless import chromium_path, launch

sync_api = pytest.importorskip("playwright.sync_api", reason="needs the viz-test extra")
if chromium_path() is None:
    pytest.skip("no chromium (apt-get install chromium)", allow_module_level=True)
VIEWPORT = {"width": 1280, "height": 760}


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with sync_api.sync_playwright() as playwright:
        launched = launch(playwright)
        yield launched
        launched.close()


@pytest.fixture(
    scope="module",
    params=["paper/case1", "robots/panda-spheres", "paper/dynamic", "paper/sliding-two-holes"],
)
def replay(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> tuple:
    """(replay file, problem, trajectory) of a planar arm, the Panda, a moving obstacle and the
    sliding arm (a rail, rings of spheres)."""
    scenario = load_scenario(request.param)
    trajectory = plan(scenario.problem)
    out = tmp_path_factory.mktemp("browser")
    folder = write_results(scenario.problem, trajectory, out, figures=False)
    return write_replay(folder), scenario.problem, trajectory


@pytest.fixture
def page(browser: Any, replay: tuple) -> Iterator[tuple[Any, list[str]]]:
    """The replay opened in a fresh page, with the console's errors collected."""
    page = browser.new_page(viewport=VIEWPORT)
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(replay[0].resolve().as_uri())
    page.wait_for_function("window.sidestepReplay && window.sidestepReplay.ready", timeout=30_000)
    yield page, errors
    page.close()


def _screenshot(page: Any, name: str) -> np.ndarray:
    """The 3-D view's pixels, shape (h, w, 3); saved under $SIDESTEP_SCREENSHOTS if set."""
    from PIL import Image

    png = page.locator("#view canvas").screenshot()
    folder = os.environ.get("SIDESTEP_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        (Path(folder) / name).write_bytes(png)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def test_no_console_errors_and_every_object_drawn(page: tuple, replay: tuple) -> None:
    browser_page, errors = page
    _, problem, _ = replay
    counts = browser_page.evaluate("window.sidestepReplay.counts()")
    assert counts["capsule"] == len(problem.chain.collision.radii)
    assert counts.get("obstacle", 0) == len(problem.obstacles)
    assert counts.get("rail", 0) == int(problem.chain.joint_types[0] == PRISMATIC)
    browser_page.evaluate("window.sidestepReplay.setFrame(window.sidestepReplay.frames - 1)")
    assert errors == []


def test_slider_end_is_the_last_configuration(page: tuple, replay: tuple) -> None:
    browser_page, errors = page
    _, problem, trajectory = replay
    browser_page.fill("#slider", str(browser_page.evaluate("window.sidestepReplay.frames") - 1))
    state = browser_page.evaluate("window.sidestepReplay.state()")
    starts, ends = capsule_segments(problem.chain, trajectory.q[-1])
    scale = problem.chain.reach
    drawn = np.array(state["capsules"])  # (k, 2, 3), read back from the drawn meshes
    np.testing.assert_allclose(drawn[:, 0], starts, atol=1e-6 * scale)
    np.testing.assert_allclose(drawn[:, 1], ends, atol=1e-6 * scale)
    tip = np.zeros(3)
    tip[problem.chain.position_rows] = trajectory.tip[-1]
    np.testing.assert_allclose(state["tip"], tip, atol=1e-6 * scale)
    assert state["t"] == pytest.approx(trajectory.t[-1], rel=1e-6)
    assert errors == []


def test_screenshots_differ_where_the_arm_is(page: tuple, replay: tuple) -> None:
    browser_page, errors = page
    path, problem, trajectory = replay
    api = "window.sidestepReplay"
    frames = browser_page.evaluate(f"{api}.frames")
    # the boxes on screen of the drawn arm at the start and at the end, and of the tip's path
    boxes = [browser_page.evaluate(f"{api}.armBox({f})") for f in (0, frames - 1)]
    tips = np.zeros((len(trajectory.t), 3))
    tips[:, problem.chain.position_rows] = trajectory.tip
    pixels = np.array(browser_page.evaluate(f"{api}.project({tips.tolist()})"))
    boxes.append([*pixels.min(axis=0), *pixels.max(axis=0)])
    browser_page.evaluate(f"{api}.setFrame(0)")
    first = _screenshot(browser_page, f"{path.parent.name}-start.png")
    browser_page.evaluate(f"{api}.setFrame(frames - 1)".replace("frames", str(frames)))
    last = _screenshot(browser_page, f"{path.parent.name}-end.png")
    changed = np.abs(first - last).sum(axis=2) > 30
    inside = np.zeros_like(changed)
    pad = 4
    for box in boxes:
        x0, y0, x1, y1 = (int(v) for v in np.round(box))
        inside[max(y0 - pad, 0) : y1 + pad, max(x0 - pad, 0) : x1 + pad] = True
    x0, y0, x1, y1 = (int(v) for v in np.round(boxes[1]))  # the arm at the end
    assert changed[y0 : y1 + 1, x0 : x1 + 1].mean() > 0.02  # the arm moved on screen
    if not problem.obstacles.moving:  # else the spheres moved too
        assert changed[~inside].mean() < 1e-3  # and nothing else did
    assert errors == []


def test_play_advances_in_time(page: tuple) -> None:
    browser_page, errors = page
    api = "window.sidestepReplay"
    browser_page.select_option("#speed", "10")
    browser_page.click("#play")
    browser_page.wait_for_function(f"{api}.state().frame > 0", timeout=10_000)
    before = browser_page.evaluate(f"{api}.renderedFrames()")
    browser_page.wait_for_timeout(500)
    assert browser_page.evaluate(f"{api}.renderedFrames()") > before
    browser_page.click("#play")  # pause
    assert errors == []


def test_zone_toggles_hide_the_zones(page: tuple, replay: tuple) -> None:
    browser_page, errors = page
    _, problem, _ = replay
    visible = """() => { let n = 0; window.sidestepReplay.zones().forEach(z => { n += z.visible; });
        return n; }"""
    zones = sum(
        (s.safety_radius > 0) + (s.full_priority_radius > 0) for s in problem.obstacles.spheres
    )
    # shown at first unless there are many spheres (more than 8: the rings of a hole)
    assert browser_page.evaluate(visible) == (zones if len(problem.obstacles) <= 8 else 0)
    browser_page.check("#show-safety")
    browser_page.check("#show-full")
    assert browser_page.evaluate(visible) == zones
    browser_page.uncheck("#show-safety")
    browser_page.uncheck("#show-full")
    assert browser_page.evaluate(visible) == 0
    assert errors == []


def test_comparison_overlays_every_method(browser: Any, tmp_path: Path) -> None:
    """Two methods of paper/dynamic in one page: both arms drawn, each at its own last pose at
    the end (pinv collides early and stays where it stopped)."""
    problem = load_scenario("paper/dynamic").problem
    plans = {method: plan(problem, method) for method in ("gp-wadv", "pinv")}
    folders = [write_results(problem, t, tmp_path / m, figures=False) for m, t in plans.items()]
    page = browser.new_page(viewport=VIEWPORT)
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(write_replay(folders, tmp_path / "compare.html").resolve().as_uri())
    page.wait_for_function("window.sidestepReplay && window.sidestepReplay.ready")
    assert page.evaluate("window.sidestepReplay.methods") == list(plans)
    counts = page.evaluate("window.sidestepReplay.counts()")
    assert counts["capsule"] == 2 * len(problem.chain.collision.radii)
    assert counts["obstacle"] == len(problem.obstacles)
    page.evaluate("window.sidestepReplay.setTime(1e9)")
    for state, trajectory in zip(
        page.evaluate("window.sidestepReplay.states()"), plans.values(), strict=True
    ):
        starts, ends = capsule_segments(problem.chain, trajectory.q[-1])
        drawn = np.array(state["capsules"])
        np.testing.assert_allclose(drawn[:, 0], starts, atol=1e-6)
        np.testing.assert_allclose(drawn[:, 1], ends, atol=1e-6)
        assert state["t"] == pytest.approx(trajectory.t[-1], rel=1e-6)
    page.close()
    assert errors == []
