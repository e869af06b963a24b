"""Running a benchmark: every task planned once, on a local process pool or a Dask cluster, each
finished run appended to ``runs.jsonl`` at once, so an interrupted benchmark resumes where it
stopped."""

from __future__ import annotations

import json
import math
import os
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import as_completed
from pathlib import Path
from typing import Any

from sidestep.bench.address import scheduler_address
from sidestep.bench.tasks import BenchTask
from sidestep.errors import BenchError, OutputError, OutputWarning

#: One JSON record per finished run, appended as runs finish.
RUNS_FILE = "runs.jsonl"

#: The summary keys a run record carries (see `sidestep.planning.metrics.summarize`).
METRIC_KEYS = (
    "status",
    "reason",
    "reached",
    "steps",
    "duration",
    "waypoints_reached",
    "waypoints_total",
    "min_clearance",
    "time_in_zone",
    "steps_in_zone",
    "steps_tip_in_zone",
    "rms_path_deviation",
    "max_path_deviation",
    "max_joint_speed",
    "max_joint_accel",
    "max_interior_accel_ratio",
    "max_joint_jerk",
    "chatter",
    "reversals",
    "wall_time_s",
    "wall_time_per_step_s",
)

Record = dict[str, Any]
ProgressCallback = Callable[[Record], None]

#: How a finished run can end (`sidestep.planning.trajectory.Status`).
STATUSES = ("reached", "collision", "stalled", "step_limit", "diverged", "no_plan")

#: The text fields of a finished run's record; every other of its `METRIC_KEYS` but
#: ``reached`` (a bool) is a finite number or null.
_TEXT_KEYS = ("key", "digest", "suite", "scenario", "method", "status")


def record_problem(record: Record) -> str | None:
    """What makes ``record`` (a line of ``runs.jsonl``) unusable as a finished run, or None.

    A finished run has every key of `_TEXT_KEYS` as text, a status of `STATUSES`, ``reason``
    text or null, ``reached`` a bool and every other of `METRIC_KEYS` a finite number or null.
    """
    for key in _TEXT_KEYS:
        if not isinstance(record.get(key), str):
            return f"{key!r} is missing or not text"
    if record["status"] not in STATUSES:
        return f"status {record['status']!r} is not one of {', '.join(STATUSES)}"
    for key in METRIC_KEYS:
        if key not in record:
            return f"{key!r} is missing"
        value = record[key]
        if key in _TEXT_KEYS:
            continue
        if key == "reason":
            ok = value is None or isinstance(value, str)
        elif key == "reached":
            ok = isinstance(value, bool)
        else:
            ok = value is None or (
                isinstance(value, int | float)
                and not isinstance(value, bool)
                and math.isfinite(value)
            )
        if not ok:
            return f"{key!r} is {value!r}"
    return None


def run_task(task: BenchTask) -> Record:
    """Plan one task and return its run record (a failed plan is a record like any other; an
    exception inside the planner, a bug, is a record with status ``error`` and its traceback)."""
    from sidestep.planning.metrics import summarize
    from sidestep.planning.planner import plan

    record: Record = {
        "key": task.key,
        "digest": task.digest,
        "suite": task.suite,
        "scenario": task.scenario,
        "method": task.label,
    }
    try:
        problem = task.problem()
        record |= {
            "robot": problem.chain.name,
            "joints": problem.chain.n_joints,
            "obstacles": len(problem.obstacles),
            "moving": problem.obstacles.moving,
        }
        summary = summarize(problem, plan(problem, task.method))
    except Exception as error:  # a bug in a method: kept as a result, the benchmark goes on
        return record | {
            "status": "error",
            "reason": f"{error.__class__.__name__}: {error}",
            "reached": False,
            "traceback": traceback.format_exc(),
        }
    return record | {key: summary[key] for key in METRIC_KEYS}


def _finished_lines(path: Path) -> Iterator[tuple[int, str, Record]]:
    """``(line number, key, record)`` of every line of ``path`` (a ``runs.jsonl``) that could be
    a finished run: a JSON object with a text key and a status other than ``error`` (a run that
    raised, a method's bug, is run again). A line cut short by an interruption is left out.

    Raises:
        BenchError: the file cannot be read.
    """
    if not path.exists():
        return
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as error:
        raise BenchError(f"{path}: cannot be read ({error.strerror})") from None
    for number, line in enumerate(text.splitlines(), start=1):
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            continue
        if not isinstance(record, dict) or not isinstance(record.get("key"), str):
            continue
        if record.get("status") != "error":
            yield number, record["key"], record


def recorded_digests(out: Path) -> dict[str, str]:
    """The digest of every finished run in ``out/runs.jsonl`` (one `load_records` would keep if
    its task's digest is the same), by key: what `sidestep.bench.tasks.collect_tasks` need not
    validate again.

    Raises:
        BenchError: the file cannot be read.
    """
    return {
        key: record["digest"]
        for _, key, record in _finished_lines(out / RUNS_FILE)
        if record_problem(record) is None
    }


def load_records(out: Path, tasks: Sequence[BenchTask]) -> dict[str, Record]:
    """The finished runs in ``out/runs.jsonl`` that belong to these tasks, by key.

    A run counts only if its scenario and sidestep are unchanged (same digest); a line cut short
    by an interruption, or a run that ended in ``error`` (an exception in a method), is redone.
    So is a record of one of these tasks that is not a finished run (`record_problem`: a field
    missing, NaN, of the wrong type), with an `OutputWarning` naming its line.

    Raises:
        BenchError: the file cannot be read.
    """
    path = out / RUNS_FILE
    wanted = {task.key: task.digest for task in tasks}
    records: dict[str, Record] = {}
    for number, key, record in _finished_lines(path):
        if key not in wanted or record.get("digest") != wanted[key]:
            continue
        problem = record_problem(record)
        if problem is None:
            records[key] = record
        else:
            warnings.warn(
                OutputWarning(f"{path}: line {number}: {problem}; {key} is run again"),
                stacklevel=2,
            )
    return records


def _local(tasks: Sequence[BenchTask], jobs: int) -> Iterator[Record]:
    """The runs here, or the first here and the rest on ``jobs`` processes, which inherit (or,
    spawned, load) the kernels it compiled: a cold cache is compiled once, not in every worker."""
    if jobs == 1 or len(tasks) <= 1:
        yield from map(run_task, tasks)
        return
    from sidestep.planning.batch import process_pool

    yield run_task(tasks[0])
    pool = process_pool(min(jobs, len(tasks) - 1))
    try:
        futures = [pool.submit(run_task, task) for task in tasks[1:]]
        for future in as_completed(futures):
            yield future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _dask(tasks: Sequence[BenchTask], scheduler: str, timeout: float) -> Iterator[Record]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise BenchError(
            "--scheduler needs dask.distributed: pip install 'sidestep[dask]'"
        ) from None
    try:
        client = Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError) as error:
        raise BenchError(f"cannot reach the Dask scheduler at {scheduler}: {error}") from None
    except (ValueError, TypeError):
        raise BenchError(
            f"{scheduler!r} is not a scheduler address such as tcp://HOST:PORT"
        ) from None
    try:
        futures = client.map(run_task, list(tasks), pure=False)
        for future in dask_completed(futures):
            try:
                record = future.result()
            except Exception as error:  # a worker lost or unable to run sidestep
                raise BenchError(
                    f"the Dask cluster at {scheduler} failed a run ({error.__class__.__name__}: "
                    f"{error}); finished runs are kept: run the same command again to resume"
                ) from None
            yield record
    finally:
        client.close()


def run_bench(
    tasks: Sequence[BenchTask],
    out: Path,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: ProgressCallback | None = None,
    connect_timeout: float = 10.0,
) -> list[Record]:
    """Plan every task not already finished in ``out`` and return all their records, in the
    tasks' order.

    Args:
        tasks: what to run (`sidestep.bench.tasks.collect_tasks`).
        out: the benchmark's folder; created if missing. Runs finished there before (same
            task, same scenario) are kept and not redone.
        jobs: local worker processes (ignored with ``scheduler``).
        scheduler: the address of a running Dask scheduler (``tcp://HOST:PORT``): the tasks go
            to its workers, which need sidestep installed.
        progress: called with every record as it finishes (and once per run kept from before).
        connect_timeout: s to wait for the Dask scheduler.

    Raises:
        BenchError: the folder cannot be written, ``scheduler`` is not an address (checked even
            when nothing is left to run), or the cluster cannot be reached or fails.
        OutputError: ``runs.jsonl`` cannot be written (a full disk: "no space left writing").
    """
    if scheduler is not None:
        try:
            scheduler = scheduler_address(scheduler)
        except ValueError as error:
            raise BenchError(str(error)) from None
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise BenchError(f"{out}: cannot create the benchmark folder ({error.strerror})") from None
    done = load_records(out, tasks)
    for record in done.values():
        if progress is not None:
            progress(record)
    pending = [task for task in tasks if task.key not in done]
    if not pending:
        results: Iterable[Record] = ()
    elif scheduler is not None:
        results = _dask(pending, scheduler, connect_timeout)
    else:
        results = _local(pending, jobs)
    try:
        _append(out / RUNS_FILE, results, done, progress)
    except OSError as error:
        raise OutputError.writing(out / RUNS_FILE, error) from None
    return [done[task.key] for task in tasks]


def _append(
    path: Path,
    results: Iterable[Record],
    done: dict[str, Record],
    progress: ProgressCallback | None,
) -> None:
    """Append every record as it arrives (flushed to disk at once) and note it in ``done``."""
    with path.open("a", encoding="utf-8") as stream:
        if stream.tell() and not path.read_bytes().endswith(b"\n"):
            stream.write("\n")  # end the line an interruption cut short
        for record in results:
            record["finished"] = time.time()
            stream.write(json.dumps(record, allow_nan=False) + "\n")
            stream.flush()
            os.fsync(stream.fileno())
            done[record["key"]] = record
            if progress is not None:
                progress(record)
