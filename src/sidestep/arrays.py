"""The NumPy array types sidestep's annotations use, in a module of their own so that every layer
(geometry, robots, control, planning, outputs) can name them without importing another layer."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: An array of float64, any shape (each annotated use states its shape and units).
FloatArray = NDArray[np.float64]
#: An array of int64, any shape (indices, counts, kinds).
IntArray = NDArray[np.int64]
