"""The kernels' first compile: a one-line notice while it runs, and `warm_up`, which does it up
front (``sidestep warmup``).

numba compiles a kernel for each new combination of argument types at its first call and keeps
the machine code in its cache (``__pycache__`` beside the sources, or ``NUMBA_CACHE_DIR``), from
which a later process loads it in about a second. A cold cache is detected by what numba does,
not guessed: it broadcasts its ``numba:compile`` event only when it compiles, never when it
loads a kernel from the cache (`numba.core.event`), so `compile_notice` speaks exactly when a
compile starts, and `warm_up` counts what it compiled.
"""

from __future__ import annotations

import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from numba.core import event

#: What the first compile costs: ``sidestep run paper/case1`` on an empty cache compiles for
#: about this long on a 2-core machine (`benchmarks/results/compile_time.md`), s.
COMPILE_SECONDS = 60

NOTICE = (
    f"sidestep: compiling sidestep's kernels (up to about {COMPILE_SECONDS} s, once per "
    "machine; `sidestep warmup` does it up front)..."
)

#: Methods `warm_up` plans every built-in scenario with, besides the scenario's own: every
#: method of the velocity-law kernel, and the whole-path planner (``global``, ``sidestep bench
#: --feasibility``) and its fallback.
WARMUP_METHODS = ("gp-wadv", "paper-literal", "pinv", "mk85", "gp-gradient", "gp-wadv+global")

#: The built-in scenarios `warm_up` also plans with the global planner and writes with figures:
#: a planar and a 3-D arm, static and moving spheres, a position and a full-pose path.
WARMUP_FULL = (
    "paper/case1",
    "paper/dynamic",
    "robots/panda-spheres",
    "robots/panda-moving-sphere",
    "robots/panda-rail-pose",
)


class _Compiles(event.Listener):  # type: ignore[misc]
    """Counts the compiles of sidestep's own kernels; calls ``first`` when the first starts."""

    def __init__(self, first: Callable[[], None] | None = None) -> None:
        self.first = first
        self.count = 0

    def on_start(self, ev: event.Event) -> None:
        if not ev.data["dispatcher"].py_func.__module__.startswith("sidestep."):
            return
        if self.count == 0 and self.first is not None:
            self.first()
        self.count += 1

    def on_end(self, ev: event.Event) -> None:
        pass


@contextmanager
def compile_notice(stream: TextIO | None = None) -> Iterator[None]:
    """Within the block, print `NOTICE` on ``stream`` (default stderr) once, when numba starts
    compiling one of sidestep's kernels (a cold cache); with a warm cache, nothing."""

    def notice() -> None:
        out = sys.stderr if stream is None else stream
        print(NOTICE, file=out, flush=True)

    with event.install_listener("numba:compile", _Compiles(notice)):
        yield


@dataclass(frozen=True)
class WarmupReport:
    """What `warm_up` did.

    Attributes:
        seconds: wall time, s.
        compiled: kernel compiles (one per kernel and signature, nested ones included); 0: the
            cache already held everything.
        plans: plans made.
    """

    seconds: float
    compiled: int
    plans: int


def warm_up(progress: Callable[[str], None] | None = None) -> WarmupReport:
    """Compile (or load) every kernel a ``sidestep run`` or ``sidestep bench`` of the built-in
    paper, robot and robustness scenarios needs, so that none of them compiles later.

    Plans every built-in scenario with each of `WARMUP_METHODS` (the compiled loop and the
    step-by-step one, every kernel the planner and its checks call from Python), writes each
    result without figures, and the scenarios of `WARMUP_FULL` also with the global planner and
    with their figures and replay (which call the kinematics from Python), all into a temporary
    folder.

    Args:
        progress: called with each scenario's name before it is planned.
    """
    from sidestep.outputs import write_results
    from sidestep.planning.planner import plan
    from sidestep.scenario import builtin_scenarios, load_scenario

    counter = _Compiles()
    started = time.perf_counter()
    plans = 0
    with (
        event.install_listener("numba:compile", counter),
        tempfile.TemporaryDirectory(prefix="sidestep-warmup-") as folder,
    ):
        for name in builtin_scenarios():
            if progress is not None:
                progress(name)
            scenario = load_scenario(name)
            full = name in WARMUP_FULL
            methods = dict.fromkeys(
                [*([scenario.method] if scenario.method else []), *WARMUP_METHODS]
                + (["global"] if full else [])
            )
            for k, method in enumerate(methods):
                trajectory = plan(scenario.problem, method)
                plans += 1
                if k == 0:
                    write_results(scenario.problem, trajectory, Path(folder), full, replay=full)
    return WarmupReport(time.perf_counter() - started, counter.count, plans)
