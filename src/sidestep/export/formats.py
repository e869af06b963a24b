"""Writing sampled trajectories: CSV, and ROS 2's trajectory_msgs/JointTrajectory as JSON or YAML.

Every file is written whole or not at all (`sidestep.atomic`). The JointTrajectory mapping has
the message's own field names (``header``, ``joint_names``, ``points`` with ``positions``,
``velocities``, ``accelerations``, ``effort``, ``time_from_start`` as ``sec`` / ``nanosec``), so
``rosidl_runtime_py.set_message_fields`` or ``ros2 topic pub`` take it as it is.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from sidestep.atomic import write_atomically
from sidestep.export.timing import Samples


def duration_fields(seconds: float) -> dict[str, int]:
    """builtin_interfaces/Duration (or Time) of ``seconds`` >= 0: whole seconds and nanoseconds."""
    total = round(seconds * 1e9)
    return {"sec": total // 1_000_000_000, "nanosec": total % 1_000_000_000}


def joint_trajectory(samples: Samples, joint_names: tuple[str, ...]) -> dict[str, Any]:
    """trajectory_msgs/JointTrajectory of the samples, one point per sample, as a mapping."""
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
        "joint_names": list(joint_names),
        "points": [
            {
                "positions": samples.q[k].tolist(),
                "velocities": samples.qd[k].tolist(),
                "accelerations": samples.qdd[k].tolist(),
                "effort": [],
                "time_from_start": duration_fields(float(samples.t[k])),
            }
            for k in range(len(samples.t))
        ],
    }


def csv_columns(joint_names: tuple[str, ...]) -> list[str]:
    """``t``, then ``q_<joint>`` for each joint, ``qd_<joint>``, ``qdd_<joint>``."""
    return ["t", *(f"{kind}_{name}" for kind in ("q", "qd", "qdd") for name in joint_names)]


def write_csv(samples: Samples, joint_names: tuple[str, ...], path: Path) -> None:
    """One row per sample, columns of `csv_columns` (s, rad or length, per s, per s²)."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(csv_columns(joint_names))
    rows = np.column_stack([samples.t, samples.q, samples.qd, samples.qdd])
    writer.writerows([repr(float(v)) for v in row] for row in rows)
    write_atomically(path, text.getvalue().encode("utf-8"))


def write_json(samples: Samples, joint_names: tuple[str, ...], path: Path) -> None:
    """The JointTrajectory (`joint_trajectory`) as JSON."""
    data = json.dumps(joint_trajectory(samples, joint_names), allow_nan=False)
    write_atomically(path, (data + "\n").encode("utf-8"))


def write_yaml(samples: Samples, joint_names: tuple[str, ...], path: Path) -> None:
    """The JointTrajectory (`joint_trajectory`) as YAML (safe, block style)."""
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # libyaml's, when PyYAML has it
    data = yaml.dump(joint_trajectory(samples, joint_names), Dumper=dumper, sort_keys=False)
    write_atomically(path, data.encode("utf-8"))
