"""Reading a result folder (what `sidestep.outputs.write_results` wrote) for a replay.

Only the folder is read: ``summary.json`` (scenario, method, status, robot), ``obstacles.json``
(every sphere and its motion) and ``trajectory.npz`` (the per-step arrays and the scene arrays of
`sidestep.viz.record`). Anything missing or malformed is a `ScenarioError` naming the file and
the field.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.errors import ScenarioError
from sidestep.geometry.obstacles import Motion, Sphere
from sidestep.viz.record import SCENE_KEYS

#: The per-step arrays of ``trajectory.npz`` a replay reads, besides `SCENE_KEYS`.
STEP_KEYS = ("t", "q", "tip", "link_clearance", "closest_sphere")


@dataclass(frozen=True, eq=False)
class ResultFolder:
    """A result folder's contents, as a replay needs them.

    Attributes:
        path: the folder.
        summary: ``summary.json`` as written (scenario, method, status, robot, parameters, ...).
        spheres: every sphere actually used, in ``obstacles.json``'s order.
        arrays: ``trajectory.npz``'s `STEP_KEYS` and `SCENE_KEYS` arrays (N recorded steps:
            ``t`` shape (N,), ``q`` (N, n), ``tip`` (N, m_p), ``link_clearance`` and
            ``closest_sphere`` (N, n), and those of `sidestep.viz.record.scene_arrays`).
    """

    path: Path
    summary: dict[str, Any]
    spheres: tuple[Sphere, ...]
    arrays: dict[str, np.ndarray]

    @property
    def planar(self) -> bool:
        """Whether the task's tip position is 2-D (a planar arm in its x-y plane)."""
        return int(self.arrays["tip"].shape[1]) == 2

    def centers_at(self, times: FloatArray) -> FloatArray:
        """Every sphere's centre at each of ``times`` (s), world frame, shape (len(times), s, 3)."""
        return np.array([[s.motion.position(float(t)) for s in self.spheres] for t in times])


def read_folder(folder: Path) -> ResultFolder:
    """Read and check a result folder.

    Raises:
        ScenarioError: the folder or one of its files is missing, unreadable or lacks a field
            (a folder written before the scene arrays existed: run the scenario again).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ScenarioError(str(folder), "", "is not a folder of sidestep results")
    summary = _json(folder / "summary.json")
    for key in ("scenario", "method", "status", "robot"):
        if key not in summary:
            raise ScenarioError(str(folder / "summary.json"), key, "missing")
    obstacles = _json(folder / "obstacles.json")
    spheres = tuple(
        _sphere(folder / "obstacles.json", k, entry)
        for k, entry in enumerate(_field(folder / "obstacles.json", obstacles, "spheres", list))
    )
    return ResultFolder(folder, summary, spheres, _arrays(folder / "trajectory.npz"))


def _json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScenarioError(str(path), "", "missing: not a folder of sidestep results") from None
    except (OSError, ValueError) as error:
        raise ScenarioError(str(path), "", f"cannot be read ({error})") from None
    if not isinstance(data, dict):
        raise ScenarioError(str(path), "", "is not a JSON object")
    return data


def _field(path: Path, data: dict[str, Any], key: str, kind: type) -> Any:
    if not isinstance(data.get(key), kind):
        raise ScenarioError(str(path), key, f"missing or not a {kind.__name__}")
    return data[key]


def _sphere(path: Path, k: int, entry: Any) -> Sphere:
    """Sphere ``k`` of ``obstacles.json``; centres and motion points padded to 3-D (z = 0)."""
    where = f"spheres[{k}]"
    try:
        motion = entry["motion"]
        if motion["type"] == "static":
            move = Motion.static(_padded([entry["center"]])[0])
        else:
            move = Motion(np.asarray(motion["times"], dtype=float), _padded(motion["points"]))
        return Sphere(
            move,
            float(entry["radius"]),
            float(entry["safety_radius"]),
            float(entry["full_priority_radius"]),
        )
    except (KeyError, TypeError, ValueError) as error:
        raise ScenarioError(str(path), where, f"not a sphere record ({error})") from None


def _padded(points: Any) -> FloatArray:
    """Points of 2 or 3 coordinates as 3-D points, shape (k, 3)."""
    array = np.asarray(points, dtype=float)
    if array.ndim != 2 or array.shape[1] not in (2, 3):
        raise ValueError("points need 2 or 3 coordinates")
    return np.pad(array, ((0, 0), (0, 3 - array.shape[1])))


def _arrays(path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path) as npz:
            present = set(npz.files)
            missing = [key for key in (*STEP_KEYS, *SCENE_KEYS) if key not in present]
            if missing:
                raise ScenarioError(
                    str(path),
                    missing[0],
                    "missing (a folder written before sidestep recorded the scene for replays: "
                    "run the scenario again)",
                )
            return {key: npz[key] for key in (*STEP_KEYS, *SCENE_KEYS)}
    except FileNotFoundError:
        raise ScenarioError(str(path), "", "missing: not a folder of sidestep results") from None
    except (OSError, ValueError, zipfile.BadZipFile) as error:
        raise ScenarioError(str(path), "", f"cannot be read ({error})") from None
