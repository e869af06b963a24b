"""The feasibility section of a benchmark report: labels from the global planner's runs, and
each method's success against them."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from sidestep.bench.feasibility import FEASIBLE, INFEASIBLE, NOT_FOUND, feasibility_markdown, label
from sidestep.bench.tasks import collect_tasks
from sidestep.cli import main
from sidestep.planning.global_plan import PROVABLY_INFEASIBLE


def _run(scenario: str, method: str, status: str, reason: str = "") -> dict[str, Any]:
    return {
        "suite": "s",
        "scenario": scenario,
        "method": method,
        "status": status,
        "reason": reason,
    }


def _records() -> list[dict[str, Any]]:
    proof = f"{PROVABLY_INFEASIBLE}: at path point 3 ...; no chain at this resolution ..."
    return [
        _run("a", "global@16", "reached"),
        _run("b", "global@16", "no_plan", proof),
        _run("c", "global@16", "no_plan", "no chain at this resolution (16 samples per layer)"),
        _run("d", "global@16", "reached"),
        _run("a", "global@32", "reached"),
        _run("b", "global@32", "no_plan", proof),
        _run("c", "global@32", "reached"),
        _run("d", "global@32", "reached"),
        _run("a", "gp-wadv", "reached"),
        _run("b", "gp-wadv", "reached"),  # by leaving the path
        _run("c", "gp-wadv", "reached"),  # a miss of global@16
        _run("d", "gp-wadv", "stalled"),
    ]


def test_labels() -> None:
    records = _records()
    assert [label(r) for r in records[:4]] == [FEASIBLE, INFEASIBLE, NOT_FOUND, FEASIBLE]
    # a chain longer than the scenario's max_steps proves nothing either way
    assert label(_run("e", "global@16", "step_limit", "step limit of 40 reached")) == NOT_FOUND
    assert label(_run("e", "global@16", "diverged")) == "error"


def test_success_on_the_feasible_tasks_beside_the_raw_rate() -> None:
    text = "\n".join(feasibility_markdown(_records()))
    assert "| global@16 | 4 | 2 | 1 | 1 |" in text
    assert "| global@32 | 4 | 3 | 1 | 0 |" in text  # the label changes with the resolution
    # gp-wadv: 3 of 4 tasks; of the 2 labelled feasible at 16 samples, 1; it reached one
    # provably infeasible task (off the path) and one the planner missed
    assert "| gp-wadv | 3/4 (75 %) | 1/2 (50 %) | 1 | 1 |" in text


def test_no_section_without_a_global_run() -> None:
    assert feasibility_markdown([r for r in _records() if r["method"] == "gp-wadv"]) == []


def test_each_resolution_is_a_task_of_its_own() -> None:
    tasks = collect_tasks(["paper/case1"], ["gp-wadv", "global"], (8, 16))
    assert [t.key for t in tasks] == [
        "paper/paper-case1::gp-wadv",
        "paper/paper-case1::global@8",
        "paper/paper-case1::global@16",
    ]
    assert tasks[1].problem().params.global_samples == 8
    assert tasks[0].problem().params.global_samples == 16  # the scenario's, unused by gp-wadv


def test_bench_feasibility_from_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "bench"
    argv = ["bench", "paper/case1", "paper/dynamic", "--methods", "pinv", "--feasibility"]
    assert main([*argv, "-o", str(out), "--no-figures", "-q"]) == 0
    text = (out / "summary.md").read_text()
    # case 1 is feasible; the dynamic case's circle crosses the tip's path at the nominal time
    assert "| global | 2 | 1 | 1 | 0 |" in text
    assert "| pinv | 1/2 (50 %) | 1/1 (100 %) | 0 | 0 |" in text
    with pytest.raises(SystemExit) as exited:
        main([*argv, "--global-samples", "0", "-o", str(out)])
    assert exited.value.code == 2
    assert "--global-samples: 0 is not a whole number >= 1" in capsys.readouterr().err
