"""Shapes fed to the velocity law as proxy spheres (docs/shapes.md).

The law (`sidestep.control.law.joint_velocity`) takes spheres. Each cycle, for every collision
capsule b and shape k, the point of the shape closest to the capsule's segment becomes a sphere
of radius 0 there, and one more per shape is the shape's point closest to the tip, with the
shape's velocity and its margins as the zones (measured from a radius-0 centre, a margin from
the surface is a radius). Of the (k + 1) S slots, allocated once, only the proxies of capsules
near their shape (`REACH`) are written, one after another after the real spheres, and passed
on; ``owner`` says which shape each one stands for.
A proxy is a real point of the obstacle, so every other capsule seeing it is kept at least as far
from the shape; the capsule it was made for sees exactly its distance to the shape and, from the
closest points, the shape's normal there.

Point clouds (`sidestep.geometry.cloud`) are fed the same way, after the shapes: per capsule
(and the tip) and cloud, the cloud's nearest point within reach, found through its voxel grid, as
a proxy on that point's ball (`fill_cloud_proxies`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray, IntArray
from sidestep.geometry.cloud import CloudArrays, GridFields, cloud_arrays, segment_cloud
from sidestep.geometry.obstacles import SphereArrays
from sidestep.geometry.shape_distance import segment_shape
from sidestep.geometry.shapes import ShapeArrays, static_shape_arrays
from sidestep.robots.chain import ChainArrays
from sidestep.robots.kinematics import body_segments, joint_poses


@njit(cache=True)
def proxy_count(n_bodies: int, n_shapes: int) -> int:
    """Proxy slots for ``n_shapes`` shapes and an arm of ``n_bodies`` capsules (0 without
    shapes)."""
    return (n_bodies + 1) * n_shapes


#: A proxy is passed to the law only while its capsule (or the tip) is within this many safety
#: margins of the shape (plus its radius, plus how far the shape moves within the law's horizon):
#: one zone width beyond the zone, as `sidestep.planning.loop.moving_sphere_near` counts a
#: sphere as near. The law's pairs, damper rows and one-period check only ever act inside the
#: zone, and in one step no capsule comes near crossing a zone width (the sweep between steps
#: checks every step regardless).
REACH = 2.0


@njit(cache=True)
def fill_proxies(
    starts: FloatArray,
    ends: FloatArray,
    body_radii: FloatArray,
    tip: FloatArray,
    tip_radius: float,
    shapes: tuple[IntArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
    horizon: float,
    first: int,
    out: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    owner: IntArray,
) -> int:
    """Write the proxies near the arm from row ``first`` on, one after another, and return how
    many: for capsule b (then the tip) and shape k, the shape's point closest to the segment,
    kept while the distance is below `REACH` safety margins plus the capsule's radius plus the
    shape's travel in ``horizon`` seconds (the law's look-ahead and period).

    Args:
        starts, ends: the capsules' world segments, each shape (k, 3); body_radii: (k,).
        tip: the tip's world position, shape (3,); tip_radius: its envelope's radius.
        shapes: the shapes at this instant: kinds, centres, velocities, rotations, half extents,
            safety margins, full-priority margins (`ShapeArrays`' fields, S shapes).
        first: the first proxy row (the number of real spheres).
        out: centres and velocities (each (first + (k + 1) S, 3)), safety and full-priority
            radii (each (first + (k + 1) S,)), written from row ``first`` on.
        owner: shape ((k + 1) S,), int64: the shape of each proxy written (index k).
    """
    kinds, centers, velocities, rotations, halves, margins, full_margins = shapes
    out_centers, out_velocities, out_safety, out_full = out
    n_bodies = starts.shape[0]
    row = first
    for b in range(n_bodies + 1):
        a = tip if b == n_bodies else starts[b]
        e = tip if b == n_bodies else ends[b]
        radius = tip_radius if b == n_bodies else body_radii[b]
        for k in range(kinds.shape[0]):
            d, _ = segment_shape(
                kinds[k], a, e, centers[k], rotations[k], halves[k], out_centers[row]
            )
            speed = np.sqrt(np.sum(velocities[k] ** 2))
            if d >= REACH * margins[k] + radius + speed * horizon:
                continue
            out_velocities[row] = velocities[k]
            out_safety[row] = margins[k]
            out_full[row] = full_margins[k]
            owner[row - first] = k
            row += 1
    return row - first


#: `CloudArrays.fields` at one instant: the grid's fields, offsets, velocities, safety and
#: full-priority margins.
CloudFields = tuple[GridFields, FloatArray, FloatArray, FloatArray, FloatArray]


@njit(cache=True)
def _written(centers: FloatArray, first: int, row: int, owner: IntArray, shape: int) -> bool:
    """Whether the centre in row ``row`` equals that of a proxy of ``shape`` written since row
    ``first``."""
    for k in range(first, row):
        if (
            owner[k - first] == shape
            and centers[k, 0] == centers[row, 0]
            and centers[k, 1] == centers[row, 1]
            and centers[k, 2] == centers[row, 2]
        ):
            return True
    return False


@njit(cache=True)
def fill_cloud_proxies(
    starts: FloatArray,
    ends: FloatArray,
    body_radii: FloatArray,
    tip: FloatArray,
    tip_radius: float,
    clouds: CloudFields,
    horizon: float,
    first: int,
    out: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    owner: IntArray,
    owner_base: int,
    hints: IntArray,
) -> tuple[int, float]:
    """`fill_proxies` for point clouds: for capsule b (then the tip) and cloud c, the point of
    the cloud's balls closest to the segment (`sidestep.geometry.cloud.segment_cloud`), kept
    while nearer than `REACH` safety margins plus the capsule's radius plus the cloud's travel
    in ``horizon`` seconds; written from row ``first`` on, each with owner ``owner_base + c``
    (the shapes come first). ``hints``, shape (k + 1, C), int64: each capsule's nearest point
    of each cloud at the last call (-1: none), a start for the grid's query
    (`sidestep.geometry.cloud.nearest_point`), updated in place.

    A point already written for the same cloud (the nearest point of several capsules, bare
    points) is not written again: every capsule sees it once, at its own distance.

    Returns:
        count: how many proxies were written.
        floor: a lower bound of every capsule's clearance to the clouds (inf without clouds):
            the clearance of those with a proxy, the reach less the radius for the others.
    """
    grid, offsets, velocities, margins, full_margins = clouds
    out_centers, out_velocities, out_safety, out_full = out
    n_bodies = starts.shape[0]
    row = first
    floor = np.inf
    for b in range(n_bodies + 1):
        a = tip if b == n_bodies else starts[b]
        e = tip if b == n_bodies else ends[b]
        radius = tip_radius if b == n_bodies else body_radii[b]
        for c in range(margins.shape[0]):
            speed = np.sqrt(np.sum(velocities[c] ** 2))
            limit = REACH * margins[c] + radius + speed * horizon
            d, found = segment_cloud(
                grid, c, a, e, offsets[c], limit, out_centers[row], hints[b, c]
            )
            hints[b, c] = found
            if b < n_bodies:
                floor = min(floor, min(d, limit) - radius)
            if d >= limit or _written(out_centers, first, row, owner, owner_base + c):
                continue
            out_velocities[row] = velocities[c]
            out_safety[row] = margins[c]
            out_full[row] = full_margins[c]
            owner[row - first] = owner_base + c
            row += 1
    return row - first, floor


@njit(cache=True)
def fill_all_proxies(
    starts: FloatArray,
    ends: FloatArray,
    chain: ChainArrays,
    tip: FloatArray,
    shapes: tuple[IntArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
    clouds: CloudFields,
    horizon: float,
    first: int,
    out: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    owner: IntArray,
    hints: IntArray,
) -> tuple[int, float]:
    """`fill_proxies` then `fill_cloud_proxies` from row ``first`` on (the clouds' owners after
    the shapes'): how many were written, and the clouds' clearance floor."""
    count = fill_proxies(
        starts, ends, chain.body_radii, tip, chain.tip_radius, shapes, horizon, first, out, owner
    )
    more, floor = fill_cloud_proxies(
        starts,
        ends,
        chain.body_radii,
        tip,
        chain.tip_radius,
        clouds,
        horizon,
        first + count,
        out,
        owner[count:],
        shapes[0].shape[0],
        hints,
    )
    return count + more, floor


@njit(cache=True)
def owner_of_proxies(closest: IntArray, n_spheres: int, owner: IntArray) -> None:
    """Turn proxy rows in ``closest`` (per link, shape (n,)) into obstacle indices in place:
    row ``n_spheres + i`` is shape ``owner[i]``, obstacle ``n_spheres + owner[i]``."""
    for i in range(closest.shape[0]):
        if closest[i] >= n_spheres:
            closest[i] = n_spheres + owner[closest[i] - n_spheres]


@njit(cache=True)
def _with_proxies(
    chain: ChainArrays,
    q: FloatArray,
    spheres: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
    shapes: tuple[IntArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
    clouds: CloudFields,
    horizon: float,
    hints: IntArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, IntArray]:
    """`with_proxies` over arrays: the five sphere arrays with the proxies appended, and each
    proxy's shape (the clouds counted after the shapes)."""
    centers, velocities, radii, safety, full = spheres
    s = centers.shape[0]
    n_bodies = chain.body_links.shape[0]
    n_shapes = shapes[0].shape[0]
    total = s + proxy_count(n_bodies, n_shapes + clouds[3].shape[0])
    out = (np.empty((total, 3)), np.empty((total, 3)), np.empty(total), np.empty(total))
    out[0][:s] = centers
    out[1][:s] = velocities
    out[2][:s] = safety
    out[3][:s] = full
    owner = np.empty(total - s, dtype=np.int64)
    rotations, origins, _ = joint_poses(chain, q)
    starts, ends = body_segments(chain, rotations, origins)
    tip = origins[q.shape[0]]
    count, _ = fill_all_proxies(
        starts, ends, chain, tip, shapes, clouds, horizon, s, out, owner, hints
    )
    n = s + count
    all_radii = np.zeros(n)
    all_radii[:s] = radii
    return (
        out[0][:n].copy(),
        out[1][:n].copy(),
        all_radii,
        out[2][:n].copy(),
        out[3][:n].copy(),
        owner[:count].copy(),
    )


def _shape_fields(shapes: ShapeArrays | None) -> tuple:  # type: ignore[type-arg]
    """The shapes' fields as the kernels take them (none for None)."""
    if shapes is None:
        shapes = static_shape_arrays(())

    def dense(array: FloatArray) -> FloatArray:
        return np.ascontiguousarray(array, dtype=np.float64)

    return (
        np.ascontiguousarray(shapes.kinds, dtype=np.int64),
        dense(shapes.centers),
        dense(shapes.velocities),
        dense(shapes.rotations),
        dense(shapes.half_extents),
        dense(shapes.safety_margins),
        dense(shapes.full_priority_margins),
    )


def with_proxies(
    chain: ChainArrays,
    q: FloatArray,
    spheres: SphereArrays,
    shapes: ShapeArrays | None,
    horizon: float = 0.0,
    clouds: CloudArrays | None = None,
    hints: IntArray | None = None,
) -> tuple[SphereArrays, IntArray]:
    """The spheres followed by the shapes' and the clouds' proxies near the arm at q (fresh
    arrays), and the shape each proxy stands for (for `owner_of_proxies`; cloud c counts as
    shape ``S + c``); the spheres alone, unchanged, without shapes or clouds. ``horizon``: the
    law's look-ahead and period, s (`fill_proxies`); ``hints``: `fill_cloud_proxies`' (shape
    (k + 1, C), updated in place; None: none kept)."""
    n_shapes = 0 if shapes is None else len(shapes.kinds)
    n_clouds = 0 if clouds is None else len(clouds.safety_margins)
    if n_shapes == 0 and n_clouds == 0:
        return spheres, np.empty(0, dtype=np.int64)
    if clouds is None:
        clouds = cloud_arrays(())

    def dense(array: FloatArray) -> FloatArray:
        return np.ascontiguousarray(array, dtype=np.float64)

    centers, velocities, radii, safety, full, owner = _with_proxies(
        chain,
        dense(q),
        (
            dense(spheres[0]),
            dense(spheres[1]),
            dense(spheres[2]),
            dense(spheres[3]),
            dense(spheres[4]),
        ),
        _shape_fields(shapes),
        clouds.fields(),
        float(horizon),
        np.full((chain.body_links.shape[0] + 1, n_clouds), -1, dtype=np.int64)
        if hints is None
        else hints,
    )
    return SphereArrays(centers, velocities, radii, safety, full), owner
