"""Shared helpers: an independent numpy forward kinematics and hand-built test chains."""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from sidestep.robots import PRISMATIC, REVOLUTE, Chain


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix of a 3-vector."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def reference_fk(chain: Chain, q: np.ndarray) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """Forward kinematics written independently of the kernels (4x4 products, expm rotations).

    Returns:
        moved: the world pose (4x4) of each joint's frame after its own motion (the frame that
            carries link i).
        origins: shape (n + 1, 3), joint origins (after the joint's own motion) and the tip.
        axes: shape (n, 3), world joint axes.
    """
    n = chain.n_joints
    T = np.eye(4)
    moved, origins, axes = [], [], []
    for i in range(n):
        T = T @ chain.T_parent_joint[i]
        axis = chain.joint_axes[i]
        axes.append(T[:3, :3] @ axis)
        M = np.eye(4)
        if chain.joint_types[i] == PRISMATIC:
            M[:3, 3] = axis * q[i]
        else:
            M[:3, :3] = expm(skew(axis) * q[i])
        T = T @ M
        origins.append(T[:3, 3].copy())
        moved.append(T.copy())
    T = T @ chain.T_last_tip
    origins.append(T[:3, 3].copy())
    return moved, np.array(origins), np.array(axes)


def reference_segments(chain: Chain, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Link segments from `reference_fk`: link i rides with joint i's moved frame and ends where
    the next joint sits before its own motion (the tip for the last link); each shape (n, 3)."""
    moved, origins, _ = reference_fk(chain, q)
    n = chain.n_joints
    ends = [(moved[i] @ chain.T_parent_joint[i + 1])[:3, 3] for i in range(n - 1)]
    return origins[:-1], np.array([*ends, origins[-1]])


def transform(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def mixed_chain(seed: int, n: int = 6) -> Chain:
    """A spatial chain of mixed revolute/prismatic joints with random axes and fixed rotations."""
    rng = np.random.default_rng(seed)
    types = np.array([REVOLUTE, PRISMATIC, *rng.integers(0, 2, n - 2)])
    rng.shuffle(types)
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    T_parent = np.stack(
        [
            transform(Rotation.random(random_state=rng).as_matrix(), rng.uniform(-1.0, 1.0, 3))
            for _ in range(n)
        ]
    )
    T_tip = transform(Rotation.random(random_state=rng).as_matrix(), rng.uniform(-1.0, 1.0, 3))
    return Chain(
        name=f"mixed-{seed}",
        joint_types=types,
        joint_axes=axes,
        T_parent_joint=T_parent,
        T_last_tip=T_tip,
        link_radii=np.full(n, 0.05),
        task_rows=np.array([0, 1, 2]),
        joint_names=tuple(f"j{i}" for i in range(n)),
    )


def random_q(chain: Chain, rng: np.random.Generator) -> np.ndarray:
    """Random joint positions: angles in [-pi, pi], displacements within the chain's reach."""
    scale = chain.reach
    return np.where(
        chain.joint_types == PRISMATIC,
        rng.uniform(-0.5 * scale, 0.5 * scale, chain.n_joints),
        rng.uniform(-np.pi, np.pi, chain.n_joints),
    )


def reference_pair_distances(chain: Chain, q: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Centre-to-segment distance of every (link, sphere centre), shape (n, s), by plain NumPy
    on `reference_segments` (centres shape (s, 3))."""
    starts, ends = reference_segments(chain, q)
    out = np.empty((len(starts), len(centers)))
    for i, (a, b) in enumerate(zip(starts, ends, strict=True)):
        for j, c in enumerate(centers):
            ab = b - a
            t = np.clip(np.dot(c - a, ab) / np.dot(ab, ab), 0.0, 1.0) if np.dot(ab, ab) else 0.0
            out[i, j] = np.linalg.norm(a + t * ab - c)
    return out
