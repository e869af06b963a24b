"""Fault injection: kill -9 at random points of `run` and `bench` (and of their workers), a full
disk (a small tmpfs where mounting is possible, else ENOSPC injected), concurrent writers. Each
asserts no data loss, no foreign file touched and the leftovers cleaned by the next run."""

from __future__ import annotations

import csv
import errno
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import yaml

import sidestep.bench.report as bench_report
import sidestep.outputs as outputs
from sidestep.bench.run import RUNS_FILE
from sidestep.cli import EXIT_BAD_INPUT, EXIT_OK, main
from sidestep.folders import MARKER, listed_files
from test_bench import SMALL

SIDESTEP = [sys.executable, "-m", "sidestep.cli"]
RUN = ["run", "paper/case2", "-q"]
NAMES = ("paper-case2",)


def _suite(folder: Path, count: int) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for k in range(count):
        doc = dict(SMALL, name=f"small-{k}", q0=[0.3 + 0.02 * k, 0.4, 0.4])
        (folder / f"small-{k}.yaml").write_text(yaml.safe_dump(doc))
    return folder


def _tree(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def _complete(folder: Path) -> bool:
    """A results folder as sidestep leaves it: the marker, every listed file there, whole."""
    files = listed_files(folder)
    if files is None or not all((folder / f).is_file() for f in files):
        return False
    json.loads((folder / "summary.json").read_text())
    np.load(folder / "trajectory.npz")
    return True


def _hidden(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith("."))


@contextmanager
def _tmpfs(folder: Path, size: str) -> Iterator[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    mount = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True
    )
    if mount.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mount.stderr.decode().strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=False)


def _fill(folder: Path) -> Path:
    """Fill the file system of ``folder`` to the last byte with a file of nobody's."""
    filler = folder / "filler.bin"
    descriptor = os.open(filler, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    try:
        for chunk in (1 << 16, 4096, 1):
            try:
                while True:
                    os.write(descriptor, b"\xff" * chunk)
            except OSError as error:
                assert error.errno == errno.ENOSPC
    finally:
        os.close(descriptor)
    return filler


def test_a_full_disk_in_run_is_exit_2_and_old_results_stay(tmp_path: Path) -> None:
    with _tmpfs(tmp_path / "disk", "1m") as disk:
        out = disk / "out"
        assert main([*RUN, "--no-figures", "-o", str(out)]) == EXIT_OK
        old = {name: _tree(out / name) for name in NAMES}
        filler = _fill(disk)
        size = filler.stat().st_size
        result = subprocess.run(
            [*SIDESTEP, *RUN, "--no-figures", "-o", str(out)], capture_output=True, text=True
        )
        assert result.returncode == EXIT_BAD_INPUT, result.stderr
        assert "no space left writing" in result.stderr
        assert "Traceback" not in result.stderr
        assert {name: _tree(out / name) for name in old} == old
        assert filler.stat().st_size == size
        assert _hidden(out) == []
        filler.unlink()
        assert main([*RUN, "--no-figures", "-o", str(out)]) == EXIT_OK
        assert all(_complete(out / name) for name in old)


def test_a_full_disk_injected_in_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Where no tmpfs can be mounted: ENOSPC raised by the writing of trajectory.npz."""
    assert main([*RUN, "--no-figures", "-o", str(tmp_path)]) == EXIT_OK
    old = _tree(tmp_path / "paper-case2")

    def full(*args: object, **kwargs: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(outputs, "_write_npz", full)
    capsys.readouterr()
    assert main([*RUN, "--no-figures", "-o", str(tmp_path)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert f"no space left writing {tmp_path / 'paper-case2' / 'trajectory.npz'}" in err
    assert _tree(tmp_path / "paper-case2") == old
    assert _hidden(tmp_path) == []


def _stale(table: Path) -> None:
    """Make a bench table differ from what a resume would write, so that the resume writes it."""
    table.write_text(table.read_text() + "stale,\n")


def test_a_full_disk_in_bench_is_exit_2_and_the_old_report_stays(tmp_path: Path) -> None:
    suite = _suite(tmp_path / "s", 2)
    with _tmpfs(tmp_path / "disk", "1m") as disk:
        out = disk / "bench"
        argv = ["bench", str(suite), "--methods", "pinv", "--no-figures", "-q", "-o", str(out)]
        assert main(argv) == EXIT_OK
        _stale(out / "results.csv")  # so the resume has a table to write (unchanged ones are not)
        old = _tree(out)
        _fill(disk)
        result = subprocess.run([*SIDESTEP, *argv], capture_output=True, text=True)
        assert result.returncode == EXIT_BAD_INPUT, result.stderr
        assert f"no space left writing {out / 'results.csv'}" in result.stderr
        assert "Traceback" not in result.stderr
        assert _tree(out) == old


def test_a_full_disk_injected_in_bench(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["bench", str(_suite(tmp_path / "s", 1)), "--methods", "pinv", "--no-figures", "-q"]
    assert main([*argv, "-o", str(tmp_path / "b")]) == EXIT_OK
    _stale(tmp_path / "b" / "results.csv")
    old = _tree(tmp_path / "b")

    def full(path: Path, data: bytes) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(bench_report, "write_atomically", full)
    capsys.readouterr()
    assert main([*argv, "-o", str(tmp_path / "b")]) == EXIT_BAD_INPUT
    assert f"no space left writing {tmp_path / 'b' / 'results.csv'}" in capsys.readouterr().err
    assert _tree(tmp_path / "b") == old


def _start(argv: list[str]) -> subprocess.Popen[bytes]:
    return subprocess.Popen([*SIDESTEP, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def test_kill_9_at_random_points_of_run_loses_nothing(tmp_path: Path) -> None:
    """Killed at random instants while planning and writing (with figures, the longest
    writes): each folder is the old results or the new ones, whole; a user's files in the
    results folder and beside it are untouched; the next run leaves nothing hidden behind."""
    out = tmp_path / "out"
    argv = [*RUN, "-o", str(out)]
    assert main(argv) == EXIT_OK
    notes = out / "paper-case2" / "notes.txt"
    notes.write_text("mine")
    beside = out / "theirs.txt"
    beside.write_text("theirs")
    rng = np.random.default_rng(13)
    started = time.monotonic()
    first = _start(argv)
    first.communicate()
    whole = time.monotonic() - started  # one run's wall time, the range of the kill instants
    for delay in rng.uniform(0.3 * whole, 1.05 * whole, 4):
        process = _start(argv)
        time.sleep(delay)
        process.send_signal(signal.SIGKILL)
        process.wait()
        for name in NAMES:
            assert _complete(out / name), (delay, sorted(p.name for p in out.iterdir()))
        assert notes.read_text() == "mine" and beside.read_text() == "theirs"
    assert main(argv) == EXIT_OK
    assert _hidden(out) == []
    assert notes.read_text() == "mine" and beside.read_text() == "theirs"


def _bench_rows(out: Path) -> list[dict[str, str]]:
    return list(csv.DictReader((out / "results.csv").open()))


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def test_kill_9_of_bench_and_of_its_workers_then_resume(tmp_path: Path) -> None:
    """The benchmark killed at random instants (itself, or one of its workers): every later
    run resumes, and the last one's report has every run once, as a clean benchmark's."""
    suite = _suite(tmp_path / "s", 6)
    argv = ["bench", str(suite), "--methods", "pinv,gp-wadv", "--no-figures", "-q"]
    assert main([*argv, "-o", str(tmp_path / "clean")]) == EXIT_OK
    out = tmp_path / "b"
    rng = np.random.default_rng(7)
    for trial in range(4):
        process = _start([*argv, "-j", "2", "-o", str(out)])
        time.sleep(rng.uniform(0.5, 3.0))
        workers = _children(process.pid)
        if trial % 2 and workers:
            os.kill(workers[0], signal.SIGKILL)  # a worker dies: the parent stops, in one line
            _, err = process.communicate(timeout=120)
            assert process.returncode in (EXIT_OK, EXIT_BAD_INPUT), err
            assert b"Traceback" not in err
        else:
            process.send_signal(signal.SIGKILL)
            process.wait()
        lines = (out / RUNS_FILE).read_text().splitlines() if (out / RUNS_FILE).exists() else []
        for line in lines[:-1]:  # only the last line can be cut short
            json.loads(line)
        deadline = time.monotonic() + 10
        while any(map(_alive, workers)) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(map(_alive, workers)), "a worker outlived its benchmark"
    assert main([*argv, "-o", str(out)]) == EXIT_OK
    keys = [(r["suite"], r["scenario"], r["method"]) for r in _bench_rows(out)]
    clean = [(r["suite"], r["scenario"], r["method"], r["status"]) for r in _bench_rows(out)]
    assert len(keys) == len(set(keys)) == 12
    assert clean == [
        (r["suite"], r["scenario"], r["method"], r["status"])
        for r in _bench_rows(tmp_path / "clean")
    ]


def test_killing_the_parent_of_run_j2_kills_its_workers(tmp_path: Path) -> None:
    suite = _suite(tmp_path / "s", 8)
    files = sorted(str(p) for p in suite.glob("*.yaml"))
    process = _start(["run", *files, "-j", "2", "--no-figures", "-q", "-o", str(tmp_path / "o")])
    deadline = time.monotonic() + 60
    workers: list[int] = []
    while len(workers) < 2 and time.monotonic() < deadline and process.poll() is None:
        workers = _children(process.pid)
        time.sleep(0.05)
    if len(workers) < 2:
        pytest.skip("the run ended before its workers could be seen")
    process.send_signal(signal.SIGKILL)
    process.wait()
    deadline = time.monotonic() + 10
    while any(map(_alive, workers)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(map(_alive, workers))


def test_concurrent_runs_into_one_folder(tmp_path: Path) -> None:
    """Three `sidestep run`s of the same scenarios into one folder at once: all succeed, the
    folders are whole, nothing is left beside them."""
    argv = ["run", "paper/case2", "paper/case1", "--no-figures", "-q", "-o", str(tmp_path)]
    processes = [_start(argv) for _ in range(3)]
    errors = [p.communicate(timeout=120)[1] for p in processes]
    assert [p.returncode for p in processes] == [EXIT_OK] * 3, errors
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper-case1", "paper-case2"]
    assert all(_complete(tmp_path / name) for name in ("paper-case1", "paper-case2"))
    assert all((tmp_path / n / MARKER).is_file() for n in ("paper-case1", "paper-case2"))
