"""The arm's checked capsule pairs at a configuration: their clearances (numba kernels)."""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.geometry.capsule_distance import segment_segment
from sidestep.robots.chain import ChainArrays, FloatArray, IntArray
from sidestep.robots.self_collision import all_segments

#: `sidestep.robots.self_collision.SelfCollision.fields`: pairs (P, 2), the base capsules'
#: starts and ends (B, 3) and radii (B,), the safety and full-priority margins, the arm's size.
SelfFields = tuple[IntArray, FloatArray, FloatArray, FloatArray, float, float, float]


@njit(cache=True)
def all_radii(chain: ChainArrays, base_radii: FloatArray) -> FloatArray:
    """Radii of the chain's capsules then the base's, shape (k + B,)."""
    k = chain.body_radii.shape[0]
    out = np.empty(k + base_radii.shape[0])
    out[:k] = chain.body_radii
    out[k:] = base_radii
    return out


@njit(cache=True)
def least_self_clearance(
    chain: ChainArrays, q: FloatArray, self_fields: SelfFields
) -> tuple[float, int]:
    """The least clearance of the checked pairs at q and its pair (inf and -1 with none)."""
    pairs, base_starts, base_ends, base_radii = self_fields[:4]
    if pairs.shape[0] == 0:
        return np.inf, -1
    starts, ends = all_segments(chain, q, base_starts, base_ends)
    radii = all_radii(chain, base_radii)
    on_a = np.empty(3)
    on_b = np.empty(3)
    least, which = np.inf, -1
    for k in range(pairs.shape[0]):
        a, b = pairs[k, 0], pairs[k, 1]
        gap = segment_segment(starts[a], ends[a], starts[b], ends[b], on_a, on_b)
        gap -= radii[a] + radii[b]
        if gap < least:
            least, which = gap, k
    return least, which
