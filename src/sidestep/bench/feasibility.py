"""Feasibility labels from the global planner's runs, and each method's success against them.

A task is labelled by a run of the global planner (`sidestep.planning.global_plan`) at one
resolution (samples per path point): ``feasible`` when it found a chain (a proof: the chain is
checked), ``infeasible`` when the tip's own envelope meets a sphere on the path (a proof, at any
resolution), ``not found`` when no chain exists at that resolution, or the chain (slowed to the
acceleration limits) needs more than the scenario's ``max_steps`` (no proof either way). These
are *strict* labels: the tip on the path at every path point. A local method such as gp-wadv may
still reach a task labelled otherwise by leaving the path inside a safety zone; the report counts
those apart.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

from sidestep.bench.run import Record
from sidestep.planning.global_plan import PROVABLY_INFEASIBLE

#: The registry name of the global planner; its runs are labelled ``global`` or ``global@N``.
GLOBAL = "global"

FEASIBLE, INFEASIBLE, NOT_FOUND = "feasible", "infeasible", "not found"


def is_global(method: str) -> bool:
    """A run label of the global planner (``global``, ``global@32``)."""
    return method == GLOBAL or method.startswith(GLOBAL + "@")


def label(record: Record) -> str:
    """A global run's label of its task (module docstring); ``error`` if it raised."""
    if record["status"] == "reached":
        return FEASIBLE
    if record["status"] == "no_plan":
        reason = str(record.get("reason", ""))
        return INFEASIBLE if reason.startswith(PROVABLY_INFEASIBLE) else NOT_FOUND
    if record["status"] == "step_limit":
        return NOT_FOUND
    return "error"


def _by_task(records: Sequence[Record]) -> dict[tuple[str, str], dict[str, Record]]:
    table: dict[tuple[str, str], dict[str, Record]] = defaultdict(dict)
    for r in records:
        table[r["suite"], r["scenario"]][r["method"]] = r
    return table


def _percent(successes: int, runs: int) -> str:
    return f"{successes}/{runs} ({100 * successes / runs:.0f} %)" if runs else ""


def feasibility_markdown(records: Sequence[Record]) -> list[str]:
    """The report's feasibility section (empty without a global run): per suite, the tasks of
    each label at each resolution run, then each method's success over all tasks beside its
    success on those labelled feasible at the first resolution, and the tasks it reached that
    are not labelled feasible (the consistency check: strictly infeasible ones it reached by
    leaving the path, and ones the planner missed at that resolution)."""
    labellers = [m for m in dict.fromkeys(r["method"] for r in records) if is_global(m)]
    if not labellers:
        return []
    chosen = labellers[0]
    methods = [m for m in dict.fromkeys(r["method"] for r in records) if not is_global(m)]
    tasks = _by_task(records)
    lines = [
        "## Feasibility (strict: the tip on the path at every path point)",
        "",
        f"Labels from `{chosen}` (the first resolution run); `global@N` keeps N samples of the "
        "posture per path point. *infeasible*: the tip's own envelope meets a sphere on the "
        "path (a proof); *not found*: no chain at that resolution.",
        "",
    ]
    for suite in dict.fromkeys(suite for suite, _ in tasks):
        runs = {key: cell for key, cell in tasks.items() if key[0] == suite}
        lines += [f"### {suite}", "", "| resolution | tasks | feasible | infeasible | not found |"]
        lines.append("|---|---:|---:|---:|---:|")
        for labeller in labellers:
            labels = [label(cell[labeller]) for cell in runs.values() if labeller in cell]
            lines.append(
                f"| {labeller} | {len(labels)} | {labels.count(FEASIBLE)} | "
                f"{labels.count(INFEASIBLE)} | {labels.count(NOT_FOUND)} |"
            )
        feasible = {
            key for key, cell in runs.items() if chosen in cell and label(cell[chosen]) == FEASIBLE
        }
        lines += [
            "",
            "| method | success, all tasks | success, feasible tasks | reached, infeasible | "
            "reached, not found |",
            "|---|---:|---:|---:|---:|",
        ]
        for method in methods:
            mine = {key: cell[method] for key, cell in runs.items() if method in cell}
            reached = {key for key, r in mine.items() if r["status"] == "reached"}
            on_feasible = [key for key in mine if key in feasible]
            unlabelled: dict[str, int] = defaultdict(int)
            for key in reached - feasible:
                unlabelled[label(runs[key][chosen]) if chosen in runs[key] else "unlabelled"] += 1
            lines.append(
                f"| {method} | {_percent(len(reached), len(mine))} | "
                f"{_percent(len(reached & feasible), len(on_feasible))} | "
                f"{unlabelled[INFEASIBLE]} | {unlabelled[NOT_FOUND]} |"
            )
        lines.append("")
    return lines
