"""A benchmark's report: the runs as a table, their aggregate per suite and method (CSV and
Markdown), success per class of scenario, and figures."""

from __future__ import annotations

import csv
import io
import math
import statistics
from collections import defaultdict
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from sidestep.atomic import write_atomically
from sidestep.bench.feasibility import feasibility_markdown
from sidestep.bench.run import METRIC_KEYS, Record
from sidestep.errors import OutputError
from sidestep.planning.metrics import CHATTER_STEPS

#: Columns of results.csv, one row per run.
RUN_COLUMNS = (
    "suite",
    "scenario",
    "method",
    "robot",
    "joints",
    "obstacles",
    "moving",
    *(k for k in METRIC_KEYS if k != "reason"),
    "reason",
)

#: Columns of summary.csv, one row per (suite, method).
SUMMARY_COLUMNS = (
    "suite",
    "method",
    "runs",
    "success_rate",
    "collision_rate",
    "stalled_rate",
    "other_failure_rate",
    "min_clearance_median",
    "min_clearance_p05",
    "time_in_zone_mean",
    "rms_path_deviation_median",
    "max_path_deviation_median",
    "max_joint_speed_median",
    "max_joint_accel_median",
    "max_interior_accel_ratio_median",
    "max_joint_jerk_median",
    "chatter_max",
    "chatter_share",
    "steps_median",
    "time_per_step_us_median",
)

Row = dict[str, Any]

#: A run chatters (`chatter_share`) when its joint velocity reverses on at least this many
#: consecutive steps (`sidestep.planning.metrics.chatter_report`).


def _values(records: Sequence[Record], key: str) -> list[float]:
    """The finite numbers ``key`` holds in ``records`` (NaN, inf and non-numbers left out)."""
    values = (r.get(key) for r in records)
    return [float(v) for v in values if isinstance(v, int | float) and math.isfinite(v)]


def _median(values: list[float]) -> float:
    return statistics.median(values) if values else math.nan


def _quantile(values: list[float], share: float) -> float:
    if not values:
        return math.nan
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(share * len(ordered)))]


def _rate(records: Sequence[Record], test: Callable[[Record], bool]) -> float:
    return sum(map(test, records)) / len(records) if records else math.nan


def _share(values: list[float], test: Callable[[float], bool]) -> float:
    return sum(map(test, values)) / len(values) if values else math.nan


def aggregate(records: Sequence[Record]) -> list[Row]:
    """One row per (suite, method) with `SUMMARY_COLUMNS`, suites and methods in first-seen
    order. Medians of the speeds, accelerations, jerks and steps are over the successful runs
    (a collision ends a run early and says little about its smoothness); clearance, time in
    the zones and chatter are over all runs (``chatter_max`` the longest run of velocity
    reversals, ``chatter_share`` the share of runs with at least `CHATTER_STEPS` in a row).
    A run whose record lacks a key (an error, or a record written before the key existed)
    counts in none of that key's columns; a column no run has is empty."""
    groups: dict[tuple[str, str], list[Record]] = defaultdict(list)
    for r in records:
        groups[r["suite"], r["method"]].append(r)
    rows = []
    for (suite, method), runs in groups.items():
        reached = [r for r in runs if r["status"] == "reached"]
        clearance = _values(runs, "min_clearance")
        per_step = [1e6 * v for v in _values(runs, "wall_time_per_step_s")]
        chatter = _values(runs, "chatter")
        rows.append(
            {
                "suite": suite,
                "method": method,
                "runs": len(runs),
                "success_rate": _rate(runs, lambda r: r["status"] == "reached"),
                "collision_rate": _rate(runs, lambda r: r["status"] == "collision"),
                "stalled_rate": _rate(runs, lambda r: r["status"] == "stalled"),
                "other_failure_rate": _rate(
                    runs, lambda r: r["status"] not in ("reached", "collision", "stalled")
                ),
                "min_clearance_median": _median(clearance),
                "min_clearance_p05": _quantile(clearance, 0.05),
                "time_in_zone_mean": statistics.fmean(_values(runs, "time_in_zone") or [math.nan]),
                "rms_path_deviation_median": _median(_values(reached, "rms_path_deviation")),
                "max_path_deviation_median": _median(_values(reached, "max_path_deviation")),
                "max_joint_speed_median": _median(_values(reached, "max_joint_speed")),
                "max_joint_accel_median": _median(_values(reached, "max_joint_accel")),
                "max_interior_accel_ratio_median": _median(
                    _values(reached, "max_interior_accel_ratio")
                ),
                "max_joint_jerk_median": _median(_values(reached, "max_joint_jerk")),
                "chatter_max": int(max(chatter)) if chatter else None,
                "chatter_share": _share(chatter, lambda v: v >= CHATTER_STEPS),
                "steps_median": _median(_values(reached, "steps")),
                "time_per_step_us_median": _median(per_step),
            }
        )
    return rows


def scenario_class(record: Record) -> str:
    """The class a run's scenario falls in: its obstacle count and whether one moves."""
    count = record.get("obstacles")
    if count is None:
        return "unknown"
    plural = "s" if count != 1 else ""
    return f"{count} obstacle{plural}, {'moving' if record.get('moving') else 'static'}"


def class_success(records: Sequence[Record]) -> dict[tuple[str, str], dict[str, tuple[int, int]]]:
    """Per (suite, class) and method: (successes, runs)."""
    table: dict[tuple[str, str], dict[str, list[int]]] = defaultdict(
        lambda: defaultdict(lambda: [0, 0])
    )
    for r in records:
        cell = table[r["suite"], scenario_class(r)][r["method"]]
        cell[0] += r["status"] == "reached"
        cell[1] += 1
    return {
        key: {m: (s, n) for m, (s, n) in methods.items()} for key, methods in sorted(table.items())
    }


def wins_over(
    records: Sequence[Record], reference: str
) -> list[tuple[str, str, str, float, float]]:
    """Classes where another method succeeds more often than ``reference``: (suite, class,
    method, its success rate, the reference's)."""
    out = []
    for (suite, label), methods in class_success(records).items():
        if reference not in methods:
            continue
        ref_s, ref_n = methods[reference]
        for method, (s, n) in methods.items():
            if method != reference and s / n > ref_s / ref_n:
                out.append((suite, label, method, s / n, ref_s / ref_n))
    return out


def _cell(value: Any) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return ""
        return f"{value:.4g}"
    return "" if value is None else str(value)


def _csv(rows: Sequence[Row], columns: Sequence[str]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in columns])
    return buffer.getvalue()


def _percent(value: float) -> str:
    return "" if math.isnan(value) else f"{100 * value:.1f} %"


def markdown(records: Sequence[Record], reference: str = "gp-wadv") -> str:
    """The benchmark's report: per suite, a table of the methods, then success per class and
    the classes where a method beats ``reference``, and with runs of the global planner the
    feasibility labels and each method's success on the feasible tasks
    (`sidestep.bench.feasibility`)."""
    rows = aggregate(records)
    lines = ["# Benchmark", ""]
    for suite in dict.fromkeys(r["suite"] for r in rows):
        lines += [
            f"## {suite}",
            "",
            "| method | runs | success | collision | stalled | other | clearance median | "
            "clearance p5 | time in zones (s) | RMS path dev. | peak joint speed | "
            "peak accel | accel / limit | peak jerk | chatter max | "
            f"chatter ≥ {CHATTER_STEPS} | steps | µs/step |",
            "|---|" + "---:|" * 17,
        ]
        for row in (r for r in rows if r["suite"] == suite):
            lines.append(
                f"| {row['method']} | {row['runs']} | {_percent(row['success_rate'])} | "
                f"{_percent(row['collision_rate'])} | {_percent(row['stalled_rate'])} | "
                f"{_percent(row['other_failure_rate'])} | "
                + " | ".join(
                    _cell(row[c])
                    for c in (
                        "min_clearance_median",
                        "min_clearance_p05",
                        "time_in_zone_mean",
                        "rms_path_deviation_median",
                        "max_joint_speed_median",
                        "max_joint_accel_median",
                        "max_interior_accel_ratio_median",
                        "max_joint_jerk_median",
                        "chatter_max",
                    )
                )
                + f" | {_percent(row['chatter_share'])} | "
                + " | ".join(
                    _cell(row[c])
                    for c in (
                        "steps_median",
                        "time_per_step_us_median",
                    )
                )
                + " |"
            )
        lines.append("")
    methods = list(dict.fromkeys(r["method"] for r in records))
    lines += [
        "## Success per class of scenario",
        "",
        "| suite | class | " + " | ".join(methods) + " |",
        "|---|---|" + "---:|" * len(methods),
    ]
    for (suite, label), cells in class_success(records).items():
        text = [f"{cells[m][0]}/{cells[m][1]}" if m in cells else "" for m in methods]
        lines.append(f"| {suite} | {label} | " + " | ".join(text) + " |")
    wins = wins_over(records, reference)
    lines += ["", f"## Where a method succeeds more often than {reference}", ""]
    lines += [
        f"* {suite}, {label}: {method} {_percent(rate)} against {_percent(ref)}"
        for suite, label, method, rate, ref in wins
    ] or ["None."]
    feasibility = feasibility_markdown(records)
    if feasibility:
        lines += ["", *feasibility]
    return "\n".join(lines) + "\n"


def _write_unless_same(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically unless the file already holds exactly that."""
    try:
        if path.read_bytes() == data:
            return
    except OSError:
        pass  # missing or unreadable: written anew
    write_atomically(path, data)


def write_report(records: Sequence[Record], out: Path, figures: bool = True) -> list[Path]:
    """Write results.csv, summary.csv, summary.md and (with ``figures``) success_rate.png and
    clearance.png into ``out``, each atomically; return the paths. A table that already holds
    the same text, and figures drawn from the same runs (`write_bench_figures`), are left as
    they are, so a resume with nothing new rewrites nothing.

    Raises:
        OutputError: a file cannot be written (a full disk: "no space left writing ..."); the
            files already there are left as they were.
    """
    written = []
    for name, text in (
        ("results.csv", _csv(records, RUN_COLUMNS)),
        ("summary.csv", _csv(aggregate(records), SUMMARY_COLUMNS)),
        ("summary.md", markdown(records)),
    ):
        try:
            _write_unless_same(out / name, text.encode())
        except OSError as error:
            raise OutputError.writing(out / name, error) from None
        written.append(out / name)
    if figures:
        from sidestep.bench.figures import write_bench_figures

        try:
            written += write_bench_figures(records, out)
        except OSError as error:
            raise OutputError.writing(f"{out}/ (its figures)", error) from None
    return written
