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

#: What ``sidestep run paper/case1`` on an empty cache compiles for, and what ``sidestep warmup``
#: does, on a 2-core machine, s of CPU (`benchmarks/results/compile_time.md`).
RUN_COMPILE_SECONDS = 60
WARMUP_COMPILE_SECONDS = 120


def notice(seconds: int) -> str:
    """The line `compile_notice` prints, for a compile of about ``seconds``."""
    return (
        f"sidestep: compiling sidestep's kernels (about {seconds} s, once per machine; "
        "`sidestep warmup` compiles them all)..."
    )


#: The notice of a run (`compile_notice`'s default).
NOTICE = notice(RUN_COMPILE_SECONDS)

#: Methods `warm_up` plans every built-in position-path scenario with, besides the scenario's own:
#: those ``sidestep bench`` compares by default (the methods of the velocity-law kernel), and
#: gp-wadv with the global planner's fallback.
WARMUP_METHODS = ("gp-wadv", "paper-literal", "pinv", "mk85", "gp-gradient", "gp-wadv+global")

#: The built-in scenarios `warm_up` also plans with the whole-path planner (``global``, as
#: ``sidestep bench --feasibility`` does): a planar and a 3-D arm with a moving sphere, and the
#: full-pose path.
WARMUP_GLOBAL = ("paper/dynamic", "robots/panda-moving-sphere", "robots/panda-rail-pose")

#: The built-in scenarios whose results `warm_up` writes with their figures and replay (which
#: call the kinematics from Python): a planar and a 3-D arm with a moving sphere.
WARMUP_FIGURES = ("paper/dynamic", "robots/panda-moving-sphere")


class _Compiles(event.Listener):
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
def compile_notice(message: str = NOTICE, stream: TextIO | None = None) -> Iterator[None]:
    """Within the block, print ``message`` on ``stream`` (default stderr) once, when numba starts
    compiling one of sidestep's kernels (a cold cache); with a warm cache, nothing."""

    def speak() -> None:
        print(message, file=sys.stderr if stream is None else stream, flush=True)

    with event.install_listener("numba:compile", _Compiles(speak)):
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


def warm_up() -> WarmupReport:
    """Compile (or load) every kernel a ``sidestep run`` or ``sidestep bench`` of the built-in
    paper, robot and robustness scenarios needs, so that none of them compiles later.

    Plans every built-in scenario with each of `WARMUP_METHODS` (a full-pose one with its own
    method only: every method runs it in the same compiled loop), writes each result without
    figures (those of `WARMUP_FIGURES` with them and with the replay), and plans those of
    `WARMUP_GLOBAL` also with the global planner, all into a temporary folder.
    """
    from sidestep.control.methods import DEFAULT_METHOD
    from sidestep.outputs import write_results
    from sidestep.planning.planner import plan
    from sidestep.planning.shape_support import takes_shapes
    from sidestep.scenario import builtin_scenarios, load_scenario

    counter = _Compiles()
    started = time.perf_counter()
    plans = 0
    with (
        event.install_listener("numba:compile", counter),
        tempfile.TemporaryDirectory(prefix="sidestep-warmup-") as folder,
    ):
        for name in builtin_scenarios():
            scenario = load_scenario(name)
            figures = name in WARMUP_FIGURES
            methods = [scenario.method or DEFAULT_METHOD]
            if not scenario.problem.path.has_orientation:
                methods += WARMUP_METHODS
            if name in WARMUP_GLOBAL:
                methods.append("global")
            obstacles = scenario.problem.obstacles
            if obstacles.shapes or obstacles.clouds:  # the kernel's methods only
                methods = [m for m in methods if takes_shapes(m)]
            for k, method in enumerate(dict.fromkeys(methods)):
                trajectory = plan(scenario.problem, method)
                plans += 1
                if k == 0:
                    write_results(
                        scenario.problem, trajectory, Path(folder), figures, replay=figures
                    )
    return WarmupReport(time.perf_counter() - started, counter.count, plans)
