"""Seeded scenario suites: many random scenarios of one kind, written as ordinary scenario files.

Scenario i of a suite depends only on (seed, i) (its random stream is
``numpy.random.default_rng([seed, i])``), so a suite of 500 holds the suite of 100 as its first
100 files. Every scenario is one the plain pseudo-inverse follows to the target when there are no
obstacles, with obstacles placed against that plain motion (`sidestep.suites.generate`).

Kinds: ``planar`` (the paper's 7R arm among circles, `sidestep.suites.planar`) and ``panda`` (the
Franka Emika Panda among spheres, `sidestep.suites.panda`), obstacles where the plain motion
passes; and the hard kinds of each arm, obstacles where avoiding was seen to fail
(`sidestep.suites.hard`): ``<arm>-start-near``, ``<arm>-wrist-cluster``,
``<arm>-elbow-crossing``, ``<arm>-beside-path`` and ``<arm>-cluttered``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml

from sidestep.atomic import write_atomically
from sidestep.suites.common import SuiteKind, load, meets_zone, whole_number
from sidestep.suites.generate import generate_scenario
from sidestep.suites.panda import PANDA, PANDA_HARD
from sidestep.suites.planar import PLANAR, PLANAR_HARD

_KINDS: dict[str, SuiteKind] = {
    kind.name: kind for kind in (PLANAR, PANDA, *PLANAR_HARD, *PANDA_HARD)
}

#: The kinds of suite: ``planar``, ``panda``, then the hard kinds of each arm
#: (``planar-start-near`` ... ``panda-cluttered``, `sidestep.suites.hard`).
SUITE_KINDS = tuple(_KINDS)

__all__ = ["SUITE_KINDS", "generate_suite", "load", "meets_zone", "write_suite"]


def _check(kind: str, count: int, seed: int) -> SuiteKind:
    """The kind's definition; ValueError on an unknown kind, count < 1 or a negative seed."""
    if kind not in _KINDS:
        raise ValueError(f"unknown suite kind {kind!r} (known: {', '.join(SUITE_KINDS)})")
    whole_number(count, "count", 1)
    whole_number(seed, "seed", 0)
    return _KINDS[kind]


def generate_suite(kind: str, count: int, seed: int) -> list[dict[str, Any]]:
    """``count`` scenario documents (the mappings a scenario YAML file holds), reproducible from
    ``seed``.

    Args:
        kind: one of `SUITE_KINDS`.
        count: number of scenarios, >= 1; they are named ``<kind>-0000`` onwards.
        seed: >= 0.

    Raises:
        ValueError: an unknown kind, count < 1 or a negative seed.
    """
    spec = _check(kind, count, seed)
    return [generate_scenario(spec, seed, index) for index in range(count)]


def write_suite(kind: str, count: int, seed: int, out: Path) -> list[Path]:
    """Generate a suite (`generate_suite`) and write it to the folder ``out`` (created).

    Each scenario goes to ``out/<name>.yaml``, and ``out/suite.json`` lists the kind, count,
    seed, sidestep version and the file names. Every file is written whole or not at all
    (`sidestep.atomic`). Scenario files an earlier suite.json there listed and this suite does
    not hold are removed, so the folder is exactly this suite (plus files it never wrote).

    Returns:
        The scenario files' paths, in suite order (``suite.json`` not included).
    """
    from sidestep import __version__

    documents = generate_suite(kind, count, seed)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    earlier = _listed(out / "suite.json")
    paths = []
    for document in documents:
        path = out / f"{document['name']}.yaml"
        text = yaml.safe_dump(document, sort_keys=False, default_flow_style=None)
        write_atomically(path, text.encode())
        paths.append(path)
    index = {
        "kind": kind,
        "count": count,
        "seed": seed,
        "sidestep_version": __version__,
        "files": [p.name for p in paths],
    }
    write_atomically(out / "suite.json", (json.dumps(index, indent=2) + "\n").encode())
    for name in sorted(set(earlier) - {p.name for p in paths}):
        (out / name).unlink(missing_ok=True)
    return paths


def _listed(index: Path) -> list[str]:
    """The scenario files an earlier suite.json lists (none if it is missing or unreadable)."""
    try:
        files = json.loads(index.read_text(encoding="utf-8")).get("files", [])
    except (OSError, ValueError, AttributeError):
        return []
    return [f for f in files if isinstance(f, str) and Path(f).name == f and f.endswith(".yaml")]
