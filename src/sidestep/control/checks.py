"""Checks of the numbers an online `Controller` is given, in one compiled pass (a few µs).

`first_bad_input` finds the first unusable value; the controller turns its code into an error
that names the argument, the row and what is wrong.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray

#: What `first_bad_input` found, by its code (0: nothing).
PROBLEMS = (
    "",
    "q is not finite",
    "xd_ee is not finite",
    "spheres: a centre is not finite",
    "spheres: a velocity is not finite",
    "spheres: a radius is not a finite number > 0",
    "spheres: a safety radius is not finite and larger than the radius",
    "spheres: a full-priority radius is not finite, >= 0 and smaller than the safety radius",
    "waypoint is not finite",
)

#: The codes of `PROBLEMS` whose index is a sphere's row (the others: an element's index).
SPHERE_PROBLEMS = (3, 4, 5, 6, 7)


@njit(cache=True)
def first_bad_input(
    q: FloatArray,
    xd: FloatArray,
    centers: FloatArray,
    velocities: FloatArray,
    radii: FloatArray,
    safety_radii: FloatArray,
    full_priority_radii: FloatArray,
    waypoint: FloatArray,
) -> tuple[int, int]:
    """The first unusable input: (its code in `PROBLEMS`, the row of the sphere or the index
    of the element), (0, -1) if every value can be used.

    Args:
        q: joint positions (n,); xd: tip velocity (m,); centers, velocities: (s, 3);
        radii, safety_radii, full_priority_radii: (s,); waypoint: (3,), all NaN for none.
    """
    for i in range(q.shape[0]):
        if not np.isfinite(q[i]):
            return 1, i
    for i in range(xd.shape[0]):
        if not np.isfinite(xd[i]):
            return 2, i
    for j in range(radii.shape[0]):
        for r in range(3):
            if not np.isfinite(centers[j, r]):
                return 3, j
            if not np.isfinite(velocities[j, r]):
                return 4, j
        if not (np.isfinite(radii[j]) and radii[j] > 0):
            return 5, j
        if not (np.isfinite(safety_radii[j]) and safety_radii[j] > radii[j]):
            return 6, j
        full = full_priority_radii[j]
        if not (np.isfinite(full) and 0 <= full < safety_radii[j]):
            return 7, j
    if not np.all(np.isnan(waypoint)):
        for r in range(3):
            if not np.isfinite(waypoint[r]):
                return 8, r
    return 0, -1
