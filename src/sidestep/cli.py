"""The ``sidestep`` command line: a thin layer over the public API.

Exit codes: 0 every scenario reached its last waypoint without collision; 1 a plan failed (its
results are still written, the reason is in its summary); 2 bad input (the message names the file,
the field and what is wrong) or an output folder that cannot or may not be written.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from sidestep.control.methods import DEFAULT_METHOD, METHODS
from sidestep.errors import OutputError, ScenarioError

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


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not >= 1")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sidestep",
        description="Obstacle-avoiding trajectories for redundant manipulators (GP-WADV).",
    )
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
    run.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    run.add_argument(
        "-j",
        "--jobs",
        type=_positive_int,
        default=1,
        help="plan this many scenarios at once in worker processes (default 1)",
    )
    commands.add_parser("scenarios", help="list the built-in scenarios")
    return parser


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
    from sidestep.outputs import check_output_folder, write_results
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
    failed = 0
    for k, trajectory in _plans(args, scenarios, methods):
        source, scenario = args.scenarios[k], scenarios[k]
        folder = write_results(scenario.problem, trajectory, args.out, not args.no_figures)
        failed += not trajectory.reached
        if not args.quiet:
            _report(source, summarize(scenario.problem, trajectory), folder)
    return EXIT_PLAN_FAILED if failed else EXIT_OK


def _list() -> int:
    from sidestep.scenario import builtin_scenarios

    entries = builtin_scenarios()
    width = max(map(len, entries), default=0)
    for name, description in entries.items():
        print(f"{name:<{width}}  {description}")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sidestep`` console script; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        return _run(args) if args.command == "run" else _list()
    except (ScenarioError, OutputError) as error:
        print(f"sidestep: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("sidestep: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
