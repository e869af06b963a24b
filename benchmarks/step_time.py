"""Time one GP-WADV velocity step of a planar 7R arm with 1, 10 and 100 circular obstacles.

Usage: python benchmarks/step_time.py [--repeats 7] [--seed 0] [--obstacles 1 10 100]
       [--json benchmarks/results/step_time.json] [--spin SECONDS]

One step is `sidestep.control.methods.Controller.evaluate(q, xd_ee, spheres)` with the default
method (gp-wadv) for `planar([1.0] * 7)` and `AvoidanceParams(1.5, 1.0, 0.5)`. The same step is
also timed two levels down, to split the cost:

* "kernel call": `sidestep.control.law.joint_velocity` called from Python with the controller's
  own arrays, law parameters and state, exactly as `Controller.evaluate` calls it;
* "compiled": the same kernel called from a numba-compiled loop, i.e. without numba's dispatch
  (type checking and unboxing of the arguments, boxing of the results).

So evaluate - kernel call is the Python wrapper, kernel call - compiled is numba's dispatch, and
compiled is the work of the kernel itself.

The measured configuration: joint angles drawn uniformly in [-0.5, 0.5] rad, and obstacles whose
centres are a point drawn on the arm offset by 1.0-2.0 in a random direction (radius 0.3-0.8,
safety radius = radius + 0.5, full-priority radius = radius; an obstacle that a link penetrates is
drawn again, as the arm is never inside an obstacle). The obstacles are drawn one after
another from `numpy.random.default_rng(seed)`, so a smaller set is the start of a larger one.

Each timing loops over enough calls for at least 0.2 s, repeated ``--repeats`` times, and reports
the median and the spread (min-max) per call in microseconds. ``--spin`` keeps calling
`Controller.evaluate` on the last obstacle set afterwards, for a profiler to attach (e.g.
``perf record -p PID``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from numba import njit

from _common import (
    Runner,
    Timing,
    cpu_ticks,
    cpu_usage,
    git,
    load_average,
    loop_ns,
    machine_info,
    measure_in_turns,
)
from sidestep.arrays import FloatArray
from sidestep.control import law
from sidestep.control.law import joint_velocity, no_self_dampers
from sidestep.control.methods import AvoidanceParams, Controller, VelocityCommand
from sidestep.geometry.obstacles import Motion, Obstacles, Sphere, SphereArrays
from sidestep.robots.kinematics import joint_frames
from sidestep.robots.models import planar

LINK_LENGTHS = (1.0,) * 7
PARAMS = AvoidanceParams(safety_radius=1.5, full_priority_radius=1.0, escape_speed=0.5)
JOINT_SPREAD = 0.5  # rad: the measured q is uniform in [-JOINT_SPREAD, JOINT_SPREAD]
OFFSET_RANGE = (1.0, 2.0)  # distance of an obstacle's centre from its point on the arm
RADIUS_RANGE = (0.3, 0.8)
ZONE_MARGIN = 0.5  # safety radius = radius + ZONE_MARGIN
TIP_VELOCITY = (0.2, 0.0)  # commanded xd_ee, length/s
MIN_LOOP_NS = 200_000_000  # every timed loop runs at least 0.2 s


@dataclass(frozen=True)
class Row:
    """The results for one obstacle count.

    Attributes:
        obstacles: number of obstacles.
        n_active: (link, sphere) pairs inside their safety zone in the measured configuration.
        tip_in_zone: the tip is inside a safety zone (the tip-deviation branch runs).
        evaluate: `Controller.evaluate`.
        kernel_call: `joint_velocity` called from Python.
        compiled: `joint_velocity` called from a compiled loop.
    """

    obstacles: int
    n_active: int
    tip_in_zone: bool
    evaluate: Timing
    kernel_call: Timing
    compiled: Timing

    @property
    def on_cpu(self) -> float:
        """The lowest `Timing.on_cpu` of the three timings."""
        return min(t.on_cpu for t in (self.evaluate, self.kernel_call, self.compiled))

    def shares(self) -> dict[str, float]:
        """Fractions of the median evaluate time: Python wrapper, numba dispatch, kernel work."""
        total = self.evaluate.median_us
        return {
            "wrapper": (total - self.kernel_call.median_us) / total,
            "dispatch": (self.kernel_call.median_us - self.compiled.median_us) / total,
            "kernel": self.compiled.median_us / total,
        }

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: counts, the three timings and the shares."""
        return {
            "obstacles": self.obstacles,
            "n_active": self.n_active,
            "tip_in_zone": self.tip_in_zone,
            "evaluate": self.evaluate.to_dict(),
            "kernel_call": self.kernel_call.to_dict(),
            "compiled": self.compiled.to_dict(),
            "shares_of_evaluate": self.shares(),
        }


@dataclass(frozen=True, eq=False)
class Scene:
    """The measured configuration.

    Attributes:
        q: joint angles, shape (n,).
        xd_ee: commanded tip velocity, shape (2,).
        spheres: the obstacles in the order drawn; a count's set is the first that many.
    """

    q: FloatArray
    xd_ee: FloatArray
    spheres: tuple[Sphere, ...]

    def obstacles(self, count: int) -> SphereArrays:
        """The first ``count`` obstacles in the form the velocity law takes."""
        return Obstacles(self.spheres[:count]).at(0.0)


@dataclass(frozen=True)
class Report:
    """Everything a run measured, with what it ran on.

    Attributes:
        command: the command line.
        machine: `machine_info`.
        load_average: the 1-minute load average before and after the run.
        cpu_usage: `cpu_usage` of all CPUs over the run.
        code: `code_version`.
        setup: the controller, seed and configuration.
        first_call_ms: the process's first `Controller.evaluate`, ms.
        first_call_kind: "cache load" or "compile" (see `first_call`).
        rows: one per obstacle count.
    """

    command: str
    machine: dict[str, object]
    load_average: tuple[float | None, float | None]
    cpu_usage: dict[str, float]
    code: dict[str, object]
    setup: dict[str, object]
    first_call_ms: float
    first_call_kind: str
    rows: tuple[Row, ...]

    def to_dict(self) -> dict[str, object]:
        """JSON-ready."""
        return {
            "command": self.command,
            "machine": self.machine,
            "conditions": {
                "load_average_1min": list(self.load_average),
                "cpu_usage_during_run": self.cpu_usage,
            },
            "code": self.code,
            "setup": self.setup,
            "first_call": {"ms": self.first_call_ms, "kind": self.first_call_kind},
            "rows": [row.to_dict() for row in self.rows],
        }

    def format(self) -> str:
        """Machine line, first-call time and the table."""
        m = self.machine
        loads = ", ".join("-" if v is None else f"{v:.2f}" for v in self.load_average)
        usage = ", ".join(f"{k.removesuffix('_share')} {v:.0%}" for k, v in self.cpu_usage.items())
        return "\n".join(
            [
                f"{m['cpu_model'] or m['processor'] or m['machine']}, {m['cpu_count']} CPUs, "
                f"Python {m['python']}, NumPy {m['numpy']}, numba {m['numba']}, {m['date']}",
                f"load average (1 min) before, after: {loads}; all {m['cpu_count']} CPUs during "
                f"the run: {usage or 'unknown'}",
                f"first call (compile or cache load): {self.first_call_ms:.1f} ms "
                f"({self.first_call_kind})",
                format_table(self.rows),
            ]
        )


@njit
def _compiled_loop(
    chain: object,
    q: FloatArray,
    xd_ee: FloatArray,
    spheres: SphereArrays,
    params: object,
    law_state: FloatArray,
    calls: int,
) -> float:
    """Call `joint_velocity` ``calls`` times inside compiled code (no dispatch per call)."""
    total = 0.0
    bias = np.zeros(q.shape[0])
    waypoint = np.full(3, np.nan)
    self_dampers = (np.empty((0, q.shape[0])), np.empty(0))
    for _ in range(calls):
        out = joint_velocity(
            chain, q, xd_ee, spheres, params, law_state, bias, waypoint, self_dampers
        )
        total += out[0][0]
    return total


def make_controller() -> Controller:
    """The benchmarked controller: gp-wadv on a planar 7R arm with unit links."""
    return Controller(planar(list(LINK_LENGTHS)), PARAMS)


def random_configuration(rng: np.random.Generator, n_joints: int) -> FloatArray:
    """Joint angles uniform in [-JOINT_SPREAD, JOINT_SPREAD] rad, shape (n,)."""
    return rng.uniform(-JOINT_SPREAD, JOINT_SPREAD, n_joints)


def random_sphere(
    rng: np.random.Generator, controller: Controller, q: FloatArray, origins: FloatArray
) -> Sphere:
    """One static obstacle near the arm at ``q``, whose joint origins and tip are ``origins``.

    The centre is a uniform point on a uniformly chosen link (for this all-revolute arm link i
    runs from ``origins[i]`` to ``origins[i + 1]``), offset by OFFSET_RANGE in a uniform direction
    in the plane. A sphere that some link penetrates (the controller's link clearance < 0) is
    drawn again.
    """
    n_links = origins.shape[0] - 1
    while True:
        link = rng.integers(n_links)
        on_arm = origins[link] + rng.uniform() * (origins[link + 1] - origins[link])
        angle = rng.uniform(0.0, 2.0 * np.pi)
        offset = rng.uniform(*OFFSET_RANGE)
        radius = rng.uniform(*RADIUS_RANGE)
        center = on_arm + offset * np.array([np.cos(angle), np.sin(angle), 0.0])
        sphere = Sphere(Motion.static(center), radius, radius + ZONE_MARGIN, radius)
        still = np.zeros(controller.chain.task_dim)
        command = controller.evaluate(q, still, Obstacles((sphere,)).at(0.0))
        if command.link_clearance.min() > 0.0:
            return sphere


def make_scene(controller: Controller, seed: int, count: int) -> Scene:
    """The configuration for ``seed``: q first, then ``count`` obstacles one after another."""
    rng = np.random.default_rng(seed)
    q = random_configuration(rng, controller.chain.n_joints)
    origins, _ = joint_frames(controller.chain.arrays(), q)
    spheres = tuple(random_sphere(rng, controller, q, origins) for _ in range(count))
    controller.reset()
    return Scene(q, np.array(TIP_VELOCITY), spheres)


def first_call(controller: Controller) -> tuple[float, str]:
    """Time of the first `Controller.evaluate` in this process (q = 0, no obstacles), ms, and kind.

    Run before any other kernel. The kind is what numba reports for `joint_velocity`: "cache load"
    or "compile" ("already compiled" if a kernel call ran before).
    """
    compiled_before = bool(joint_velocity.signatures)
    n, m = controller.chain.n_joints, controller.chain.task_dim
    spheres = controller.spheres(np.empty((0, m + 1)))
    start = time.perf_counter_ns()
    controller.evaluate(np.zeros(n), np.array(TIP_VELOCITY), spheres)
    elapsed_ms = (time.perf_counter_ns() - start) / 1e6
    stats = joint_velocity.stats
    if compiled_before:
        kind = "already compiled"
    elif sum(stats.cache_hits.values()) > 0:
        kind = "cache load"
    else:
        kind = "compile"
    return elapsed_ms, kind


def evaluate_runner(
    controller: Controller, q: FloatArray, xd_ee: FloatArray, spheres: SphereArrays
) -> Runner:
    """Steps through `Controller.evaluate`."""
    evaluate = controller.evaluate

    def run(calls: int) -> None:
        for _ in range(calls):
            evaluate(q, xd_ee, spheres)

    return run


def kernel_runner(
    controller: Controller, q: FloatArray, xd_ee: FloatArray, spheres: SphereArrays
) -> Runner:
    """Steps through `joint_velocity` called from Python, with the arguments evaluate passes."""
    chain, params, axis = controller._arrays, controller._law, controller._law_state

    def run(calls: int) -> None:
        for _ in range(calls):
            joint_velocity(
                chain,
                q,
                xd_ee,
                spheres,
                params,
                axis,
                np.zeros(q.shape[0]),
                np.full(3, np.nan),
                no_self_dampers(q.shape[0]),
            )

    return run


def compiled_runner(
    controller: Controller, q: FloatArray, xd_ee: FloatArray, spheres: SphereArrays
) -> Runner:
    """Steps through `joint_velocity` called from a compiled loop."""
    chain, params, axis = controller._arrays, controller._law, controller._law_state

    def run(calls: int) -> None:
        _compiled_loop(chain, q, xd_ee, spheres, params, axis, calls)

    return run


def calibrate(run: Runner) -> int:
    """Number of calls that makes one loop take at least MIN_LOOP_NS.

    One untimed call first compiles whatever is still to compile (the compiled loop itself).
    """
    run(1)
    calls = 1
    while True:
        elapsed, _ = loop_ns(run, calls)
        if elapsed >= MIN_LOOP_NS:
            return calls
        calls = max(2 * calls, int(calls * 1.2 * MIN_LOOP_NS / max(elapsed, 1)))


def measure(runners: Sequence[Runner], repeats: int) -> list[Timing]:
    """Per-call times of each runner over ``repeats`` loops of at least MIN_LOOP_NS each, the
    runners taking turns within every repeat (`measure_in_turns`)."""
    return measure_in_turns(runners, [calibrate(run) for run in runners], repeats)


def measure_row(controller: Controller, scene: Scene, count: int, repeats: int) -> Row:
    """Time the three levels for the first ``count`` obstacles of ``scene``."""
    spheres = scene.obstacles(count)
    controller.reset()
    command: VelocityCommand = controller.evaluate(scene.q, scene.xd_ee, spheres)
    runners = [
        make_runner(controller, scene.q, scene.xd_ee, spheres)
        for make_runner in (evaluate_runner, kernel_runner, compiled_runner)
    ]
    return Row(count, command.n_active, command.tip_in_zone, *measure(runners, repeats))


def code_version() -> dict[str, object]:
    """Git commit and dirty flag of the checkout, and the SHA-256 of the kernel's source file."""
    status = git("status", "--porcelain")
    return {
        "commit": git("rev-parse", "HEAD"),
        "dirty": None if status is None else bool(status),
        "law_py_sha256": hashlib.sha256(Path(law.__file__).read_bytes()).hexdigest(),
    }


def _cell(t: Timing) -> str:
    return f"{t.median_us:8.1f} [{t.min_us:.1f}-{t.max_us:.1f}]"


def format_table(rows: Sequence[Row]) -> str:
    """A plain-text table: us/step, median [min-max], and the shares of the evaluate time."""
    header = (
        f"{'obstacles':>9} {'pairs':>5} {'tip':>3} | {'Controller.evaluate':>24} | "
        f"{'kernel call':>24} | {'compiled kernel':>24} | wrapper dispatch kernel | on CPU"
    )
    lines = [
        "us/step: median [min-max] over the repeats; on CPU: the lowest CPU/wall time of the three",
        header,
        "-" * len(header),
    ]
    for row in rows:
        s = row.shares()
        lines.append(
            f"{row.obstacles:>9} {row.n_active:>5} {'yes' if row.tip_in_zone else 'no':>3} | "
            f"{_cell(row.evaluate):>24} | {_cell(row.kernel_call):>24} | "
            f"{_cell(row.compiled):>24} | {s['wrapper']:7.0%} {s['dispatch']:8.0%} "
            f"{s['kernel']:6.0%} | {row.on_cpu:6.0%}"
        )
    return "\n".join(lines)


def spin(controller: Controller, scene: Scene, count: int, seconds: float) -> None:
    """Call `Controller.evaluate` on ``count`` obstacles for ``seconds`` (for a profiler)."""
    print(f"spinning Controller.evaluate for {seconds:g} s in PID {os.getpid()}", flush=True)
    run = evaluate_runner(controller, scene.q, scene.xd_ee, scene.obstacles(count))
    deadline = time.perf_counter() + seconds
    while time.perf_counter() < deadline:
        run(1000)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed loops per value (7)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the configuration (0)")
    parser.add_argument(
        "--obstacles", type=int, nargs="+", default=[1, 10, 100], help="obstacle counts"
    )
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    parser.add_argument(
        "--spin", type=float, default=0.0, help="then run evaluate this long (s), for profiling"
    )
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be at least 1")
    if min(args.obstacles) < 0:
        parser.error("--obstacles must be counts >= 0")
    return args


def run(args: argparse.Namespace) -> tuple[Report, Controller, Scene]:
    """Measure every obstacle count; also returns the controller and scene it used."""
    machine = machine_info()
    load_before, ticks_before = load_average(), cpu_ticks()
    controller = make_controller()
    first_ms, first_kind = first_call(controller)
    scene = make_scene(controller, args.seed, max(args.obstacles))
    rows = tuple(measure_row(controller, scene, n, args.repeats) for n in args.obstacles)
    report = Report(
        command=" ".join(["python", *sys.argv]),
        machine=machine,
        load_average=(load_before, load_average()),
        cpu_usage=cpu_usage(ticks_before, cpu_ticks()),
        code=code_version(),
        setup={
            "chain": controller.chain.name,
            "method": controller.method.name,
            "params": asdict(PARAMS),
            "seed": args.seed,
            "q": scene.q.tolist(),
            "xd_ee": scene.xd_ee.tolist(),
            "repeats": args.repeats,
            "min_loop_s": MIN_LOOP_NS / 1e9,
        },
        first_call_ms=first_ms,
        first_call_kind=first_kind,
        rows=rows,
    )
    return report, controller, scene


def main(argv: Sequence[str] | None = None) -> None:
    """Measure, print the report, optionally write the JSON, then optionally spin."""
    args = parse_args(argv)
    report, controller, scene = run(args)
    print(report.format())
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report.to_dict(), indent=2) + "\n", encoding="utf-8")
    if args.spin > 0:
        spin(controller, scene, args.obstacles[-1], args.spin)


if __name__ == "__main__":
    main()
