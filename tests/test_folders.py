"""Results folders: sidestep replaces only what its marker lists, never a file it did not write."""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sidestep import load_scenario, plan
from sidestep.cli import EXIT_BAD_INPUT, EXIT_OK, main
from sidestep.errors import OutputError
from sidestep.folders import MARKER, StagingFolder, clean_leftovers, listed_files
from sidestep.outputs import write_results

RUN = ["run", "paper/case2", "--no-figures", "-q"]


def _tree(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def test_a_folder_with_a_look_alike_summary_is_never_touched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The issue's reproduction: summary.json with scenario, method and status, and a data/."""
    other = tmp_path / "other" / "paper-case2"
    (other / "data").mkdir(parents=True)
    (other / "summary.json").write_text('{"scenario":"x","method":"m","status":"done"}')
    (other / "data" / "weights.bin").write_text("w")
    before = _tree(other)
    assert main([*RUN, "-o", str(tmp_path / "other")]) == EXIT_BAD_INPUT
    assert f"no {MARKER}" in capsys.readouterr().err
    assert _tree(other) == before
    assert sorted(p.name for p in (tmp_path / "other").iterdir()) == ["paper-case2"]


def test_a_forged_or_broken_marker_is_not_sidesteps(tmp_path: Path) -> None:
    for text in ("", "[]", '{"files": []}', '{"written_by": "sidestep", "files": "x"}'):
        (tmp_path / MARKER).write_text(text)
        assert listed_files(tmp_path) is None
    (tmp_path / MARKER).write_text('{"written_by": "sidestep", "files": ["a", "../b", "c/d"]}')
    assert listed_files(tmp_path) == ["a"]


def test_a_users_file_in_a_results_folder_survives_a_rerun(tmp_path: Path) -> None:
    assert main([*RUN, "-o", str(tmp_path)]) == EXIT_OK
    folder = tmp_path / "paper-case2"
    files = listed_files(folder)
    assert files is not None
    assert sorted(files) == sorted(p.name for p in folder.iterdir() if p.name != MARKER)
    (folder / "notes.txt").write_text("mine")
    (folder / "extra").mkdir()
    (folder / "extra" / "data.bin").write_bytes(b"\x00\x01")
    assert main([*RUN, "-o", str(tmp_path)]) == EXIT_OK
    assert (folder / "notes.txt").read_text() == "mine"
    assert (folder / "extra" / "data.bin").read_bytes() == b"\x00\x01"
    assert listed_files(folder) == files  # the user's files are kept, never listed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper-case2"]  # nothing hidden left


def test_figures_are_listed(tmp_path: Path) -> None:
    problem = load_scenario("paper/case2").problem
    folder = write_results(problem, plan(problem), tmp_path)
    assert set(listed_files(folder) or ()) == {p.name for p in folder.iterdir()} - {MARKER}
    assert "snapshots.png" in (listed_files(folder) or ())


def _leftover(out: Path, name: str, files: dict[str, str]) -> Path:
    """A staging folder as a killed run leaves it: files announced, some written, unlocked."""
    staging = StagingFolder(out, name)
    for path in staging.add(*files):
        path.write_text(files[path.name])
    staging.close()
    return staging.path


def test_leftovers_of_a_killed_run_are_cleaned_but_foreign_files_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    dead = _leftover(tmp_path, "paper-case2", {"trajectory.csv": "half"})
    kept = _leftover(tmp_path, "paper-case1", {"summary.json": "{}"})
    (kept / "mine.txt").write_text("a user's file in a hidden folder")
    lookalike = tmp_path / ".paper-case2.abcdefgh.staging"  # the name, but no marker
    lookalike.mkdir()
    (lookalike / "trajectory.csv").write_text("not sidestep's")
    assert main([*RUN, "-o", str(tmp_path)]) == EXIT_OK
    assert "kept, it holds files sidestep did not write" in capsys.readouterr().err
    assert not dead.exists()
    assert sorted(p.name for p in kept.iterdir()) == ["mine.txt"]
    assert (lookalike / "trajectory.csv").read_text() == "not sidestep's"


def test_a_swap_cut_short_gets_its_old_results_back(tmp_path: Path) -> None:
    assert main([*RUN, "-o", str(tmp_path)]) == EXIT_OK
    before = _tree(tmp_path / "paper-case2")
    retired = tmp_path / ".paper-case2.k1ll3d_9.retired"
    (tmp_path / "paper-case2").rename(retired)  # killed between the two renames
    clean_leftovers(tmp_path)
    assert _tree(tmp_path / "paper-case2") == before
    assert not retired.exists()


def _hold_staging(out: Path, ready: multiprocessing.synchronize.Event) -> None:
    staging = StagingFolder(out, "paper-case2")
    staging.add("trajectory.csv")[0].write_text("being written")
    ready.set()
    time.sleep(60)


def test_a_live_writers_staging_folder_is_left_alone(tmp_path: Path) -> None:
    context = multiprocessing.get_context("fork")
    ready = context.Event()
    writer = context.Process(target=_hold_staging, args=(tmp_path, ready))
    writer.start()
    try:
        assert ready.wait(30)
        (live,) = tmp_path.glob(".paper-case2.*.staging")
        clean_leftovers(tmp_path)
        assert (live / "trajectory.csv").read_text() == "being written"
    finally:
        writer.kill()
        writer.join()
    clean_leftovers(tmp_path)  # its writer is dead now
    assert not live.exists()


def test_a_read_only_output_is_refused_before_planning(tmp_path: Path) -> None:
    target = tmp_path / "ro"
    target.mkdir()
    mount = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(target)], capture_output=True
    )
    if mount.returncode != 0:
        pytest.skip(f"cannot mount a read-only tmpfs: {mount.stderr.decode().strip()}")
    try:
        started = time.monotonic()
        result = subprocess.run(
            [sys.executable, "-m", "sidestep.cli", "run", "paper/case2", "-o", str(target / "o")],
            capture_output=True,
            text=True,
        )
        assert result.returncode == EXIT_BAD_INPUT, result.stderr
        assert "cannot write results there" in result.stderr
        assert "Traceback" not in result.stderr
        assert "paper-case2: reached" not in result.stdout
        assert time.monotonic() - started < 60
    finally:
        subprocess.run(["umount", str(target)], check=True)


def _commit_together(out: Path, barrier: multiprocessing.synchronize.Barrier, k: int) -> None:
    staging = StagingFolder(out, "same")
    (path,) = staging.add("data.txt")
    path.write_text(f"writer {k}")
    barrier.wait()
    try:
        staging.commit()
    except BaseException as error:  # reported to the parent through the exit code
        print(f"writer {k}: {error!r}", file=sys.stderr)
        os._exit(1)
    os._exit(0)


def test_writers_reaching_the_final_rename_together_do_not_race(tmp_path: Path) -> None:
    """Eight writers of one folder released at once, ten times: every commit succeeds, the
    folder holds one writer's complete results, nothing is left beside it."""
    context = multiprocessing.get_context("fork")
    for _ in range(10):
        barrier = context.Barrier(8)
        writers = [
            context.Process(target=_commit_together, args=(tmp_path, barrier, k)) for k in range(8)
        ]
        for writer in writers:
            writer.start()
        for writer in writers:
            writer.join(60)
        assert [w.exitcode for w in writers] == [0] * 8
        assert (tmp_path / "same" / "data.txt").read_text().startswith("writer ")
        assert sorted(p.name for p in tmp_path.iterdir()) == ["same"]
        assert json.loads((tmp_path / "same" / MARKER).read_text())["files"] == ["data.txt"]


def test_a_foreign_folder_appearing_before_the_swap_is_refused(tmp_path: Path) -> None:
    staging = StagingFolder(tmp_path, "x")
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "theirs").write_text("t")
    with pytest.raises(OutputError, match="appeared meanwhile"):
        staging.commit()
    staging.discard()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x"]
    assert (tmp_path / "x" / "theirs").read_text() == "t"
