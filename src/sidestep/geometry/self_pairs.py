"""The arm's checked capsule pairs at a configuration: their clearances (numba kernels)."""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray, IntArray
from sidestep.geometry.capsule_distance import pair_clearances
from sidestep.robots.chain import ChainArrays
from sidestep.robots.kinematics import body_segments, joint_poses

#: `sidestep.robots.self_collision.SelfCollision.fields`: pairs (P, 2), the base capsules'
#: starts and ends (B, 3) and radii (B,), the safety and full-priority margins, the arm's size.
SelfFields = tuple[IntArray, FloatArray, FloatArray, FloatArray, float, float, float]


@njit(cache=True)
def all_segments(
    chain: ChainArrays, q: FloatArray, base_starts: FloatArray, base_ends: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """World segments of every capsule at q, the chain's then the base's, each (k + B, 3)."""
    rotations, origins, _ = joint_poses(chain, q)
    return placed_segments(chain, rotations, origins, base_starts, base_ends)


@njit(cache=True)
def placed_segments(
    chain: ChainArrays,
    rotations: FloatArray,
    origins: FloatArray,
    base_starts: FloatArray,
    base_ends: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """`all_segments` from the joint frames already placed (`joint_poses`' rotations and
    origins)."""
    starts, ends = body_segments(chain, rotations, origins)
    k = starts.shape[0]
    all_starts = np.empty((k + base_starts.shape[0], 3))
    all_ends = np.empty_like(all_starts)
    all_starts[:k] = starts
    all_ends[:k] = ends
    all_starts[k:] = base_starts
    all_ends[k:] = base_ends
    return all_starts, all_ends


@njit(cache=True)
def all_radii(chain: ChainArrays, base_radii: FloatArray) -> FloatArray:
    """Radii of the chain's capsules then the base's, shape (k + B,)."""
    k = chain.body_radii.shape[0]
    out = np.empty(k + base_radii.shape[0])
    out[:k] = chain.body_radii
    out[k:] = base_radii
    return out


@njit(cache=True)
def pair_gaps(chain: ChainArrays, q: FloatArray, self_fields: SelfFields) -> FloatArray:
    """The clearance of every checked pair at q, shape (P,)."""
    pairs, base_starts, base_ends, base_radii = self_fields[:4]
    starts, ends = all_segments(chain, q, base_starts, base_ends)
    return pair_clearances(starts, ends, all_radii(chain, base_radii), pairs)


@njit(cache=True)
def least_self_clearance(
    chain: ChainArrays, q: FloatArray, self_fields: SelfFields
) -> tuple[float, int]:
    """The least clearance of the checked pairs at q and its pair (inf and -1 with none)."""
    if self_fields[0].shape[0] == 0:
        return np.inf, -1
    gaps = pair_gaps(chain, q, self_fields)
    which = int(np.argmin(gaps))
    return gaps[which], which
