"""Self-collision between two recorded steps: the arm's checked capsule pairs followed along the
step by conservative advancement, as `sidestep.planning.sweep` follows the obstacles."""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.geometry.self_pairs import SelfFields, least_self_clearance
from sidestep.planning.sweep import (
    CONTACT,
    MAX_SAMPLES,
    SCAN_SAMPLES,
    _displacement_bound,
)
from sidestep.robots.chain import ChainArrays, FloatArray


@njit(cache=True)
def _between(q0: FloatArray, q1: FloatArray, f: float, q: FloatArray) -> None:
    """q <- the state a share ``f`` of the way from q0 to q1 (q1 itself at f >= 1)."""
    for i in range(q.shape[0]):
        q[i] = q1[i] if f >= 1.0 else (1 - f) * q0[i] + f * q1[i]


@njit(cache=True)
def sweep_self(
    chain: ChainArrays,
    offsets: FloatArray,
    reach: float,
    self_fields: SelfFields,
    q0: FloatArray,
    q1: FloatArray,
    clearance0: float,
) -> tuple[int, float, FloatArray]:
    """The first self-collision on the step q0 -> q1 (q moving linearly), or none.

    No point of the arm moves farther than the step's `displacement_bound` D, so two points of
    it close by at most 2 D over the step: from a state with least pair clearance c the next
    one checked is a share c / (4 D) of the step on (at least `CONTACT` of the arm's size), so
    no pair can close by more than c / 2 in between. A step needing more than `MAX_SAMPLES`
    states is scanned on at `SCAN_SAMPLES` even states; the first colliding one is the answer,
    else the state where the advancement stopped counts as a contact (as the obstacles' sweep).

    Args:
        self_fields: the checked pairs (`sidestep.robots.self_collision.SelfCollision.fields`).
        clearance0: the least pair clearance at q0, not above the true one.

    Returns:
        samples: how many states were checked (0: none needed).
        f: the share of the step at the first colliding state, NaN if none.
        q: the joint positions there (q1 if none).
    """
    if self_fields[0].shape[0] == 0:
        return 0, np.nan, q1
    closing = 2.0 * _displacement_bound(chain.joint_types, offsets, reach, q0, q1)
    if closing < 0.5 * clearance0:
        return 0, np.nan, q1
    contact = CONTACT * (reach + np.sum(offsets))
    f, clearance = 0.0, clearance0
    q = np.empty_like(q0)
    for sample in range(MAX_SAMPLES):
        f = min(1.0, f + max(0.5 * clearance, contact) / closing)
        _between(q0, q1, f, q)
        clearance = least_self_clearance(chain, q, self_fields)[0]
        if clearance < 0:
            return sample + 1, f, q
        if f >= 1.0:
            return sample + 1, np.nan, q1
    stopped, q_stopped = f, q.copy()
    for k in range(1, SCAN_SAMPLES + 1):
        f = stopped + k * (1.0 - stopped) / SCAN_SAMPLES
        _between(q0, q1, f, q)
        if least_self_clearance(chain, q, self_fields)[0] < 0:
            return MAX_SAMPLES + k, f, q
    return MAX_SAMPLES + SCAN_SAMPLES, stopped, q_stopped
