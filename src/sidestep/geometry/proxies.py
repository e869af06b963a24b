"""Shapes fed to the velocity law as proxy spheres (docs/shapes.md).

The law (`sidestep.control.law.joint_velocity`) takes spheres. Each cycle, for every collision
capsule b and shape k, the point of the shape closest to the capsule's segment becomes a sphere
of radius 0 there (slot ``b * S + k`` after the real spheres), and one more per shape is the
shape's point closest to the tip (slot ``n_bodies * S + k``), with the shape's velocity and its
margins as the zones (measured from a radius-0 centre, a margin from the surface is a radius).
A proxy is a real point of the obstacle, so every other capsule seeing it is kept at least as far
from the shape; the capsule it was made for sees exactly its distance to the shape and, from the
closest points, the shape's normal there.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.geometry.obstacles import SphereArrays
from sidestep.geometry.shape_distance import segment_shape
from sidestep.geometry.shapes import ShapeArrays
from sidestep.robots.chain import ChainArrays, FloatArray, IntArray
from sidestep.robots.kinematics import body_segments, joint_poses


def proxy_count(n_bodies: int, n_shapes: int) -> int:
    """Proxy slots for ``n_shapes`` shapes and an arm of ``n_bodies`` capsules (0 without
    shapes)."""
    return (n_bodies + 1) * n_shapes


@njit(cache=True)
def fill_proxies(
    starts: FloatArray,
    ends: FloatArray,
    tip: FloatArray,
    kinds: IntArray,
    centers: FloatArray,
    velocities: FloatArray,
    rotations: FloatArray,
    half_extents: FloatArray,
    first: int,
    out_centers: FloatArray,
    out_velocities: FloatArray,
) -> None:
    """Write the proxies' centres and velocities from row ``first`` on.

    Args:
        starts, ends: the capsules' world segments, each shape (k, 3).
        tip: the tip's world position, shape (3,).
        kinds, centers, velocities, rotations, half_extents: the shapes at this instant
            (`ShapeArrays`' fields, S shapes).
        first: the first proxy row (the number of real spheres).
        out_centers, out_velocities: shape (first + (k + 1) S, 3), written in rows first on.
    """
    n_shapes = kinds.shape[0]
    n_bodies = starts.shape[0]
    for b in range(n_bodies + 1):
        a = tip if b == n_bodies else starts[b]
        e = tip if b == n_bodies else ends[b]
        for k in range(n_shapes):
            row = first + b * n_shapes + k
            segment_shape(
                kinds[k], a, e, centers[k], rotations[k], half_extents[k], out_centers[row]
            )
            out_velocities[row] = velocities[k]


@njit(cache=True)
def fill_proxies_at(
    chain: ChainArrays,
    q: FloatArray,
    kinds: IntArray,
    centers: FloatArray,
    velocities: FloatArray,
    rotations: FloatArray,
    half_extents: FloatArray,
    first: int,
    out_centers: FloatArray,
    out_velocities: FloatArray,
) -> None:
    """`fill_proxies` for the arm at joint positions q (its capsules and tip from the
    kinematics)."""
    rotations_q, origins, _ = joint_poses(chain, q)
    starts, ends = body_segments(chain, rotations_q, origins)
    fill_proxies(
        starts,
        ends,
        origins[q.shape[0]],
        kinds,
        centers,
        velocities,
        rotations,
        half_extents,
        first,
        out_centers,
        out_velocities,
    )


@njit(cache=True)
def owner_of_proxies(closest: IntArray, n_spheres: int, n_shapes: int) -> None:
    """Turn proxy rows in ``closest`` (per link, shape (n,)) into obstacle indices in place:
    row ``n_spheres + b S + k`` is shape k, obstacle ``n_spheres + k``."""
    for i in range(closest.shape[0]):
        if closest[i] >= n_spheres:
            closest[i] = n_spheres + (closest[i] - n_spheres) % n_shapes


def with_proxies(
    chain: ChainArrays, q: FloatArray, spheres: SphereArrays, shapes: ShapeArrays
) -> SphereArrays:
    """The spheres followed by the shapes' proxies for the arm at q (fresh arrays; the spheres
    alone, unchanged, without shapes)."""
    n_shapes = shapes.kinds.shape[0]
    if n_shapes == 0:
        return spheres
    s = spheres.centers.shape[0]
    slots = proxy_count(chain.body_links.shape[0], n_shapes)
    centers = np.empty((s + slots, 3))
    velocities = np.empty((s + slots, 3))
    centers[:s] = spheres.centers
    velocities[:s] = spheres.velocities
    fill_proxies_at(
        chain,
        np.ascontiguousarray(q, dtype=float),
        shapes.kinds,
        np.ascontiguousarray(shapes.centers, dtype=float),
        np.ascontiguousarray(shapes.velocities, dtype=float),
        np.ascontiguousarray(shapes.rotations, dtype=float),
        np.ascontiguousarray(shapes.half_extents, dtype=float),
        s,
        centers,
        velocities,
    )
    repeats = slots // n_shapes
    return SphereArrays(
        centers,
        velocities,
        np.concatenate([spheres.radii, np.zeros(slots)]),
        np.concatenate([spheres.safety_radii, np.tile(shapes.safety_margins, repeats)]),
        np.concatenate(
            [spheres.full_priority_radii, np.tile(shapes.full_priority_margins, repeats)]
        ),
    )
