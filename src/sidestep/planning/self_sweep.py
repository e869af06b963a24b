"""Self-collision between two recorded steps: the arm's checked capsule pairs followed along the
step by conservative advancement, as `sidestep.planning.sweep` follows the obstacles."""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray
from sidestep.geometry.self_pairs import SelfFields, least_self_clearance, pair_gaps
from sidestep.planning.sweep import CONTACT, MAX_SAMPLES, SCAN_SAMPLES, joint_travel
from sidestep.robots.chain import ChainArrays


@njit(cache=True)
def _between(q0: FloatArray, q1: FloatArray, f: float, q: FloatArray) -> None:
    """q <- the state a share ``f`` of the way from q0 to q1 (q1 itself at f >= 1)."""
    for i in range(q.shape[0]):
        q[i] = q1[i] if f >= 1.0 else (1 - f) * q0[i] + f * q1[i]


@njit(cache=True)
def _pair_travel(chain: ChainArrays, travel: FloatArray, self_fields: SelfFields) -> FloatArray:
    """How far each checked pair's gap can shrink over the step, shape (P,): only the joints
    between its two links move one capsule relative to the other (both ride the joints before
    the lower link rigidly, which keeps their distance), so the bound is the sum of those
    joints' `joint_travel`, lower link (exclusive) to upper link (inclusive; the base is -1)."""
    pairs = self_fields[0]
    k_chain = chain.body_links.shape[0]
    out = np.zeros(pairs.shape[0])
    for k in range(pairs.shape[0]):
        a, b = pairs[k, 0], pairs[k, 1]
        link_a = chain.body_links[a] if a < k_chain else -1
        link_b = chain.body_links[b] if b < k_chain else -1
        for j in range(min(link_a, link_b) + 1, max(link_a, link_b) + 1):
            out[k] += travel[j]
    return out


@njit(cache=True)
def _advance(
    chain: ChainArrays, q: FloatArray, self_fields: SelfFields, travel: FloatArray
) -> tuple[float, float]:
    """At q: the least pair clearance, and the largest share of the step over which no pair
    can lose half its clearance (inf if none can close)."""
    gaps = pair_gaps(chain, q, self_fields)
    share = np.inf
    for k in range(gaps.shape[0]):
        if travel[k] > 0.0:
            share = min(share, 0.5 * max(gaps[k], 0.0) / travel[k])
    return gaps.min(), share


@njit(cache=True)
def sweep_self(
    chain: ChainArrays,
    offsets: FloatArray,
    reach: float,
    self_fields: SelfFields,
    q0: FloatArray,
    q1: FloatArray,
    clearance0: float = 0.0,
) -> tuple[int, float, FloatArray]:
    """The first self-collision on the step q0 -> q1 (q moving linearly), or none.

    Conservative advancement per pair: a pair's gap shrinks over the step by at most the
    `joint_travel` of the joints between its links (`_pair_travel`), so from a state the next
    one checked is the largest share of the step over which no pair can lose half its clearance
    (at least `CONTACT` of the arm's size). A step needing more than `MAX_SAMPLES` states is
    scanned on at `SCAN_SAMPLES` even states; the first colliding one is the answer, else the
    state where the advancement stopped counts as a contact (as the obstacles' sweep).

    Args:
        self_fields: the checked pairs (`sidestep.robots.self_collision.SelfCollision.fields`).
        clearance0: the least pair clearance at q0 if known (never above the true one; 0: not
            known): a step over which no pair's gap can shrink by half of it is passed without
            measuring the pairs again.

    Returns:
        samples: how many states were checked after q0 (0: none needed).
        f: the share of the step at the first colliding state, NaN if none.
        q: the joint positions there (q1 if none).
    """
    if self_fields[0].shape[0] == 0:
        return 0, np.nan, q1
    travel = _pair_travel(
        chain, joint_travel(chain.joint_types, offsets, reach, q0, q1), self_fields
    )
    if np.max(travel) < 0.5 * clearance0:
        return 0, np.nan, q1
    size = reach + np.sum(offsets)
    least, share = _advance(chain, q0, self_fields, travel)
    if least < 0:
        return 0, 0.0, q0.copy()
    if share >= 1.0:
        return 0, np.nan, q1
    f = 0.0
    q = np.empty_like(q0)
    for sample in range(MAX_SAMPLES):
        f = min(1.0, f + max(share, CONTACT * size / max(np.max(travel), 1e-300)))
        _between(q0, q1, f, q)
        least, share = _advance(chain, q, self_fields, travel)
        if least < 0:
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
