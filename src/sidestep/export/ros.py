"""A ROS 2 bag of a sampled trajectory, written with rosbags (no ROS installation needed).

The bag (rosbag2, SQLite storage, metadata version 8, messages typed as in ROS 2 Humble) holds:

- ``/joint_trajectory``: one trajectory_msgs/msg/JointTrajectory with a point per sample, at the
  bag's start;
- ``/joint_states``: one sensor_msgs/msg/JointState per sample (positions, velocities; no
  efforts), stamped and logged at its time on the trajectory.

Times start at ``start_ns`` (default 0, the epoch: a recorded plan, not a recording of a robot).
The bag folder is written under a temporary name beside its final one and renamed into place;
an existing bag there is replaced, anything else refused.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from sidestep.errors import ExtraUnavailableError, OutputError
from sidestep.export.timing import EXPORT_EXTRA, Samples

TRAJECTORY_TOPIC = "/joint_trajectory"
STATE_TOPIC = "/joint_states"
TRAJECTORY_TYPE = "trajectory_msgs/msg/JointTrajectory"
STATE_TYPE = "sensor_msgs/msg/JointState"


def typestore() -> Any:
    """rosbags' ROS 2 Humble message types."""
    try:
        from rosbags.typesys import Stores, get_typestore
    except ImportError as error:
        raise ExtraUnavailableError("the rosbag2 export", str(error), EXPORT_EXTRA) from None
    return get_typestore(Stores.ROS2_HUMBLE)


def _messages(
    store: Any, samples: Samples, joint_names: tuple[str, ...], start_ns: int
) -> tuple[Any, list[tuple[int, Any]]]:
    """The JointTrajectory message and the (stamp ns, JointState) messages."""
    import numpy as np

    types = store.types
    Time, Duration = types["builtin_interfaces/msg/Time"], types["builtin_interfaces/msg/Duration"]
    Header = types["std_msgs/msg/Header"]
    Point = types["trajectory_msgs/msg/JointTrajectoryPoint"]
    stamps = [start_ns + round(float(t) * 1e9) for t in samples.t]

    def time_of(ns: int, kind: Any) -> Any:
        return kind(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    points = [
        Point(
            positions=samples.q[k].copy(),
            velocities=samples.qd[k].copy(),
            accelerations=samples.qdd[k].copy(),
            effort=np.empty(0),
            time_from_start=time_of(stamps[k] - start_ns, Duration),
        )
        for k in range(len(stamps))
    ]
    trajectory = types[TRAJECTORY_TYPE](
        header=Header(stamp=time_of(start_ns, Time), frame_id=""),
        joint_names=list(joint_names),
        points=points,
    )
    states = [
        (
            ns,
            types[STATE_TYPE](
                header=Header(stamp=time_of(ns, Time), frame_id=""),
                name=list(joint_names),
                position=samples.q[k].copy(),
                velocity=samples.qd[k].copy(),
                effort=np.empty(0),
            ),
        )
        for k, ns in enumerate(stamps)
    ]
    return trajectory, states


def write_rosbag2(
    samples: Samples, joint_names: tuple[str, ...], path: Path, start_ns: int = 0
) -> None:
    """The bag of the samples (see the module) as the folder ``path``.

    Raises:
        ExtraUnavailableError: rosbags is not installed.
        OutputError: ``path`` exists and is not a bag, or cannot be written.
    """
    store = typestore()
    from rosbags.rosbag2 import Writer

    if path.exists() and not (path / "metadata.yaml").is_file():
        raise OutputError(
            f"{path}: exists and is not a rosbag2 folder; remove it or choose another -o"
        )
    trajectory, states = _messages(store, samples, joint_names, start_ns)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    except OSError as error:
        raise OutputError(f"{path}: cannot write the bag ({error.strerror})") from None
    bag = staging / path.name
    try:
        with Writer(bag, version=8) as writer:
            plan = writer.add_connection(TRAJECTORY_TOPIC, TRAJECTORY_TYPE, typestore=store)
            joints = writer.add_connection(STATE_TOPIC, STATE_TYPE, typestore=store)
            writer.write(plan, start_ns, store.serialize_cdr(trajectory, TRAJECTORY_TYPE))
            for ns, state in states:
                writer.write(joints, ns, store.serialize_cdr(state, STATE_TYPE))
        os.chmod(bag, 0o755)
        if path.exists():
            retired = staging / ".old"
            path.rename(retired)
        bag.rename(path)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
