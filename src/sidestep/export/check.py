"""The collision re-check of a timed path, with the planner's own sweep.

A re-timed path is not the path the planner checked: the spline between planned states bends
off the planner's straight steps, and with moving obstacles a new timing meets the spheres
elsewhere. So the samples are checked again, every sample's clearance and every step between
two samples swept (`sidestep.planning.sweep.sweep_obstacles`, the planner's own: conservative
advancement, q and the spheres moving linearly between the samples, no tunnelling). The loop over
the samples is compiled with the planner's kernels: a timed path has thousands of samples, and a
Python loop would spend most of its time in the calls into them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray
from sidestep.export.result import PlannedPath
from sidestep.geometry.obstacles import spheres_at
from sidestep.planning.sweep import (
    SweptObstacles,
    cloud_clearance,
    levers,
    obstacle_clearance,
    sweep_obstacles,
    swept_obstacles,
)
from sidestep.robots.chain import ChainArrays


@dataclass(frozen=True)
class Recheck:
    """What the re-check found.

    Attributes:
        contact_t: s, on the timed path's clock, of the first collision found; None if none.
        contact_q: joint positions then, shape (n,); None if none.
        min_clearance: the smallest clearance of any capsule to any sphere over the samples
            checked (up to the contact; inf without spheres).
    """

    contact_t: float | None
    contact_q: FloatArray | None
    min_clearance: float

    @property
    def clear(self) -> bool:
        """True when no collision was found."""
        return self.contact_t is None


def recheck(path: PlannedPath, t: FloatArray, q: FloatArray) -> Recheck:
    """Check the samples against the path's spheres: each sample's clearance and the sweep of
    each step between two samples.

    Args:
        t: sample times, s, shape (K,) (the spheres are placed at these times).
        q: joint positions, shape (K, n).
    """
    if not len(path.obstacles):
        return Recheck(None, None, np.inf)
    offsets, reach = levers(path.chain)
    hit, t_hit, q_hit, least = _first_contact(
        path.chain.arrays(),
        offsets,
        reach,
        swept_obstacles(path.obstacles),
        np.ascontiguousarray(t, dtype=np.float64),
        np.ascontiguousarray(q, dtype=np.float64),
    )
    if hit < 0:
        return Recheck(None, None, float(least))
    return Recheck(float(t_hit), q_hit, float(least))


@njit(cache=True)
def _first_contact(
    chain: ChainArrays,
    offsets: FloatArray,
    reach: float,
    obstacles: SweptObstacles,
    t: FloatArray,
    q: FloatArray,
) -> tuple[int, float, FloatArray, float]:
    """`recheck` over arrays (``obstacles`` as `sweep_obstacles` takes them): the index of the
    sample the first contact follows (-1 if none), its time and joint positions, and the least
    clearance over the samples checked (each cloud's exact through its grid)."""
    motions, radii, shape_motions, geometry, clouds = obstacles
    centers = np.empty((radii.shape[0], 3))
    velocities = np.empty((radii.shape[0], 3))
    shape_centers = np.empty((geometry[0].shape[0], 3))
    shape_velocities = np.empty_like(shape_centers)
    every_shape = np.arange(geometry[0].shape[0])
    cloud_motions, references, grid = clouds
    cloud_offsets = np.empty_like(references)
    cloud_velocities = np.empty_like(references)
    least = np.inf
    for k in range(t.shape[0]):
        spheres_at(motions.times, motions.points, motions.first, t[k], centers, velocities)
        spheres_at(
            shape_motions.times,
            shape_motions.points,
            shape_motions.first,
            t[k],
            shape_centers,
            shape_velocities,
        )
        clearance = obstacle_clearance(
            chain, q[k], centers, radii, shape_centers, geometry, every_shape
        )
        if references.shape[0] > 0:
            spheres_at(
                cloud_motions.times,
                cloud_motions.points,
                cloud_motions.first,
                t[k],
                cloud_offsets,
                cloud_velocities,
            )
            cloud_offsets -= references
            clearance = min(clearance, cloud_clearance(chain, q[k], grid, cloud_offsets, np.inf))
        least = min(least, clearance)
        if clearance <= 0:
            return k, t[k], q[k].copy(), least
        if k + 1 < t.shape[0]:
            _, t_hit, q_hit = sweep_obstacles(
                chain,
                offsets,
                reach,
                obstacles,
                q[k],
                q[k + 1],
                t[k],
                t[k + 1],
                clearance,
            )
            if not np.isnan(t_hit):
                return k, t_hit, q_hit, least
    return -1, np.nan, q[-1].copy(), least
