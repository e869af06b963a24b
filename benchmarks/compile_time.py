"""The first run's compile: how long, where the time goes, and what `sidestep warmup` changes.

Usage: python benchmarks/compile_time.py [--out benchmarks/results/compile_time.md]
       [--json benchmarks/results/compile_time.json]

Each row is a fresh process of the console script, timed from outside (wall and CPU of the
child), on an empty numba cache (a temporary ``NUMBA_CACHE_DIR``) and then on what it left:

1. ``sidestep run paper/case1`` cold, then the same again (warm);
2. on another empty cache, ``sidestep warmup`` cold, then ``sidestep run paper/case1`` (the first
   run after a warmup), then ``sidestep warmup`` again (warm: it only loads).

Where the time goes: the first cold run is made again in this process with a listener on
numba's ``numba:compile`` event (broadcast for every compile, nested ones inside their
caller's), on a third empty cache; the table gives each sidestep kernel's own time (its compile
less that of the kernels it compiled inside it) and the outermost compiles (what Python called).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

from _common import machine_info, report

SIDESTEP = [sys.executable, "-m", "sidestep.cli"]
CASE1 = ["run", "paper/case1"]

#: Run in a child on an empty cache: record every compile of a CLI command, print it as JSON.
PROBE = """
import json, sys, time
from numba.core import event
from sidestep.cli import main
records, stack = [], []

class Listener(event.Listener):
    def on_start(self, ev):
        f = ev.data["dispatcher"].py_func
        stack.append((f"{f.__module__}.{f.__qualname__}", time.perf_counter(), len(stack)))

    def on_end(self, ev):
        name, start, depth = stack.pop()
        records.append({"name": name, "seconds": time.perf_counter() - start, "depth": depth})

event.register("numba:compile", Listener())
start = time.perf_counter()
main(sys.argv[1:])
print(json.dumps({"total": time.perf_counter() - start, "records": records}))
"""


def timed(arguments: list[str], cache: str) -> dict[str, float]:
    """Wall and CPU seconds (user + system) of one ``sidestep ARGUMENTS`` child process."""
    env = os.environ | {"NUMBA_CACHE_DIR": cache}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([*SIDESTEP, *arguments], env=env, check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu}


def fresh_processes() -> dict[str, dict[str, float]]:
    rows: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        case1 = [*CASE1, "-o", out]
        rows["run paper/case1`, empty cache"] = timed(case1, cache)
        rows["run paper/case1`, warm cache"] = timed(case1, cache)
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        case1 = [*CASE1, "-o", out]
        rows["warmup`, empty cache"] = timed(["warmup"], cache)
        rows["run paper/case1`, the first run after it"] = timed(case1, cache)
        rows["warmup`, warm cache"] = timed(["warmup"], cache)
    return rows


def compile_breakdown() -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        env = os.environ | {"NUMBA_CACHE_DIR": cache}
        result = subprocess.run(
            [sys.executable, "-c", PROBE, *CASE1, "-q", "-o", out],
            env=env,
            check=True,
            capture_output=True,
            text=True,
        )
    data: dict[str, Any] = json.loads(result.stdout.splitlines()[-1])
    own: dict[str, float] = defaultdict(float)
    children: dict[int, float] = {}
    for record in data["records"]:  # in the order they end: a kernel's callees before it
        inner = children.pop(record["depth"] + 1, 0.0)
        own[record["name"]] += record["seconds"] - inner
        children[record["depth"]] = children.get(record["depth"], 0.0) + record["seconds"]
    outer = [(r["name"], r["seconds"]) for r in data["records"] if r["depth"] == 0]
    return {"total": data["total"], "own": dict(own), "outer": outer, "count": len(data["records"])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="write the Markdown here too")
    parser.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    rows = fresh_processes()
    breakdown = compile_breakdown()
    load_after = os.getloadavg()[0]
    info = machine_info()
    sidestep_own = {k: v for k, v in breakdown["own"].items() if k.startswith("sidestep.")}
    numba_own = sum(v for k, v in breakdown["own"].items() if not k.startswith("sidestep."))
    top = sorted(sidestep_own.items(), key=lambda item: -item[1])[:15]
    lines = [
        "# The first run's compile",
        "",
        f"Generated by `python benchmarks/compile_time.py` on {info['date']}; "
        f"{info['cpu_model']}, {info['cpu_count']} CPUs; Python {info['python']}, numba "
        f"{info['numba']}. Load average {load_before:.2f} before, {load_after:.2f} after: other "
        "processes shared the 2 CPUs, so wall times run above CPU times; one run each.",
        "",
        "## Fresh processes (console script, temporary NUMBA_CACHE_DIR)",
        "",
        "| command | wall (s) | CPU (s) |",
        "|---|---|---|",
        *(f"| `sidestep {k} | {v['wall_s']:.1f} | {v['cpu_s']:.1f} |" for k, v in rows.items()),
        "",
        "## Where the cold `sidestep run paper/case1` spends its compile",
        "",
        f"{breakdown['count']} compiles (numba's `numba:compile` events, {len(sidestep_own)} of "
        f"sidestep's kernels, the rest numba's own overloads such as `np.empty`); the command "
        f"took {breakdown['total']:.1f} s in-process. Outermost compiles (called from Python):",
        "",
        "| kernel | s, with what it compiled inside |",
        "|---|---|",
        *(f"| `{name}` | {seconds:.1f} |" for name, seconds in breakdown["outer"]),
        "",
        "Each kernel's own time (its compile less the kernels compiled inside it; numba's "
        f"overloads together {numba_own:.1f} s), the 15 largest:",
        "",
        "| kernel | own s |",
        "|---|---|",
        *(f"| `{name}` | {seconds:.2f} |" for name, seconds in top),
    ]
    text = "\n".join(lines)
    report(text, args.out)
    if args.json is not None:
        record = {"machine": info, "load": [load_before, load_after], "fresh": rows} | breakdown
        args.json.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
