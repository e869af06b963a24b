"""What numba's dispatch costs per call of the velocity-law kernel from Python.

Usage: python benchmarks/dispatch.py [--runs 7] [--out benchmarks/results/dispatch.md]
       [--json benchmarks/results/dispatch.json]

The scene is benchmarks/peer_step.py's: the Panda, 10 spheres, ``Controller(panda(),
AvoidanceParams(0.2, 0.1, 0.1), "gp-wadv", period=0.01)``. The arguments are the ones
`Controller.evaluate` hands the kernel (``joint_velocity_from_tuples``), caught on one call. Timed,
per call:

* ``evaluate``: `Controller.evaluate` (input checks, the kernel, the `VelocityCommand`);
* ``kernel from Python``: ``joint_velocity_from_tuples(*arguments)`` called from Python;
* ``kernel in a compiled loop``: the same call made from a numba-compiled loop (no dispatch);
* ``trivial, same arguments``: a compiled function that takes the same arguments and returns
  nine values of the kernel's result types (three of its input arrays, six scalars), doing
  nothing else: numba's dispatch alone (typing and unboxing the arguments, boxing the results);
* ``trivial, the tuples named``: the same with the chain, spheres and law parameters as the
  named tuples they are outside the kernel (`ChainArrays`, `SphereArrays`, `LawParams`), which
  is why the controller passes plain ones;
* ``trivial, no arguments``: a compiled function of no arguments returning None (the floor of
  a call into compiled code).

"kernel from Python" - "kernel in a compiled loop" is the dispatch as the kernel pays it. Each
quantity is timed in loops of at least ``--run-seconds`` (0.2 s), the quantities taking turns in
every run, ``--runs`` runs; the table gives the median and the spread (min-max) in microseconds.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

import sidestep
from _common import generated_by, machine_info, report
from peer_step import CENTERS, PARAMS, PERIOD, Q_READY, SPHERE_RADIUS, XD
from sidestep.control import methods as methods_module
from sidestep.control.law import joint_velocity_from_tuples

Runner = Callable[[int], object]


def controller_and_arguments() -> tuple[sidestep.Controller, Any, tuple[Any, ...]]:
    """The controller, its spheres, and the arguments its `evaluate` passes the kernel."""
    controller = sidestep.Controller(sidestep.robots.panda(), PARAMS, "gp-wadv", period=PERIOD)
    rows = np.column_stack([CENTERS, np.full(len(CENTERS), SPHERE_RADIUS)])
    spheres = controller.spheres(rows)
    caught: list[tuple[Any, ...]] = []

    def catch(*arguments: Any) -> Any:
        caught.append(arguments)
        return joint_velocity_from_tuples(*arguments)

    methods_module.joint_velocity_from_tuples = catch  # type: ignore[assignment]
    try:
        controller.evaluate(Q_READY, XD, spheres)
    finally:
        methods_module.joint_velocity_from_tuples = joint_velocity_from_tuples
    controller.reset()
    return controller, spheres, caught[0]


def leaves(value: Any) -> tuple[int, int]:
    """Arrays and scalars in ``value``, through nested tuples."""
    if isinstance(value, tuple):
        counts = [leaves(item) for item in value]
        return sum(c[0] for c in counts), sum(c[1] for c in counts)
    return (1, 0) if isinstance(value, np.ndarray) else (0, 1)


@njit
def trivial(chain, q, xd_ee, spheres, params, law_state, bias, waypoint, self_dampers):  # type: ignore[no-untyped-def]
    """Nine results of the kernel's types (arrays float, float, int; six scalars), no work."""
    return q, xd_ee, chain[0], 0.0, 0, False, 1.0, -1, 0


@njit
def nothing() -> None:
    return None


@njit
def kernel_loop(calls, chain, q, xd_ee, spheres, params, law_state, bias, waypoint, self_dampers):  # type: ignore[no-untyped-def]
    total = 0.0
    for _ in range(calls):
        out = joint_velocity_from_tuples(
            chain, q, xd_ee, spheres, params, law_state, bias, waypoint, self_dampers
        )
        total += out[0][0]
    return total


def runners(
    controller: sidestep.Controller, spheres: Any, arguments: tuple[Any, ...]
) -> dict[str, Runner]:
    def evaluate(calls: int) -> None:
        for _ in range(calls):
            controller.evaluate(Q_READY, XD, spheres)

    def kernel(calls: int) -> None:
        for _ in range(calls):
            joint_velocity_from_tuples(*arguments)

    def compiled(calls: int) -> None:
        kernel_loop(calls, *arguments)

    def same_arguments(calls: int) -> None:
        for _ in range(calls):
            trivial(*arguments)

    named = (controller._arrays, arguments[1], arguments[2], spheres, controller._law)
    rest = arguments[5:]

    def named_tuples(calls: int) -> None:
        for _ in range(calls):
            trivial(*named, *rest)

    def no_arguments(calls: int) -> None:
        for _ in range(calls):
            nothing()

    return {
        "evaluate": evaluate,
        "kernel from Python": kernel,
        "kernel in a compiled loop": compiled,
        "trivial, same arguments": same_arguments,
        "trivial, the tuples named": named_tuples,
        "trivial, no arguments": no_arguments,
    }


def calls_for(run: Runner, seconds: float) -> int:
    """Calls that take at least ``seconds``."""
    calls = 1
    while True:
        start = time.perf_counter()
        run(calls)
        if time.perf_counter() - start >= seconds:
            return calls
        calls *= 2


def measure(
    table: dict[str, Runner], runs: int, seconds: float
) -> dict[str, dict[str, list[float]]]:
    """Microseconds per call of every runner, wall and this thread's CPU time, one value per
    run, the runners taking turns."""
    for run in table.values():
        run(10)  # compile, warm the caches
    calls = {name: calls_for(run, seconds) for name, run in table.items()}
    out: dict[str, dict[str, list[float]]] = {name: {"wall": [], "cpu": []} for name in table}
    for _ in range(runs):
        for name, run in table.items():
            wall, cpu = time.perf_counter(), time.thread_time()
            run(calls[name])
            out[name]["cpu"].append((time.thread_time() - cpu) / calls[name] * 1e6)
            out[name]["wall"].append((time.perf_counter() - wall) / calls[name] * 1e6)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--run-seconds", type=float, default=0.2)
    parser.add_argument("--out", type=Path, default=None, help="write the Markdown here too")
    parser.add_argument("--json", type=Path, default=None, help="write the raw times here")
    args = parser.parse_args()
    controller, spheres, arguments = controller_and_arguments()
    arrays, scalars = leaves(arguments)
    load_before = os.getloadavg()[0]
    times = measure(runners(controller, spheres, arguments), args.runs, args.run_seconds)
    load_after = os.getloadavg()[0]
    medians = {name: statistics.median(v["cpu"]) for name, v in times.items()}
    walls = {name: statistics.median(v["wall"]) for name, v in times.items()}
    dispatch = medians["kernel from Python"] - medians["kernel in a compiled loop"]
    info = machine_info()
    lines = [
        "# numba's dispatch of the velocity-law kernel",
        "",
        generated_by("dispatch.py", info)
        + f" Load average {load_before:.2f} before, {load_after:.2f} after: "
        "other processes shared the CPUs, so the figures are this thread's CPU time per call "
        "(`time.thread_time`), which waiting for a CPU does not inflate; the wall time beside.",
        "",
        f"Panda, 10 spheres, gp-wadv. The kernel takes {len(arguments)} arguments holding "
        f"{arrays} arrays and {scalars} scalars (the chain, spheres and law parameters as plain "
        "tuples) and returns 9 values.",
        "",
        f"| per call (median of {args.runs} runs) | CPU µs | min-max | wall µs |",
        "|---|---|---|---|",
        *(
            f"| {name} | {medians[name]:.2f} | {min(v['cpu']):.2f}-{max(v['cpu']):.2f} | "
            f"{walls[name]:.2f} |"
            for name, v in times.items()
        ),
        "",
        f"Dispatch as the kernel pays it (kernel from Python - in a compiled loop): "
        f"{dispatch:.1f} µs; a compiled function taking the same arguments and doing nothing: "
        f"{medians['trivial, same arguments']:.1f} µs.",
    ]
    text = "\n".join(lines)
    report(text, args.out)
    if args.json is not None:
        record = {
            "machine": info,
            "load_average": [load_before, load_after],
            "arguments": len(arguments),
            "arrays": arrays,
            "scalars": scalars,
            "runs_us": times,
        }
        args.json.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
