"""A serial kinematic chain as frozen arrays, ready for the compiled kernels.

Conventions (METHOD.md section 2-3): joint ``i`` sits at the origin of frame ``i``; link ``i`` is
the segment from joint ``i``'s origin toward joint ``i + 1``; the last link ends at the tip
(the end-effector). Only joints ``0..i`` move a point on link ``i``: a link rides rigidly with its
joint's frame (as a URDF child link), so a joint's origin is taken after its own motion, and a
link followed by a prismatic joint ends where that joint sits before it slides
(`sidestep.robots.kinematics.link_ends`).

Frame ``i`` is reached from the moved frame ``i - 1`` by the fixed transform ``T_parent_joint[i]``
(``T_parent_joint[0]`` is the base-to-first-joint transform); the joint then moves its frame about
(revolute, angle in rad) or along (prismatic, in length units) its unit axis, given in its own
frame.
The tip is ``T_last_tip`` after the last moved frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

REVOLUTE = 0
PRISMATIC = 1

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class ChainArrays(NamedTuple):
    """The chain as a tuple of arrays, the form the numba kernels take.

    Fields:
        joint_types: shape (n,), int64, ``REVOLUTE`` or ``PRISMATIC``.
        joint_axes: shape (n, 3), unit axes in each joint's own frame.
        T_parent_joint: shape (n, 4, 4), fixed transforms to each joint frame.
        T_last_tip: shape (4, 4), fixed transform from the last joint frame to the tip.
        link_radii: shape (n,), radius of each link's cylindrical envelope.
        task_rows: shape (m,), int64, rows of the 3-D tip position that form the task (m = 2 for a
            planar arm in x-y, 3 in space).
    """

    joint_types: NDArray[np.int64]
    joint_axes: FloatArray
    T_parent_joint: FloatArray
    T_last_tip: FloatArray
    link_radii: FloatArray
    task_rows: NDArray[np.int64]


def _readonly(array: NDArray[np.generic]) -> NDArray[np.generic]:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Chain:
    """A serial chain of revolute and prismatic joints (frozen; arrays are read-only).

    Build one with a model function (`sidestep.robots.planar`, `sidestep.robots.sliding`) or
    directly from arrays shaped as in `ChainArrays`.
    """

    name: str
    joint_types: NDArray[np.int64]
    joint_axes: FloatArray
    T_parent_joint: FloatArray
    T_last_tip: FloatArray
    link_radii: FloatArray
    task_rows: NDArray[np.int64]
    joint_names: tuple[str, ...]

    def __post_init__(self) -> None:
        n = len(self.joint_types)
        shapes = {
            "joint_axes": (self.joint_axes, (n, 3)),
            "T_parent_joint": (self.T_parent_joint, (n, 4, 4)),
            "T_last_tip": (self.T_last_tip, (4, 4)),
            "link_radii": (self.link_radii, (n,)),
        }
        for field, (value, shape) in shapes.items():
            if np.shape(value) != shape:
                raise ValueError(f"Chain.{field} must have shape {shape}, got {np.shape(value)}")
        if n == 0:
            raise ValueError("Chain needs at least one joint")
        if not set(np.asarray(self.joint_types).tolist()) <= {REVOLUTE, PRISMATIC}:
            raise ValueError("Chain.joint_types must be REVOLUTE (0) or PRISMATIC (1)")
        if len(self.joint_names) != n:
            raise ValueError(f"Chain.joint_names must have {n} names")
        axes = np.asarray(self.joint_axes, dtype=float)
        norms = np.linalg.norm(axes, axis=1)
        if np.any(norms < 1e-12):
            raise ValueError("Chain.joint_axes must be non-zero")
        object.__setattr__(self, "joint_types", _readonly(np.asarray(self.joint_types, np.int64)))
        object.__setattr__(self, "joint_axes", _readonly(axes / norms[:, None]))
        for field in ("T_parent_joint", "T_last_tip", "link_radii"):
            value = np.asarray(getattr(self, field), dtype=np.float64)
            object.__setattr__(self, field, _readonly(value))
        object.__setattr__(self, "task_rows", _readonly(np.asarray(self.task_rows, np.int64)))

    @property
    def n_joints(self) -> int:
        """Number of joints n (= number of links)."""
        return len(self.joint_types)

    @property
    def task_dim(self) -> int:
        """Dimension m of the end-effector position task (2 planar, 3 spatial)."""
        return len(self.task_rows)

    @property
    def reach(self) -> float:
        """Sum of the fixed translations along the chain: the length scale for damping terms."""
        offsets = np.linalg.norm(self.T_parent_joint[:, :3, 3], axis=1).sum()
        return float(offsets + np.linalg.norm(self.T_last_tip[:3, 3]))

    def arrays(self) -> ChainArrays:
        """The chain in the tuple-of-arrays form the compiled kernels take."""
        return ChainArrays(
            self.joint_types,
            self.joint_axes,
            self.T_parent_joint,
            self.T_last_tip,
            self.link_radii,
            self.task_rows,
        )
