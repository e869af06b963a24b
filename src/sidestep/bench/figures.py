"""A benchmark's figures: how each method's runs ended, and the distribution of their clearance.

* ``success_rate.png``: per suite, one bar per method split into reached / collision / stalled /
  other failures (step limit, diverged, error), as shares of its runs;
* ``clearance.png``: per suite, the empirical distribution of every run's minimum clearance, one
  curve per method, with the collision line at 0 (a collided run's clearance is the depth
  found when it ended).

Beside them, ``.figures.json`` holds a hash of what they were drawn from (each run's suite,
method, status and clearance, in order, with sidestep's source and matplotlib's version) and of
the two files: a report of the same runs, the files untouched, leaves them as they are instead of
drawing them again (`write_bench_figures`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sidestep.atomic import write_atomically
from sidestep.bench.run import Record
from sidestep.bench.tasks import code_fingerprint
from sidestep.report.figures import save_figure
from sidestep.report.style import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: The figures' stamp: the hash of their input and of each file as written.
STAMP_FILE = ".figures.json"

#: How a run ended, in the order and colours of the bars.
OUTCOMES = (
    ("reached", "tab:green"),
    ("collision", "tab:red"),
    ("stalled", "tab:orange"),
    ("other", "tab:gray"),
)


def _outcome(record: Record) -> str:
    status = str(record["status"])
    return status if status in ("reached", "collision", "stalled") else "other"


def _groups(records: Sequence[Record]) -> tuple[list[str], list[str]]:
    suites = list(dict.fromkeys(r["suite"] for r in records))
    methods = list(dict.fromkeys(r["method"] for r in records))
    return suites, methods


def write_bench_figures(records: Sequence[Record], out: Path) -> list[Path]:
    """Write success_rate.png and clearance.png into ``out``; return their paths.

    Where the stamp beside them (`STAMP_FILE`) says they were drawn from the same input and
    both files are still as written, they are kept: drawing them again would give the same
    bytes.
    """
    suites, methods = _groups(records)
    paths = [out / "success_rate.png", out / "clearance.png"]
    key = _input_hash(records)
    files = _file_hashes(paths)
    if None not in files.values() and _stamp(out) == {"input": key, "files": files}:
        return paths
    save_figure(_success_figure(records, suites, methods), paths[0])
    save_figure(_clearance_figure(records, suites, methods), paths[1])
    stamp = {"input": key, "files": _file_hashes(paths)}
    write_atomically(out / STAMP_FILE, json.dumps(stamp, indent=1).encode())
    return paths


def _input_hash(records: Sequence[Record]) -> str:
    """A hash of everything the figures are drawn from: what they show of each run, sidestep's
    source (the drawing code and style) and matplotlib's version."""
    shown = [[r["suite"], r["method"], r["status"], r.get("min_clearance")] for r in records]
    text = json.dumps([code_fingerprint(), metadata.version("matplotlib"), shown], default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _file_hashes(paths: Sequence[Path]) -> dict[str, str | None]:
    """The SHA-256 of each file by name, None for a file missing or unreadable."""
    hashes: dict[str, str | None] = {}
    for path in paths:
        try:
            hashes[path.name] = hashlib.sha256(path.read_bytes()).hexdigest()
        except OSError:
            hashes[path.name] = None
    return hashes


def _stamp(out: Path) -> object:
    """The stamp in ``out`` as parsed, or None where there is none or it is not JSON."""
    try:
        return json.loads((out / STAMP_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _success_figure(records: Sequence[Record], suites: list[str], methods: list[str]) -> Figure:
    figure = new_figure(6.5, 0.6 + (0.45 * len(methods) + 0.6) * len(suites))
    axes = figure.subplots(len(suites), 1, squeeze=False)[:, 0]
    for ax, suite in zip(axes, suites, strict=True):
        runs = {
            m: [r for r in records if r["suite"] == suite and r["method"] == m] for m in methods
        }
        left = np.zeros(len(methods))
        for outcome, color in OUTCOMES:
            share = np.array(
                [
                    sum(_outcome(r) == outcome for r in runs[m]) / len(runs[m]) if runs[m] else 0
                    for m in methods
                ]
            )
            ax.barh(methods, 100 * share, left=100 * left, color=color, label=outcome)
            left += share
        for k, m in enumerate(methods):
            if runs[m]:
                reached = sum(_outcome(r) == "reached" for r in runs[m]) / len(runs[m])
                ax.text(1, k, f"{100 * reached:.0f} %", va="center", fontsize=8, color="white")
        ax.invert_yaxis()
        ax.set_xlim(0, 100)
        ax.set_title(f"{suite} ({max(len(v) for v in runs.values())} scenarios)", fontsize=9)
    axes[-1].set_xlabel("share of runs (%)")
    axes[0].legend(ncols=4, fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.15))
    return figure


def _clearance_figure(records: Sequence[Record], suites: list[str], methods: list[str]) -> Figure:
    figure = new_figure(6.5, 2.6 * len(suites) + 0.4)
    axes = figure.subplots(len(suites), 1, squeeze=False)[:, 0]
    for ax, suite in zip(axes, suites, strict=True):
        for m in methods:
            values = np.array(
                [
                    float(r["min_clearance"])
                    for r in records
                    if r["suite"] == suite
                    and r["method"] == m
                    and isinstance(r.get("min_clearance"), int | float)
                ]
            )
            if values.size:
                ax.ecdf(values, label=m)
        ax.axvline(0.0, color="black", linewidth=0.8)
        ax.set_ylim(0.0, 1.02)
        ax.set_ylabel("share of runs with clearance ≤ x")
        ax.set_title(f"{suite}: minimum clearance of each run", fontsize=9)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel("minimum clearance over the run (scenario length unit)")
    return figure
