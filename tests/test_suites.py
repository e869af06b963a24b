"""Seeded scenario suites (`sidestep.suites`): reproducible, ordinary scenario files, and hard:
the plain pseudo-inverse follows each path when it is free, and meets the obstacles when not."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

import sidestep
from sidestep.planning.planner import plan
from sidestep.planning.problem import Problem
from sidestep.planning.sweep import capsule_segments, clearances
from sidestep.robots.models import panda
from sidestep.scenario import Scenario, load_scenario
from sidestep.suites import generate_suite, write_suite

SEED = 11
COUNTS = {"planar": 12, "panda": 6}

#: The ordinary kinds; the hard ones are tests/test_suites_hard.py's.
BASE_KINDS = ("planar", "panda")

#: What the suites promise, restated here rather than read from the kinds' definitions.
PROMISES: dict[str, dict[str, Any]] = {
    "planar": {
        "start_margin": 0.1,
        "travel": (1.5, 4.0),
        "radius": (0.2, 0.8),
        "safety_gap": 0.5,
        "full_gap": 0.2,
        "path": {"step": 0.1, "speed": 0.5},
        "escape_speed": 0.5,
        "noun": "circle",
    },
    "panda": {
        "start_margin": 0.02,
        "travel": (0.15, 0.4),
        "radius": (0.03, 0.08),
        "safety_gap": 0.13,
        "full_gap": 0.04,
        "path": {"step": 0.002, "speed": 0.05, "tolerance": 0.002},
        "escape_speed": 0.1,
        "noun": "sphere",
    },
}

Document = dict[str, Any]

#: SHA-256 of each document of the ``COUNTS`` suites with ``SEED`` (its JSON, keys sorted), as
#: generated before the hard kinds and placement strategies were added: the ordinary kinds must
#: not change.
DIGESTS = {
    "planar": (
        "6567ec094fb8519103cf2b5467f4d83e489c972b27987dc823f15c3bd2677775",
        "d1a48b534049c20f32fb159a8786dba12204d4bf256b417f2a7aa742f360efff",
        "9e48757ac3e2babfaf53f8b35761a563c41dc040acdc8a4e7afc97af350a23b7",
        "c58c9caabf6036db768a603532b7a8b7d67ccf4dee7b8dcac054676f922eb028",
        "82dddd2006e253407c4846f3c9d7fd6eacb6507ed8ac0c17aa6c262dc22aef41",
        "c89cffab93418c29fa2adede5bcc98467d8eb4642d7b557c9839229c4e44bc92",
        "d1ebd84e13f464a7d4e4beb185b539334858ae2c71a9cd55c92306de094b9443",
        "75b550d6ca12217868c6a98f9293b4385c7dc0cfe90718f82e0bc78f4949b566",
        "f9f907d62cb34308e31aa56811f95b01030a698665171a0f8d7b621e93ad97a0",
        "b0aa790468da31d2d8e073c5235abd526f97c2d2d0149f315d82d646f44b2b56",
        "ce96a3eb4cf238c65287054b6e257ee95d9ddb336f132a72cf8dcb89405f18c1",
        "5618aa9ef6d77aff896b0757e76afee996bad49bc27c44ebd80b500d640da529",
    ),
    "panda": (
        "12f869eea5223819ef9bfd763c0955541b838dc9a9ebc2127920c725b3322da6",
        "14cf78560e1f9eab9fc9610e810c238e16067bf27442d62a4ea5cd38da95bf9c",
        "983bf74cb53e443eb052b0bd57f585c8273e747e88db278abdabf8397ab4c23a",
        "ef59fefa19d46b16c2a8233ae71b642c52961a03fd4db116a0c9b8a7f8a4c0ab",
        "3f39a56ba5eca7aaf5cd56204f53d70a75e93537769b5308e2a5e209d7de220d",
        "3d56b6b8baca596ed7f4ed98a3c275c58ab194d5420bc071f25ad3e415096963",
    ),
}


@pytest.fixture(scope="module")
def suites() -> dict[str, list[Document]]:
    return {kind: generate_suite(kind, count, SEED) for kind, count in COUNTS.items()}


def _problem(document: Document) -> Problem:
    return Scenario.from_dict(document).problem


def _without_obstacles(document: Document) -> Document:
    return {**document, "obstacles": []}


@pytest.mark.parametrize("kind", BASE_KINDS)
def test_a_suite_is_reproducible_and_each_scenario_depends_on_its_index_alone(
    suites: dict[str, list[Document]], kind: str
) -> None:
    count = COUNTS[kind]
    assert generate_suite(kind, count, SEED) == suites[kind]
    assert generate_suite(kind, count // 2, SEED) == suites[kind][: count // 2]
    other = generate_suite(kind, 2, SEED + 1)
    for a, b in zip(other, suites[kind], strict=False):
        assert a["q0"] != b["q0"]
        assert a["obstacles"] != b["obstacles"]


@pytest.mark.parametrize("kind", BASE_KINDS)
def test_the_ordinary_kinds_generate_what_they_always_did(
    suites: dict[str, list[Document]], kind: str
) -> None:
    digests = [
        hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest() for d in suites[kind]
    ]
    assert digests == list(DIGESTS[kind])


@pytest.mark.parametrize("kind", BASE_KINDS)
def test_every_document_is_a_scenario_file_that_says_what_it_is(
    suites: dict[str, list[Document]], kind: str, tmp_path: Path
) -> None:
    promise = PROMISES[kind]
    for index, document in enumerate(suites[kind]):
        path = tmp_path / f"{document['name']}.yaml"
        path.write_text(yaml.safe_dump(document, sort_keys=False), encoding="utf-8")
        scenario = load_scenario(str(path))
        assert scenario.name == f"{kind}-{index:04d}"
        np.testing.assert_array_equal(scenario.problem.q0, document["q0"])
        obstacles = document["obstacles"]
        moving = sum("motion" in o for o in obstacles)
        assert 1 <= len(obstacles) <= 4
        assert moving <= 1
        description = document["description"]
        for part in (f"seed {SEED}", f"scenario {index}", f"{len(obstacles)} {promise['noun']}"):
            assert part in description
        assert f"({moving} moving)" in description


@pytest.mark.parametrize("kind", BASE_KINDS)
def test_parameters_are_the_promised_ones(suites: dict[str, list[Document]], kind: str) -> None:
    promise = PROMISES[kind]
    for document in suites[kind]:
        assert promise["path"].items() <= document["path"].items()
        assert document["avoidance"]["escape_speed"] == promise["escape_speed"]
        for spec, sphere in zip(
            document["obstacles"], _problem(document).obstacles.spheres, strict=True
        ):
            low, high = promise["radius"]
            assert low <= sphere.radius <= high
            assert sphere.safety_radius == pytest.approx(sphere.radius + promise["safety_gap"])
            assert sphere.full_priority_radius == pytest.approx(sphere.radius + promise["full_gap"])
            assert spec["safety_radius"] == sphere.safety_radius  # stated on every sphere


@pytest.mark.parametrize("kind", BASE_KINDS)
def test_the_start_is_clear_of_every_obstacle(suites: dict[str, list[Document]], kind: str) -> None:
    for document in suites[kind]:
        problem = _problem(document)
        clearance = clearances(problem.chain, problem.q0, problem.obstacles, 0.0)
        assert clearance.min() >= PROMISES[kind]["start_margin"], document["name"]
        for k, sphere in enumerate(problem.obstacles.spheres):
            if not sphere.motion.is_static:  # coming in: outside its safety zone at t = 0
                assert clearance[:, k].min() >= sphere.safety_radius - sphere.radius


@pytest.mark.parametrize("kind", BASE_KINDS)
def test_no_safety_zone_reaches_the_start_tip_or_the_target(
    suites: dict[str, list[Document]], kind: str
) -> None:
    for document in suites[kind]:
        problem = _problem(document)
        points = np.zeros((2, 3))
        points[:, problem.chain.position_rows] = problem.path.points
        for sphere in problem.obstacles.spheres:
            a, b = sphere.motion.points[0], sphere.motion.points[-1]
            along = np.linspace(0.0, 1.0, 201)[:, None]
            centers = a + along * (b - a)
            for point in points:
                distance = np.linalg.norm(centers - point, axis=1).min()
                assert distance >= sphere.safety_radius, document["name"]


@pytest.mark.parametrize("kind", BASE_KINDS)
def test_the_plain_pseudo_inverse_reaches_the_target_when_there_are_no_obstacles(
    suites: dict[str, list[Document]], kind: str
) -> None:
    low, high = PROMISES[kind]["travel"]
    for document in suites[kind]:
        problem = _problem(_without_obstacles(document))
        start, target = problem.path.points
        assert low <= np.linalg.norm(target - start) <= high
        trajectory = plan(problem, "pinv")
        assert trajectory.status == "reached", (document["name"], trajectory.reason)


@pytest.mark.parametrize("kind", BASE_KINDS)
def test_the_plain_pseudo_inverse_meets_a_safety_zone(
    suites: dict[str, list[Document]], kind: str
) -> None:
    """Every method counts the (capsule, sphere) pairs in a zone at each step, the plain
    pseudo-inverse too (it just does not avoid them)."""
    for document in suites[kind]:
        trajectory = plan(_problem(document), "pinv")
        assert trajectory.n_active.max() > 0, document["name"]


def test_planar_starts_are_not_folded(suites: dict[str, list[Document]]) -> None:
    """Links that share no joint are apart at the start (dense samples along each link)."""
    for document in suites["planar"]:
        problem = _problem(document)
        assert np.abs(problem.q0[1:]).max() <= 1.2
        starts, ends = capsule_segments(problem.chain, problem.q0)
        u = np.linspace(0.0, 1.0, 101)[:, None, None]
        samples = starts[None] + u * (ends - starts)[None]  # (101, links, 3)
        for i in range(len(starts)):
            for j in range(i + 2, len(starts)):
                gaps = np.linalg.norm(samples[:, i, None] - samples[None, :, j], axis=-1)
                assert gaps.min() > 0.25, (document["name"], i, j)


def test_panda_starts_are_sane_poses(suites: dict[str, list[Document]]) -> None:
    chain = panda()
    band = 0.1 * (chain.upper - chain.lower)
    for document in suites["panda"]:
        q0 = np.array(document["q0"])
        assert np.all(q0 >= chain.lower + band - 1e-6)
        assert np.all(q0 <= chain.upper - band + 1e-6)
        problem = _problem(document)
        assert problem.path.points[:, 2].min() > 0.1  # tip and target well above the floor


def test_a_share_of_scenarios_has_one_moving_obstacle() -> None:
    documents = generate_suite("planar", 40, SEED)
    moving = [sum("motion" in o for o in d["obstacles"]) for d in documents]
    assert set(moving) == {0, 1}
    assert 0.1 <= np.mean(moving) <= 0.45  # 25 % drawn
    assert {len(d["obstacles"]) for d in documents} == {1, 2, 3, 4}


def test_write_suite_writes_loadable_files_and_an_index(
    suites: dict[str, list[Document]], tmp_path: Path
) -> None:
    out = tmp_path / "new" / "suite"
    paths = write_suite("planar", 3, SEED, out)
    assert [p.name for p in paths] == ["planar-0000.yaml", "planar-0001.yaml", "planar-0002.yaml"]
    assert sorted(p.name for p in out.iterdir()) == sorted([p.name for p in paths] + ["suite.json"])
    for path, document in zip(paths, suites["planar"], strict=False):
        assert yaml.safe_load(path.read_text(encoding="utf-8")) == document
        assert load_scenario(str(path)).name == document["name"]
    index = json.loads((out / "suite.json").read_text(encoding="utf-8"))
    assert index == {
        "kind": "planar",
        "count": 3,
        "seed": SEED,
        "sidestep_version": sidestep.__version__,
        "files": [p.name for p in paths],
    }


def test_write_suite_leaves_no_temporary_file_when_a_write_fails(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def refuse(src: str, dst: str) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(OSError, match="disk full"):
        write_suite("planar", 1, SEED, tmp_path)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("kind", "count", "seed", "message"),
    [
        ("cubic", 1, 0, "unknown suite kind 'cubic' \\(known: planar, panda, planar-start-near, "),
        ("planar", 0, 0, "count must be a whole number >= 1, got 0"),
        ("panda", -2, 0, "count must be a whole number >= 1"),
        ("planar", 2.0, 0, "count must be a whole number"),
        ("planar", 1, -1, "seed must be a whole number >= 0, got -1"),
    ],
)
def test_bad_arguments_are_refused_before_anything_is_written(
    kind: str, count: Any, seed: int, message: str, tmp_path: Path
) -> None:
    with pytest.raises(ValueError, match=message):
        generate_suite(kind, count, seed)
    with pytest.raises(ValueError, match=message):
        write_suite(kind, count, seed, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_smaller_suite_replaces_a_larger_one(tmp_path: Path) -> None:
    mine = tmp_path / "notes.txt"
    mine.write_text("kept")
    write_suite("planar", 3, SEED, tmp_path)
    write_suite("planar", 2, SEED, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "notes.txt",
        "planar-0000.yaml",
        "planar-0001.yaml",
        "suite.json",
    ]


def test_command_line_suite(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from sidestep.cli import main

    assert main(["suite", "planar", "--count", "2", "--seed", "3", "-o", str(tmp_path)]) == 0
    assert "wrote 2 scenarios" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        main(["suite", "planar", "--count", "2", "--seed", "-1", "-o", str(tmp_path)])
    assert exit_info.value.code == 2
    assert "-1 is not a whole number >= 0" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["suite", "planar-nowhere", "--count", "2", "-o", str(tmp_path)])
    assert exit_info.value.code == 2
    assert "planar-cluttered" in capsys.readouterr().err  # the choices, from suites.SUITE_KINDS
