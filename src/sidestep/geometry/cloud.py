"""Point clouds as obstacles, with a compiled broad phase (docs/shapes.md, "Point clouds").

A point cloud is N points (a depth camera's, a scan's), each a ball of one radius >= 0, with
zones as margins from the balls' surfaces (as a box's). It moves as a box does (a `Motion` of
its displacement, without turning), so its points are put into a **uniform voxel grid** once,
in the cloud's own frame, and every query moves the query segment instead of the points.

The grid is a counting sort of the points by cell (row-major cell index, x slowest): the points
of cell c are rows ``cell_start[c]:cell_start[c + 1]`` of the sorted points. Beside it, the far
field (`far_field`: how many cells each cell is from the nearest occupied one) and, for every
cell of more than `DENSE` points, its points sorted again by sub-cell (`subdivide`). A query for
the point nearest a segment within a distance ``limit`` (`nearest_point`) first bounds the
distance from the far field along the segment (`segment_floor`), then scans the occupied cell
whose centre is nearest the segment (or starts from a hint, e.g. the last cycle's nearest
point), then every other occupied cell (and dense cell's sub-cell) whose lower bound, its
centre's distance less its half diagonal, is below the best distance found so far, column by
column, runs of empty cells skipped by the far field. Its cost grows with the points near the
segment, not with the whole cloud. Building everything is O(N + cells).

Several clouds are packed one after another (`CloudGrid`): cloud c's points are rows
``point_first[c]:point_first[c + 1]`` and its cell table is
``cell_start[cell_first[c]:cell_first[c + 1]]`` (holding absolute point rows).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sidestep.arrays import FloatArray, IntArray
from sidestep.frozen import KeepsArraysReadOnly
from sidestep.limits import MAX_CLOUD_POINTS

if TYPE_CHECKING:  # obstacles.py imports this module
    from sidestep.geometry.obstacles import Motion

#: At most this many grid cells per point (and at least `MIN_CELLS` in all): a cloud spread
#: wide with a small cell gets larger cells instead, so the grid's memory and a query's
#: enumeration of empty cells stay bounded.
CELLS_PER_POINT = 8
MIN_CELLS = 4096
#: The default cell edge, as a share of the cloud's safety margin (benchmarks/results/
#: cloud_step.md: smaller cells scan fewer points, larger ones visit fewer cells).
CELL_SHARE = 0.5
#: A cell holding more than this many points is cut into sub-cells (s^3 of them), each scanned
#: only where its own lower bound is below the best distance so far (a dense cloud, e.g. 100,000
#: points on a small object, puts thousands of points in a cell a margin wide).
DENSE = 48
#: The sub-cells per axis s of a cloud's dense cells: about sqrt(m / `SUB_POINTS`) for m
#: points in its median dense cell (a surface's points spread over s^2 of the s^3 sub-cells),
#: within `MIN_SUB`..`MAX_SUB`.
SUB_POINTS = 2
MIN_SUB = 2
MAX_SUB = 8


#: `CloudGrid`'s fields as a plain tuple (what the kernels take).
GridFields = tuple[
    FloatArray,
    IntArray,
    IntArray,
    IntArray,
    FloatArray,
    FloatArray,
    IntArray,
    FloatArray,
    NDArray[np.uint8],
    IntArray,
    IntArray,
    IntArray,
]


class CloudGrid(NamedTuple):
    """C point clouds' voxel grids, packed (the form the kernels take; fixed for a plan).

    Fields:
        points: shape (P, 3), every cloud's points sorted by cell, in the cloud's own frame
            (where they are at its motion's start), the chain's length unit.
        point_first: shape (C + 1,), int64: cloud c's points are rows
            ``point_first[c]:point_first[c + 1]``.
        cell_start: int64: cloud c's cell table is ``cell_start[cell_first[c]:cell_first[c +
            1]]`` (one more entry than it has cells); cell k's points are rows
            ``table[k]:table[k + 1]`` of ``points``.
        cell_first: shape (C + 1,), int64.
        origins: shape (C, 3), the corner of each grid's first cell.
        cell_sizes: shape (C,), each grid's cell edge.
        dims: shape (C, 3), int64, cells along x, y, z.
        point_radii: shape (C,), every point's ball radius (>= 0).
        far: uint8, packed as ``cell_start``: each cell's `far_field` (how many cells from the
            nearest occupied one).
        dense: int64, packed as ``cell_start``: for a cell of more than `DENSE` points, the
            row of ``sub_start`` where its s^3 sub-cells' table starts (their points sorted by
            sub-cell, x slowest), else -1.
        sub_start: int64, the dense cells' sub-cell tables, s^3 + 1 absolute point rows each.
        subs: shape (C,), int64, each cloud's s (sub-cells per axis of a dense cell).
    """

    points: FloatArray
    point_first: IntArray
    cell_start: IntArray
    cell_first: IntArray
    origins: FloatArray
    cell_sizes: FloatArray
    dims: IntArray
    point_radii: FloatArray
    far: NDArray[np.uint8]
    dense: IntArray
    sub_start: IntArray
    subs: IntArray

    def as_tuple(self) -> GridFields:
        """The fields as a plain tuple (numba dispatches those faster than named ones)."""
        return (
            self.points,
            self.point_first,
            self.cell_start,
            self.cell_first,
            self.origins,
            self.cell_sizes,
            self.dims,
            self.point_radii,
            self.far,
            self.dense,
            self.sub_start,
            self.subs,
        )


class CloudArrays(NamedTuple):
    """Point clouds at one instant (C clouds): their packed grids and where they are.

    Fields:
        grid: the `CloudGrid` (fixed: the points in each cloud's own frame).
        offsets: shape (C, 3), how far each cloud has moved from its own frame.
        velocities: shape (C, 3), length/s.
        safety_margins: shape (C,), the safety zone's width from the balls' surfaces.
        full_priority_margins: shape (C,).
    """

    grid: CloudGrid
    offsets: FloatArray
    velocities: FloatArray
    safety_margins: FloatArray
    full_priority_margins: FloatArray

    def fields(self) -> tuple:  # type: ignore[type-arg]
        """As the kernels take them: the grid's fields as a plain tuple, then the rest."""
        return (
            self.grid.as_tuple(),
            np.ascontiguousarray(self.offsets, dtype=np.float64),
            np.ascontiguousarray(self.velocities, dtype=np.float64),
            np.ascontiguousarray(self.safety_margins, dtype=np.float64),
            np.ascontiguousarray(self.full_priority_margins, dtype=np.float64),
        )


def cloud_arrays(clouds: Sequence[PointCloud]) -> CloudArrays:
    """The clouds where their points are given (no offset), at rest: for
    `sidestep.control.methods.Controller.evaluate`, e.g. a camera's cloud of this cycle."""
    count = len(clouds)
    return CloudArrays(
        pack_grids(clouds),
        np.zeros((count, 3)),
        np.zeros((count, 3)),
        np.array([cloud.safety_margin for cloud in clouds], dtype=float),
        np.array([cloud.full_priority_margin for cloud in clouds], dtype=float),
    )


def cloud_references(motions: tuple[FloatArray, FloatArray, IntArray]) -> FloatArray:
    """Each motion's first point, shape (C, 3) (a cloud's offset at t is its motion's position
    less this), from packed motions (`sidestep.geometry.obstacles.MotionArrays`' fields)."""
    _, points, first = motions
    return np.ascontiguousarray(points[first[:-1]], dtype=np.float64).reshape(-1, 3)


def grid_dims(lower: FloatArray, upper: FloatArray, cell: float, n_points: int) -> tuple:  # type: ignore[type-arg]
    """The cell edge and the cells along x, y, z for points spanning ``lower``..``upper`` (each
    shape (3,)): ``cell`` (> 0), grown until the grid has at most
    max(`CELLS_PER_POINT` * n_points, `MIN_CELLS`) cells."""
    budget = max(CELLS_PER_POINT * n_points, MIN_CELLS)
    span = np.maximum(np.asarray(upper) - np.asarray(lower), 0.0)
    while True:
        dims = np.floor(span / cell).astype(np.int64) + 1
        if int(np.prod(dims)) <= budget:
            return float(cell), dims
        cell *= 1.25


@njit(cache=True)
def build_grid(
    points: FloatArray, origin: FloatArray, cell: float, dims: IntArray
) -> tuple[FloatArray, IntArray]:
    """The points sorted by cell and the cell table (a counting sort, O(N + cells)).

    Args:
        points: shape (N, 3), finite.
        origin: the first cell's corner, shape (3,) (at or below every point).
        cell: the cell edge, > 0; dims: cells along x, y, z, shape (3,), int64, covering every
            point.

    Returns:
        sorted: shape (N, 3); table: shape (cells + 1,), int64, cell k's rows
        ``table[k]:table[k + 1]``.
    """
    n = points.shape[0]
    cells = dims[0] * dims[1] * dims[2]
    index = np.empty(n, dtype=np.int64)
    table = np.zeros(cells + 1, dtype=np.int64)
    for p in range(n):
        k = 0
        for r in range(3):
            i = int((points[p, r] - origin[r]) / cell)
            i = min(max(i, 0), dims[r] - 1)
            k = k * dims[r] + i
        index[p] = k
        table[k + 1] += 1
    for k in range(cells):
        table[k + 1] += table[k]
    fill = table[:cells].copy()
    out = np.empty((n, 3))
    for p in range(n):
        row = fill[index[p]]
        fill[index[p]] += 1
        out[row] = points[p]
    return out, table


@njit(cache=True)
def subdivide(
    points: FloatArray, table: IntArray, origin: FloatArray, cell: float, dims: IntArray, sub: int
) -> tuple[IntArray, IntArray]:
    """Sort the points of every cell holding more than `DENSE` of them by ``sub``^3 sub-cell,
    in place (x slowest), and return ``dense`` (per cell, its sub-table's first row or -1;
    shape (cells + 1,)) and ``sub_start`` (the sub-tables, ``sub``^3 + 1 rows each)."""
    cells = dims[0] * dims[1] * dims[2]
    subs = sub * sub * sub
    dense = np.full(cells + 1, -1, dtype=np.int64)
    count = 0
    for k in range(cells):
        if table[k + 1] - table[k] > DENSE:
            dense[k] = count * (subs + 1)
            count += 1
    sub_start = np.empty(count * (subs + 1), dtype=np.int64)
    step = cell / sub
    for k in range(cells):
        if dense[k] < 0:
            continue
        start, stop = table[k], table[k + 1]
        corner = np.empty(3)
        rest = k
        for r in range(2, -1, -1):
            corner[r] = origin[r] + (rest % dims[r]) * cell
            rest //= dims[r]
        index = np.empty(stop - start, dtype=np.int64)
        counts = np.zeros(subs + 1, dtype=np.int64)
        for p in range(start, stop):
            key = 0
            for r in range(3):
                i = min(max(int((points[p, r] - corner[r]) / step), 0), sub - 1)
                key = key * sub + i
            index[p - start] = key
            counts[key + 1] += 1
        for s in range(subs):
            counts[s + 1] += counts[s]
        block = points[start:stop].copy()
        fill = counts[:subs].copy()
        for p in range(stop - start):
            points[start + fill[index[p]]] = block[p]
            fill[index[p]] += 1
        for s in range(subs + 1):
            sub_start[dense[k] + s] = start + counts[s]
    return dense, sub_start


@njit(cache=True)
def _scan_cell(
    grid: GridFields,
    c: int,
    cell: int,
    a: FloatArray,
    ab: FloatArray,
    ab2: float,
    best2: float,
    best: int,
) -> tuple[float, int]:
    """`_scan` of cell ``cell`` (its index in ``cell_start``) of cloud c; a dense cell's
    sub-cells one by one, each skipped whose centre lies farther than the best distance so far
    plus its half diagonal."""
    points, cell_start, dense, sub_start = grid[0], grid[2], grid[9], grid[10]
    sub = grid[11][c]
    if dense[cell] < 0:
        return _scan(points, cell_start[cell], cell_start[cell + 1], a, ab, ab2, best2, best)
    origins, h, dims = grid[4], grid[5][c], grid[6]
    local = cell - grid[3][c]
    kz = local % dims[c, 2]
    ky = (local // dims[c, 2]) % dims[c, 1]
    kx = local // (dims[c, 2] * dims[c, 1])
    step = h / sub
    half_diagonal = 0.5 * np.sqrt(3.0) * step
    row = dense[cell]
    for i in range(sub):
        x = origins[c, 0] + kx * h + (i + 0.5) * step
        for j in range(sub):
            y = origins[c, 1] + ky * h + (j + 0.5) * step
            for k in range(sub):
                start, stop = sub_start[row], sub_start[row + 1]
                row += 1
                if start == stop:
                    continue
                z = origins[c, 2] + kz * h + (k + 0.5) * step
                reach = np.sqrt(best2) + half_diagonal
                if _center_distance2(a, ab, ab2, x, y, z) >= reach * reach:
                    continue
                best2, best = _scan(points, start, stop, a, ab, ab2, best2, best)
    return best2, best


@njit(cache=True)
def point_bounds(points: FloatArray) -> tuple[bool, FloatArray, FloatArray]:
    """Whether every coordinate of ``points`` (shape (N, 3)) is finite, and their lower and
    upper corners, each shape (3,) (zeros for no points), in one pass."""
    lower = np.zeros(3)
    upper = np.zeros(3)
    for p in range(points.shape[0]):
        for r in range(3):
            v = points[p, r]
            if not np.isfinite(v):
                return False, lower, upper
            if p == 0 or v < lower[r]:
                lower[r] = v
            if p == 0 or v > upper[r]:
                upper[r] = v
    return True, lower, upper


#: The far field saturates here (cells); a cell this far from every point is at least
#: ``(FAR_CAP - 1) * cell`` from the cloud.
FAR_CAP = 255


@njit(cache=True)
def far_field(table: IntArray, dims: IntArray) -> NDArray[np.uint8]:
    """How many cells (Chebyshev, in cell indices) each cell is from the nearest occupied one,
    saturating at `FAR_CAP`: two raster passes, each over the 13 neighbours already visited
    (exact for the chessboard metric). Shape (cells + 1,) (the last entry unused, so the far
    field packs as the cell table does).

    A point in a cell whose entry is f lies at least ``(f - 1) * cell`` from every point of the
    cloud (`segment_floor`).
    """
    nx, ny, nz = dims[0], dims[1], dims[2]
    far = np.empty(nx * ny * nz + 1, dtype=np.uint8)
    for k in range(nx * ny * nz):
        far[k] = 0 if table[k] < table[k + 1] else FAR_CAP
    far[nx * ny * nz] = FAR_CAP
    for sweep in range(2):
        sign = 1 if sweep == 0 else -1
        for step_i in range(nx):
            i = step_i if sweep == 0 else nx - 1 - step_i
            for step_j in range(ny):
                j = step_j if sweep == 0 else ny - 1 - step_j
                for step_k in range(nz):
                    k = step_k if sweep == 0 else nz - 1 - step_k
                    here = (i * ny + j) * nz + k
                    best = int(far[here])
                    if best == 0:
                        continue
                    for di in range(-1, 1):
                        for dj in range(-1, 2):
                            for dk in range(-1, 2):
                                if di == 0 and (dj > 0 or (dj == 0 and dk >= 0)):
                                    continue
                                ii, jj, kk = i + sign * di, j + sign * dj, k + sign * dk
                                if ii < 0 or ii >= nx or jj < 0 or jj >= ny or kk < 0 or kk >= nz:
                                    continue
                                best = min(best, int(far[(ii * ny + jj) * nz + kk]) + 1)
                    far[here] = min(best, FAR_CAP)
    return far


@njit(cache=True)
def _center_distance2(
    a: FloatArray, ab: FloatArray, ab2: float, x: float, y: float, z: float
) -> float:
    """Squared distance of the point (x, y, z) to the segment a + t ab, t in [0, 1]."""
    px = x - a[0]
    py = y - a[1]
    pz = z - a[2]
    t = 0.0
    if ab2 > 0.0:
        t = min(max((px * ab[0] + py * ab[1] + pz * ab[2]) / ab2, 0.0), 1.0)
    dx = px - t * ab[0]
    dy = py - t * ab[1]
    dz = pz - t * ab[2]
    return dx * dx + dy * dy + dz * dz


@njit(cache=True)
def _scan(
    points: FloatArray,
    start: int,
    stop: int,
    a: FloatArray,
    ab: FloatArray,
    ab2: float,
    best2: float,
    best: int,
) -> tuple[float, int]:
    """The nearest of rows start:stop to the segment if nearer than sqrt(best2)."""
    for p in range(start, stop):
        d2 = _center_distance2(a, ab, ab2, points[p, 0], points[p, 1], points[p, 2])
        if d2 < best2:
            best2, best = d2, p
    return best2, best


@njit(cache=True)
def _column(
    a: FloatArray, ab: FloatArray, x: float, y: float, radius: float, z0: float, h: float, nz: int
) -> tuple[int, int]:
    """The cells k0..k1 (k1 < k0: none) of the column at (x, y) whose centres can lie within
    ``radius`` of the segment a + t ab: those with z within ``radius`` of the segment's points
    that are within ``radius`` of the column's axis (in x-y). ``z0``: the grid's lower z, ``h``
    its cell edge, ``nz`` its cells along z."""
    ux, uy = a[0] - x, a[1] - y
    qa = ab[0] * ab[0] + ab[1] * ab[1]
    qb = ux * ab[0] + uy * ab[1]
    qc = ux * ux + uy * uy - radius * radius
    if qa > 0.0:
        disc = qb * qb - qa * qc
        if disc < 0.0:
            return 0, -1
        root = np.sqrt(disc)
        t0 = max((-qb - root) / qa, 0.0)
        t1 = min((-qb + root) / qa, 1.0)
        if t0 > t1:
            return 0, -1
    elif qc > 0.0:
        return 0, -1
    else:
        t0, t1 = 0.0, 1.0
    za, zb = a[2] + t0 * ab[2], a[2] + t1 * ab[2]
    low = (min(za, zb) - radius - z0) / h - 0.5
    high = (max(za, zb) + radius - z0) / h - 0.5
    if high < 0.0 or low > nz - 1:
        return 0, -1
    k0 = 0 if low < 0.0 else int(np.ceil(low))
    k1 = nz - 1 if high >= nz - 1 else int(np.floor(high))
    return k0, k1


@njit(cache=True)
def _columns(
    grid: GridFields, c: int, a: FloatArray, b: FloatArray, radius: float
) -> tuple[int, int, int, int]:
    """The columns i0..i1 x j0..j1 of cloud c's grid whose centres (in x-y) lie within
    ``radius`` of the segment a-b's x-y box (i1 < i0: none)."""
    origins, cell_sizes, dims = grid[4], grid[5], grid[6]
    h = cell_sizes[c]
    i0, i1 = _axis_range(min(a[0], b[0]), max(a[0], b[0]), radius, origins[c, 0], h, dims[c, 0])
    j0, j1 = _axis_range(min(a[1], b[1]), max(a[1], b[1]), radius, origins[c, 1], h, dims[c, 1])
    if i1 < i0 or j1 < j0:
        return 0, -1, 0, -1
    return i0, i1, j0, j1


@njit(cache=True)
def _axis_range(
    low: float, high: float, radius: float, origin: float, h: float, count: int
) -> tuple[int, int]:
    """The cells along one axis whose centres lie within ``radius`` of [low, high] (the
    grid's cells of edge h from ``origin``, ``count`` of them); second < first: none."""
    first = (low - radius - origin) / h - 0.5
    last = (high + radius - origin) / h - 0.5
    if last < 0.0 or first > count - 1:
        return 0, -1
    return (0 if first < 0.0 else int(np.ceil(first))), (
        count - 1 if last >= count - 1 else int(np.floor(last))
    )


@njit(cache=True)
def _nearest_cell(
    grid: GridFields, c: int, a: FloatArray, b: FloatArray, ab: FloatArray, radius: float
) -> int:
    """The occupied cell of cloud c (its index in ``cell_start``) whose centre is nearest the
    segment a-b, among those within ``radius`` of it; -1 if none."""
    cell_first, origins, h, far = grid[3], grid[4], grid[5][c], grid[8]
    ny, nz = grid[6][c, 1], grid[6][c, 2]
    ab2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]
    i0, i1, j0, j1 = _columns(grid, c, a, b, radius)
    found, least = -1, radius * radius
    for i in range(i0, i1 + 1):
        x = origins[c, 0] + (i + 0.5) * h
        for j in range(j0, j1 + 1):
            y = origins[c, 1] + (j + 0.5) * h
            k0, k1 = _column(a, ab, x, y, radius, origins[c, 2], h, nz)
            row = cell_first[c] + (i * ny + j) * nz
            k = k0
            while k <= k1:
                empty = far[row + k]
                if empty:  # this cell and the next empty - 1 along z hold no point
                    k += empty
                    continue
                d2 = _center_distance2(a, ab, ab2, x, y, origins[c, 2] + (k + 0.5) * h)
                if d2 < least:
                    found, least = row + k, d2
                k += 1
    return found


@njit(cache=True)
def segment_floor(grid: GridFields, c: int, a: FloatArray, b: FloatArray) -> float:
    """A lower bound of the distance from the segment a-b (cloud frame) to cloud c's point
    centres, from the far field at points spaced at most a cell apart along it: each point's
    bound (its distance to the grid's box outside it, ``(far - 1) * cell`` inside) less half
    the spacing; 0 where the segment passes an occupied cell or its neighbours."""
    far, cell_first, origins, h = grid[8], grid[3], grid[4], grid[5][c]
    dims = grid[6]
    length = 0.0
    for r in range(3):
        length += (b[r] - a[r]) ** 2
    length = np.sqrt(length)
    samples = max(1, int(np.ceil(length / h)))
    least = np.inf
    for m in range(samples):
        f = (m + 0.5) / samples
        outside = 0.0
        cell = 0
        for r in range(3):
            x = a[r] + f * (b[r] - a[r]) - origins[c, r]
            top = dims[c, r] * h
            gap = -x if x < 0.0 else (x - top if x > top else 0.0)
            outside += gap * gap
            i = min(max(int(x / h) if x > 0.0 else 0, 0), dims[c, r] - 1)
            cell = cell * dims[c, r] + i
        outside = np.sqrt(outside)
        inside = (int(far[cell_first[c] + cell]) - 1) * h - outside
        least = min(least, max(outside, inside))
        if least <= 0.5 * length / samples:
            return 0.0
    return max(least - 0.5 * length / samples, 0.0)


@njit(cache=True)
def _start(
    grid: GridFields, c: int, a: FloatArray, b: FloatArray, ab: FloatArray, limit: float, hint: int
) -> tuple[float, int, int]:
    """`nearest_point`'s first best: the hint's squared distance if it is a point of cloud c
    nearer than ``limit``, else the nearest point of the occupied cell whose centre is nearest
    the segment (looked for within a radius doubled from the far field's bound); returns the
    squared distance (the limit's while none is nearer), the point's row (-1: none nearer than
    the limit in that cell) and that cell (-1: the hint was used, or no occupied cell lies
    within the limit)."""
    h = grid[5][c]
    half_diagonal = 0.5 * np.sqrt(3.0) * h
    ab2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]
    best2 = limit * limit if np.isfinite(limit) else np.inf
    if grid[1][c] <= hint < grid[1][c + 1]:
        points = grid[0]
        guess = _center_distance2(a, ab, ab2, points[hint, 0], points[hint, 1], points[hint, 2])
        if guess < best2:
            return guess, hint, -1
    floor = segment_floor(grid, c, a, b)
    if floor >= limit:
        return best2, -1, -1
    radius = max(h, floor)
    while True:
        radius = min(radius, limit)
        first = _nearest_cell(grid, c, a, b, ab, radius + half_diagonal)
        if first >= 0 or radius >= limit:
            break
        radius *= 2.0
    if first < 0:
        return best2, -1, -1
    best2, best = _scan_cell(grid, c, first, a, ab, ab2, best2, -1)
    return best2, best, first


@njit(cache=True)
def nearest_point(
    grid: GridFields, c: int, a: FloatArray, b: FloatArray, limit: float, hint: int = -1
) -> tuple[float, int]:
    """The point of cloud c nearest the segment a-b (both in the cloud's own frame), if one is
    nearer than ``limit`` (centre distance; inf for no bound).

    First the occupied cell whose centre is nearest the segment (`_nearest_cell`, looked for
    within a radius doubled from one cell edge until one is found or the limit is passed) is
    scanned; then every other occupied cell whose centre lies within the best distance so far
    plus a cell's half diagonal (column by column, `_column`): no nearer point can lie
    elsewhere. The cells visited are those within about the nearest distance of the segment,
    whatever the limit. A ``hint``, any point of the cloud (e.g. the last cycle's nearest: the
    arm moves little between cycles), nearer than the limit starts the second pass at its
    distance and skips the first.

    Args:
        grid: the `CloudGrid`'s fields.
        c: the cloud's index.
        a, b: the segment's ends, shape (3,) (a == b: a point).
        limit: only points nearer than this count, >= 0.
        hint: a row of ``grid.points``, or -1 for none (a row outside cloud c is ignored).

    Returns:
        distance: from the point's centre to the segment (inf if none is nearer than limit).
        row: the point's row in ``grid.points`` (-1 if none).
    """
    cell_first, origins, far = grid[3], grid[4], grid[8]
    h = grid[5][c]
    ny, nz = grid[6][c, 1], grid[6][c, 2]
    if cell_first[c + 1] - cell_first[c] < 2:
        return np.inf, -1
    half_diagonal = 0.5 * np.sqrt(3.0) * h
    ab = np.empty(3)
    for r in range(3):
        ab[r] = b[r] - a[r]
    ab2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]
    best2, best, first = _start(grid, c, a, b, ab, limit, hint)
    if best < 0 and first < 0:  # no occupied cell within the limit
        return np.inf, -1
    reach = np.sqrt(best2) + half_diagonal
    i0, i1, j0, j1 = _columns(grid, c, a, b, reach)
    for i in range(i0, i1 + 1):
        x = origins[c, 0] + (i + 0.5) * h
        for j in range(j0, j1 + 1):
            y = origins[c, 1] + (j + 0.5) * h
            reach = np.sqrt(best2) + half_diagonal
            k0, k1 = _column(a, ab, x, y, reach, origins[c, 2], h, nz)
            row = cell_first[c] + (i * ny + j) * nz
            k = k0
            while k <= k1:
                cell = row + k
                empty = far[cell]
                if empty:  # this cell and the next empty - 1 along z hold no point
                    k += empty
                    continue
                k += 1
                if cell == first:
                    continue
                d2 = _center_distance2(a, ab, ab2, x, y, origins[c, 2] + (k - 0.5) * h)
                reach = np.sqrt(best2) + half_diagonal
                if d2 < reach * reach:
                    best2, best = _scan_cell(grid, c, cell, a, ab, ab2, best2, best)
    if best < 0:
        return np.inf, -1
    return np.sqrt(best2), best


@njit(cache=True)
def segment_cloud(
    grid: GridFields,
    c: int,
    a: FloatArray,
    b: FloatArray,
    offset: FloatArray,
    limit: float,
    on_cloud: FloatArray,
    hint: int = -1,
) -> tuple[float, int]:
    """Distance from the segment a-b (world) to cloud c's balls when below ``limit``, else inf:
    the nearest point's centre distance less the point radius (0 when the segment enters a
    ball), found through the grid (`nearest_point`, with its ``hint``), and the point's row
    (-1 if none).

    Args:
        offset: how far the cloud has moved from its own frame, shape (3,), world.
        limit: distances at or beyond it are not looked for (inf: no bound).
        on_cloud: shape (3,), set to the ball's point closest to the segment (world) when one is
            found: the centre moved toward the segment by the radius, or the segment's own
            point where the segment enters the ball.
    """
    points = grid[0]
    radius = grid[7][c]
    a_local = np.empty(3)
    b_local = np.empty(3)
    for r in range(3):
        a_local[r] = a[r] - offset[r]
        b_local[r] = b[r] - offset[r]
    d, row = nearest_point(grid, c, a_local, b_local, limit + radius, hint)
    if row < 0:
        return np.inf, -1
    ab2 = 0.0
    along = 0.0
    for r in range(3):
        ab2 += (b_local[r] - a_local[r]) ** 2
        along += (points[row, r] - a_local[r]) * (b_local[r] - a_local[r])
    t = min(max(along / ab2, 0.0), 1.0) if ab2 > 0.0 else 0.0
    for r in range(3):
        on_segment = a[r] + t * (b[r] - a[r])
        center = points[row, r] + offset[r]
        if d > radius:
            on_cloud[r] = center + radius * (on_segment - center) / d
        else:
            on_cloud[r] = on_segment
    return max(d - radius, 0.0), row


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def pack_grids(clouds: Sequence[PointCloud]) -> CloudGrid:
    """The clouds' grids packed one after another (read-only; one cloud's own grid as it is)."""
    if len(clouds) == 1:
        return clouds[0].grid
    grids = [cloud.grid for cloud in clouds]

    def joined(arrays: list[np.ndarray], empty: np.ndarray) -> np.ndarray:
        return np.concatenate(arrays) if arrays else empty

    def starts(lengths: list[int]) -> np.ndarray:
        return np.cumsum([0, *lengths]).astype(np.int64)

    points = starts([len(g.points) for g in grids])
    subs = starts([len(g.sub_start) for g in grids])
    ints = np.empty(0, dtype=np.int64)
    packed = CloudGrid(
        joined([g.points for g in grids], np.empty((0, 3))),
        points,
        joined([g.cell_start + o for g, o in zip(grids, points, strict=False)], ints),
        starts([len(g.cell_start) for g in grids]),
        joined([g.origins for g in grids], np.empty((0, 3))),
        joined([g.cell_sizes for g in grids], np.empty(0)),
        joined([g.dims for g in grids], np.empty((0, 3), dtype=np.int64)),
        joined([g.point_radii for g in grids], np.empty(0)),
        joined([g.far for g in grids], np.empty(0, dtype=np.uint8)),
        joined(
            [np.where(g.dense >= 0, g.dense + o, -1) for g, o in zip(grids, subs, strict=False)],
            ints,
        ),
        joined([g.sub_start + o for g, o in zip(grids, points, strict=False)], ints),
        joined([g.subs for g in grids], ints),
    )
    return CloudGrid._make(_frozen(np.ascontiguousarray(a)) for a in packed)


@dataclass(frozen=True, eq=False)
class PointCloud(KeepsArraysReadOnly):
    """A point-cloud obstacle: N points, each a ball of ``radius``, with zones from the balls'
    surfaces, put into its voxel grid when made.

    Making one costs one pass over the points (finite check and bounds), the grid's counting
    sort, its far field and the dense cells' sub-cell sort, all O(N + cells): 0.6-0.7 ms for
    10,000 points, 8-11 ms for 100,000 on a shared 2-vCPU machine (benchmarks/results/
    cloud_step.md). The online `sidestep.control.methods.Controller` can take a new one each
    cycle at that cost.

    Attributes:
        points: shape (N, 3) (given as (N, 2) for a planar arm: z = 0), world, where the cloud
            is at its motion's start; 0 <= N <= `sidestep.limits.MAX_CLOUD_POINTS`. Kept in
            the grid's order (sorted by cell), not as given.
        safety_margin, full_priority_margin: the zones, from the balls' surfaces.
        radius: every point's ball radius, >= 0 (0: the points themselves).
        motion: how the cloud moves, without turning: a `Motion` of its displacement (the
            cloud is displaced by ``motion.position(t) - motion.points[0]``; from the origin in
            scenario files); None: at rest.
        cell: the grid's cell edge; None: `CELL_SHARE` times the safety margin (grown where the
            cloud is spread so wide that the grid would hold more than `CELLS_PER_POINT` cells
            per point).
    """

    points: FloatArray
    safety_margin: float
    full_priority_margin: float = 0.0
    radius: float = 0.0
    motion: Motion | None = None
    cell: float | None = None
    grid: CloudGrid = field(init=False, repr=False)

    kind = "cloud"

    def __post_init__(self) -> None:
        from sidestep.geometry.obstacles import Motion  # obstacles.py imports this module

        points = np.asarray(self.points, dtype=float)
        if points.ndim == 1 and points.size == 0:
            points = points.reshape(0, 3)
        if points.ndim != 2 or points.shape[1] not in (2, 3):
            raise ValueError(f"points must have shape (N, 3) or (N, 2), got {points.shape}")
        if len(points) > MAX_CLOUD_POINTS:
            raise ValueError(
                f"a cloud may hold at most {MAX_CLOUD_POINTS} points, got {len(points)}"
            )
        if points.shape[1] == 2:
            points = np.column_stack([points, np.zeros(len(points))])
        points = np.ascontiguousarray(points)
        finite, lower, upper = point_bounds(points)
        if not finite:
            raise ValueError("every point must be finite (no NaN or inf)")
        if not (np.isfinite(self.radius) and self.radius >= 0):
            raise ValueError("radius must be a finite number >= 0")
        if not (self.safety_margin > 0 and np.isfinite(self.safety_margin)):
            raise ValueError("safety_margin must be > 0")
        if not 0 <= self.full_priority_margin < self.safety_margin:
            raise ValueError("full_priority_margin must be >= 0 and smaller than safety_margin")
        cell = CELL_SHARE * self.safety_margin if self.cell is None else float(self.cell)
        if not (np.isfinite(cell) and cell > 0):
            raise ValueError("cell must be > 0")
        cell, dims = grid_dims(lower, upper, cell, len(points))
        ordered, table = build_grid(points, lower, cell, dims)
        counts = np.diff(table)
        crowded = counts[counts > DENSE]
        sub = MIN_SUB
        if len(crowded):
            sub = int(np.clip(np.sqrt(np.median(crowded) / SUB_POINTS), MIN_SUB, MAX_SUB))
        dense, sub_start = subdivide(ordered, table, lower, cell, dims, sub)
        grid = CloudGrid(
            ordered,
            np.array([0, len(points)], dtype=np.int64),
            table,
            np.array([0, len(table)], dtype=np.int64),
            lower.reshape(1, 3),
            np.array([cell]),
            dims.reshape(1, 3),
            np.array([float(self.radius)]),
            far_field(table, dims),
            dense,
            sub_start,
            np.array([sub], dtype=np.int64),
        )
        object.__setattr__(self, "grid", CloudGrid._make(_frozen(a) for a in grid))
        object.__setattr__(self, "points", self.grid.points)
        if self.motion is None:
            object.__setattr__(self, "motion", Motion.static(np.zeros(3)))

    @property
    def moving_motion(self) -> Motion:
        """The motion (never None once made)."""
        assert self.motion is not None
        return self.motion

    def at(self, t: float) -> FloatArray:
        """The points at time t (s), shape (N, 3) (a fresh array)."""
        motion = self.moving_motion
        return np.asarray(self.points + (motion.position(t) - motion.points[0]))

    def drawn(self, count: int, t: float = 0.0) -> FloatArray:
        """At most ``count`` of the points at time t, evenly strided through the grid's order
        (so every occupied region keeps some), shape (<= count, 3): for figures."""
        points = self.grid.points
        step = max(1, -(-len(points) // max(count, 1)))
        motion = self.moving_motion
        return np.asarray(points[::step] + (motion.position(t) - motion.points[0]))

    def to_dict(self, dim: int = 3, max_points: int = 2000) -> dict[str, object]:
        """JSON-ready description: counts, radius, zones, bounds, motion and at most
        ``max_points`` of the points (a subsample, `drawn`; ``points_shown`` says how many)."""
        shown = self.drawn(max_points)
        lower = self.points.min(axis=0) if len(self.points) else np.zeros(3)
        upper = self.points.max(axis=0) if len(self.points) else np.zeros(3)
        return {
            "kind": "cloud",
            "count": len(self.points),
            "radius": self.radius,
            "safety_margin": self.safety_margin,
            "full_priority_margin": self.full_priority_margin,
            "lower": lower[:dim].tolist(),
            "upper": upper[:dim].tolist(),
            "cell": float(self.grid.cell_sizes[0]),
            "motion": self.moving_motion.to_dict(dim),
            "points_shown": len(shown),
            "points": shown[:, :dim].round(6).tolist(),
        }
