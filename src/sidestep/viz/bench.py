"""`sidestep bench --replays`: every benchmarked scenario's methods overlaid in one HTML replay.

The benchmark keeps summaries, not trajectories, so the runs are planned again here, locally
(plans are deterministic: the same trajectories as the benchmark's), their result folders
written to ``OUT/replays/<suite>/<method>/<scenario>/`` (without figures) and one comparison per
scenario to ``OUT/replays/<suite>/<scenario>.html``. It costs as much as the benchmark and about
1-2 MB a scenario: meant for a few scenarios, not a suite of thousands.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from sidestep.bench.tasks import BenchTask
from sidestep.outputs import write_results
from sidestep.planning.batch import plan_many
from sidestep.viz.replay import write_replay

#: The folder of the replays inside a benchmark's folder.
REPLAYS = "replays"


def write_bench_replays(tasks: Sequence[BenchTask], out: Path, jobs: int = 1) -> list[Path]:
    """Plan every task again, write its result folder, and one comparison page per scenario
    (its methods overlaid); return the pages' paths, one per (suite, scenario) in task order.

    Raises:
        OutputError: a folder or page cannot be written.
    """
    root = Path(out) / REPLAYS
    problems = [task.load().problem for task in tasks]
    folders: dict[tuple[str, str], list[Path]] = {}
    for k, trajectory in plan_many(problems, [task.method for task in tasks], jobs):
        task = tasks[k]
        folder = write_results(
            problems[k], trajectory, root / task.suite / task.method, figures=False
        )
        folders.setdefault((task.suite, task.scenario), []).append(folder)
    return [  # plan_many yields in the tasks' order: the methods in the order given
        write_replay(found, root / suite / f"{scenario}.html")
        for (suite, scenario), found in folders.items()
    ]
