"""What a benchmark runs: every (scenario, method) pair of the suites and files it is given."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sidestep.control.methods import get_method
from sidestep.errors import ScenarioError, ShapeUnsupportedError
from sidestep.planning.problem import Problem
from sidestep.planning.shape_support import check_shapes
from sidestep.scenario import Scenario, read_document

#: Scenario files a suite folder holds.
SCENARIO_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class BenchTask:
    """One plan of a benchmark: a scenario (as its validated document) and a method.

    Attributes:
        suite: the folder the scenario came from (its name), or ``builtin``.
        scenario: the scenario's ``name`` field.
        source: the file or built-in name it was read from, for messages.
        document: the scenario's fields (what its YAML holds), so a worker on another machine
            needs no access to the file.
        folder: where the scenario's relative paths (a URDF) start.
        method: a registered method name.
        samples: for a whole-path method (``global``), its resolution
            (`AvoidanceParams.global_samples`) when the benchmark sets it; None: the scenario's.
        digest: a hash of the document and of sidestep's source (`code_fingerprint`); a
            finished run counts for a resumed benchmark only if neither changed. (A URDF file
            the scenario names, and the peers' library versions, are not part of it.)
    """

    suite: str
    scenario: str
    source: str
    document: dict[str, Any]
    folder: str
    method: str
    digest: str
    samples: int | None = None

    @property
    def label(self) -> str:
        """The method as the report names it: ``global@32`` for a resolution the benchmark set."""
        return method_label(self.method, self.samples)

    @property
    def key(self) -> str:
        """Identifies the run within a benchmark: ``suite/scenario::label`` (`task_key`)."""
        return task_key(self.suite, self.scenario, self.label)

    def load(self) -> Scenario:
        """The validated scenario."""
        return Scenario.from_dict(self.document, self.source, Path(self.folder))

    def problem(self) -> Problem:
        """The scenario's problem, at the benchmark's resolution if it set one."""
        problem = self.load().problem
        if self.samples is None:
            return problem
        params = dataclasses.replace(problem.params, global_samples=self.samples)
        return dataclasses.replace(problem, params=params)


def task_key(suite: str, scenario: str, label: str) -> str:
    """A run's key within a benchmark (runs.jsonl's ``key``): ``suite/scenario::label``."""
    return f"{suite}/{scenario}::{label}"


def method_label(method: str, samples: int | None) -> str:
    """A task's method as the report names it: ``global@32`` at a resolution the benchmark set,
    else the method's name."""
    return method if samples is None else f"{method}@{samples}"


def scenario_sources(items: Sequence[str]) -> list[tuple[str, str]]:
    """``(suite, source)`` of every scenario the items name, in order.

    An item is a folder (every ``*.yaml``/``*.yml`` in it, sorted; the suite is the folder's
    name), a scenario file (the suite is its folder's name) or a built-in name (suite
    ``paper`` for ``paper/case1``).

    Raises:
        ScenarioError: a folder without scenario files.
    """
    sources: list[tuple[str, str]] = []
    for item in dict.fromkeys(items):  # an item given twice is read once
        path = Path(item)
        if path.is_dir():
            files = sorted(p for p in path.iterdir() if p.suffix in SCENARIO_SUFFIXES)
            if not files:
                raise ScenarioError(item, "", "is a folder without scenario files (*.yaml)")
            sources += [(path.resolve().name, str(f)) for f in files]
        elif path.is_file():
            sources.append((path.resolve().parent.name, item))
        else:  # a built-in name: its group (``paper`` of ``paper/case1``) is the suite
            sources.append((item.split("/")[0] if "/" in item else "builtin", item))
    return sources


@functools.cache
def code_fingerprint() -> str:
    """A hash of sidestep's own source files: any change to a method changes it."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _digest(document: dict[str, Any]) -> str:
    text = json.dumps([code_fingerprint(), document], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _task_methods(
    methods: Sequence[str], global_samples: Sequence[int]
) -> list[tuple[str, int | None]]:
    """``(method, samples)`` of every task of one scenario, in order: a whole-path method once
    per resolution of ``global_samples`` if given, every other method once."""
    pairs: list[tuple[str, int | None]] = []
    for method in methods:
        resolutions: Sequence[int | None] = (None,)
        if get_method(method).plans_whole_path and global_samples:
            resolutions = global_samples
        pairs += [(method, samples) for samples in resolutions]
    return pairs


def _check_shapes(scenario: Scenario, source: str, methods: Sequence[str]) -> None:
    """Raise a `ScenarioError` naming ``source`` if a method cannot take its obstacles."""
    for method in methods:
        try:
            check_shapes(scenario.problem.obstacles, method)
        except ShapeUnsupportedError as error:
            raise ScenarioError(source, "", f"method {method!r} {error.reason}") from None


def _recorded_name(
    data: Any, suite: str, digest: str, labels: Sequence[str], recorded: Mapping[str, str]
) -> str | None:
    """The scenario's name if every one of its tasks (``labels``) has a finished run with this
    digest in ``recorded``, else None. Such a scenario was validated, with the same document and
    the same sidestep (the digest covers both), before those runs were planned."""
    name = data.get("name") if isinstance(data, dict) else None
    if not isinstance(name, str) or not labels:
        return None
    if all(recorded.get(task_key(suite, name, label)) == digest for label in labels):
        return name
    return None


def collect_tasks(
    items: Sequence[str],
    methods: Sequence[str],
    global_samples: Sequence[int] = (),
    recorded: Mapping[str, str] | None = None,
) -> list[BenchTask]:
    """Every (scenario, method) task, scenario-major; each scenario validated here, up front
    (but for one whose runs are all ``recorded``).
    A whole-path method (``global``) runs once per resolution of ``global_samples`` if given
    (samples per path point), else at the scenario's.

    Args:
        recorded: the digests of the runs a benchmark folder already holds, by key
            (`sidestep.bench.run.recorded_digests`). A scenario whose every task is there with
            its digest (its document and sidestep unchanged) is not validated again, nor its
            problem built: a resume with nothing left to plan reads only the documents.

    Raises:
        ScenarioError: a scenario that does not load, two scenarios of one suite with the
            same name, or a scenario with boxes or planes for a method that cannot take them.
        KeyError: an unknown method.
    """
    pairs = _task_methods(methods, global_samples)
    labels = [method_label(method, samples) for method, samples in pairs]
    tasks: list[BenchTask] = []
    seen: dict[tuple[str, str], str] = {}
    for suite, source in scenario_sources(items):
        data, name, folder = read_document(source)
        digest = _digest(data)
        scenario_name = _recorded_name(data, suite, digest, labels, recorded or {})
        scenario = None
        if scenario_name is None:
            scenario = Scenario.from_dict(data, name, folder)
            scenario_name = scenario.name
        if (suite, scenario_name) in seen:
            raise ScenarioError(
                source,
                "name",
                f"{scenario_name!r} is also the name of {seen[suite, scenario_name]} "
                f"in suite {suite!r}",
            )
        seen[suite, scenario_name] = source
        if scenario is not None:
            _check_shapes(scenario, source, methods)
        tasks += [
            BenchTask(suite, scenario_name, name, data, str(folder), method, digest, samples)
            for method, samples in pairs
        ]
    return tasks
