"""A chain timed within the acceleration limits along its own joint path (`retime_chain`)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sidestep.planning.retime import point_on_chain, retime_chain


def _rows(samples: np.ndarray, progress: np.ndarray) -> np.ndarray:
    q = np.empty((len(progress), samples.shape[1]))
    for i, s in enumerate(progress):
        point_on_chain(samples, float(s), q[i])
    return q


def _on_the_path(samples: np.ndarray, q: np.ndarray, progress: np.ndarray) -> None:
    """Each row on the chain's own piecewise-linear joint path, by an interpolation of its own."""
    for row, s in zip(q, progress, strict=True):
        k = min(int(s), len(samples) - 2)
        f = s - k
        np.testing.assert_allclose(row, (1 - f) * samples[k] + f * samples[k + 1], atol=1e-12)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.integers(2, 40),
    st.integers(1, 4),
    st.floats(1e-4, 1e-1),
    st.floats(0.01, 1.0),
    st.booleans(),
    st.integers(0, 2**31),
)
def test_the_rows_keep_the_limits_along_the_chain(
    length: int, joints: int, spread: float, share: float, tied: bool, seed: int
) -> None:
    """A random walk of samples (kinks everywhere), the room a share of its steps (so that the
    rows needed stay within a few thousand per sample)."""
    rng = np.random.default_rng(seed)
    samples = np.cumsum(rng.normal(0.0, spread, (length, joints)), axis=0)
    rooms = share * spread * rng.uniform(0.5, 2.0, joints)
    start = rng.uniform(-1.0, 1.0, joints) * rooms  # a motion before the start it can follow
    progress, complete = retime_chain(samples, rooms, start, tied, 100_000)
    assert complete
    assert progress[0] == 0.0 and progress[-1] == length - 1
    advances = np.diff(progress)
    assert np.all(advances > 0) and np.all(advances <= 1.0 + 1e-12)  # never past the schedule
    q = _rows(samples, progress)
    _on_the_path(samples, q, progress)
    motions = np.diff(q, axis=0)
    assert np.all(np.abs(np.diff(motions, axis=0)) <= rooms * (1 + 1e-9))
    if tied:
        assert np.all(np.abs(motions[0] - start) <= rooms * (1 + 1e-9))


def test_a_chain_within_the_limits_is_its_own_rows() -> None:
    samples = np.linspace(0.0, 1.0, 11)[:, None] * np.array([[1.0, -0.5]])
    progress, complete = retime_chain(samples, np.full(2, 1e-9), np.zeros(2), False, 100)
    assert complete
    np.testing.assert_array_equal(progress, np.arange(11.0))


def test_a_kink_is_crossed_slowly_and_the_rows_stop_at_max_rows() -> None:
    samples = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0]])
    room = np.full(2, 0.05)
    progress, complete = retime_chain(samples, room, np.zeros(2), False, 10_000)
    assert complete and len(progress) > len(samples)
    q = _rows(samples, progress)
    assert np.all(np.abs(np.diff(q, n=2, axis=0)) <= room * (1 + 1e-9))
    cut, whole = retime_chain(samples, room, np.zeros(2), False, 10)
    assert not whole and len(cut) == 10
    np.testing.assert_array_equal(cut, progress[:10])
    # a first motion tied to one it cannot follow within the limits: no timing
    none, found = retime_chain(samples, room, np.array([0.0, 1.0]), True, 10_000)
    assert not found and len(none) == 0
