"""Small vector kernels shared by the velocity law and its peers (numba, over NumPy arrays)."""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray


@njit(cache=True)
def cross3(a: FloatArray, b: FloatArray) -> FloatArray:
    """The cross product a x b of two 3-vectors, shape (3,) each, in any one unit (the result's
    is their product's): a new array, shape (3,). Cheaper than ``np.cross`` on 3-vectors, and the
    same arithmetic in numba and as Python (its ``py_func``)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )
