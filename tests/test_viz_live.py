"""The live view (`sidestep.viz.live.LiveView`): its scene, its rate, and its page in a real
headless browser against its local server. Skipped without viser or chromium (see
tests/test_viz_browser.py)."""

from __future__ import annotations

import io
import os
import socket
import statistics
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from sidestep.geometry.obstacles import SphereArrays
from sidestep.planning.sweep import capsule_segments
from sidestep.robots import panda
from sidestep.viz.headless import chromium_path, launch

pytest.importorskip("viser", reason="needs the live extra")
from sidestep.viz.live import LiveView

Q0 = np.zeros(7)
Q1 = np.array([0.8, 0.5, 0.0, -1.5, 0.0, 1.8, 0.7])


def _spheres(*centres: tuple[float, float, float]) -> SphereArrays:
    s = len(centres)
    return SphereArrays(
        np.array(centres, dtype=float),
        np.zeros((s, 3)),
        np.full(s, 0.05),
        np.full(s, 0.15),
        np.full(s, 0.08),
    )


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _pushed(view: LiveView, after: int, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while view.pushes <= after:
        assert time.monotonic() < deadline, "the view never sent the update"
        time.sleep(0.01)


@pytest.fixture(scope="module")
def view() -> Iterator[LiveView]:
    with LiveView(panda(), port=_free_port()) as live:
        yield live


def test_scene_is_the_arm_and_spheres(view: LiveView) -> None:
    before = view.pushes
    view.update(Q1, _spheres((0.5, 0.0, 0.5), (0.3, 0.3, 0.6)))
    _pushed(view, before)
    starts, ends = capsule_segments(view.chain, Q1)
    nodes = view.nodes
    np.testing.assert_allclose(
        nodes["cylinders"].batched_positions, 0.5 * (starts + ends), atol=1e-6
    )
    np.testing.assert_allclose(
        nodes["ends"].batched_positions, np.vstack([starts, ends]), atol=1e-6
    )
    # each cylinder's axis (the turned +z) along its capsule
    for wxyz, start, end in zip(nodes["cylinders"].batched_wxyzs, starts, ends, strict=True):
        w, x, y, z = wxyz
        axis = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
        length = np.linalg.norm(end - start)
        if length > 1e-9:
            np.testing.assert_allclose(axis, (end - start) / length, atol=1e-5)
    for key in ("body", "safety", "full"):
        assert nodes[key].batched_positions.shape == (2, 3)
    before = view.pushes
    view.update(Q1, _spheres((0.5, 0.0, 0.5)))  # one sphere fewer
    _pushed(view, before)
    assert view.nodes["body"].batched_positions.shape == (1, 3)


def test_update_is_cheap_and_sends_at_the_rate(view: LiveView) -> None:
    spheres = _spheres((0.5, 0.0, 0.5))
    costs = []
    for k in range(2000):
        start = time.perf_counter()
        view.update(Q0 + 1e-4 * k, spheres)
        costs.append(time.perf_counter() - start)
    assert statistics.median(costs) < 500e-6  # s: the control loop is not slowed
    before, start = view.pushes, time.monotonic()
    while time.monotonic() - start < 1.5:
        view.update(Q0 + 0.2 * np.sin(time.monotonic()), spheres)
        time.sleep(0.004)
    rate = (view.pushes - before) / (time.monotonic() - start)
    print(f"live view: {rate:.1f} pushes/s, update {statistics.median(costs) * 1e6:.1f} us")
    assert 10.0 <= rate <= 31.0  # at most `rate` (30 Hz); near it on an idle machine


@pytest.mark.skipif(chromium_path() is None, reason="no chromium (apt-get install chromium)")
def test_page_shows_the_arm_move(view: LiveView) -> None:
    from PIL import Image
    from playwright.sync_api import sync_playwright

    view.update(Q0, _spheres((0.5, 0.0, 0.5)))
    with sync_playwright() as playwright:
        browser = launch(playwright)
        page = browser.new_page(viewport={"width": 900, "height": 700})
        errors: list[str] = []
        connected: list[str] = []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("console", lambda m: connected.append(m.text) if "Connected" in m.text else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(view.url)
        page.wait_for_selector("canvas", timeout=60_000)
        deadline = time.monotonic() + 60
        # the page logs its connection before the server has registered the client: wait for both
        while (not connected or not view.server.get_clients()) and time.monotonic() < deadline:
            page.wait_for_timeout(200)
        assert connected and len(view.server.get_clients()) >= 1
        page.wait_for_timeout(2000)
        shots = []
        for name, q in (("live-start.png", Q0), ("live-moved.png", Q1)):
            before = view.pushes
            view.update(q, _spheres((0.5, 0.0, 0.5)))
            _pushed(view, before)
            page.wait_for_timeout(2000)
            png = page.locator("canvas").first.screenshot(timeout=90_000)
            if os.environ.get("SIDESTEP_SCREENSHOTS"):
                Path(os.environ["SIDESTEP_SCREENSHOTS"], name).write_bytes(png)
            shots.append(np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int))
        browser.close()
    changed = np.abs(shots[0] - shots[1]).sum(axis=2) > 30
    assert changed.mean() > 0.002  # the arm moved on screen
    assert errors == []
