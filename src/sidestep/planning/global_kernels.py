"""The global planner's compiled part: inverse kinematics samples at every path point, the
layered graph between them and its search, in one numba call (`search_layers`).

The maths is the local law's: forward kinematics and the tip Jacobian of
`sidestep.robots.kinematics`, the clearance of `sidestep.planning.sweep.min_clearance` and the
conservative-advancement sweep `sidestep.planning.sweep.sweep_step` between two layers, the
spheres where `sidestep.geometry.obstacles.spheres_at` puts them at each layer's nominal time;
where self-collision is checked, the clearance of the arm's checked capsule pairs
(`sidestep.geometry.self_pairs.least_self_clearance`) and their sweep between two layers
(`sidestep.planning.self_sweep.sweep_self`), the ones the local loop uses.
`sidestep.planning.global_plan` prepares the arrays and turns the result into a `Trajectory`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sidestep.arrays import FloatArray, IntArray
from sidestep.geometry.distance import segment_distance
from sidestep.geometry.obstacles import MotionArrays, spheres_at
from sidestep.geometry.self_pairs import SelfFields, least_self_clearance
from sidestep.planning.self_sweep import sweep_self
from sidestep.planning.sweep import min_clearance, nearby_spheres, sweep_step
from sidestep.robots.chain import ChainArrays
from sidestep.robots.kinematics import body_segments, distance_gradient, joint_poses, tip_jacobian

#: How a layer can end the search (`LayerSearch.failure`): every layer has a sample (`FOUND`),
#: or the first layer without one had no inverse-kinematics solution within the joint limits,
#: none clear of the spheres, none reachable from the layer before, or (where self-collision is
#: checked) none whose own capsule pairs are apart.
FOUND, NO_SOLUTION, NO_CLEAR_SAMPLE, NO_CONNECTION, NO_SELF_CLEAR_SAMPLE = range(5)

#: At most this many of the cheapest samples of the layer before within the speed limits are
#: swept toward a sample (a motion the sweep cannot prove clear costs up to
#: `sidestep.planning.sweep.MAX_SAMPLES` clearance evaluations).
CONNECT_TRIES = 4

#: Damped-least-squares iterations at most, from a seed of the layer before / a random seed.
NEAR_ITERATIONS = 20
RANDOM_ITERATIONS = 100


class LayerSearch(NamedTuple):
    """What `search_layers` found.

    Fields:
        q: the samples kept at each layer, shape (L, K, n) (rows past ``counts`` unused).
        counts: samples kept per layer, shape (L,).
        parent: each sample's predecessor in the layer before (its row), shape (L, K).
        motion: each sample's motion from its predecessor, shape (L, K, n) (layer 0: the
            motion before the start, `search_layers`'s ``accel``).
        cost: the cheapest chain's cost up to each sample, shape (L, K).
        depth: layers with samples (L when the whole path was planned).
        failure: `FOUND`, or why layer ``depth`` has none.
        tried: candidates solved per layer.
        solved: of those, inside the joint limits with the tip on the point.
        clear: of those, clear of every sphere.
        apart: of those, with every checked self-collision pair apart (``clear`` without pairs).
    """

    q: FloatArray
    counts: IntArray
    parent: IntArray
    motion: FloatArray
    cost: FloatArray
    depth: int
    failure: int
    tried: int
    solved: int
    clear: int
    apart: int


class LayerInputs(NamedTuple):
    """`search_layers`' arguments that every layer reads (as it takes them)."""

    motion_fields: tuple[FloatArray, FloatArray, IntArray]
    radii: FloatArray
    targets: FloatArray
    rotations: FloatArray
    times: FloatArray
    joint_box: tuple[FloatArray, FloatArray, FloatArray, FloatArray]
    metric: tuple[FloatArray, FloatArray]
    accel: tuple[FloatArray, FloatArray, bool]
    draws: tuple[FloatArray, FloatArray]
    numbers: tuple[int, float, float, float, float, float, float, float, float, float]


@njit(cache=True)
def _rotation_error(R_target: FloatArray, R: FloatArray, out: FloatArray) -> float:
    """Write the rotation vector of R_target R^T (world frame, rad) into ``out`` (3,); return
    its angle."""
    E = R_target @ R.T
    c = min(1.0, max(-1.0, 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)))
    angle = np.arccos(c)
    s = np.sin(angle)
    factor = 0.5 if s < 1e-9 else 0.5 * angle / s
    out[0] = factor * (E[2, 1] - E[1, 2])
    out[1] = factor * (E[0, 2] - E[2, 0])
    out[2] = factor * (E[1, 0] - E[0, 1])
    return float(angle)


@njit(cache=True)
def solve_tip_pose(
    chain: ChainArrays,
    target: FloatArray,
    rotation: FloatArray,
    q: FloatArray,
    scales: FloatArray,
    box: tuple[FloatArray, FloatArray],
    tolerances: tuple[float, float],
    steps: tuple[float, float, float],
    iterations: int,
) -> bool:
    """Move q (n,) in place until the tip is on ``target`` (and, for a full-pose task, turned
    to ``rotation``) within the tolerances.

    Damped least squares in the law's joint metric (scales s_j, `joint_scales`): dq = S^2 J^T
    (J S^2 J^T + damping^2 I)^-1 e, the position error cut to ``largest_error`` long, the
    orientation rows (the rotation vector of R_target R^T, and the Jacobian's angular rows)
    times ``length`` so that both are lengths, q clipped to the box after every iteration. From
    a seed near the solution (the previous path point's sample) this is the minimum-norm
    continuation of the seed.

    Args:
        chain: the task's rows (position rows first, as `Chain` orders them).
        target: the task's position coordinates, shape (m_p,); rotation: shape (3, 3), read
            only where the task has orientation rows.
        box: the joint limits (lower, upper), each shape (n,).
        tolerances: of the position (length) and the orientation (rad).
        steps: damping, largest_error and length, all lengths.

    Returns:
        True when the tip is within the tolerances.
    """
    n = q.shape[0]
    m = chain.task_rows.shape[0]
    lower, upper = box
    tolerance, angular_tolerance = tolerances
    damping, largest_error, length = steps
    error = np.empty(m)
    turn = np.zeros(3)
    m_p = target.shape[0]
    for _ in range(iterations + 1):
        rotations, origins, axes = joint_poses(chain, q)
        norm = 0.0
        for r in range(m_p):
            error[r] = target[r] - origins[n, chain.task_rows[r]]
            norm += error[r] * error[r]
        norm = np.sqrt(norm)
        angle = 0.0
        if m > m_p:
            angle = _rotation_error(rotation, rotations[n], turn)
            for r in range(m_p, m):
                error[r] = length * turn[chain.task_rows[r] - 3]
        if norm <= tolerance and angle <= angular_tolerance:
            return True
        if norm > largest_error:
            error[:m_p] *= largest_error / norm
        J = tip_jacobian(chain, origins, axes) * scales
        J[m_p:] *= length
        A = J @ J.T
        for r in range(m):
            A[r, r] += damping * damping
        step = scales * (J.T @ np.linalg.solve(A, error))
        for j in range(n):
            q[j] = min(max(q[j] + step[j], lower[j]), upper[j])
    return False


@njit(cache=True)
def push_away(
    chain: ChainArrays,
    q: FloatArray,
    centers: FloatArray,
    radii: FloatArray,
    scales: FloatArray,
    length: float,
) -> None:
    """Move q (n,) in place by ``length`` (metric length) the way the clearance of the closest
    (capsule, sphere) pair grows fastest: S^2 g / |S g| with g = n0^T J0(x0) (eq 12's J_d,
    `distance_gradient`) at the capsule's point nearest the sphere. Nothing moves without
    spheres, or where g vanishes."""
    rotations, origins, axes = joint_poses(chain, q)
    starts, ends = body_segments(chain, rotations, origins)
    least, body, sphere, along = np.inf, -1, -1, 0.0
    for b in range(starts.shape[0]):
        for j in range(centers.shape[0]):
            t, d = segment_distance(starts[b], ends[b], centers[j])
            if d - radii[j] - chain.body_radii[b] < least:
                least, body, sphere, along = d - radii[j] - chain.body_radii[b], b, j, t
    if body < 0:
        return
    point = starts[body] + along * (ends[body] - starts[body])
    normal = point - centers[sphere]
    size = np.sqrt(np.sum(normal * normal))
    if size == 0.0:
        return
    gradient = np.empty(q.shape[0])
    distance_gradient(
        chain.joint_types, origins, axes, chain.body_links[body], point, normal / size, gradient
    )
    norm = np.sqrt(np.sum((scales * gradient) ** 2))
    if norm > 0.0:
        q += (length / norm) * scales * scales * gradient


@njit(cache=True)
def _metric_distance_sq(a: FloatArray, b: FloatArray, scales: FloatArray) -> float:
    """sum_j ((b_j - a_j) / s_j)^2: a motion's length squared in the law's joint metric."""
    total = 0.0
    for j in range(a.shape[0]):
        d = (b[j] - a[j]) / scales[j]
        total += d * d
    return total


@njit(cache=True)
def _within_speed(a: FloatArray, b: FloatArray, max_step: FloatArray) -> bool:
    """Every joint moves at most ``max_step`` (its speed limit times the layer's dt)."""
    return bool(np.all(np.abs(b - a) <= max_step))


@njit(cache=True)
def _within_accel(a: FloatArray, b: FloatArray, before: FloatArray, room: FloatArray) -> bool:
    """The motion a -> b differs from the motion ``before`` by at most ``room`` at every joint
    (its acceleration limit times dt^2: the finite-difference acceleration of
    `sidestep.planning.metrics.joint_accelerations` within the limit)."""
    return bool(np.all(np.abs(b - a - before) <= room))


@njit(cache=True)
def _cheapest_parent(
    chain: ChainArrays,
    levers: tuple[FloatArray, float],
    motions: MotionArrays,
    radii: FloatArray,
    previous: FloatArray,
    previous_cost: FloatArray,
    q: FloatArray,
    times: tuple[float, float],
    scales: FloatArray,
    max_step: FloatArray,
    accel: tuple[FloatArray, FloatArray, bool],
    pairs: tuple[SelfFields, FloatArray],
) -> tuple[int, float]:
    """The sample of the layer before (rows of ``previous``, shape (k, n)) through which q is
    reached cheapest, and that cost (cost so far plus the motion's metric length squared), among
    those within the speed limits (and, where ``accel`` = (room, the samples' own motions
    shape (k, n), checked) says so, the acceleration limits, `_within_accel`) whose straight
    motion to q the sweeps find clear (`motion_clear`: the spheres that can reach the arm within
    the step, and the self-collision pairs of ``pairs``, with the least pair clearance of each
    sample before, shape (k,)); (-1, inf) if none. Candidates are swept cheapest first, so the
    first clear one is the answer; after `CONNECT_TRIES` blocked ones the sample counts as
    unreachable."""
    room, motions_before, checked = accel
    k = previous.shape[0]
    costs = np.full(k, np.inf)
    for a in range(k):
        if _within_speed(previous[a], q, max_step) and (
            not checked or _within_accel(previous[a], q, motions_before[a], room)
        ):
            costs[a] = previous_cost[a] + _metric_distance_sq(previous[a], q, scales)
    for a in np.argsort(costs)[:CONNECT_TRIES]:
        if not np.isfinite(costs[a]):
            break
        if motion_clear(
            chain, levers, motions, radii, (pairs[0], pairs[1][a]), previous[a], q, times
        ):
            return a, costs[a]
    return -1, np.inf


@njit(cache=True)
def motion_clear(
    chain: ChainArrays,
    levers: tuple[FloatArray, float],
    motions: MotionArrays,
    radii: FloatArray,
    pairs: tuple[SelfFields, float],
    q0: FloatArray,
    q1: FloatArray,
    times: tuple[float, float],
) -> bool:
    """Whether the sweeps prove the straight joint motion q0 -> q1 (each shape (n,)) over
    ``times`` clear of every sphere (`sweep_step`, against the spheres that can reach the arm
    within the step, `nearby_spheres`) and of every checked self-collision pair (`sweep_self`;
    ``pairs``: the pairs' fields, none with self-collision off, and the least pair clearance
    at q0, length, 0 if not known); q0 itself is taken to be clear."""
    offsets, reach = levers
    if radii.shape[0] > 0:
        near, near_radii, near_clearance = nearby_spheres(
            chain, offsets, reach, motions, radii, q0, q1, times[0], times[1]
        )
        if near_radii.shape[0] > 0:
            _, t_hit, _ = sweep_step(
                chain, offsets, reach, near, near_radii, q0, q1, times[0], times[1], near_clearance
            )
            if not np.isnan(t_hit):
                return False
    _, f, _ = sweep_self(chain, offsets, reach, pairs[0], q0, q1, max(pairs[1], 0.0))
    return bool(np.isnan(f))


@njit(cache=True)
def first_blocked_row(
    chain_fields: tuple,  # type: ignore[type-arg]
    levers: tuple[FloatArray, float],
    motion_fields: tuple[FloatArray, FloatArray, IntArray],
    radii: FloatArray,
    self_fields: SelfFields,
    q: FloatArray,
    times: FloatArray,
) -> int:
    """The first row of a plan (``q`` shape (N, n) at ``times`` shape (N,)) that is not clear
    of every sphere and, with self-collision pairs (``self_fields``), of itself, or whose motion
    to the next row the sweeps (`motion_clear`) do not prove clear; -1 if there is none."""
    chain = ChainArrays(*chain_fields)
    motions = MotionArrays(*motion_fields)
    s = radii.shape[0]
    centers = np.empty((s, 3))
    velocities = np.empty((s, 3))
    for k in range(q.shape[0]):
        spheres_at(motions.times, motions.points, motions.first, times[k], centers, velocities)
        gap = least_self_clearance(chain, q[k], self_fields)[0]
        if min_clearance(chain, q[k], centers, radii) <= 0 or gap <= 0:
            return k
        if k + 1 < q.shape[0] and not motion_clear(
            chain,
            levers,
            motions,
            radii,
            (self_fields, gap),
            q[k],
            q[k + 1],
            (times[k], times[k + 1]),
        ):
            return k
    return -1


@njit(cache=True)
def _keep_spread(
    candidates: FloatArray,
    costs: FloatArray,
    scales: FloatArray,
    samples: int,
    separation: float,
) -> IntArray:
    """Rows of ``candidates`` (those of finite cost) to keep, at most ``samples``: the cheapest
    half, cheapest first, each at least ``separation`` (metric length) from every one kept
    before it; then, one at a time, the candidate farthest from all kept (farthest-point
    sampling), so the layer holds the cheapest chains and postures spread over all that can be
    reached, from which the next layers can still turn away from what lies ahead."""
    kept = np.empty(samples, dtype=np.int64)
    nearest = np.full(costs.shape[0], np.inf)  # squared metric distance to the nearest kept
    count = 0
    limit = separation * separation
    for c in np.argsort(costs):
        if not np.isfinite(costs[c]) or 2 * count >= samples:
            break
        if nearest[c] >= limit:
            kept[count] = c
            count += 1
            for o in range(costs.shape[0]):
                d = _metric_distance_sq(candidates[c], candidates[o], scales)
                nearest[o] = min(nearest[o], d)
    while count < samples:
        best, farthest = -1, limit
        for o in range(costs.shape[0]):
            if np.isfinite(costs[o]) and nearest[o] >= farthest:
                best, farthest = o, nearest[o]
        if best < 0:
            break
        kept[count] = best
        count += 1
        for o in range(costs.shape[0]):
            d = _metric_distance_sq(candidates[best], candidates[o], scales)
            nearest[o] = min(nearest[o], d)
    return kept[:count]


# _seed, _link and _layer are inlined into search_layers: numba optimises each compiled function
# with all it calls (a function of its own would repeat the IK's and the sweep's optimisation),
# and a call per candidate passes every array of its arguments
@njit(cache=True, inline="always")
def _seed(
    chain: ChainArrays,
    c: int,
    previous: tuple[FloatArray, FloatArray],
    draws: tuple[FloatArray, FloatArray],
    box: tuple[FloatArray, FloatArray],
    spheres: tuple[FloatArray, FloatArray],
    moves: tuple[FloatArray, FloatArray, float, bool],
    samples: int,
    seed: FloatArray,
    before: FloatArray,
) -> bool:
    """Write candidate c's inverse-kinematics start into ``seed`` (shape (n,)); True where it
    starts from the layer before, False for a random start.

    Of the layer before's samples (``previous``: their postures and the motions that reached
    them, each (k, n)), taken in turn: first each sample itself, then each moved ``spread``
    away from its closest sphere (`push_away`), then the samples moved by random offsets
    (``draws[0]`` row c, standard normal, scaled by ``spread``); from candidate 2 K on, a
    random configuration in the sampling ``box`` (lower, upper; ``draws[1]`` row c - 2 K,
    uniform in [0, 1)). With acceleration limits (``moves``: the joint scales, the nudge (half
    the acceleration room, at most ``spread``), ``spread`` and whether samples carry motions),
    each sample first moves on by its own motion (constant velocity) and the push and random
    offsets are cut to the nudge. ``spheres``: their centres at the layer's time and radii;
    ``before``: room for one posture.
    """
    postures, motions = previous
    scales, nudge, spread, extrapolate = moves
    if c >= 2 * samples:
        low, high = box
        seed[:] = low + draws[1][c - 2 * samples] * (high - low)
        return False
    count = postures.shape[0]
    seed[:] = postures[c % count]
    if extrapolate:
        seed += motions[c % count]
    if count <= c < 2 * count:
        before[:] = seed
        push_away(chain, seed, spheres[0], spheres[1], scales, spread)
        if extrapolate:
            seed[:] = before + np.minimum(np.maximum(seed - before, -nudge), nudge)
    elif c >= 2 * count:
        if extrapolate:
            seed += draws[0][c] * nudge
        else:
            seed += spread * draws[0][c] * scales
    return True


@njit(cache=True, inline="always")
def _link(
    chain: ChainArrays,
    levers: tuple[FloatArray, float],
    motions: MotionArrays,
    spheres: tuple[FloatArray, FloatArray],
    previous: tuple[FloatArray, FloatArray, FloatArray],
    candidates: FloatArray,
    on_path: NDArray[np.bool_],
    times: tuple[float, float],
    metric: tuple[FloatArray, FloatArray],
    accel: tuple[FloatArray, bool],
    costs: tuple[float, float],
    pairs: tuple[SelfFields, FloatArray, FloatArray],
) -> tuple[FloatArray, IntArray, int, int]:
    """Each solved candidate (rows of ``candidates`` where ``on_path``) clear of every sphere
    (``spheres``: their centres at the layer's time and radii) and with every checked
    self-collision pair apart linked to the cheapest sample of the layer before it can be
    reached from (`_cheapest_parent`; ``previous``: their postures, costs and motions): its
    cost (that chain's, plus ``penalty`` times (1 - clearance / ``band``)^2 where the clearance
    is below ``band``, ``costs`` = (band, penalty), plus ``penalty`` times (1 - gap / m)^2 where
    the least pair clearance (gap) is below the pairs' safety margin m), its parent (-1 and inf
    cost where it has none), how many were clear of the spheres and how many of those had their
    pairs apart. ``pairs``: the self-collision fields (none with it off), the least pair
    clearance of each sample before (shape (k,)), and room where each candidate's is written
    (shape (candidates,)). ``accel``: the acceleration room and whether it is checked at this
    layer (where samples carry motions: from layer 1 on if the start is tied to a motion before
    it, from layer 2 on otherwise)."""
    postures, previous_cost, previous_motion = previous
    scales, max_step = metric
    band, penalty = costs
    self_fields, previous_gaps, gaps = pairs
    tried = candidates.shape[0]
    reached = np.full(tried, np.inf)
    parents = np.full(tried, -1, dtype=np.int64)
    clear = apart = 0
    for c in range(tried):
        if not on_path[c]:
            continue
        clearance = min_clearance(chain, candidates[c], spheres[0], spheres[1])
        if clearance <= 0:
            continue
        clear += 1
        gaps[c] = least_self_clearance(chain, candidates[c], self_fields)[0]
        if gaps[c] <= 0:
            continue
        apart += 1
        a, through = _cheapest_parent(
            chain,
            levers,
            motions,
            spheres[1],
            postures,
            previous_cost,
            candidates[c],
            times,
            scales,
            max_step,
            (accel[0], previous_motion, accel[1]),
            (self_fields, previous_gaps),
        )
        if a >= 0:
            shortfall = max(0.0, 1.0 - clearance / band) if band > 0 else 0.0
            reached[c] = through + penalty * shortfall * shortfall
            if np.isfinite(gaps[c]):
                closeness = max(0.0, 1.0 - gaps[c] / self_fields[4])
                reached[c] += penalty * closeness * closeness
            parents[c] = a
    return reached, parents, clear, apart


@njit(cache=True, inline="always")
def _layer(
    chain: ChainArrays,
    levers: tuple[FloatArray, float],
    k: int,
    inputs: LayerInputs,
    self_fields: SelfFields,
    found: tuple[FloatArray, IntArray, IntArray, FloatArray, FloatArray],
    work: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray],
) -> tuple[int, int, int, int]:
    """Layer k of `search_layers` (``found``: its result's arrays so far, ``work``: room for
    the spheres' centres and velocities, the candidates, one posture, the least self-collision
    pair clearance of each sample of the layer before (K,), replaced by the layer's own, and of
    each candidate): 2 K + r candidates seeded (`_seed`), solved (`solve_tip_pose`; candidate
    c aims at target c mod T), linked (`_link`) and kept (`_keep_spread`); returns `FOUND`
    (the layer stored, `_store`) or why it has no sample (`_why_empty`), and how many
    candidates were solved, clear of the spheres and, of those, with their pairs apart."""
    radii, targets, rotations, times, joint_box, metric, accel, draws, numbers = inputs[1:]
    q, counts, _, motion, cost = found
    centers, velocities, candidates, before, kept_gaps, gaps = work
    motions = MotionArrays(*inputs.motion_fields)
    samples, tolerance, angular_tolerance, damping, largest, length = numbers[:6]
    spread, separation, band, penalty = numbers[6:]
    scales = metric[0]
    room, _, tied = accel
    extrapolate = bool(np.any(np.isfinite(room)))
    moves = (scales, np.minimum(spread * scales, 0.5 * room), spread, extrapolate)
    spheres_at(motions.times, motions.points, motions.first, times[k], centers, velocities)
    count = counts[k - 1]
    previous = q[k - 1, :count]
    tried = candidates.shape[0]
    on_path = np.zeros(tried, dtype=np.bool_)
    for c in range(tried):
        seed = candidates[c]
        near = _seed(
            chain,
            c,
            (previous, motion[k - 1, :count]),
            (draws[0][k], draws[1][k]),
            (joint_box[2], joint_box[3]),
            (centers, radii),
            moves,
            samples,
            seed,
            before,
        )
        on_path[c] = solve_tip_pose(
            chain,
            targets[k, c % targets.shape[1]],
            rotations[k],
            seed,
            scales,
            (joint_box[0], joint_box[1]),
            (tolerance, angular_tolerance),
            (damping, largest, length),
            NEAR_ITERATIONS if near else RANDOM_ITERATIONS,
        )
    reached, parents, clear, apart = _link(
        chain,
        levers,
        motions,
        (centers, radii),
        (previous, cost[k - 1, :count], motion[k - 1, :count]),
        candidates,
        on_path,
        (times[k - 1], times[k]),
        metric,
        (room, extrapolate and (k > 1 or tied)),
        (band, penalty),
        (self_fields, kept_gaps[:count], gaps),
    )
    solved = int(on_path.sum())
    kept = _keep_spread(candidates, reached, scales, samples, separation)
    if kept.shape[0] == 0:
        return _why_empty(solved, clear, apart), solved, clear, apart
    _store(k, kept, candidates, (reached, parents, gaps), previous, found, kept_gaps)
    return FOUND, solved, clear, apart


@njit(cache=True)
def _why_empty(solved: int, clear: int, apart: int) -> int:
    """Why a layer kept no sample, from how many candidates were solved, clear of the spheres
    and, of those, with their self-collision pairs apart: the first stage none passed, else
    `NO_CONNECTION`."""
    if solved == 0:
        return NO_SOLUTION
    if clear == 0:
        return NO_CLEAR_SAMPLE
    if apart == 0:
        return NO_SELF_CLEAR_SAMPLE
    return NO_CONNECTION


@njit(cache=True, inline="always")
def _store(
    k: int,
    kept: IntArray,
    candidates: FloatArray,
    linked: tuple[FloatArray, IntArray, FloatArray],
    previous: FloatArray,
    found: tuple[FloatArray, IntArray, IntArray, FloatArray, FloatArray],
    kept_gaps: FloatArray,
) -> None:
    """Store the rows ``kept`` of ``candidates`` (shape (tried, n)) as layer k of ``found``
    (`_layer`'s), each with its cost and parent (``linked``: per candidate, its cost, parent
    row in ``previous``, the layer before's postures, and least self-collision pair
    clearance, which goes into ``kept_gaps``) and its motion from that parent."""
    q, counts, parent, motion, cost = found
    reached, parents, gaps = linked
    for i in range(kept.shape[0]):
        q[k, i] = candidates[kept[i]]
        parent[k, i] = parents[kept[i]]
        motion[k, i] = q[k, i] - previous[parents[kept[i]]]
        cost[k, i] = reached[kept[i]]
        kept_gaps[i] = gaps[kept[i]]
    counts[k] = kept.shape[0]


@njit(cache=True)
def _first_layer(
    q0: FloatArray, accel: tuple[FloatArray, FloatArray, bool], layers: int, samples: int
) -> tuple[FloatArray, IntArray, IntArray, FloatArray, FloatArray]:
    """`LayerSearch`'s arrays for ``layers`` layers of ``samples`` samples, layer 0 q0 alone
    (at cost 0, with the motion before it where ``accel`` ties the first motion to it)."""
    n = q0.shape[0]
    q = np.zeros((layers, samples, n))
    counts = np.zeros(layers, dtype=np.int64)
    parent = np.full((layers, samples), -1, dtype=np.int64)
    motion = np.zeros((layers, samples, n))
    cost = np.full((layers, samples), np.inf)
    q[0, 0] = q0
    if accel[2]:
        motion[0, 0] = accel[1]
    counts[0], cost[0, 0] = 1, 0.0
    return q, counts, parent, motion, cost


@njit(cache=True)
def search_layers(
    chain_fields: tuple,  # type: ignore[type-arg]
    levers: tuple[FloatArray, float],
    motion_fields: tuple[FloatArray, FloatArray, IntArray],
    radii: FloatArray,
    targets: FloatArray,
    rotations: FloatArray,
    times: FloatArray,
    q0: FloatArray,
    joint_box: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    metric: tuple[FloatArray, FloatArray],
    accel: tuple[FloatArray, FloatArray, bool],
    draws: tuple[FloatArray, FloatArray],
    numbers: tuple[int, float, float, float, float, float, float, float, float, float],
    self_fields: SelfFields,
) -> LayerSearch:
    """Sample every path point's configurations, link consecutive layers, keep the cheapest chains.

    Layer 0 is q0 alone. At layer k (`_layer`), 2 K + r inverse-kinematics solves
    (`solve_tip_pose`) start from the samples of layer k - 1 and from random configurations
    (`_seed`). A solution counts if the tip is on the point, the joints within their limits,
    every capsule clear of every sphere at the layer's time and every checked self-collision
    pair apart. Each is linked to the cheapest sample of layer k - 1 that it can be reached
    from (`_link`); the layer keeps ``samples`` of them, the cheapest half and then the
    farthest apart (`_keep_spread`). The cost of a chain is the sum of its motions' squared
    metric lengths plus a penalty where a sample's clearance is below a band, and one where its
    least self-collision pair clearance is below the pairs' safety margin.

    With acceleration limits (``accel``'s room finite at some joint), a sample carries the
    motion that reached it, seeds move on by it, and a sample is linked only where its motion
    differs from its predecessor's by at most the room (`_within_accel`). Each sample keeps one
    predecessor, so the chain found keeps the limits but is the cheapest only among the chains
    the samples' own predecessors allow (a greedy dynamic programme: the exact one would need a
    state per pair of samples, K^2 per layer and K^3 links).

    Args:
        chain_fields: `ChainArrays` (a position or a full-pose task), as a plain tuple.
        levers: `sidestep.planning.sweep.levers`.
        motion_fields: the spheres' `MotionArrays`; radii, shape (s,).
        targets: the path points' positions, shape (L, T, m_p): T targets per point, candidate c
            aiming at target c mod T (T = 1 for the strict label; the relaxed one's
            alternatives, `sidestep.planning.global_plan.relaxed_targets`); rotations: their
            orientations, shape (L, 3, 3) (read for a full-pose task only); times: their
            nominal times, shape (L,).
        q0: the start, shape (n,) (its tip is ``targets[0, 0]``).
        joint_box: the joint limits (lower, upper), then the box random seeds are drawn in
            (lower, upper), each shape (n,), finite.
        metric: the law's joint scales s_j (`joint_scales`), and how far each joint may move
            between two layers (its speed limit times dt), each shape (n,).
        accel: each joint's acceleration limit times dt^2 (inf: none; all inf: the search above
            without motions), the motion before q0 (shape (n,)), and whether the first motion
            is tied to it.
        draws: offsets, shape (L, 2 samples, n), standard normal; random seeds, shape (L, r, n),
            uniform in [0, 1).
        numbers: samples (K), the IK's position and orientation tolerances, its damping,
            largest error and orientation length (`solve_tip_pose`), spread (metric length of
            the offsets), separation, clearance band, penalty; see `_keep_spread`.
        self_fields: the checked self-collision pairs
            (`sidestep.robots.self_collision.SelfCollision.fields`; none with self-collision
            off, `sidestep.robots.self_collision.no_self_fields`).
    """
    layers, samples = targets.shape[0], numbers[0]
    found = _first_layer(q0, accel, layers, samples)
    tried = 2 * samples + draws[1].shape[1]
    chain = ChainArrays(*chain_fields)
    work = _work_room(chain, q0, self_fields, (samples, tried, radii.shape[0]))
    inputs = LayerInputs(
        motion_fields, radii, targets, rotations, times, joint_box, metric, accel, draws, numbers
    )
    solved = clear = apart = 0
    depth, failure = layers, FOUND
    for k in range(1, layers):
        failure, solved, clear, apart = _layer(chain, levers, k, inputs, self_fields, found, work)
        if failure != FOUND:
            depth = k
            break
    q, counts, parent, motion, cost = found
    return LayerSearch(q, counts, parent, motion, cost, depth, failure, tried, solved, clear, apart)


@njit(cache=True)
def _work_room(
    chain: ChainArrays, q0: FloatArray, self_fields: SelfFields, sizes: tuple[int, int, int]
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """`_layer`'s ``work`` for ``sizes`` = (samples K, candidates per layer, spheres s): room
    for the spheres' centres and velocities (s, 3), the candidates (candidates, n), one posture
    (n,), the samples' least self-collision pair clearance (K,; layer 0's, q0's, filled in) and
    the candidates' (candidates,)."""
    samples, tried, s = sizes
    n = q0.shape[0]
    kept_gaps = np.empty(samples)
    kept_gaps[0] = least_self_clearance(chain, q0, self_fields)[0]
    return (
        np.empty((s, 3)),
        np.empty((s, 3)),
        np.empty((tried, n)),
        np.empty(n),
        kept_gaps,
        np.empty(tried),
    )
