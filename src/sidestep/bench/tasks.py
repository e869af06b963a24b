"""What a benchmark runs: every (scenario, method) pair of the suites and files it is given."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from collections.abc import Sequence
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
        return self.method if self.samples is None else f"{self.method}@{self.samples}"

    @property
    def key(self) -> str:
        """Identifies the run within a benchmark: ``suite/scenario::label``."""
        return f"{self.suite}/{self.scenario}::{self.label}"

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


def collect_tasks(
    items: Sequence[str], methods: Sequence[str], global_samples: Sequence[int] = ()
) -> list[BenchTask]:
    """Every (scenario, method) task, scenario-major; each scenario validated here, up front.
    A whole-path method (``global``) runs once per resolution of ``global_samples`` if given
    (samples per path point), else at the scenario's.

    Raises:
        ScenarioError: a scenario that does not load, two scenarios of one suite with the
            same name, or a scenario with boxes or planes for a method that cannot take them.
        KeyError: an unknown method.
    """
    for method in methods:
        get_method(method)
    tasks: list[BenchTask] = []
    seen: dict[tuple[str, str], str] = {}
    for suite, source in scenario_sources(items):
        data, name, folder = read_document(source)
        scenario = Scenario.from_dict(data, name, folder)
        if (suite, scenario.name) in seen:
            raise ScenarioError(
                source,
                "name",
                f"{scenario.name!r} is also the name of {seen[suite, scenario.name]} "
                f"in suite {suite!r}",
            )
        seen[suite, scenario.name] = source
        digest = _digest(data)
        for method in methods:
            try:
                check_shapes(scenario.problem.obstacles, method)
            except ShapeUnsupportedError as error:
                raise ScenarioError(source, "", f"method {method!r} {error.reason}") from None
        for method in methods:
            resolutions: Sequence[int | None] = (None,)
            if get_method(method).plans_whole_path and global_samples:
                resolutions = global_samples
            tasks += [
                BenchTask(suite, scenario.name, name, data, str(folder), method, digest, samples)
                for samples in resolutions
            ]
    return tasks
