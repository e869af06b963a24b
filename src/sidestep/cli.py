"""The ``sidestep`` command line: a thin layer over the public API.

Exit codes: 0 every scenario reached its last waypoint without collision; 1 a plan failed (its
results are still written, the reason is in its summary); 2 bad input (the message names the file,
the field and what is wrong) or an output folder that cannot or may not be written.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Iterator, Sequence
from concurrent.futures.process import BrokenProcessPool
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from sidestep import __version__
from sidestep.control.methods import DEFAULT_METHOD, METHODS
from sidestep.errors import (
    BenchError,
    ExtraUnavailableError,
    MethodUnavailableError,
    OutputError,
    OutputWarning,
    RobotModelWarning,
    ScenarioError,
    SidestepWarning,
)
from sidestep.suites import SUITE_KINDS
from sidestep.suites.common import whole_number
from sidestep.viz import COMPARE_FILE, REPLAY_FILE
from sidestep.warmup import WARMUP_COMPILE_SECONDS, compile_notice, notice

if TYPE_CHECKING:
    from sidestep.planning.trajectory import Trajectory
    from sidestep.scenario import Scenario

EXIT_OK = 0
EXIT_PLAN_FAILED = 1
EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse with exit code 2 and a one-line message for bad arguments (its default too)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"sidestep: error: {message}\n")


def _whole_number(text: str, least: int) -> int:
    """``text`` as a whole number >= ``least`` (`sidestep.suites.common.whole_number`), else
    argparse's error."""
    try:
        return whole_number(int(text), "value", least)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text} is not a whole number >= {least}") from None


def _positive_int(text: str) -> int:
    return _whole_number(text, 1)


def _natural(text: str) -> int:
    return _whole_number(text, 0)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sidestep",
        description="Obstacle-avoiding trajectories for redundant manipulators (GP-WADV).",
    )
    parser.add_argument("--version", action="version", version=f"sidestep {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = commands.add_parser("run", help="plan scenarios and write their results")
    run.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="file or built-in name")
    run.add_argument("-o", "--out", type=Path, default=Path("sidestep-out"), help="output folder")
    run.add_argument(
        "--method",
        choices=sorted(METHODS),
        default=None,
        help=f"method (default: the scenario's, else {DEFAULT_METHOD}): "
        + "; ".join(f"{m.name}: {m.description}" for m in METHODS.values()),
    )
    run.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    run.add_argument(
        "--replay", action="store_true", help=f"also write {REPLAY_FILE}, the HTML replay"
    )
    run.add_argument(
        "--animate",
        choices=("gif", "mp4"),
        default=None,
        help="also write the snapshot figure as an animation, snapshots.gif or snapshots.mp4 "
        "(MP4 needs ffmpeg)",
    )
    run.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    run.add_argument(
        "-j",
        "--jobs",
        type=_positive_int,
        default=1,
        help="plan this many scenarios at once in worker processes (default 1)",
    )
    commands.add_parser("scenarios", help="list the built-in scenarios")
    warmup = commands.add_parser(
        "warmup",
        help="compile the kernels now (once per machine), so that no later run waits for them",
        description="Compile every numba kernel a run or benchmark of the built-in scenarios "
        "needs (numba keeps them in its cache: __pycache__ beside sidestep's sources, or "
        "NUMBA_CACHE_DIR), by planning each built-in scenario with every method into a "
        "temporary folder, and print how long it took. With a warm cache it only loads them.",
    )
    warmup.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    _add_bench(commands)
    _add_suite(commands)
    _add_export(commands)
    _add_view(commands)
    return parser


def _add_view(commands: Any) -> None:
    view = commands.add_parser(
        "view",
        help="write a result folder's interactive replay (one offline HTML file)",
        description="Write the HTML replay of a folder `sidestep run` wrote: the arm, the "
        "obstacles and their zones moving in time, the paths and the clearance plot. Several "
        "folders of one scenario (other methods) are overlaid in one view. One file, no network "
        "or server needed.",
    )
    view.add_argument(
        "folders", nargs="+", type=Path, metavar="FOLDER", help="a result folder, OUT/<name>"
    )
    view.add_argument(
        "-o",
        "--out",
        type=Path,
        default=None,
        help=f"HTML file (default FOLDER/{REPLAY_FILE}; for several, {COMPARE_FILE} beside "
        "the first)",
    )
    view.add_argument("--open", action="store_true", help="open it in the web browser")


def _view(args: argparse.Namespace) -> int:
    from sidestep.viz import write_replay

    path = write_replay(args.folders, args.out)
    print(f"replay written to {path}")
    if args.open:
        import webbrowser

        webbrowser.open(path.resolve().as_uri())
    return EXIT_OK


#: Methods `sidestep bench` compares unless told otherwise: every method of sidestep's kernel.
BENCH_METHODS = ",".join(name for name, m in METHODS.items() if m.configure is not None)


def _method_list(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in METHODS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown method {', '.join(map(repr, unknown))} (known: {', '.join(METHODS)})"
            if unknown
            else "no method given"
        )
    return list(dict.fromkeys(names))


def _sample_list(text: str) -> tuple[int, ...]:
    from sidestep.limits import MAX_GLOBAL_SAMPLES

    values = tuple(_positive_int(part.strip()) for part in text.split(",") if part.strip())
    if not values:
        raise argparse.ArgumentTypeError("no sample count given")
    if max(values) > MAX_GLOBAL_SAMPLES:
        raise argparse.ArgumentTypeError(f"at most {MAX_GLOBAL_SAMPLES} samples per path point")
    return tuple(dict.fromkeys(values))


def _scheduler_address(text: str) -> str:
    from sidestep.bench.address import scheduler_address

    try:
        return scheduler_address(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _add_bench(commands: Any) -> None:
    bench = commands.add_parser(
        "bench",
        help="compare methods on scenario suites (tables, figures; resumable)",
        description="Plan every scenario with every method and compare them. Finished runs are "
        "kept in OUT/runs.jsonl: the same command run again after an interruption resumes.",
    )
    bench.add_argument(
        "items", nargs="+", metavar="SUITE_OR_FILE", help="suite folder, scenario file or name"
    )
    bench.add_argument(
        "--methods",
        type=_method_list,
        default=_method_list(BENCH_METHODS),
        help=f"comma-separated methods (default: {BENCH_METHODS}; peers: "
        + ", ".join(name for name, m in METHODS.items() if m.is_peer)
        + ")",
    )
    bench.add_argument(
        "--feasibility",
        action="store_true",
        help="also run the global planner on every scenario: the report labels each task "
        "feasible / infeasible / not found (tip on the path) and gives each method's success "
        "on the feasible ones beside its raw rate",
    )
    bench.add_argument(
        "--global-samples",
        type=_sample_list,
        default=(),
        metavar="N[,M...]",
        help="the global planner's resolution, samples per path point (default: the "
        "scenario's, 16); several run it at each, the first labels the tasks",
    )
    bench.add_argument("-o", "--out", type=Path, default=Path("sidestep-bench"))
    bench.add_argument("-j", "--jobs", type=_positive_int, default=1, help="local processes")
    bench.add_argument(
        "--scheduler",
        type=_scheduler_address,
        default=None,
        metavar="tcp://HOST:PORT",
        help="run on this Dask scheduler's workers instead (they need sidestep installed)",
    )
    bench.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    bench.add_argument(
        "--replays",
        action="store_true",
        help="also write each scenario's methods overlaid in one HTML replay, "
        "OUT/replays/<suite>/<scenario>.html (plans every run again, locally: for a few "
        "scenarios)",
    )
    bench.add_argument("-q", "--quiet", action="store_true", help="no progress bar or table")


def _add_suite(commands: Any) -> None:
    suite = commands.add_parser(
        "suite",
        help="generate a seeded suite of random scenario files",
        description="Write COUNT random scenario files of one kind. planar, panda: obstacles "
        "where the plain pseudo-inverse passes. The hard kinds, per arm, place them where "
        "avoiding was seen to fail: ARM-start-near (next to a link at the start), "
        "ARM-wrist-cluster (a group beside the wrist), ARM-elbow-crossing (moving across the "
        "elbow or forearm), ARM-beside-path (zones over the tip's straight path), "
        "ARM-cluttered (3-6 spheres along the motion, a path of 2-3 segments).",
    )
    suite.add_argument(
        "kind", choices=SUITE_KINDS, metavar="KIND", help="one of: " + ", ".join(SUITE_KINDS)
    )
    suite.add_argument("--count", type=_positive_int, required=True, help="scenarios")
    suite.add_argument(
        "--seed", type=_natural, default=0, help="scenario i depends on (seed, i) only"
    )
    suite.add_argument("-o", "--out", type=Path, required=True, help="folder for the files")


class _Progress:
    """A one-line progress indicator on a terminal; silent elsewhere."""

    def __init__(self, label: str, stream: TextIO) -> None:
        self.label = label
        self.stream = stream
        self.enabled = stream.isatty()
        self._last = 0.0

    def __call__(self, step: int, max_steps: int) -> None:
        now = time.monotonic()
        if self.enabled and now - self._last > 0.1:
            self._last = now
            self.stream.write(f"\r{self.label}: step {step} (limit {max_steps})")
            self.stream.flush()

    def done(self) -> None:
        if self.enabled:
            self.stream.write("\r\033[K")
            self.stream.flush()


def _plans(
    args: argparse.Namespace, scenarios: list[Scenario], methods: list[str]
) -> Iterator[tuple[int, Trajectory]]:
    """(index, trajectory) of every scenario: here with a progress line, or on a process pool."""
    from sidestep.planning.batch import plan_many
    from sidestep.planning.planner import plan

    if args.jobs > 1:
        yield from plan_many([s.problem for s in scenarios], methods, args.jobs)
        return
    for k, (source, scenario) in enumerate(zip(args.scenarios, scenarios, strict=True)):
        progress = _Progress(source, sys.stderr)
        trajectory = plan(scenario.problem, methods[k], None if args.quiet else progress)
        progress.done()
        yield k, trajectory


def _report(source: str, s: dict[str, Any], folder: Path) -> None:
    """One line per plan (and its failure reason and joint-limit events, if any)."""
    clearance = "none" if s["min_clearance"] is None else f"{s['min_clearance']:.4g}"
    print(
        f"{source}: {s['status']} ({s['method']}) in {s['steps']} steps, "
        f"min clearance {clearance}, max joint speed {s['max_joint_speed']:.3g} -> {folder}"
    )
    if not s["reached"]:
        print(f"  {s['reason']}")
    for event in s["joint_limits"]["events"]:
        print(
            f"  {event['joint']} {event['limit']} limit slowed {event['steps']} steps "
            f"(first at t = {event['first_t']:.4g} s)"
        )


def _run(args: argparse.Namespace) -> int:
    from sidestep.folders import check_output_folder
    from sidestep.outputs import write_results
    from sidestep.planning.metrics import summarize
    from sidestep.scenario import load_scenario

    scenarios = [load_scenario(source) for source in args.scenarios]
    seen: dict[str, str] = {}
    for source, scenario in zip(args.scenarios, scenarios, strict=True):
        if scenario.name in seen:
            raise ScenarioError(
                source,
                "name",
                f"{scenario.name!r} is also the name of {seen[scenario.name]}: "
                "their results would overwrite each other",
            )
        seen[scenario.name] = source
        check_output_folder(args.out, scenario.name)
    methods = [args.method or scenario.method or DEFAULT_METHOD for scenario in scenarios]
    _check_available(methods)
    if args.animate:
        from sidestep.report.animate import check_animation_format

        check_animation_format(args.animate)
    failed = 0
    for k, trajectory in _plans(args, scenarios, methods):
        source, scenario = args.scenarios[k], scenarios[k]
        folder = write_results(
            scenario.problem,
            trajectory,
            args.out,
            not args.no_figures,
            replay=args.replay,
            animate=args.animate,
        )
        failed += not trajectory.reached
        if not args.quiet:
            _report(source, summarize(scenario.problem, trajectory), folder)
    return EXIT_PLAN_FAILED if failed else EXIT_OK


def _check_available(methods: Sequence[str]) -> None:
    """Import every peer method's library now: a missing one is bad input (exit 2, with its
    install hint) before anything is planned."""
    for name in dict.fromkeys(methods):
        if METHODS[name].is_peer:
            METHODS[name].adapter_class()


def _bench(args: argparse.Namespace) -> int:
    from sidestep.bench.report import markdown, write_report
    from sidestep.bench.run import recorded_digests, run_bench
    from sidestep.bench.tasks import collect_tasks

    methods = list(args.methods)
    if (args.feasibility or args.global_samples) and "global" not in methods:
        methods.append("global")
    _check_available(methods)
    tasks = collect_tasks(args.items, methods, args.global_samples, recorded_digests(args.out))
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), desc="bench", unit="run", file=sys.stderr, disable=None)
    try:
        records = run_bench(
            tasks,
            args.out,
            args.jobs,
            args.scheduler,
            None if bar is None else lambda _: bar.update(),
        )
    except KeyboardInterrupt:
        print(
            f"sidestep: interrupted; finished runs are kept in {args.out / 'runs.jsonl'}: run the "
            "same command again to resume",
            file=sys.stderr,
        )
        return 130
    finally:
        if bar is not None:
            bar.close()
    write_report(records, args.out, figures=not args.no_figures)
    if args.replays:
        from sidestep.viz.bench import write_bench_replays

        pages = write_bench_replays(tasks, args.out, args.jobs)
        if not args.quiet:
            print(f"{len(pages)} replays in {args.out}/replays/")
    if not args.quiet:
        print(markdown(records))
        print(f"results in {args.out}/: results.csv, summary.csv, summary.md, figures")
    errors = [r for r in records if r["status"] == "error"]
    for r in errors:
        print(f"sidestep: {r['key']} raised {r['reason']}", file=sys.stderr)
    return EXIT_PLAN_FAILED if errors else EXIT_OK


def _suite(args: argparse.Namespace) -> int:
    from sidestep.suites import write_suite

    try:
        paths = write_suite(args.kind, args.count, args.seed, args.out)
    except OSError as error:
        raise OutputError(f"{args.out}: cannot write the suite ({error.strerror})") from None
    print(f"wrote {len(paths)} scenarios to {args.out}/")
    return EXIT_OK


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{value} is not a finite number > 0")
    return value


#: Servo models of `sidestep play` (`sidestep.export.servo.SERVOS`, kept here so --help imports
#: nothing).
SERVO_MODELS = ("ax-18a", "ax-12a")


def _add_export(commands: Any) -> None:
    """``sidestep export`` and ``sidestep play``: a result folder timed, then written or played."""
    export = commands.add_parser(
        "export",
        help="a plan timed within the joint limits, as CSV, JointTrajectory JSON/YAML or a rosbag2",
        description="Re-time a plan (time-optimal for a static scene, the planner's timing with "
        "moving obstacles), re-check it collision-free and write it sampled at --rate. Needs "
        "pip install 'sidestep[export]'.",
    )
    export.add_argument(
        "--format", required=True, choices=("csv", "json-trajectory", "yaml-trajectory", "rosbag2")
    )
    export.add_argument("-o", "--out", type=Path, default=None, help="file (a folder for rosbag2)")
    play = commands.add_parser(
        "play",
        help="play a plan on Dynamixel servos (protocol 1.0), or print the packets",
        description="Time a plan as `export` does and stream it to AX-series servos, one "
        "sync-write per tick; every target is checked against the servos' and the map's ranges "
        "before anything moves; Ctrl-C holds position. Needs pip install 'sidestep[export]'.",
    )
    play.add_argument("--servo", required=True, choices=SERVO_MODELS)
    play.add_argument("--map", required=True, type=Path, help="servo map file (YAML)")
    play.add_argument("--port", default=None, help="serial device of the servo bus")
    play.add_argument("--rail-port", default=None, help="serial device of a stepper-driven rail")
    play.add_argument("--dry-run", action="store_true", help="print the packets, move nothing")
    play.add_argument("--settle", type=float, default=2.0, help="s at the start pose (default 2)")
    for command, rate in ((export, 1000.0), (play, 50.0)):
        command.add_argument("folder", type=Path, metavar="OUT/NAME", help="a result folder")
        command.add_argument("--rate", type=_positive_float, default=rate, help=f"Hz ({rate:g})")
        command.add_argument(
            "--timing",
            choices=("auto", "optimal", "planner"),
            default="auto",
            help="auto (default): time-optimal for a static scene, the planner's with moving "
            "obstacles",
        )
        command.add_argument(
            "--max-velocity",
            default=None,
            metavar="V[,V...]",
            help="speed limits for joints without one (one per joint, or one "
            "for all of one kind), rad/s or length/s",
        )
        command.add_argument(
            "--max-acceleration",
            default=None,
            metavar="A[,A...]",
            help="acceleration limits likewise, rad/s² or length/s²",
        )
        command.add_argument(
            "--scenario",
            default=None,
            help="the scenario planned (default: the built-in of its name)",
        )


def _export(args: argparse.Namespace) -> int:
    """`sidestep export` and `sidestep play`; exit 1 for a plan that cannot be timed or that
    collides once timed."""
    from sidestep.export.limits import parse_limits
    from sidestep.export.run import PlayRequest, TimingRequest, describe, export_result, play_result
    from sidestep.export.timed import RecheckError
    from sidestep.export.timing import TimingError

    request = TimingRequest(
        args.rate,
        args.timing,
        None if args.max_velocity is None else parse_limits(args.max_velocity, "--max-velocity"),
        None
        if args.max_acceleration is None
        else parse_limits(args.max_acceleration, "--max-acceleration"),
        args.scenario,
    )
    try:
        if args.command == "play":
            if args.port is None and not args.dry_run:
                raise ScenarioError("<command line>", "--port", "give the bus's port, or --dry-run")
            port = None if args.dry_run else args.port
            where = PlayRequest(args.servo, args.map, port, args.rail_port, args.settle)
            return play_result(args.folder, request, where)
        path, plan = export_result(args.folder, args.format, request, args.out)
    except (RecheckError, TimingError) as error:
        print(f"sidestep: {error}", file=sys.stderr)
        return EXIT_PLAN_FAILED
    print(describe(plan))
    print(f"  -> {path}")
    return EXIT_OK


def _warmup(args: argparse.Namespace) -> int:
    from sidestep.warmup import warm_up

    report = warm_up()
    if not args.quiet:
        what = (
            f"compiled {report.compiled} kernel signatures"
            if report.compiled
            else "nothing to compile: every kernel loaded from numba's cache"
        )
        print(f"sidestep warmup: {what}; {report.plans} plans in {report.seconds:.1f} s")
    return EXIT_OK


def _list() -> int:
    from sidestep.scenario import builtin_scenarios

    entries = builtin_scenarios()
    width = max(map(len, entries), default=0)
    for name, description in entries.items():
        print(f"{name:<{width}}  {description}")
    return EXIT_OK


def _show_warning(message: Warning | str, category: type[Warning], *args: Any, **kw: Any) -> None:
    """sidestep's own warnings as one line, ``sidestep: warning: ...``; others as Python's."""
    if issubclass(category, SidestepWarning):
        print(f"sidestep: warning: {message}", file=sys.stderr)
    else:
        _python_show_warning(message, category, *args, **kw)


_python_show_warning = warnings.showwarning


def _compile_notice(args: argparse.Namespace) -> AbstractContextManager[None]:
    """A one-line notice when the kernels compile (a cold cache), on stderr if it is a terminal
    (as `_Progress`: a successful run writes nothing to a redirected stderr), except with -q."""
    if getattr(args, "quiet", False) or not sys.stderr.isatty():
        return nullcontext()
    if args.command == "warmup":
        return compile_notice(notice(WARMUP_COMPILE_SECONDS))
    return compile_notice()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sidestep`` console script; returns the exit code."""
    args = _parser().parse_args(argv)
    commands = {
        "run": _run,
        "bench": _bench,
        "suite": _suite,
        "export": _export,
        "play": _export,
        "view": _view,
        "warmup": _warmup,
    }
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        warnings.simplefilter("always", OutputWarning)
        warnings.simplefilter("default", RobotModelWarning)  # once per URDF and link
        try:
            with _compile_notice(args):
                return commands[args.command](args) if args.command in commands else _list()
        except (
            ScenarioError,
            OutputError,
            MethodUnavailableError,
            BenchError,
            ExtraUnavailableError,
        ) as error:
            print(f"sidestep: error: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except BrokenProcessPool:
            print(
                "sidestep: error: a worker process died (killed, or out of memory); what "
                "finished is kept: run the same command again",
                file=sys.stderr,
            )
            return EXIT_BAD_INPUT
        except KeyboardInterrupt:
            print("sidestep: interrupted", file=sys.stderr)
            return 130


if __name__ == "__main__":
    sys.exit(main())
