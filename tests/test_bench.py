"""sidestep bench: tasks from suites, runs on a pool or a Dask cluster, resuming, reports."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import pytest
import yaml

import sidestep.bench.run as bench_run
from sidestep.bench.report import aggregate, class_success, write_report
from sidestep.bench.run import RUNS_FILE, recorded_digests, run_bench
from sidestep.bench.tasks import collect_tasks
from sidestep.cli import main
from sidestep.errors import BenchError, ScenarioError

#: A small planar scene: 3 unit links, a circle beside the path, 20-odd steps.
SMALL: dict[str, Any] = {
    "name": "small",
    "robot": {"type": "planar", "link_lengths": [1.0, 1.0, 1.0]},
    "q0": [0.3, 0.4, 0.4],
    "path": {"waypoints": [[1.6, 1.6]], "step": 0.05},
    "obstacles": [{"center": [2.3, 0.6], "radius": 0.3}],
    "avoidance": {"safety_radius": 0.8, "full_priority_radius": 0.5, "escape_speed": 0.5},
    "max_steps": 200,
}


def _suite(folder: Path, count: int = 2) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for k in range(count):
        doc = dict(SMALL, name=f"small-{k}", q0=[0.3 + 0.05 * k, 0.4, 0.4])
        (folder / f"small-{k}.yaml").write_text(yaml.safe_dump(doc))
    return folder


def test_tasks_come_from_folders_files_and_builtin_names(tmp_path: Path) -> None:
    suite = _suite(tmp_path / "mine", 2)
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump(dict(SMALL, name="other")))
    tasks = collect_tasks([str(suite), str(other), "paper/case1"], ["gp-wadv", "pinv"])
    assert [t.key for t in tasks] == [
        "mine/small-0::gp-wadv",
        "mine/small-0::pinv",
        "mine/small-1::gp-wadv",
        "mine/small-1::pinv",
        f"{tmp_path.name}/other::gp-wadv",
        f"{tmp_path.name}/other::pinv",
        "paper/paper-case1::gp-wadv",
        "paper/paper-case1::pinv",
    ]
    assert tasks[0].load().problem.chain.n_joints == 3


def test_bad_suites_are_refused_before_anything_runs(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    with pytest.raises(ScenarioError, match="without scenario files"):
        collect_tasks([str(tmp_path / "empty")], ["pinv"])
    suite = _suite(tmp_path / "dup", 1)
    (suite / "copy.yaml").write_text(yaml.safe_dump(dict(SMALL, name="small-0")))
    with pytest.raises(ScenarioError, match="also the name"):
        collect_tasks([str(suite)], ["pinv"])
    bad = tmp_path / "bad" / "x.yaml"
    bad.parent.mkdir()
    bad.write_text(yaml.safe_dump(dict(SMALL, max_steps=-1)))
    with pytest.raises(ScenarioError, match="max_steps"):
        collect_tasks([str(bad)], ["pinv"])


def _counting(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    planned: list[str] = []
    real = bench_run.run_task

    def counted(task: Any) -> dict[str, Any]:
        planned.append(task.key)
        return real(task)

    monkeypatch.setattr(bench_run, "run_task", counted)
    return planned


def test_an_interrupted_benchmark_resumes_without_redoing_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    tasks = collect_tasks([str(_suite(tmp_path / "s", 2))], ["gp-wadv", "pinv"])
    out = tmp_path / "out"
    first = run_bench(tasks, out)
    lines = (out / RUNS_FILE).read_text().splitlines()
    assert len(lines) == 4
    # as if interrupted while writing the third record
    (out / RUNS_FILE).write_text("\n".join(lines[:2]) + "\n" + lines[2][: len(lines[2]) // 2])
    planned = _counting(monkeypatch)
    again = run_bench(tasks, out)
    assert planned == [tasks[2].key, tasks[3].key]
    assert [r["key"] for r in again] == [t.key for t in tasks]
    assert [r["status"] for r in again] == [r["status"] for r in first]
    # nothing left to do
    planned.clear()
    run_bench(tasks, out)
    assert planned == []
    # a changed scenario is planned again; the other is kept
    doc = yaml.safe_load((tmp_path / "s" / "small-1.yaml").read_text())
    doc["max_steps"] = 150
    (tmp_path / "s" / "small-1.yaml").write_text(yaml.safe_dump(doc))
    changed = collect_tasks([str(tmp_path / "s")], ["gp-wadv", "pinv"])
    run_bench(changed, out)
    assert planned == [changed[2].key, changed[3].key]


def _validations(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The sources `collect_tasks` validates (builds a `Scenario` of), in order, from now on."""
    import sidestep.bench.tasks as bench_tasks

    validated: list[str] = []
    real = bench_tasks.Scenario.from_dict

    def counted(data: Any, source: str = "<dict>", folder: Any = None) -> Any:
        validated.append(Path(source).name)
        return real(data, source, folder)

    monkeypatch.setattr(bench_tasks.Scenario, "from_dict", counted)
    return validated


def test_a_resume_builds_no_problem_for_recorded_scenarios(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A scenario whose runs are all recorded with its digest is neither validated nor built
    again, and its tasks are those of a full collection; an edited scenario, or a changed
    sidestep, is validated and planned again."""
    import sidestep.bench.tasks as bench_tasks

    suite = _suite(tmp_path / "s", 2)
    out = tmp_path / "out"
    methods = ["gp-wadv", "pinv"]
    full = collect_tasks([str(suite)], methods)
    run_bench(full, out)
    validated = _validations(monkeypatch)
    resumed = collect_tasks([str(suite)], methods, recorded=recorded_digests(out))
    assert validated == []
    assert resumed == full
    # one run missing: its scenario is validated again
    lines = (out / RUNS_FILE).read_text().splitlines()
    (out / RUNS_FILE).write_text("\n".join(lines[:3]) + "\n")
    assert collect_tasks([str(suite)], methods, recorded=recorded_digests(out)) == full
    assert validated == ["small-1.yaml"]
    run_bench(full, out)
    # an edited scenario
    validated.clear()
    doc = yaml.safe_load((suite / "small-0.yaml").read_text())
    doc["max_steps"] = 150
    (suite / "small-0.yaml").write_text(yaml.safe_dump(doc))
    edited = collect_tasks([str(suite)], methods, recorded=recorded_digests(out))
    assert validated == ["small-0.yaml"]
    planned = _counting(monkeypatch)
    run_bench(edited, out)
    assert planned == [edited[0].key, edited[1].key]
    # a changed sidestep: every scenario validated and planned again
    validated.clear()
    planned.clear()
    monkeypatch.setattr(bench_tasks, "code_fingerprint", lambda: "another version")
    changed = collect_tasks([str(suite)], methods, recorded=recorded_digests(out))
    assert validated == ["small-0.yaml", "small-1.yaml"]
    run_bench(changed, out)
    assert planned == [t.key for t in changed]


def test_a_recorded_scenario_keeps_its_name_checked(tmp_path: Path) -> None:
    """Two recorded scenarios of one suite with one name are still refused."""
    suite = _suite(tmp_path / "s", 1)
    out = tmp_path / "out"
    run_bench(collect_tasks([str(suite)], ["pinv"]), out)
    (suite / "zz-copy.yaml").write_text((suite / "small-0.yaml").read_text())
    with pytest.raises(ScenarioError, match="also the name"):
        collect_tasks([str(suite)], ["pinv"], recorded=recorded_digests(out))


def test_a_no_op_bench_rewrites_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A resume with nothing new leaves the tables byte-identical and the figures as drawn,
    without drawing them; the figures kept are those a full redraw gives; a new run redraws."""
    import sidestep.bench.figures as bench_figures

    suite = _suite(tmp_path / "s", 2)
    out = tmp_path / "out"
    argv = ["bench", str(suite), "--methods", "gp-wadv,pinv", "-o", str(out), "-q"]
    assert main(argv) == 0
    names = ["summary.md", "summary.csv", "results.csv", "success_rate.png", "clearance.png"]
    before = {name: (out / name).read_bytes() for name in names}
    times = {name: (out / name).stat().st_mtime_ns for name in names}
    drawn: list[str] = []
    real = bench_figures.save_figure

    def counted(figure: Any, path: Path) -> None:
        drawn.append(path.name)
        real(figure, path)

    monkeypatch.setattr(bench_figures, "save_figure", counted)
    assert main(argv) == 0
    assert drawn == []
    assert {name: (out / name).read_bytes() for name in names} == before
    assert {name: (out / name).stat().st_mtime_ns for name in names} == times
    # a full redraw gives the same files
    (out / bench_figures.STAMP_FILE).unlink()
    assert main(argv) == 0
    assert drawn == ["success_rate.png", "clearance.png"]
    assert {name: (out / name).read_bytes() for name in names} == before
    # a figure removed or changed is drawn again
    drawn.clear()
    (out / "clearance.png").write_bytes(b"not a png")
    assert main([*argv, "--no-figures"]) == 0
    assert drawn == []
    assert main(argv) == 0
    assert drawn == ["success_rate.png", "clearance.png"]
    assert (out / "clearance.png").read_bytes() == before["clearance.png"]
    # a new run: the tables and figures follow
    drawn.clear()
    (suite / "small-2.yaml").write_text(yaml.safe_dump(dict(SMALL, name="small-2")))
    assert main(argv) == 0
    assert drawn == ["success_rate.png", "clearance.png"]
    assert (out / "results.csv").read_bytes() != before["results.csv"]


def test_local_pool_gives_the_same_records(tmp_path: Path) -> None:
    tasks = collect_tasks([str(_suite(tmp_path / "s", 2))], ["gp-wadv", "mk85"])
    here = run_bench(tasks, tmp_path / "one")
    pooled = run_bench(tasks, tmp_path / "two", jobs=2)
    for a, b in zip(here, pooled, strict=True):
        assert a["key"] == b["key"] and a["status"] == b["status"] and a["steps"] == b["steps"]
        assert a["min_clearance"] == pytest.approx(b["min_clearance"], abs=1e-12)


def test_dask_cluster_runs_the_benchmark(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    tasks = collect_tasks([str(_suite(tmp_path / "s", 2))], ["gp-wadv", "pinv"])
    here = run_bench(tasks, tmp_path / "here")
    with distributed.LocalCluster(
        n_workers=1, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=None
    ) as cluster:
        remote = run_bench(tasks, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert [(r["key"], r["status"], r["steps"]) for r in remote] == [
        (r["key"], r["status"], r["steps"]) for r in here
    ]
    assert len((tmp_path / "dask" / RUNS_FILE).read_text().splitlines()) == 4


def test_a_method_that_raises_is_a_recorded_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sidestep.planning.planner as planner

    def broken(problem: Any, method: str, progress: Any = None) -> Any:
        raise RuntimeError("boom")

    monkeypatch.setattr(planner, "plan", broken)
    tasks = collect_tasks([str(_suite(tmp_path / "s", 1))], ["pinv"])
    (record,) = run_bench(tasks, tmp_path / "out")
    assert record["status"] == "error" and "boom" in record["reason"]
    assert "Traceback" in record["traceback"]


def _records() -> list[dict[str, Any]]:
    def run(scenario: str, method: str, status: str, clearance: float, obstacles: int) -> Any:
        return {
            "suite": "s",
            "scenario": scenario,
            "method": method,
            "status": status,
            "min_clearance": clearance,
            "obstacles": obstacles,
            "moving": False,
            "steps": 10,
            "max_joint_speed": 1.0,
            "wall_time_per_step_s": 1e-4,
        }

    return [
        run("a", "gp-wadv", "reached", 0.3, 1),
        run("b", "gp-wadv", "stalled", 0.1, 2),
        run("a", "pinv", "collision", -0.01, 1),
        run("b", "pinv", "reached", 0.2, 2),
    ]


def test_aggregate_counts_every_outcome() -> None:
    rows = {row["method"]: row for row in aggregate(_records())}
    assert rows["gp-wadv"]["success_rate"] == 0.5 and rows["gp-wadv"]["stalled_rate"] == 0.5
    assert rows["pinv"]["collision_rate"] == 0.5 and rows["pinv"]["success_rate"] == 0.5
    assert rows["pinv"]["min_clearance_median"] == pytest.approx(0.095)
    assert rows["gp-wadv"]["time_per_step_us_median"] == pytest.approx(100.0)
    classes = class_success(_records())
    assert classes["s", "2 obstacles, static"] == {"gp-wadv": (0, 1), "pinv": (1, 1)}


def test_report_files_are_complete(tmp_path: Path) -> None:
    paths = write_report(_records(), tmp_path)
    assert {p.name for p in paths} == {
        "results.csv",
        "summary.csv",
        "summary.md",
        "success_rate.png",
        "clearance.png",
    }
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert [r["status"] for r in rows] == ["reached", "stalled", "collision", "reached"]
    text = (tmp_path / "summary.md").read_text()
    assert "s, 2 obstacles, static: pinv 100.0 % against 0.0 %" in text
    assert not list(tmp_path.glob(".*tmp"))


def test_command_line_bench(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    suite = _suite(tmp_path / "s", 1)
    out = tmp_path / "out"
    assert main(["bench", str(suite), "--methods", "gp-wadv,pinv", "-o", str(out)]) == 0
    assert "| gp-wadv | 1 |" in capsys.readouterr().out
    summary = list(csv.DictReader((out / "summary.csv").open()))
    assert [r["method"] for r in summary] == ["gp-wadv", "pinv"]
    records = [json.loads(line) for line in (out / RUNS_FILE).read_text().splitlines()]
    assert {r["method"] for r in records} == {"gp-wadv", "pinv"}


def test_command_line_bench_refuses_an_unknown_method(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", str(_suite(tmp_path / "s", 1)), "--methods", "gp-wadv,nope"])
    assert exit_info.value.code == 2
    assert "unknown method 'nope'" in capsys.readouterr().err


def test_an_unreachable_scheduler_is_a_bench_error(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    tasks = collect_tasks([str(_suite(tmp_path / "s", 1))], ["pinv"])
    with pytest.raises(BenchError, match=r"cannot reach the Dask scheduler at tcp://127.0.0.1:9"):
        run_bench(tasks, tmp_path / "out", scheduler="tcp://127.0.0.1:9", connect_timeout=0.5)


def test_command_line_bench_into_a_file_is_bad_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "taken").write_text("not a folder")
    code = main(["bench", str(_suite(tmp_path / "s", 1)), "-o", str(tmp_path / "taken"), "-q"])
    assert code == 2
    assert "cannot create the benchmark folder" in capsys.readouterr().err


def test_resume_ignores_foreign_and_malformed_records_and_redoes_errors(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    tasks = collect_tasks([str(_suite(tmp_path / "s", 1))], ["pinv", "gp-wadv"])
    out = tmp_path / "out"
    out.mkdir()
    first, second = tasks
    lines = [
        "{}",
        "[1, 2]",
        json.dumps({"key": first.key}),  # no digest
        json.dumps({"key": first.key, "digest": "stale", "status": "reached"}),
        json.dumps({"key": second.key, "digest": second.digest, "status": "error"}),
        json.dumps({"key": "other/x::pinv", "digest": "d", "status": "reached"}),
    ]
    (out / RUNS_FILE).write_text("\n".join(lines) + "\n")
    planned = _counting(monkeypatch)
    records = run_bench(tasks, out)
    assert planned == [first.key, second.key]
    assert [r["key"] for r in records] == [first.key, second.key]
    assert all(r["status"] != "error" and r["digest"] == first.digest for r in records)


def test_an_unreadable_runs_file_is_a_bench_error(tmp_path: Path) -> None:
    tasks = collect_tasks([str(_suite(tmp_path / "s", 1))], ["pinv"])
    (tmp_path / "out" / RUNS_FILE).mkdir(parents=True)
    with pytest.raises(BenchError, match=r"runs\.jsonl"):
        run_bench(tasks, tmp_path / "out")


@pytest.mark.parametrize(
    "address", ["garbage", "tcp://127.0.0.1", "foo://1.2.3.4:5", "", " ", "tcp://h:0", "h:1:2"]
)
def test_a_malformed_scheduler_address_is_a_bench_error(tmp_path: Path, address: str) -> None:
    tasks = collect_tasks([str(_suite(tmp_path / "s", 1))], ["pinv"])
    with pytest.raises(BenchError, match="is not a scheduler address such as tcp://HOST:PORT"):
        run_bench(tasks, tmp_path / "out", scheduler=address, connect_timeout=0.5)
    # checked even when nothing is left to run, on the command line too
    run_bench(tasks, tmp_path / "out")
    with pytest.raises(BenchError, match="not a scheduler address"):
        run_bench(tasks, tmp_path / "out", scheduler=address)
    argv = ["bench", str(tmp_path / "s"), "--methods", "pinv", "-o", str(tmp_path / "out")]
    with pytest.raises(SystemExit) as exited:
        main([*argv, "--scheduler", address, "-q"])
    assert exited.value.code == 2


def _summary_without_times(out: Path) -> list[dict[str, str]]:
    rows = list(csv.DictReader((out / "summary.csv").open()))
    return [{k: v for k, v in row.items() if k != "time_per_step_us_median"} for row in rows]


def test_a_hand_edited_record_is_run_again_with_a_warning(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A valid-JSON record without its fields, or with a NaN clearance: no KeyError, no
    shifted percentile; the run is redone and the report is the one of a clean benchmark."""
    suite = _suite(tmp_path / "s", 2)
    argv = ["bench", str(suite), "--methods", "pinv", "--no-figures", "-q"]
    assert main([*argv, "-o", str(tmp_path / "clean")]) == 0
    clean = _summary_without_times(tmp_path / "clean")
    out = tmp_path / "edited"
    assert main([*argv, "-o", str(out)]) == 0
    first, second = (json.loads(line) for line in (out / RUNS_FILE).read_text().splitlines())
    del first["suite"], first["status"]
    second["min_clearance"] = float("nan")
    (out / RUNS_FILE).write_text(
        json.dumps(first) + "\n" + json.dumps(second) + "\n" + '{"key": 3}\n[1]\n'
    )
    planned = _counting(monkeypatch)
    capsys.readouterr()
    assert main([*argv, "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "Traceback" not in err and "KeyError" not in err
    assert "line 1: 'suite' is missing or not text; s/small-0::pinv is run again" in err
    assert "line 2: 'min_clearance' is nan; s/small-1::pinv is run again" in err
    assert sorted(planned) == ["s/small-0::pinv", "s/small-1::pinv"]
    assert _summary_without_times(out) == clean


def test_nan_clearances_do_not_shift_the_percentiles() -> None:
    runs = [
        {"suite": "s", "method": "m", "status": "reached", "min_clearance": c}
        for c in [float("nan")] * 3 + [0.5, 0.1, 0.3, float("inf")]
    ]
    (row,) = aggregate(runs)
    assert row["min_clearance_p05"] == 0.1
    assert row["min_clearance_median"] == 0.3


def test_time_in_zones_never_exceeds_the_plan(tmp_path: Path) -> None:
    tasks = collect_tasks([str(_suite(tmp_path / "s", 2)), "paper/dynamic"], ["gp-wadv", "pinv"])
    for record in run_bench(tasks, tmp_path / "out"):
        assert 0.0 <= record["time_in_zone"] <= record["duration"] + 1e-12
        assert record["steps_in_zone"] <= record["steps"]
