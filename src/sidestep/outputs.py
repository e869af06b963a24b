"""Writing a plan's results to a folder: trajectory CSV, summary and obstacles JSON, figures.

A scenario's folder is built under a temporary name beside its final one and renamed into place
when complete, so an interrupted run never leaves a half-written folder behind. An existing folder
is replaced only if sidestep wrote it (it holds sidestep's `summary.json`); anything else there is
refused with an `OutputError`, never deleted.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from sidestep.errors import OutputError
from sidestep.planning.metrics import summarize
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.viz.record import scene_arrays


def trajectory_columns(problem: Problem) -> list[str]:
    """CSV header: step, t, q1..qn, qd1..qdn, ee_x, ee_y[, ee_z][, ee_qx, ee_qy, ee_qz, ee_qw],
    min_clearance (the quaternion of the tip's orientation only for a full-pose path)."""
    n = problem.chain.n_joints
    axes = ["ee_x", "ee_y", "ee_z"][: len(problem.chain.position_rows)]
    if problem.path.has_orientation:
        axes += ["ee_qx", "ee_qy", "ee_qz", "ee_qw"]
    return [
        "step",
        "t",
        *(f"q{i + 1}" for i in range(n)),
        *(f"qd{i + 1}" for i in range(n)),
        *axes,
        "min_clearance",
    ]


def _quaternions(trajectory: Trajectory) -> np.ndarray:
    """The tip orientations as unit quaternions (x, y, z, w), shape (N, 4)."""
    from scipy.spatial.transform import Rotation  # only pose paths need it: a slow import

    return Rotation.from_matrix(trajectory.tip_rotation).as_quat()


def write_trajectory_csv(problem: Problem, trajectory: Trajectory, path: Path) -> None:
    """One row per recorded step (step 0 is the start), columns of `trajectory_columns`."""
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(trajectory_columns(problem))
        clearance = trajectory.min_clearance
        quaternions = _quaternions(trajectory) if problem.path.has_orientation else None
        for k in range(len(trajectory.t)):
            values = [
                trajectory.t[k],
                *trajectory.q[k],
                *trajectory.qd[k],
                *trajectory.tip[k],
                *(quaternions[k] if quaternions is not None else ()),
                clearance[k],
            ]
            writer.writerow([k, *(repr(float(v)) for v in values)])


def obstacles_record(problem: Problem) -> dict[str, Any]:
    """Every sphere actually used (rings expanded): centre at t = 0, radius, zones, motion."""
    return {
        "scenario": problem.name,
        "spheres": [
            {
                "index": k,
                "center": sphere.motion.points[0][: len(problem.chain.position_rows)].tolist(),
                "radius": sphere.radius,
                "safety_radius": sphere.safety_radius,
                "full_priority_radius": sphere.full_priority_radius,
                "motion": sphere.motion.to_dict(len(problem.chain.position_rows)),
            }
            for k, sphere in enumerate(problem.obstacles.spheres)
        ],
    }


def _write_json(data: dict[str, Any], path: Path) -> None:
    path.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n", encoding="utf-8")


def _written_by_sidestep(folder: Path) -> bool:
    try:
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(summary, dict) and {"scenario", "method", "status"} <= set(summary)


def check_output_folder(out_root: Path, name: str) -> Path:
    """The folder ``out_root / name`` results would go to, checked to be safe to (re)write.

    Raises:
        OutputError: ``out_root`` is not a folder, or the target exists and is not a folder of
            sidestep's results.
    """
    final = out_root / name
    if out_root.exists() and not out_root.is_dir():
        raise OutputError(f"{out_root}: exists and is not a folder")
    if final.exists() and not (final.is_dir() and _written_by_sidestep(final)):
        raise OutputError(
            f"{final}: exists and does not hold sidestep results; remove it or choose another -o"
        )
    return final


def write_results(
    problem: Problem, trajectory: Trajectory, out_root: Path, figures: bool = True
) -> Path:
    """Write the scenario's folder ``out_root / problem.name`` and return it.

    Contents: ``trajectory.csv``, ``summary.json``, ``obstacles.json``, ``trajectory.npz`` (every
    per-step array of the `Trajectory`, and the capsules, nominal path and rail of
    `sidestep.viz.record.scene_arrays`, which the HTML replay reads) and, with ``figures``,
    the PNG figures of `sidestep.report.figures`. An existing folder of sidestep's results of the
    same name is replaced only once the new one is complete.

    Raises:
        OutputError: see `check_output_folder`, or the folder cannot be created.
    """
    final = check_output_folder(out_root, problem.name)
    try:
        out_root.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{problem.name}.", dir=out_root))
    except OSError as error:
        raise OutputError(f"{out_root}: cannot write results ({error.strerror})") from None
    try:
        write_trajectory_csv(problem, trajectory, staging / "trajectory.csv")
        summary = summarize(problem, trajectory)
        _write_json(summary, staging / "summary.json")
        _write_json(obstacles_record(problem), staging / "obstacles.json")
        np.savez_compressed(
            staging / "trajectory.npz",
            t=trajectory.t,
            q=trajectory.q,
            qd=trajectory.qd,
            tip=trajectory.tip,
            tip_rotation=trajectory.tip_rotation,
            link_clearance=trajectory.link_clearance,
            closest_sphere=trajectory.closest_sphere,
            priority=trajectory.priority,
            n_active=trajectory.n_active,
            tip_in_zone=trajectory.tip_in_zone,
            target=trajectory.target,
            limit_scale=trajectory.limit_scale,
            limiting_joint=trajectory.limiting_joint,
            **scene_arrays(problem, trajectory),
        )
        if figures:
            from sidestep.report.figures import write_figures

            write_figures(problem, trajectory, staging)
        os.chmod(staging, 0o755)
        _swap_into_place(staging, final)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return final


def _swap_into_place(staging: Path, final: Path) -> None:
    """Rename the complete ``staging`` folder to ``final``, replacing an old one."""
    if not final.exists():
        staging.rename(final)
        return
    retired = Path(tempfile.mkdtemp(prefix=f".{final.name}.old.", dir=final.parent))
    retired.rmdir()
    final.rename(retired)
    staging.rename(final)
    shutil.rmtree(retired, ignore_errors=True)
