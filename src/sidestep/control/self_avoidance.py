"""Self-collision avoidance: a secondary null-space velocity and a damper row per pair
(docs/self-collision.md).

For every checked pair (`sidestep.robots.self_collision`) inside its safety zone, gap
g < m (surface to surface), the joint velocity that opens the gap at the law's escape speed
(eq 13-14 on the pair's distance between axes, with the pair's zones) weighted by its priority
(eq 17) is

    u = lambda(g) alpha(g) v0 grad g / (|grad g|^2 + eps^2),
    grad g = J_a(x_a)^T n - J_b(x_b)^T n,   n = (x_a - x_b) / |x_a - x_b|,

x_a, x_b the closest points of the two segments, eps = `RELATIVE_DAMPING` of the arm's size
(`Chain.reach`, per radian), summed over the pairs. The law
(`sidestep.control.law.joint_velocity`) takes it as its ``bias``: its null-space part is added
before the safety filter, so it never moves the tip and never works against an obstacle's damper
or a joint limit.

The same pass writes each such pair as a velocity damper row for the safety filter (the law's
``self_dampers``): grad g and the floor -v0 (g - g_s) / (m - g_s) on its rate, g_s =
`sidestep.control.law.DAMPER_MARGIN` m (`sidestep.control.law.damper_floor`), the damper of the
obstacle pairs. Where the path itself folds the arm, so that the null space cannot keep a gap
open, the filter slows the path or turns the tip off it, and the arm stops short of contact
rather than fold into itself; the sweep between steps still proves every step free.

Why not proxy spheres, as boxes, planes and clouds reach the law (`sidestep.geometry.proxies`):
the law sees every sphere from every capsule, so a point standing for capsule b is also seen by
b and by the links between a and b. Measured on ``robots/panda-spheres`` with the middle of the
gap as the proxy (each side seeing g / 2, half zones): the wrist's capsules, adjacent to both
links of the start's closest pair, lie over that middle, the law reads them as inside an
obstacle, and the arm froze at the start (stalled, 200 steps). The damper row above is seen by
its own two capsules only.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray
from sidestep.control.law import damper_floor, escape_gain, priority
from sidestep.geometry.capsule_distance import segment_segment
from sidestep.geometry.self_pairs import SelfFields, all_radii, placed_segments
from sidestep.robots.chain import ChainArrays
from sidestep.robots.kinematics import distance_gradient, joint_poses

#: The rows' damping, as a share of the chain's reach (the law's `RELATIVE_DAMPING` idea: a pair
#: the joints can hardly open gets a bounded velocity).
RELATIVE_DAMPING = 0.05


@njit(cache=True)
def self_avoidance(
    chain: ChainArrays,
    q: FloatArray,
    self_fields: SelfFields,
    escape_speed: float,
    out: FloatArray,
    rows: FloatArray,
    floors: FloatArray,
) -> tuple[float, int]:
    """Add the pairs' escape velocity at q (see the module docstring) to ``out`` (shape (n,),
    joint units per second) and write each pair inside its zone as a velocity damper for the
    safety filter: its gap gradient in row ``rows[r]`` (``rows`` shape (P, n), length per joint
    unit) and its floor in ``floors[r]`` (shape (P,), length/s; `damper_floor` over the gap,
    contact at 0, edge at the safety margin), r = 0, 1, ... Returns the least clearance of all
    pairs (inf with none) and how many rows were written (`joint_velocity` takes
    ``(rows[:count], floors[:count])`` as its ``self_dampers``)."""
    pairs, base_starts, base_ends, base_radii, margin, full_margin, size = self_fields
    if pairs.shape[0] == 0:
        return np.inf, 0
    rotations, origins, axes = joint_poses(chain, q)
    starts, ends = placed_segments(chain, rotations, origins, base_starts, base_ends)
    radii = all_radii(chain, base_radii)
    k_chain = chain.body_links.shape[0]
    n = q.shape[0]
    on_a = np.empty(3)
    on_b = np.empty(3)
    normal = np.empty(3)
    row_b = np.empty(n)
    eps = RELATIVE_DAMPING * size
    least = np.inf
    count = 0
    for k in range(pairs.shape[0]):
        a, b = pairs[k, 0], pairs[k, 1]
        d = segment_segment(starts[a], ends[a], starts[b], ends[b], on_a, on_b)
        both = radii[a] + radii[b]
        gap = d - both
        least = min(least, gap)
        if gap >= margin or d <= 0.0:
            continue
        for r in range(3):
            normal[r] = (on_a[r] - on_b[r]) / d
        link_a = chain.body_links[a] if a < k_chain else -1
        link_b = chain.body_links[b] if b < k_chain else -1
        gradient = rows[count]
        distance_gradient(chain.joint_types, origins, axes, link_a, on_a, normal, gradient)
        distance_gradient(chain.joint_types, origins, axes, link_b, on_b, normal, row_b)
        norm_sq = 0.0
        for i in range(n):
            gradient[i] -= row_b[i]
            norm_sq += gradient[i] * gradient[i]
        floors[count] = damper_floor(gap, 0.0, margin, escape_speed)
        count += 1
        speed = escape_gain(max(d, 1e-3 * margin + both), margin + both) * escape_speed
        speed *= priority(gap, full_margin, margin)
        for i in range(n):
            out[i] += speed * gradient[i] / (norm_sq + eps * eps)
    return least, count
