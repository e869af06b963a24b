"""A planned joint path as export and playback read it: from a result folder or a `Trajectory`.

A result folder (what `sidestep run` writes) holds the joint states (``trajectory.npz``), the
status and the robot's joint names (``summary.json``) and the spheres (``obstacles.json``), but
not the robot's geometry: that comes from the scenario, given or found among the built-in ones by
the summary's scenario name, and checked against the folder (joint names, start, spheres) so that
a plan is never re-checked against another scene.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.errors import ScenarioError
from sidestep.geometry.obstacles import Obstacles
from sidestep.planning.problem import Problem
from sidestep.planning.trajectory import Trajectory
from sidestep.robots.chain import Chain


@dataclass(frozen=True, eq=False)
class PlannedPath:
    """The joint states of a plan that reached its goal, with the scene they were planned in.

    Attributes:
        name: the scenario's name.
        source: where it was read from (a result folder, or ``"<trajectory>"``).
        chain: the robot.
        obstacles: the spheres (static or moving).
        t: planner time of each state, s, shape (N,), increasing.
        q: joint positions, shape (N, n) (rad for revolute joints, the scenario's length unit
            for prismatic ones).
    """

    name: str
    source: str
    chain: Chain
    obstacles: Obstacles
    t: FloatArray
    q: FloatArray

    @property
    def moving_obstacles(self) -> bool:
        """True when a sphere moves: the plan's timing then matters for clearance."""
        return self.obstacles.moving


def from_trajectory(problem: Problem, trajectory: Trajectory) -> PlannedPath:
    """The planned path of an in-memory plan (it must have reached its last waypoint).

    Raises:
        ScenarioError: the plan did not reach its goal.
    """
    if not trajectory.reached:
        raise ScenarioError(
            "<trajectory>", "status", f"is {trajectory.status!r}: only a reached plan is played"
        )
    return PlannedPath(
        problem.name, "<trajectory>", problem.chain, problem.obstacles, trajectory.t, trajectory.q
    )


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise ScenarioError(str(path), "", f"cannot be read ({error.strerror})") from None
    except ValueError as error:
        raise ScenarioError(str(path), "", f"is not valid JSON ({error})") from None


def _read_states(path: Path) -> tuple[FloatArray, FloatArray]:
    try:
        with np.load(path) as data:
            t, q = np.asarray(data["t"], float), np.asarray(data["q"], float)
    except OSError as error:
        raise ScenarioError(str(path), "", f"cannot be read ({error})") from None
    except (KeyError, ValueError) as error:
        raise ScenarioError(str(path), "", f"is not sidestep's trajectory ({error})") from None
    if t.ndim != 1 or q.ndim != 2 or len(t) != len(q) or len(t) < 2:
        raise ScenarioError(str(path), "q", f"has shape {q.shape} against t's {t.shape}")
    if not (np.all(np.isfinite(q)) and np.all(np.diff(t) > 0)):
        raise ScenarioError(str(path), "t", "must increase and every q must be finite")
    return t, q


def _find_builtin(name: str, summary_path: Path) -> str:
    """The built-in scenario whose ``name`` field is ``name``."""
    from sidestep.scenario import builtin_scenarios, read_document

    for builtin in builtin_scenarios():
        data = read_document(builtin)[0]
        if isinstance(data, dict) and data.get("name") == name:
            return builtin
    raise ScenarioError(
        str(summary_path),
        "scenario",
        f"{name!r} is not a built-in scenario: give the scenario file with --scenario",
    )


def load_result(folder: Path, scenario: str | None = None) -> PlannedPath:
    """The planned path of a result folder written by `sidestep run`.

    Args:
        folder: ``OUT/<name>``.
        scenario: the scenario file (or built-in name) that was planned; None: the built-in
            scenario of the summary's name.

    Raises:
        ScenarioError: a missing or unreadable file, a plan that did not reach its goal, or a
            scenario that does not match the folder (named by file and field).
    """
    from sidestep.outputs import obstacles_record
    from sidestep.scenario import load_scenario

    if not folder.is_dir():
        raise ScenarioError(str(folder), "", "is not a result folder (`sidestep run` writes them)")
    summary_path = folder / "summary.json"
    summary = _read_json(summary_path)
    if not isinstance(summary, dict) or not {"scenario", "status", "robot"} <= set(summary):
        raise ScenarioError(str(summary_path), "", "is not sidestep's summary")
    if summary["status"] != "reached":
        raise ScenarioError(
            str(summary_path),
            "status",
            f"is {summary['status']!r}: only a plan that reached its goal can be exported",
        )
    t, q = _read_states(folder / "trajectory.npz")
    source = scenario if scenario is not None else _find_builtin(summary["scenario"], summary_path)
    problem = load_scenario(source).problem
    joints = list(problem.chain.joint_names)
    if summary["robot"].get("joints") != joints:
        raise ScenarioError(
            source, "robot", f"has joints {joints}, the plan {summary['robot'].get('joints')}"
        )
    if q.shape[1] != len(joints) or not np.allclose(q[0], problem.q0, rtol=0, atol=1e-9):
        raise ScenarioError(source, "q0", f"is not the start of the plan in {folder}")
    if _read_json(folder / "obstacles.json") != json.loads(json.dumps(obstacles_record(problem))):
        raise ScenarioError(source, "obstacles", f"are not the spheres of the plan in {folder}")
    return PlannedPath(problem.name, str(folder), problem.chain, problem.obstacles, t, q)
