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


@njit(cache=True)
def cross3_into(a: FloatArray, b: FloatArray, out: FloatArray) -> None:
    """`cross3` written into ``out``, shape (3,) (which may be ``a`` or ``b``), allocating
    nothing."""
    x = a[1] * b[2] - a[2] * b[1]
    y = a[2] * b[0] - a[0] * b[2]
    z = a[0] * b[1] - a[1] * b[0]
    out[0], out[1], out[2] = x, y, z


@njit(cache=True)
def sum_squares(v: FloatArray) -> float:
    """The sum of v's squared elements, any shape, in storage order from 0: ``np.sum(v**2)`` to the
    last bit, without its temporary array."""
    total = 0.0
    for x in v.flat:
        total += x * x
    return total
