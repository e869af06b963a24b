"""`sidestep.geometry.vectors`: the 3-vector kernels against NumPy."""

from __future__ import annotations

import numpy as np

from sidestep.geometry.vectors import cross3


def test_cross3_is_numpys_cross_compiled_and_as_python() -> None:
    """The compiled kernel and its ``py_func`` (what the NEO peer calls) agree to the bit on
    seeded draws, both are ``np.cross``, and a x b is orthogonal to a."""
    rng = np.random.default_rng(16)
    as_python = getattr(cross3, "py_func", cross3)
    for _ in range(100):
        a, b = rng.normal(size=(2, 3)) * rng.uniform(0.01, 100.0, size=(2, 1))
        expected = np.cross(a, b)
        np.testing.assert_array_equal(cross3(a, b), as_python(a, b))
        np.testing.assert_allclose(
            cross3(a, b), expected, rtol=1e-12, atol=1e-12 * abs(expected).max()
        )
        assert abs(cross3(a, b) @ a) <= 1e-9 * np.linalg.norm(a) ** 2 * np.linalg.norm(b)
