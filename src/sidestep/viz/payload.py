"""A result folder as the replay's data: a JSON-ready dict the page's script reads.

Large per-frame arrays travel as base64 of little-endian float32 (about 5.3 characters a number,
against 8-10 for decimals), decoded in the page into typed arrays. A plan of more than
`MAX_FRAMES` rows is shown at that many evenly spaced rows, always with its last row and the
row of its closest approach; the clearance plot keeps every row.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Sequence
from typing import Any

import numpy as np

from sidestep.arrays import FloatArray, IntArray
from sidestep.errors import ScenarioError
from sidestep.geometry.distance import closest_point_on_segment
from sidestep.report.style import unit_named
from sidestep.viz.folder import ResultFolder

#: At most this many rows of a plan are shown in the 3-D view.
MAX_FRAMES = 1500


def packed(values: np.ndarray) -> str:
    """``values`` flattened (row-major) as base64 of little-endian float32."""
    return base64.b64encode(np.ascontiguousarray(values, dtype="<f4").tobytes()).decode("ascii")


def shown_rows(count: int, closest: int | None, most: int = MAX_FRAMES) -> IntArray:
    """The rows shown, increasing: all ``count`` if at most ``most``, else ``most`` evenly spaced
    ones with the first, the last and ``closest`` (the closest approach, if any) among them."""
    if count <= most:
        return np.arange(count, dtype=np.int64)
    rows = np.linspace(0, count - 1, most).round().astype(np.int64)
    if closest is not None:
        rows[np.argmin(np.abs(rows[1:-1] - closest)) + 1] = closest
    return np.unique(rows)


def scene_payload(results: Sequence[ResultFolder]) -> dict[str, Any]:
    """Everything the replay page draws, JSON-ready (see the module docstring for the encoding):
    one result folder, or several of one scenario (methods compared, overlaid).

    Keys: ``meta`` (scenario, unit, whether planar), ``t`` (the times the obstacles are drawn
    at, s: the shown rows of the longest run), ``path`` and ``rail`` (world points), ``spheres``
    (radius and zones; a static sphere's centre, a moving one's packed centre at each of ``t``)
    ``clouds`` (each point cloud's points as obstacles.json lists them, at most 2,000, packed,
    where the cloud starts: a moving cloud is drawn at rest) and ``runs``, one per folder (see
    `run_payload`). The scene (obstacles, path, rail) is the first folder's.

    Raises:
        ScenarioError: the folders hold different scenarios.
    """
    first = results[0]
    for other in results[1:]:
        if other.summary["scenario"] != first.summary["scenario"]:
            raise ScenarioError(
                str(other.path / "summary.json"),
                "scenario",
                f"is {other.summary['scenario']!r}, not {first.summary['scenario']!r} as in "
                f"{first.path}: only plans of one scenario are compared",
            )
    runs = [run_payload(result) for result in results]
    longest = max(results, key=lambda result: float(result.arrays["t"][-1]))
    t = longest.arrays["t"][shown_rows(len(longest.arrays["t"]), None)]
    centers = first.centers_at(t) if first.spheres else np.empty((len(t), 0, 3))
    robot = first.summary["robot"]
    return {
        "meta": {
            "scenario": first.summary["scenario"],
            "unit": unit_named(
                first.summary.get("description", ""),
                robot.get("name", ""),
                robot.get("length_unit", ""),
            ),
            "planar": first.planar,
        },
        "t": packed(t),
        "frames": len(t),
        "path": first.arrays["path_points"].tolist(),
        "rail": first.arrays["rail"].tolist(),
        "spheres": [
            {
                "radius": s.radius,
                "safety": s.safety_radius,
                "full": s.full_priority_radius,
                "moving": not s.motion.is_static,
                "center": s.motion.points[0].tolist(),
                "track": packed(centers[:, k]) if not s.motion.is_static else None,
            }
            for k, s in enumerate(first.spheres)
        ],
        "clouds": cloud_points(first),
        "runs": runs,
    }


def cloud_points(result: ResultFolder) -> list[str]:
    """Each point cloud of the folder's obstacles.json (its ``points``, a subsample of at most
    2,000) as 3-D points (z = 0 for a planar arm), packed; none if it lists no clouds."""
    listed = json.loads((result.path / "obstacles.json").read_text(encoding="utf-8"))
    out = []
    for cloud in listed.get("point_clouds", []):
        points = np.asarray(cloud.get("points", []), dtype=float).reshape(-1, 3 - result.planar)
        out.append(packed(np.pad(points, ((0, 0), (0, int(result.planar))))))
    return out


def run_payload(result: ResultFolder) -> dict[str, Any]:
    """One plan's part of the page: ``method``, ``status``, ``reason``, ``robot``, ``rows`` (its
    recorded rows), ``t`` (its shown rows' times, s), ``capsules`` (radii, links, packed world
    ends per shown row), ``tip`` (packed, per shown row), ``clearance`` (every row's time and
    per-link clearance, link names, zone edges) and ``closest`` (the closest approach: row, the
    two surface points, clearance; None without obstacles)."""
    arrays = result.arrays
    summary = result.summary
    step = summary.get("min_clearance_step")
    rows = shown_rows(len(arrays["t"]), step)
    starts, ends = arrays["capsule_starts"][rows], arrays["capsule_ends"][rows]
    tip = np.pad(arrays["tip"], ((0, 0), (0, 3 - arrays["tip"].shape[1])))[rows]
    return {
        "method": summary["method"],
        "status": summary["status"],
        "reason": summary.get("reason", ""),
        "robot": summary["robot"].get("name", ""),
        "rows": len(arrays["t"]),
        "t": packed(arrays["t"][rows]),
        "frames": len(rows),
        "capsules": {
            "count": int(starts.shape[1]),
            "radius": arrays["capsule_radius"].tolist(),
            "link": arrays["capsule_link"].tolist(),
            "ends": packed(np.stack([starts, ends], axis=2)),  # (F, k, 2, 3)
        },
        "tip": packed(tip),
        "clearance": _clearance(result),
        "closest": closest_approach(result) if step is not None else None,
    }


def _clearance(result: ResultFolder) -> dict[str, Any]:
    """The clearance plot's data: every row's time and per-link clearance (links that never
    have one left out), their names, and the zone edges as clearances (distinct d_m - r and
    d_i - r of the spheres ever nearest to a link)."""
    arrays = result.arrays
    values = arrays["link_clearance"]
    shown = np.flatnonzero(np.isfinite(values).any(axis=0))
    joints = result.summary["robot"].get("joints", [])
    names = [joints[i] if i < len(joints) else f"joint{i + 1}" for i in shown]
    nearest = np.unique(arrays["closest_sphere"])
    used = [result.spheres[k] for k in nearest if 0 <= k < len(result.spheres)]
    edges = sorted({(s.safety_radius - s.radius, s.full_priority_radius - s.radius) for s in used})
    return {
        "t": packed(arrays["t"]),
        "values": packed(values[:, shown]),
        "links": [f"link {i + 1} ({name})" for i, name in zip(shown, names, strict=True)],
        "safety_edges": sorted({safety for safety, _ in edges}),
        "full_edges": sorted({full for _, full in edges}),
    }


def closest_approach(result: ResultFolder) -> dict[str, Any] | None:
    """Where the plan came closest to an obstacle: the row, the capsule's and the sphere's
    nearest surface points (world frame) and the clearance; None without obstacles (or when the
    closest is a box or a plane, which the replay does not draw)."""
    summary = result.summary
    step, link = summary.get("min_clearance_step"), summary.get("min_clearance_link")
    if step is None or link is None or not result.spheres:
        return None
    arrays = result.arrays
    sphere = int(arrays["closest_sphere"][step, link - 1])
    if not 0 <= sphere < len(result.spheres):  # a box or a plane: the replay draws spheres only
        return None
    center = result.centers_at(arrays["t"][step : step + 1])[0, sphere]
    best: tuple[float, FloatArray, float] | None = None
    for b in np.flatnonzero(arrays["capsule_link"] == link - 1):
        a, e = arrays["capsule_starts"][step, b], arrays["capsule_ends"][step, b]
        point = closest_point_on_segment(a, e, center)
        gap = float(np.linalg.norm(center - point)) - float(arrays["capsule_radius"][b])
        if best is None or gap < best[0]:
            best = (gap, point, float(arrays["capsule_radius"][b]))
    if best is None:
        return None
    _, point, radius = best
    offset = center - point
    length = float(np.linalg.norm(offset))
    unit = offset / length if length > 0 else np.zeros(3)
    return {
        "row": int(step),
        "sphere": sphere,
        "link": int(link),
        "on_arm": (point + radius * unit).tolist(),
        "on_sphere": (center - result.spheres[sphere].radius * unit).tolist(),
        "clearance": float(arrays["link_clearance"][step, link - 1]),
    }
