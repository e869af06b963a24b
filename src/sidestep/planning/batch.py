"""Many plans at once on a local process pool (batch studies, `sidestep run --jobs N`)."""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor

from sidestep.control.methods import DEFAULT_METHOD
from sidestep.planning.planner import plan
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory

#: Linux's prctl option that signals a process when its parent dies (<linux/prctl.h>).
_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    """A worker's initializer on Linux: be killed when the process that forked it dies (even by
    kill -9), so a killed ``sidestep run -j N`` or ``bench -j N`` leaves no worker behind."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
        return  # not Linux after all: the pool still works, as it did before
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` planning processes.

    Forked on Linux: the workers share the loaded kernels (a spawned worker pays the import and
    the cache load again, about 2 s, more than most plans), and the kernels start no threads, so
    forking is safe; each worker is killed if this process dies (`_die_with_parent`). Spawned
    where fork is unavailable or unsafe (macOS, Windows).
    """
    if sys.platform != "linux":
        return ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn")
        )
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("fork"),
        initializer=_die_with_parent,
        initargs=(os.getpid(),),
    )


def _plan_one(task: tuple[int, Problem, str]) -> tuple[int, Trajectory]:
    index, problem, method = task
    return index, plan(problem, method)


def plan_many(
    problems: Sequence[Problem], methods: Sequence[str] | str = DEFAULT_METHOD, jobs: int = 1
) -> Iterator[tuple[int, Trajectory]]:
    """Plan every problem, yielding ``(index, trajectory)`` in the problems' order.

    With ``jobs`` > 1 the first plan runs here, then the others in that many worker processes
    (forked on Linux, so they share the kernels the first plan compiled or loaded; spawned
    elsewhere, where they load them from the cache it filled): on a cold cache the kernels are
    compiled once, not once per worker. With 1 every plan runs here. A failed plan is a
    trajectory status like any other; an exception in a worker (a bug) is raised here.

    Args:
        problems: what to plan.
        methods: one method for all, or one per problem.
        jobs: worker processes (1: plan in this process).
    """
    if isinstance(methods, str):
        methods = [methods] * len(problems)
    if len(methods) != len(problems):
        raise ValueError("give one method, or one per problem")
    if jobs < 1:
        raise ValueError("jobs must be >= 1")
    tasks = [
        (k, problem, method)
        for k, (problem, method) in enumerate(zip(problems, methods, strict=True))
    ]
    if jobs == 1 or len(tasks) <= 1:
        for task in tasks:
            yield _plan_one(task)
        return
    yield _plan_one(tasks[0])
    rest = tasks[1:]
    with process_pool(min(jobs, len(rest))) as pool:
        chunk = max(1, len(rest) // (8 * jobs))
        yield from pool.map(_plan_one, rest, chunksize=chunk)
