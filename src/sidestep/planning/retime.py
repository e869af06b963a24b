"""A chain of joint samples timed within the acceleration limits: the same joint path, the tip
slowed along it where the limits ask for it (`retime_chain`).

The global planner's chain is one sample per path point at the nominal times (one row per
dt). Between two consecutive motions the joint velocity can change by more than a joint's
acceleration limit allows over dt: where the chain turns in joint space (a kink, from another
posture or a corner of the path) or where its speed changes. The chain is kept as a path in
joint space, piecewise linear through the samples (the straight motions the planner swept),
and the rows are placed along it, one every dt, at progress s_i (s = k on sample k): row i is
``P(s_i)``, its motion to the next row covers ``s_{i+1} - s_i`` <= 1 samples (never faster than
the nominal schedule, so every joint keeps its speed limit and the joints stay within their
limits). The rows are chosen so that the finite-difference acceleration of the rows, as
`sidestep.planning.metrics.joint_accelerations` measures it, is within the limits at every
interior row:

* a speed cap on every segment next to a kink: a row crossing kink D = d_k - d_{k-1} changes
  the joint velocity by at most sigma |D| / dt, so sigma <= `KINK_SHARE` a dt^2 / |D| there;
* a backward envelope (how fast the rows may go and still slow down for what lies ahead, the
  speed's change per row within segment k at most (1 - `KINK_SHARE`) a dt^2 / |d_k|, its square
  changing by at most twice that per sample, as in time-optimal path parametrisation);
* a forward pass that takes, at each row, the largest advance on a grid of `CANDIDATES` below
  that envelope whose exact acceleration is within the limits; where none is, the pass starts
  again with the envelope's limits shrunk by `SHRINK` (at most `ROUNDS` times; the check
  stays at the limits themselves).

A plan that already keeps the limits comes back row for row (s_i = i). The first motion may
be tied to a velocity the arm already has (the handover from another method); otherwise the
start from rest, like the stop at the end, is not an interior step and is left free.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray

#: The share of a joint's velocity change per row allowed to a kink's crossing (the rest to
#: the change of speed along the path).
KINK_SHARE = 0.5
#: Advances tried per row, evenly spaced below the envelope.
CANDIDATES = 48
#: The limits' factor after a forward pass that found no advance within them, and how often.
SHRINK = 0.8
ROUNDS = 8


@njit(cache=True)
def point_on_chain(samples: FloatArray, s: float, out: FloatArray) -> None:
    """Write P(s) into ``out`` (n,): the chain's joint path at progress s (``samples`` shape
    (L, n), s in [0, L - 1]), sample k exactly at s = k, linear between."""
    last = samples.shape[0] - 1
    k = min(int(np.floor(s)), last)
    f = s - k
    if f <= 0.0 or k == last:
        out[:] = samples[k]
    else:
        out[:] = samples[k] + f * (samples[k + 1] - samples[k])


@njit(cache=True)
def _caps(samples: FloatArray, room: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Each segment's speed cap (kinks at either end) and its speed change allowed per row,
    each shape (L - 1,); ``room``: a dt^2 per joint, shape (n,)."""
    segments = samples.shape[0] - 1
    n = samples.shape[1]
    cap = np.ones(segments)
    ramp = np.full(segments, np.inf)
    for k in range(segments):
        for j in range(n):
            step = abs(samples[k + 1, j] - samples[k, j])
            if step > 0.0:
                ramp[k] = min(ramp[k], (1.0 - KINK_SHARE) * room[j] / step)
    for k in range(1, segments):
        for j in range(n):
            kink = abs(samples[k + 1, j] - 2.0 * samples[k, j] + samples[k - 1, j])
            if kink > 0.0:
                allowed = KINK_SHARE * room[j] / kink
                cap[k - 1] = min(cap[k - 1], allowed)
                cap[k] = min(cap[k], allowed)
    return cap, ramp


@njit(cache=True)
def _envelope(cap: FloatArray, ramp: FloatArray, last_step: float) -> FloatArray:
    """The largest speed at each sample from which every cap ahead can still be kept, shape
    (L,): backward from ``last_step`` at the end (the last row's motion may fall short of a
    whole advance), its square growing by at most twice the segment's ramp per sample."""
    segments = cap.shape[0]
    top = np.empty(segments + 1)
    top[segments] = min(1.0, last_step)
    for k in range(segments - 1, -1, -1):
        top[k] = min(cap[k], np.sqrt(top[k + 1] ** 2 + 2.0 * ramp[k]))
    return top


@njit(cache=True)
def _limit_at(top: FloatArray, cap: FloatArray, ramp: FloatArray, s: float) -> float:
    """The envelope between two samples: at progress s on segment k, min(cap_k,
    sqrt(top_{k+1}^2 + 2 ramp_k (k + 1 - s)))."""
    segments = cap.shape[0]
    k = min(int(np.floor(s)), segments - 1)
    return min(cap[k], np.sqrt(top[k + 1] ** 2 + 2.0 * ramp[k] * (k + 1 - s)))


@njit(cache=True)
def _forward(
    samples: FloatArray,
    room: FloatArray,
    factor: float,
    start: FloatArray,
    tied: bool,
    max_rows: int,
) -> tuple[FloatArray, int]:
    """One forward pass within ``room`` (a dt^2 per joint), its envelope that of ``factor``
    times the room; returns the progress of every row and how many rows there are (0: no
    advance kept the limits at some row; -1: ``max_rows`` rows did not reach the end, the
    rows so far returned)."""
    last = samples.shape[0] - 1
    n = samples.shape[1]
    cap, ramp = _caps(samples, factor * room)
    final = np.inf
    for j in range(n):
        step = abs(samples[last, j] - samples[last - 1, j])
        if step > 0.0:
            final = min(final, factor * room[j] / step)
    top = _envelope(cap, ramp, final)
    s = np.zeros(max_rows)
    here = samples[0].copy()
    ahead = np.empty(n)
    motion = start.copy()  # the last row's motion (displacement over dt)
    check = tied
    row = 0
    while s[row] < last:
        if row + 1 >= max_rows:
            return s, -1
        highest = min(1.0, _limit_at(top, cap, ramp, s[row]), last - s[row])
        chosen = -1.0
        for c in range(CANDIDATES):
            advance = highest * (1.0 - c / CANDIDATES)
            target = min(s[row] + advance, float(last))
            if target < last and advance > _limit_at(top, cap, ramp, target) * (1.0 + 1e-12):
                continue
            point_on_chain(samples, target, ahead)
            ok = True
            if check:
                for j in range(n):
                    if abs(ahead[j] - here[j] - motion[j]) > room[j]:
                        ok = False
                        break
            if ok:
                chosen = target
                break
        if chosen < 0.0:
            return s, 0
        for j in range(n):
            motion[j] = ahead[j] - here[j]
        here[:] = ahead
        row += 1
        s[row] = chosen
        check = True
    return s, row + 1


@njit(cache=True)
def _keeps_limits(samples: FloatArray, room: FloatArray, start: FloatArray, tied: bool) -> bool:
    """Whether the chain at one sample per row already keeps the limits: every motion within
    ``room`` of the one before (the first of ``start`` when ``tied``)."""
    n = samples.shape[1]
    before = start.copy()
    for k in range(samples.shape[0] - 1):
        for j in range(n):
            step = samples[k + 1, j] - samples[k, j]
            if (k > 0 or tied) and abs(step - before[j]) > room[j]:
                return False
            before[j] = step
    return True


@njit(cache=True)
def retime_chain(
    samples: FloatArray,
    room: FloatArray,
    start: FloatArray,
    tied: bool,
    max_rows: int,
) -> tuple[FloatArray, bool]:
    """The progress of every row along the chain (module docstring), s_0 = 0, and whether it
    reaches the end (s = L - 1 on its last row): shape (M,), complete; the first ``max_rows``
    rows of a timing that needs more, not complete; empty, not complete, if no timing within
    the limits was found in `ROUNDS` passes.

    Args:
        samples: the chain, shape (L, n), one sample per nominal row.
        room: each joint's acceleration limit times dt^2, shape (n,) (inf: none).
        start: the arm's motion over the dt before row 0 (its velocity times dt), shape (n,),
            read when ``tied``.
        tied: whether the first motion must be within ``room`` of ``start``.
        max_rows: rows at most.
    """
    if samples.shape[0] == 1:
        return np.zeros(1), True
    if samples.shape[0] <= max_rows and _keeps_limits(samples, room, start, tied):
        return np.arange(samples.shape[0]).astype(np.float64), True
    factor = 1.0
    for _ in range(ROUNDS):
        s, rows = _forward(samples, room, factor, start, tied, max_rows)
        if rows < 0:
            return s, False
        if rows > 0:
            return s[:rows].copy(), True
        factor *= SHRINK
    return np.zeros(0), False
