"""Writing a plan's results to a folder: trajectory CSV, summary and obstacles JSON, figures.

A scenario's folder is built under a temporary name beside its final one and renamed into place
when complete, so an interrupted run never leaves a half-written folder behind. An existing folder
is replaced only if sidestep wrote it (it holds sidestep's marker); anything else there is
refused with an `OutputError`, never deleted (`sidestep.folders` has the rule).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sidestep.errors import OutputError
from sidestep.folders import StagingFolder, check_output_folder
from sidestep.planning.metrics import summarize
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.viz.record import scene_arrays

if TYPE_CHECKING:
    from sidestep.report.animate import AnimationFormat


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


#: obstacles.json's list of each kind of shape.
_LISTS = {"box": "boxes", "plane": "planes"}


def obstacles_record(problem: Problem) -> dict[str, Any]:
    """Every sphere actually used (rings expanded): centre at t = 0, radius, zones, motion; and,
    where the problem has them, the boxes, the planes and the point clouds (``boxes``,
    ``planes``, ``point_clouds``: each with its obstacle ``index``, counted after the spheres,
    as `Trajectory.closest_sphere` counts; a cloud with its count, bounds and at most 2,000 of
    its points, `sidestep.geometry.cloud.PointCloud.to_dict`)."""
    dim = len(problem.chain.position_rows)
    obstacles = problem.obstacles
    shapes: dict[str, list[dict[str, Any]]] = {}
    for k, shape in enumerate(obstacles.shapes):
        entry = {"index": len(obstacles.spheres) + k, **shape.to_dict(dim)}
        shapes.setdefault(_LISTS[shape.kind], []).append(entry)
    first_cloud = len(obstacles.spheres) + len(obstacles.shapes)
    for c, cloud in enumerate(obstacles.clouds):
        entry = {"index": first_cloud + c, **cloud.to_dict(dim)}
        shapes.setdefault("point_clouds", []).append(entry)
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
        **shapes,
    }


def _write_json(data: dict[str, Any], path: Path) -> None:
    path.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n", encoding="utf-8")


def write_results(
    problem: Problem,
    trajectory: Trajectory,
    out_root: Path,
    figures: bool = True,
    replay: bool = False,
    animate: AnimationFormat | None = None,
) -> Path:
    """Write the scenario's folder ``out_root / problem.name`` and return it.

    Contents: ``trajectory.csv``, ``summary.json``, ``obstacles.json``, ``trajectory.npz`` (every
    per-step array of the `Trajectory`, and the capsules, nominal path and rail of
    `sidestep.viz.record.scene_arrays`, which the HTML replay reads), with ``figures`` the PNG
    figures of `sidestep.report.figures`, with ``replay`` the HTML replay ``replay.html``
    (`sidestep.viz`), with ``animate`` the animation ``snapshots.gif`` or ``.mp4``
    (`sidestep.report.animate`), and the marker `sidestep.folders.MARKER` listing them. An
    existing folder of sidestep's results of the same name is replaced only once the new one is
    complete (files in it that sidestep did not write are kept, `sidestep.folders`).

    Raises:
        OutputError: see `check_output_folder`, or a file cannot be written (a full disk:
            "no space left writing ..."); an older folder is then left as it was.
    """
    final = check_output_folder(out_root, problem.name)
    try:
        out_root.mkdir(parents=True, exist_ok=True)
        staging = StagingFolder(out_root, problem.name)
    except OSError as error:
        raise OutputError.writing(final, error) from None
    writing = final
    try:
        csv_path, summary_path, obstacles_path, npz_path = staging.add(
            "trajectory.csv", "summary.json", "obstacles.json", "trajectory.npz"
        )
        writing = final / csv_path.name
        write_trajectory_csv(problem, trajectory, csv_path)
        writing = final / summary_path.name
        _write_json(summarize(problem, trajectory), summary_path)
        writing = final / obstacles_path.name
        _write_json(obstacles_record(problem), obstacles_path)
        writing = final / npz_path.name
        _write_npz(problem, trajectory, npz_path)
        if figures:
            from sidestep.report.figures import FIGURE_FILES, write_figures

            staging.add(*FIGURE_FILES)
            writing = final
            write_figures(problem, trajectory, staging.path)
        if replay:
            from sidestep.viz.replay import REPLAY_FILE, write_replay

            (replay_path,) = staging.add(REPLAY_FILE)
            writing = final / REPLAY_FILE
            write_replay(staging.path, replay_path)
        if animate is not None:
            from sidestep.report.animate import write_animation

            (animation_path,) = staging.add(f"snapshots.{animate}")
            writing = final / animation_path.name
            write_animation(problem, trajectory, staging.path, animate)
        writing = final
        return staging.commit()
    except OSError as error:
        staging.discard()
        raise OutputError.writing(writing, error) from None
    except BaseException:
        staging.discard()
        raise


def _write_npz(problem: Problem, trajectory: Trajectory, path: Path) -> None:
    arrays: dict[str, Any] = {**trajectory.row_arrays(), **scene_arrays(problem, trajectory)}
    np.savez_compressed(path, **arrays)
