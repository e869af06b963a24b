"""The GP-WADV velocity law (paper eq 12-20, METHOD.md sections 4-5), one compiled kernel.

Every method sidestep computes itself (``gp-wadv``, ``paper-literal``, ``pinv``, ``mk85``,
``gp-gradient``) is this kernel under a different `LawParams`; there is no second copy of the
maths.

For every (capsule i, sphere j) pair inside the safety zone (d < d_m) the kernel takes the closest
point x0 on the capsule's segment, n0 = (x0 - c) / d, J_d = n0^T J0(x0) (eq 12), the escape speed
alpha v0 (eq 13-14), the priority lambda(d) (eq 17) and the weight w (eq 19), and returns

    qd = qd_primary + sum_ij w_ij lambda_ij a_ij^+ (xd0_ij - J_d,ij qd_ref),   a = g J_d P

with P = I - J^+ J, and

* ``literal_gain`` (the paper's (J_d N)^+ with N = k P, eq 15-20 as printed): g = k, which scales
  the avoidance term by 1/k; otherwise g = 1, the form obtained by substituting eq 10 into eq 7,
  where k cancels (METHOD.md section 4);
* ``eps_a``: a^+ = a^T / (a a^T + eps^2), the damped inverse that keeps the algorithmic
  singularity a -> 0 bounded (METHOD.md section 5.1), eps = max(eps_a, `RELATIVE_DAMPING` |J_d|);
  0 gives the literal a^T / (a a^T);
* ``compensate_actual``: qd_ref is the primary velocity actually applied, so the closest point moves
  at exactly xd0 for a single pair; otherwise qd_ref = J^+ xd_ee as printed;
* ``ee_deviation``: where the tip itself is inside a zone, the primary command leaves the path: in
  proportion to lambda, a command aimed into the zone is turned along the zone's surface at the
  same speed, and an escape velocity alpha v0 n is added (METHOD.md section 5.2);
* ``feedforward``: an obstacle's approach speed along n0 is added to the escape speed (section 5.3);
* ``priority_by_contact``: d_i is at least the sphere's radius, so lambda = 1 before contact;
* ``pair_weighting``: `WEIGHTED_PAIRS` weighs every active pair by eq 19; `CLOSEST_PAIR` keeps
  only the pair of least clearance, with weight 1 (Maciejewski & Klein 1985); `GRADIENT` adds
  ``gradient_gain`` alpha v0 P J_d^T per pair instead of its a^+ term: gradient projection of the
  potential H(q) = -v0 sum phi(d), phi'(d) = -alpha(d), whose gradient is v0 sum alpha J_d^T
  (Liegeois 1977);
* ``blend_primary``: the primary command is slowed by (1 - Lambda) (eq 20); without it the path
  keeps its full speed and avoidance only acts in the null space;
* ``lookahead``: zones of moving spheres are centred one look-ahead time ahead (section 5.3);
* ``filter_sweeps``: the safety filter (`_filter`): every pair's velocity damper, the
  self-collision pairs' (``self_dampers``, `sidestep.control.self_avoidance`), the joints'
  limit dampers and their speed and position limits solved together, with the least change of
  the velocity (a change of the tip's dearer than one in the null space); ``discrete_damper``
  makes the dampers' bound hold over the whole period, not only at its start;
* ``directional_blend``: the (1 - Lambda) blend slows only the path motion that closes on an
  obstacle;
* ``joint_scales``: the joint metric of the weighted pseudo-inverse (METHOD.md section 7);
* ``limit_band``: joints near a position limit get an additional deviation velocity away from it
  through the null space (the paper's Remarks 2 and 5) and a damper row of their own;
* always: what is left is scaled down as a whole where a joint would pass its speed limit or,
  within one ``period``, its position limit (`limit_step`), and the kernel says which joint did.

The primary velocity is qd_primary = J^+ (1 - Lambda) xd_ee (plus the deviation), with
Lambda = sum w lambda, the paper's (1 - lambda) factor made well defined for many pairs.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sidestep.arrays import FloatArray, IntArray
from sidestep.control.criteria import add_criteria
from sidestep.control.filter import safety_filter
from sidestep.control.pinv import pinv_and_projector
from sidestep.control.unfold import add_unfolding
from sidestep.geometry.distance import segment_distance
from sidestep.geometry.obstacles import SphereArrays
from sidestep.geometry.vectors import cross3_into, sum_squares
from sidestep.robots.chain import ChainArrays
from sidestep.robots.kinematics import (
    body_segments,
    body_segments_into,
    distance_gradient,
    joint_poses,
    joint_poses_into,
    scaled_tip_jacobian,
)

#: The velocity damper stops a pair this fraction of its zone band (d_m - contact) short of
#: contact, so the discrete steps' second-order error cannot carry it across.
DAMPER_MARGIN = 0.05

#: The joint-limit damper stops a joint this fraction of its limit band short of the limit. The
#: joint box keeps the limit itself hard (`joint_box`: the position within a period, braking in
#: time), so this margin need not cover a discrete step's second-order error as a sphere's does;
#: at `DAMPER_MARGIN` (0.029 rad on panda_joint1) a joint the path needed within that last
#: 1.7 degrees stopped the arm there (docs/method-notes.md, "The limit damper's stopping distance").
LIMIT_MARGIN = 0.005

#: Where no slowed step keeps every pair's one-period bound, the check keeps static spheres out
#: of this share of the damper's margin next to contact (`_damped_step`): a static sphere's bound
#: may give a little for a moving one's, never its contact (at 0.5, two planar plans met the
#: moving circle instead of letting a static one come to 4.5 mm).
STATIC_FLOOR = 0.1

#: a^+ of a pair is damped by at least this fraction of its gradient's length |J_d|: the
#: algorithmic singularity is a row a = J_d P that is short against J_d itself (the null space
#: can hardly move the point along its normal), and one damping for every pair (a fraction of the
#: reach) let such a row drive a large self-motion at almost no escape, whose direction flipped
#: as P turned under it: 72 reversals of the joint velocity in a row (planar suite) and flung arms.
RELATIVE_DAMPING = 0.05

#: Damping of the joint-limit damper rows in the safety filter (dimensionless: the rows are rows
#: of the projector P, at most 1 long).
LIMIT_DAMPING = 0.05

#: Damping of the null-space push off a joint's limit, target P e_j / (P_jj + eps^2): it bounds
#: the self-motion at target / (2 eps). A joint the task nearly locks (P_jj -> 0) is pushed, if
#: at all, by the few joints that can still move it, in a direction that turns with P; at 0.05
#: (10 times the push's speed) that drove period-2 limit cycles at the acceleration limits
#: (257 reversals of the joint velocity in a row, fresh seed 2's panda-cluttered-0003;
#: docs/method-notes.md, "The push off a joint limit").
LIMIT_PUSH_DAMPING = 0.25

#: The safety filter's rows are soft (`sidestep.control.filter`): a row's slack costs as if its
#: inverse were damped by this fraction of the law's damping (of a^+, or of a limit row).
FILTER_SOFTNESS = 0.1

#: The one-period check lets a pair end its step this share of the band between its stopping
#: distance d_s and a static sphere's floor short of its discrete damper. The filter holds its rows
#: at first order; a link sliding along a sphere at d_s closes on it at second order, by microns a
#: step (seen: 3.6 um), and with no give every trial step but standing still failed the check: the
#: arm froze at d_s (seed 4's panda-cluttered-0053; docs/method-notes.md, "The one-period check's
#: give"). The floor's own check keeps none.
DISCRETE_GIVE = 0.01

#: The safety filter stops once a sweep moves no residual by more than this fraction of v0.
FILTER_TOLERANCE = 1e-6

#: Elements of the kernel's state (`initial_law_state`): the circulation axis, whether the tip
#: is going round, and from `PREVIOUS_VELOCITY` on the last cycle's joint velocity.
GOING_ROUND, PREVIOUS_VELOCITY = 3, 4

#: The tip stops going round a zone once its command points out of it by more than this share of
#: its speed (`_deviate_tip`'s hysteresis).
SLIDE_EXIT = 0.2

#: How the active pairs share the avoidance (`LawParams.pair_weighting`).
WEIGHTED_PAIRS, CLOSEST_PAIR, GRADIENT = 0, 1, 2

#: Kinds of the limit that scaled a step (`joint_velocity`'s ``limit_kind``).
NO_LIMIT, POSITION_LIMIT, VELOCITY_LIMIT, ACCELERATION_LIMIT = 0, 1, 2, 3


class LawParams(NamedTuple):
    """Numeric configuration of the velocity law (see the module docstring for each switch).

    Fields:
        avoid: False gives plain pseudo-inverse path following.
        escape_speed: v0, length/s.
        nullspace_gain: k of eq 6.
        literal_gain: use (J_d N)^+ with N = k P as printed.
        sigma0: singular values of J below this are damped (length unit).
        eps_j: damping of J^+ at a zero singular value (length unit).
        eps_a: damping of a^+ (length unit).
        compensate_actual: compensate the primary motion actually applied.
        ee_deviation: let the tip leave the path inside a safety zone.
        feedforward: add the obstacle's approach speed to the escape speed.
        priority_by_contact: full priority no later than contact: d_i is raised to at least the
            sphere's radius where a scenario sets it smaller (the paper's multiple-obstacle case
            has d_i = 0.3 < r = 0.5, which leaves lambda = 0.5 at contact).
        lookahead: s; the zones of moving spheres are centred where the sphere will be this long
            ahead (c + lookahead v), so the arm reacts before a fast sphere crosses the zone band
            within one control period. Clearances are always measured at the true centre.
        filter_sweeps: at most this many sweeps of the safety filter (`sidestep.control.filter`):
            every pair's velocity damper, the joints' limit dampers and their speed and
            position limits solved together around eq 20's velocity; 0 is eq 20 alone.
        limit_band: joints closer to a position limit than this fraction of their range are
            pushed away from it through the null space (the paper's Remarks 2 and 5); 0 disables.
        limit_time: s; inside the band a joint is pushed at up to band / limit_time (or its speed
            limit if lower), and may approach the limit no faster than that, slowing to 0 at it.
        period: s, the control period: a step that would carry a joint past a position limit
            within one period is scaled down (0 leaves only the speed limits).
        pair_weighting: `WEIGHTED_PAIRS` (eq 19), `CLOSEST_PAIR` or `GRADIENT`.
        blend_primary: slow the primary command by (1 - Lambda).
        gradient_gain: the gain of the clearance gradient (`GRADIENT` only), 1 / length^2 (rad^2
            / length^2 where the joints are revolute).
        discrete_damper: check the velocity damper's bound one ``period`` ahead on the true
            kinematics and slow the step until it holds (`_damped_step`).
        directional_blend: the (1 - Lambda) blend slows only the path motion that closes on an
            obstacle: each pair's lambda counts in proportion to the rate, up to v0, at which the
            path alone would close it (0 where the path moves the point away or along).
        tip_weight: rho of the safety filter, 1 / length^2: how much dearer a change of the tip's
            velocity is than the same change in the null space.
        manipulability_gain, centering_gain: the gradient projection's secondary criteria
            (`sidestep.control.criteria.add_criteria`; 0: off), added through the null space
            before the safety filter: rad^2/s and 1/s.
        joint_scales: shape (n,), the joint metric (METHOD.md section 7): the law works in
            u = qd / joint_scales, so J^+ and P are the weighted pseudo-inverse and projector of
            the metric W = diag(joint_scales)^-2 (a prismatic joint's scale is a length: the
            plan does not depend on the length unit); all 1 is the Moore-Penrose metric.
        acceleration_limits: shape (n,), rad/s^2 or length/s^2 (inf: none): the safety filter
            keeps each joint's velocity within limit * period of the last cycle's (from rest
            at the first); a hard bound, where the dampers are soft (the arm cannot do more).
    """

    avoid: bool
    escape_speed: float
    nullspace_gain: float
    literal_gain: bool
    sigma0: float
    eps_j: float
    eps_a: float
    compensate_actual: bool
    ee_deviation: bool
    feedforward: bool
    priority_by_contact: bool
    lookahead: float
    filter_sweeps: int
    limit_band: float
    limit_time: float
    period: float
    joint_scales: FloatArray
    acceleration_limits: FloatArray
    pair_weighting: int = WEIGHTED_PAIRS
    blend_primary: bool = True
    discrete_damper: bool = False
    gradient_gain: float = 0.0
    directional_blend: bool = False
    tip_weight: float = 0.0
    manipulability_gain: float = 0.0
    centering_gain: float = 0.0


def initial_law_state(n: int) -> FloatArray:
    """The kernel's state before the first cycle (`joint_velocity`'s ``law_state``) of an arm of
    ``n`` joints, shape (4 + n,): no way round chosen, not going round, at rest."""
    state = np.zeros(PREVIOUS_VELOCITY + n)
    state[:GOING_ROUND] = np.nan
    return state


@njit(cache=True)
def priority(d: float, d_full: float, d_safe: float) -> float:
    """lambda(d) of eq 17: 1 up to d_full, a half-cosine down to 0 at d_safe, 0 beyond."""
    if d <= d_full:
        return 1.0
    if d >= d_safe:
        return 0.0
    return 0.5 * (1.0 + np.cos(np.pi * (d - d_full) / (d_safe - d_full)))


@njit(cache=True)
def escape_gain(d: float, d_safe: float) -> float:
    """alpha_v of eq 14: (d_m / d)^2 - 1 inside the zone, 0 outside."""
    if d >= d_safe:
        return 0.0
    return (d_safe / d) ** 2 - 1.0


@njit(cache=True)
def damper_stop(contact: float, edge: float) -> float:
    """The velocity damper's stopping distance d_s = contact + `DAMPER_MARGIN` (edge - contact),
    just outside contact (edge: the zone's edge d_m), in the distances' unit."""
    return contact + DAMPER_MARGIN * (edge - contact)


@njit(cache=True)
def damper_floor(distance: float, contact: float, edge: float, speed: float) -> float:
    """The velocity damper's floor on a distance's rate (Faverjon & Tournassoud 1987): the
    distance may shrink at most at speed (distance - d_s) / (edge - d_s), d_s = `damper_stop`,
    so d_s is approached ever more slowly and never crossed; returns that least rate (< 0 while
    closing is allowed, > 0 inside d_s), in the distance's unit per second (``speed`` is one
    too)."""
    return stopping_floor(distance, damper_stop(contact, edge), edge, speed)


@njit(cache=True)
def stopping_floor(distance: float, stop: float, edge: float, speed: float) -> float:
    """`damper_floor` with its stopping distance ``stop`` given: -speed (distance - stop) /
    (edge - stop), in the distance's unit per second."""
    return -speed * (distance - stop) / (edge - stop)


def no_self_dampers(n: int) -> tuple[FloatArray, FloatArray]:
    """`joint_velocity`'s ``self_dampers`` with no row (self-collision off) for ``n`` joints:
    shapes (0, n) and (0,)."""
    return np.empty((0, n)), np.empty(0)


@njit(cache=True)
def full_priority_radius(spheres: SphereArrays, j: int, params: LawParams) -> float:
    """d_i of sphere j, raised to its radius when ``params.priority_by_contact``."""
    if params.priority_by_contact:
        return max(spheres.full_priority_radii[j], spheres.radii[j])
    return spheres.full_priority_radii[j]


@njit(cache=True)
def _dot(a: FloatArray, b: FloatArray) -> float:
    """a . b for equal-length vectors (a loop: no temporary array)."""
    total = 0.0
    for i in range(a.shape[0]):
        total += a[i] * b[i]
    return total


@njit(cache=True)
def _matvec(A: FloatArray, x: FloatArray) -> FloatArray:
    """A x for a small A, shape (r, c), x (c,) -> (r,) (a loop: no BLAS call overhead)."""
    out = np.zeros(A.shape[0])
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            out[i] += A[i, j] * x[j]
    return out


@njit(cache=True)
def _add_scaled(out: FloatArray, scale: float, v: FloatArray) -> None:
    """out += scale v, in place."""
    for i in range(out.shape[0]):
        out[i] += scale * v[i]


@njit(cache=True)
def _project_row(gradient: FloatArray, P: FloatArray, gain: float, out: FloatArray) -> None:
    """out = gain gradient^T P (shapes (n,), (n, n), (n,)): a pair's null-space row."""
    n = gradient.shape[0]
    for j in range(n):
        total = 0.0
        for i in range(n):
            total += gradient[i] * P[i, j]
        out[j] = gain * total


@njit(cache=True)
def _reachable_tangent(normal: FloatArray, reachable: FloatArray, out: FloatArray) -> None:
    """Write into ``out`` (3,) the column of ``reachable`` (tip velocities per unit joint rate,
    shape (3, n)) with the largest part orthogonal to the unit ``normal``: that part.

    A head-on command gives no side to slide to; this one lies in the task space (the plane of a
    planar arm) and can be produced by the joints, unlike an arbitrary perpendicular. Where no
    column has such a part (a stretched arm), the task axis most nearly tangent; zero if none.
    """
    out[:] = 0.0
    best_norm = 0.0
    for j in range(reachable.shape[1]):
        along = 0.0
        for r in range(3):
            along += reachable[r, j] * normal[r]
        p0 = reachable[0, j] - along * normal[0]
        p1 = reachable[1, j] - along * normal[1]
        p2 = reachable[2, j] - along * normal[2]
        size = np.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        if size > best_norm:
            out[0], out[1], out[2], best_norm = p0, p1, p2, size
    if best_norm > 1e-9 * max(1.0, np.sqrt(sum_squares(reachable))):
        return
    # a stretched arm whose tip can only move along the normal: any task-space perpendicular
    part = np.empty(3)
    for axis in range(3):
        spread = 0.0
        for j in range(reachable.shape[1]):
            spread += abs(reachable[axis, j])
        if spread == 0.0:
            continue  # a direction outside the task (z of a planar arm)
        for r in range(3):
            part[r] = -normal[axis] * normal[r]
        part[axis] += 1.0
        size = np.sqrt(sum_squares(part))
        if size > best_norm:
            out[:] = part
            best_norm = size


@njit(cache=True)
def _slide(
    xd_cmd: FloatArray,
    normal: FloatArray,
    inward: float,
    lam: float,
    axis: FloatArray,
    reachable: FloatArray,
    tangent: FloatArray,
) -> None:
    """Steer a command aimed into a zone round it instead, in place (3-D vectors, shape (3,);
    ``tangent`` is scratch).

    The inward part of the command (``inward`` < 0 along the surface's unit ``normal``) is kept in
    proportion 1 - lambda and the rest of the command's speed goes along the surface, circulating
    about a fixed ``axis`` (turning only the command's own tangential part, in proportion to
    lambda, was tried: the tip then stalls going back and forth round the zone, in the paper's
    dynamic case among others): a tip aimed at an obstacle goes round its zone at path speed
    instead of stopping where the path's pull and the escape push balance. The axis is chosen
    once, when the command first points into a zone (normal x the command's tangential part, i.e.
    the side the command leans to; for a command aimed at the centre, the tip direction the arm
    can produce that is most nearly tangent, see `_reachable_tangent`), and kept (NaN while
    unset) until the tip leaves every zone: choosing afresh each step flips the way round back
    and forth where the path runs through a centre (the circulation idea of circular-field
    controllers).
    """
    speed = np.sqrt(sum_squares(xd_cmd))
    if np.isnan(axis[0]) or _cross_squared(axis, normal, tangent) <= 1e-12:
        for r in range(3):
            tangent[r] = xd_cmd[r] - inward * normal[r]
        if np.sqrt(sum_squares(tangent)) <= 1e-6 * speed:
            _reachable_tangent(normal, reachable, tangent)
        cross3_into(normal, tangent, axis)
        size = np.sqrt(sum_squares(axis))
        if size <= 0.0:
            axis[:] = np.nan
            return  # no way round to choose: leave the command as it is
        axis /= size
    cross3_into(axis, normal, tangent)
    tangent /= np.sqrt(sum_squares(tangent))
    kept = (1.0 - lam) * inward
    along = np.sqrt(max(0.0, speed * speed - kept * kept))
    for r in range(3):
        xd_cmd[r] = kept * normal[r] + along * tangent[r]


@njit(cache=True)
def _cross_squared(a: FloatArray, b: FloatArray, scratch: FloatArray) -> float:
    """|a x b|^2 of 3-vectors (the cross product is left in ``scratch``, shape (3,))."""
    cross3_into(a, b, scratch)
    return sum_squares(scratch)


@njit(cache=True)
def _tip_zones(
    tip_radius: float,
    tip: FloatArray,
    zone_centers: FloatArray,
    spheres: SphereArrays,
    params: LawParams,
    waypoint: FloatArray,
    normal: FloatArray,
    push: FloatArray,
) -> float:
    """The zones the tip (at ``tip``, shape (3,)) is in, as one surface (`_deviate_tip`): writes
    into ``normal`` the sum of their normals weighted by depth (eq 19's weights, not yet
    normalised; zero outside every zone) and into ``push`` the sum of their escape velocities
    lambda alpha v0 n (plus the approach speed with feed-forward), both shape (3,); returns the
    largest of their priorities."""
    normal[:] = 0.0
    push[:] = 0.0
    lam = 0.0
    for j in range(spheres.centers.shape[0]):
        o0 = tip[0] - zone_centers[j, 0]
        o1 = tip[1] - zone_centers[j, 1]
        o2 = tip[2] - zone_centers[j, 2]
        d = np.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
        d_safe = spheres.safety_radii[j] + tip_radius
        d_full = full_priority_radius(spheres, j, params) + tip_radius
        if not np.isnan(waypoint[0]):
            to_waypoint = _distance(waypoint, zone_centers[j])
            if to_waypoint < d_safe:
                d_full *= to_waypoint / d_safe
                d_safe = to_waypoint
        if d >= d_safe or d <= 0.0:
            continue
        n0, n1, n2 = o0 / d, o1 / d, o2 / d
        depth = d_safe - d
        normal[0] += depth * n0
        normal[1] += depth * n1
        normal[2] += depth * n2
        lam_j = priority(d, d_full, d_safe)
        lam = max(lam, lam_j)
        speed = lam_j * escape_gain(d, d_safe) * params.escape_speed
        if params.feedforward:
            velocity = spheres.velocities[j]
            approach = 0.0 + n0 * velocity[0] + n1 * velocity[1] + n2 * velocity[2]
            speed += max(0.0, approach)
        push[0] += speed * n0
        push[1] += speed * n1
        push[2] += speed * n2
    return lam


@njit(cache=True)
def _deviate_tip(
    chain: ChainArrays,
    tip: FloatArray,
    J: FloatArray,
    xd_cmd: FloatArray,
    zone_centers: FloatArray,
    spheres: SphereArrays,
    params: LawParams,
    slide_state: FloatArray,
    waypoint: FloatArray,
) -> bool:
    """Apply the tip deviation of METHOD.md section 5.2 to ``xd_cmd`` (shape (m,)) in place.

    ``J`` is the task Jacobian, shape (m, n). Only the task's position rows deviate; orientation
    rows of a full-pose task are left as commanded.

    Zones are centred at ``zone_centers`` (shape (s, 3), see ``lookahead``). The zones the tip is
    in act as one surface: its normal is the eq-19-weighted mean of their
    normals and its priority the largest of their lambdas; each zone adds its own escape velocity
    lambda alpha v0 n (lambda: that zone's priority, so the push fades out towards the zone's
    edge instead of holding the tip at a balance with the path command). ``slide_state`` (the
    kernel's state, `initial_law_state`) keeps the way round (the axis, elements 0-2, see
    `_slide`; NaN once the tip is outside every zone) and whether the tip is going round
    (element `GOING_ROUND`: 1.0 or 0.0). Going round starts
    when the command points into the surface and stops only once it points out by more than
    `SLIDE_EXIT` of its speed: without that hysteresis a command along the surface flipped
    between going round and straight at every step (seen: 372 reversals of the joint velocity in
    a row at the edge of two zones, Panda suite). Returns True if the tip is inside a zone.

    A zone never holds the tip off the waypoint it is going to (``waypoint``, shape (3,), NaN if
    none): for the tip, a sphere's safety radius is at most the waypoint's distance from its
    centre, and its full-priority radius shrinks in proportion. Scenarios keep waypoints out of
    the spheres but not out of their zones, enlarged by the tip's radius: without this the tip
    was turned round a zone that held its target, away from it (seen: 0.36 m off).
    """
    rows = chain.task_rows
    vectors = np.zeros((4, 3))  # the surface's normal, the zones' push, the command, scratch
    normal, push, command = vectors[0], vectors[1], vectors[2]
    lam = _tip_zones(chain.tip_radius, tip, zone_centers, spheres, params, waypoint, normal, push)
    norm = np.sqrt(sum_squares(normal))
    if norm <= 0.0:
        slide_state[:GOING_ROUND] = np.nan
        slide_state[GOING_ROUND] = 0.0
        return False
    normal /= norm
    reachable = np.zeros((3, J.shape[1]))
    for r in range(rows.shape[0]):
        if rows[r] < 3:
            command[rows[r]] = xd_cmd[r]
            reachable[rows[r]] = J[r]
    inward = _dot(normal, command)
    speed = np.sqrt(sum_squares(command))
    if inward < 0.0 or (slide_state[GOING_ROUND] == 1.0 and inward < SLIDE_EXIT * speed):
        _slide(command, normal, inward, lam, slide_state[:GOING_ROUND], reachable, vectors[3])
        slide_state[GOING_ROUND] = 1.0
    else:
        slide_state[GOING_ROUND] = 0.0
    command += push
    for r in range(rows.shape[0]):
        if rows[r] < 3:
            xd_cmd[r] = command[rows[r]]
    return True


@njit(cache=True)
def _limit_rows(
    chain: ChainArrays, q: FloatArray, P: FloatArray, params: LawParams, scales: FloatArray
) -> tuple[IntArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Null-space rows for the joints inside their limit band (the paper's Remarks 2 and 5).

    A joint within ``limit_band`` of its range from a limit is treated as one more pair whose
    distance is the joint's distance delta to that limit, gradient +-s_j e_j in the law's scaled
    coordinates u = qd / s (the way out), row +-s_j e_j P. Inside the band of width beta an
    additional deviation velocity pushes it out at v (1 - delta / beta)^2 (added to the rest, so
    it fades in smoothly from the band's edge), and it may close in at most at
    v (delta - delta_s) / (beta - delta_s) (the damper's floor), with
    v = min(speed limit, beta / limit_time) and delta_s = `LIMIT_MARGIN` beta.

    Returns:
        joints: the joints concerned, shape (p,); rows: shape (p, n); gradients: shape (p, n);
        targets: push speeds, shape (p,); floors: shape (p,).
    """
    n = q.shape[0]
    active = np.zeros(n, dtype=np.int64)
    count = 0
    if params.limit_band > 0.0:
        for j in range(n):
            band, _, delta = _limit_band(chain, q, params, j)
            if delta < band:
                active[count] = j
                count += 1
    rows = np.zeros((count, n))
    gradients = np.zeros((count, n))
    targets = np.zeros(count)
    floors = np.zeros(count)
    for k in range(count):
        j = active[k]
        band, sign, delta = _limit_band(chain, q, params, j)
        speed = min(chain.velocity_limits[j], band / params.limit_time)
        gradients[k, j] = sign * scales[j]
        for i in range(n):
            rows[k, i] = (sign * scales[j]) * P[j, i]
        targets[k] = speed * (1.0 - delta / band) ** 2
        floors[k] = stopping_floor(delta, LIMIT_MARGIN * band, band, speed)
    return active[:count], rows, gradients, targets, floors


@njit(cache=True)
def _limit_band(
    chain: ChainArrays, q: FloatArray, params: LawParams, j: int
) -> tuple[float, float, float]:
    """Joint j's limit band (`_limit_rows`): its width beta (``limit_band`` of the range), the
    sign of the way out (+1 from the lower limit, -1 from the upper) and the distance delta >= 0
    to the nearer limit; (0, 0, 0), a band nothing is inside, where the range is not finite and
    positive."""
    span = chain.upper[j] - chain.lower[j]
    if not np.isfinite(span) or span <= 0.0:
        return 0.0, 0.0, 0.0
    to_lower = q[j] - chain.lower[j]
    to_upper = chain.upper[j] - q[j]
    sign = 1.0 if to_lower < to_upper else -1.0
    return params.limit_band * span, sign, max(0.0, min(to_lower, to_upper))


@njit(cache=True)
def limit_step(
    chain: ChainArrays, q: FloatArray, qd: FloatArray, period: float
) -> tuple[float, int, int]:
    """The largest factor s in [0, 1] such that s qd respects every joint's speed limit and, over
    one ``period``, its position limits; with the joint and kind (`POSITION_LIMIT`,
    `VELOCITY_LIMIT`) that set it (-1 and `NO_LIMIT` when s = 1).

    Scaling the whole velocity keeps the tip on its path (only slower), so a limit is never
    crossed and never clipped joint by joint.
    """
    scale = 1.0
    joint = -1
    kind = NO_LIMIT
    for j in range(qd.shape[0]):
        speed = abs(qd[j])
        if speed * scale > chain.velocity_limits[j]:
            scale = chain.velocity_limits[j] / speed
            joint, kind = j, VELOCITY_LIMIT
        travel = speed * period  # 0 where a denormal speed underflows
        if travel > 0.0:
            room = chain.upper[j] - q[j] if qd[j] > 0.0 else q[j] - chain.lower[j]
            allowed = max(0.0, room) / travel
            if allowed < scale:
                scale = allowed
                joint, kind = j, POSITION_LIMIT
    return scale, joint, kind


@njit(cache=True)
def braking_speed(distance: float, acceleration: float, period: float) -> float:
    """The largest speed toward a limit ``distance`` away (rad or length; inf: none) that one
    cycle of ``period`` s at it and then slowing by ``acceleration`` * period a cycle still stops
    short of: v period + v^2 / (2 a) <= distance (the cycles' sum is at most that), so
    v = a (sqrt(period^2 + 2 distance / a) - period), written 2 distance / (period + sqrt(...))
    so that it keeps its digits where distance / a is far below period^2. 0 at the limit or past
    it."""
    if not distance < np.inf:
        return np.inf
    if distance <= 0.0:
        return 0.0
    return 2.0 * distance / (period + np.sqrt(period * period + 2.0 * distance / acceleration))


@njit(cache=True)
def joint_box(
    chain: ChainArrays, q: FloatArray, params: LawParams, previous: FloatArray
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """The joint velocities the arm can command this cycle, each joint on its own.

    Each joint's speed limit, its position limits within one period and, where the robot has
    acceleration limits, ``acceleration_limits * period`` about its ``previous`` velocity
    (shape (n,)); where the last cannot meet the others, the nearest velocities to the previous
    one that they allow. With acceleration limits a joint also moves toward a position limit
    no faster than it can still stop before it at its acceleration limit, cycle by cycle
    (`braking_speed`), so the limit is met by braking in time, not by a step past the
    acceleration limit at the last cycle (seen: 1.07 times panda_joint2's limit).

    Returns:
        low, high: shape (n,), rad/s or length/s.
        by_accel: shape (n, 2), whether the acceleration limit set the lower (0) and upper (1)
            bound.
    """
    n = q.shape[0]
    low = np.empty(n)
    high = np.empty(n)
    by_accel = np.zeros((n, 2), dtype=np.bool_)
    for j in range(n):
        lo, hi = -chain.velocity_limits[j], chain.velocity_limits[j]
        accel = params.acceleration_limits[j]
        if params.period > 0.0:
            lo = max(lo, (chain.lower[j] - q[j]) / params.period)
            hi = min(hi, (chain.upper[j] - q[j]) / params.period)
            if accel < np.inf:
                lo = max(lo, -braking_speed(q[j] - chain.lower[j], accel, params.period))
                hi = min(hi, braking_speed(chain.upper[j] - q[j], accel, params.period))
        lo = min(lo, hi)
        change = accel * params.period
        if change < np.inf and params.period > 0.0:
            by_accel[j, 0] = previous[j] - change > lo
            by_accel[j, 1] = previous[j] + change < hi
            lo, hi = (
                min(max(lo, previous[j] - change), hi),
                max(min(hi, previous[j] + change), lo),
            )
        low[j], high[j] = lo, hi
    return low, high, by_accel


@njit(cache=True)
def _filter(
    chain: ChainArrays,
    u: FloatArray,
    J: FloatArray,
    params: LawParams,
    scales: FloatArray,
    gradients: FloatArray,
    floors: FloatArray,
    self_dampers: tuple[FloatArray, FloatArray],
    limited: IntArray,
    limit_gradients: FloatArray,
    limit_floors: FloatArray,
    low: FloatArray,
    high: FloatArray,
    by_accel: NDArray[np.bool_],
) -> tuple[FloatArray, int, int, float]:
    """Eq 20's velocity ``u`` (scaled coordinates, shape (n,)) through the safety filter
    (`sidestep.control.filter.safety_filter`): every active pair's velocity damper (rows
    ``gradients``, shape (p, n), floors (p,)), every self-collision pair's (``self_dampers``,
    `joint_velocity`'s, in joint units: scaled here; none unless ``params.avoid``), every
    joint-limit damper (``limit_gradients``, ``limit_floors``, for the joints ``limited``) and
    each joint's speed limit and position limits within one period, solved together with the
    least change of u, a change of the tip's velocity weighted by ``params.tip_weight``; and,
    where the robot has acceleration limits, each joint within ``acceleration_limits * period``
    of its last velocity: the box ``low``, ``high`` (shape (n,), rad/s or length/s) and
    ``by_accel`` of `joint_box`. Those bounds are hard and the dampers soft: a sphere that would
    need more than the arm can do is met as well as the arm can (measured: one more collision
    with a moving sphere in 300 Panda scenarios, none with a static one).

    The velocity damper (Faverjon & Tournassoud 1987) lets a pair's distance shrink at most at
    v0 (d - d_s) / (d_m - d_s), d_s just outside contact (`DAMPER_MARGIN`), so d_s is approached
    ever more slowly and never crossed; a floor includes the sphere's own approach speed, so the
    bound holds for moving spheres too, and a floor above 0 (a sphere closing in, or a pair
    inside d_s) makes the link move away, by the tip if the null space cannot.

    Returns:
        u: the filtered velocity, shape (n,).
        limiting_joint: the joint whose limit row or bound binds hardest (-1 if none).
        limit_kind: `POSITION_LIMIT`, `VELOCITY_LIMIT` or `ACCELERATION_LIMIT` for it (`NO_LIMIT`
            if none).
        limit_scale: where a joint's limit binds, the share of the tip's commanded velocity
            kept (its projection on the command, in [0, 1]); 1 otherwise.
    """
    n = u.shape[0]
    p = gradients.shape[0]
    self_gradients, self_floors = self_dampers
    r = self_gradients.shape[0] if params.avoid else 0
    c = limit_gradients.shape[0]
    G = np.empty((p + r + c, n))
    G[:p] = gradients
    h = np.empty(p + r + c)
    h[:p] = floors
    for k in range(r):  # a self pair's row in the scaled coordinates u, as the pairs' rows
        for i in range(n):
            G[p + k, i] = self_gradients[k, i] * scales[i]
        h[p + k] = self_floors[k]
    G[p + r :] = limit_gradients
    h[p + r :] = limit_floors
    softness = (FILTER_SOFTNESS * params.eps_a) ** 2  # the self pairs' rows are as soft
    delta = np.full(p + r + c, softness)
    for k in range(c):
        delta[p + r + k] = (FILTER_SOFTNESS * LIMIT_DAMPING * scales[limited[k]]) ** 2
    lo = low / scales
    hi = high / scales
    tolerance = FILTER_TOLERANCE * params.escape_speed
    filtered, mu, bound_mu = safety_filter(
        u, J, params.tip_weight, G, h, delta, lo, hi, params.filter_sweeps, tolerance
    )
    joint, kind, scale = _binding_limit(
        chain, u, filtered, J, scales, mu[p + r :], bound_mu, limited, by_accel
    )
    return filtered, joint, kind, scale


@njit(cache=True)
def _binding_limit(
    chain: ChainArrays,
    u: FloatArray,
    filtered: FloatArray,
    J: FloatArray,
    scales: FloatArray,
    limit_mu: FloatArray,
    bound_mu: FloatArray,
    limited: IntArray,
    by_accel: NDArray[np.bool_],
) -> tuple[int, int, float]:
    """The joint limit that binds the safety filter's answer hardest, from its multipliers:
    ``limit_mu`` (c,) of the limit dampers of the joints ``limited`` (c,), ``bound_mu`` (n,) of
    the joint box (`by_accel` of `joint_box` says which bounds are acceleration limits). Returns
    the joint (-1 if none), its kind (`_filter`'s ``limit_kind``) and the share of the tip's
    velocity J u kept in J filtered (projected on it, in [0, 1]; 1 where no limit binds)."""
    n = u.shape[0]
    joint, kind, strongest = -1, NO_LIMIT, 0.0
    for k in range(limited.shape[0]):
        if limit_mu[k] > strongest:
            joint, kind, strongest = limited[k], POSITION_LIMIT, limit_mu[k]
    for j in range(n):
        if abs(bound_mu[j]) > strongest:
            strongest = abs(bound_mu[j])
            joint = j
            at_speed = abs(filtered[j] * scales[j]) >= chain.velocity_limits[j] * (1.0 - 1e-9)
            if by_accel[j, 0 if bound_mu[j] > 0.0 else 1]:
                kind = ACCELERATION_LIMIT
            else:
                kind = VELOCITY_LIMIT if at_speed else POSITION_LIMIT
    scale = 1.0
    if joint >= 0:
        size, along = 0.0, 0.0  # |J u|^2 and (J filtered) . (J u)
        for r in range(J.shape[0]):
            wanted, got = 0.0, 0.0
            for i in range(n):
                wanted += J[r, i] * u[i]
                got += J[r, i] * filtered[i]
            size += wanted * wanted
            along += got * wanted
        if size > 0.0:
            scale = min(1.0, max(0.0, along / size))
    return joint, kind, scale


@njit(cache=True)
def _damped_step(
    chain: ChainArrays,
    q: FloatArray,
    qd: FloatArray,
    spheres: SphereArrays,
    params: LawParams,
    starts: FloatArray,
    ends: FloatArray,
    distances: FloatArray,
    low: FloatArray,
    high: FloatArray,
) -> FloatArray:
    """qd slowed so that, one period on, every (capsule, sphere) pair inside its zone at the start
    or the end of the step keeps the velocity damper's bound in discrete time: the first of
    s qd, s = 1, 1/2, ..., 1/16, 0, each clipped to the joints' box [low, high] (`joint_box`: an
    arm with acceleration limits cannot stop at once, so s = 0 is the nearest to rest it can
    do), that keeps it. Shape (n,), rad/s or length/s. If none does: the full step where only
    moving spheres make it fall short (slowing down does not keep a sphere that comes at the arm
    off; it only holds the arm in its way: measured, 10 collisions fewer in 100 Panda scenarios of
    spheres crossing the elbow); else, of the trials that keep every static sphere out of the
    inner tenth of the damper's margin (d_s), the one with the largest least slack; if none does,
    the one that keeps the static spheres furthest. A static sphere's bound may give a little
    for a moving one's, never its contact (tests/data/panda-cluttered-0049.yaml).

    The damper bounds each pair's closing speed at the start of the step (first order). Over a
    long period the links' rotation closes a distance at second order as well (a link turning
    by 0.17 rad in one 0.2 s step was seen closing 0.02 on a sphere its first-order rate left
    alone), and a fast step can carry a link from outside a zone to contact. So the state one
    period ahead is evaluated: with h = d - d_s (d_s as in the pairs' dampers) and
    gamma = v0 period / (d_m - d_s), the pair must end the period with h >= (1 - gamma) h (the
    discrete form of the same damper; inside d_s: no closer), each sphere where it will be then,
    give or take `DISCRETE_GIVE` of the band below d_s (a first-order slide along a sphere at d_s
    closes on it by microns at second order; the static floor d_hard keeps no give).
    Pairs outside their zone at both ends are left alone (a far sphere coming fast is not a
    reason to stop the arm). Without acceleration limits only a moving sphere can leave no factor
    admissible (standing still keeps every static pair's bound).

    Args:
        starts, ends: the capsules' world end points at q, each shape (k, 3).
        distances: centre-to-capsule distances at q, shape (k, s).

    The bound is checked at the middle of the trial step as well as at its end (with half the
    allowed decay): a fast turn can carry a link through a sphere and out within one period
    (seen: a link at clearance 0.034 turned at 3 rad/s for 0.2 s, through a static circle,
    clear again at the step's end).

    A pair is evaluated at a point of a trial step only if it could be in its zone there: no point
    of a rigidly moved segment moves further than its farther end point, so a pair whose start
    distance exceeds d_m by more than that and the sphere's own displacement is skipped.
    """
    n_spheres = spheres.centers.shape[0]
    if params.period <= 0.0 or n_spheres == 0:
        return qd
    frames = _trial_frames(chain, q.shape[0])
    sphere_moves = _sphere_moves(spheres, params.period)
    step = np.empty(q.shape[0])  # the trial's step, and in the end the one returned
    static_short = False  # whether the full step falls short on a static sphere
    kept_scale, kept_slack = 1.0, -np.inf  # the best trial that keeps static spheres off d_hard
    best_scale, best_static = 1.0, -np.inf  # the trial that keeps them furthest off it
    scale = 1.0
    for trial in range(6):
        if trial == 5:
            scale = 0.0
        _clip_scaled(qd, scale, low, high, step)
        slack, static_slack, short_on_static = _trial_slack(
            chain, q, step, spheres, params, starts, ends, distances, sphere_moves, frames
        )
        if trial == 0:
            static_short = short_on_static
        if slack >= 0.0:
            return step
        if static_slack >= 0.0 and slack > kept_slack:
            kept_scale, kept_slack = scale, slack
        if static_slack > best_static:
            best_scale, best_static = scale, static_slack
        scale *= 0.5
    scale = (kept_scale if kept_slack > -np.inf else best_scale) if static_short else 1.0
    _clip_scaled(qd, scale, low, high, step)
    return step


@njit(cache=True)
def _sphere_moves(spheres: SphereArrays, period: float) -> FloatArray:
    """How far each sphere moves in one ``period`` (s), shape (s,), in the length unit."""
    moves = np.empty(spheres.centers.shape[0])
    for j in range(moves.shape[0]):
        moves[j] = period * np.sqrt(_dot(spheres.velocities[j], spheres.velocities[j]))
    return moves


@njit(cache=True)
def _clip_scaled(
    qd: FloatArray, scale: float, low: FloatArray, high: FloatArray, out: FloatArray
) -> None:
    """out = min(max(scale qd, low), high), elementwise (shape (n,), NaN kept as np.maximum
    keeps it); scale 1 gives qd itself clipped."""
    for i in range(qd.shape[0]):
        out[i] = np.minimum(np.maximum(scale * qd[i], low[i]), high[i])


class TrialFrames(NamedTuple):
    """Scratch for the one-period check's kinematics at a trial configuration
    (`_trial_slack`), allocated once per check (`_trial_frames`): n joints, k capsules.

    Fields:
        q: shape (n,); rotations: (n + 1, 3, 3); origins: (n + 1, 3); axes: (n, 3) (as
        `joint_poses`'); starts, ends: (k, 3) (as `body_segments`'); center: (3,), a sphere's
        centre at the trial's instant.
    """

    q: FloatArray
    rotations: FloatArray
    origins: FloatArray
    axes: FloatArray
    starts: FloatArray
    ends: FloatArray
    center: FloatArray


@njit(cache=True)
def _trial_frames(chain: ChainArrays, n: int) -> TrialFrames:
    """Uninitialised `TrialFrames` for a chain of n joints, views of one allocation."""
    k = chain.body_links.shape[0]
    buffer = np.empty(n + 9 * (n + 1) + 3 * (n + 1) + 3 * n + 6 * k + 3)
    rotations_at = n
    origins_at = rotations_at + 9 * (n + 1)
    axes_at = origins_at + 3 * (n + 1)
    starts_at = axes_at + 3 * n
    ends_at = starts_at + 3 * k
    center_at = ends_at + 3 * k
    return TrialFrames(
        buffer[:rotations_at],
        buffer[rotations_at:origins_at].reshape((n + 1, 3, 3)),
        buffer[origins_at:axes_at].reshape((n + 1, 3)),
        buffer[axes_at:starts_at].reshape((n, 3)),
        buffer[starts_at:ends_at].reshape((k, 3)),
        buffer[ends_at:center_at].reshape((k, 3)),
        buffer[center_at:],
    )


@njit(cache=True)
def _pair_band(
    chain: ChainArrays, spheres: SphereArrays, params: LawParams, b: int, j: int, d: float
) -> tuple[float, float, float, float, float]:
    """Capsule b's and sphere j's distances for the one-period check (`_damped_step`), from
    their distance d at q: the damper's stopping distance d_s (`DAMPER_MARGIN` outside
    contact), a static sphere's floor d_hard (`STATIC_FLOOR`), how far short of the discrete
    damper a step may end (`DISCRETE_GIVE` (d_s - d_hard)), h = d - d_s at the start of the step
    and the share gamma of h the damper lets go in one period, v0 period / (d_m - d_s), <= 1."""
    d_safe = spheres.safety_radii[j] + chain.body_radii[b]
    contact = spheres.radii[j] + chain.body_radii[b]
    d_stop = damper_stop(contact, d_safe)
    d_hard = contact + STATIC_FLOOR * DAMPER_MARGIN * (d_safe - contact)
    give = DISCRETE_GIVE * (d_stop - d_hard)
    band = d_safe - d_stop
    gamma = min(1.0, params.escape_speed * params.period / band)
    return d_stop, d_hard, give, d - d_stop, gamma


@njit(cache=True)
def _distance(a: FloatArray, b: FloatArray) -> float:
    """|a - b| for equal-length vectors (a loop: no temporary array)."""
    total = 0.0
    for i in range(a.shape[0]):
        diff = a[i] - b[i]
        total += diff * diff
    return np.sqrt(total)


@njit(cache=True)
def _trial_slack(
    chain: ChainArrays,
    q: FloatArray,
    step: FloatArray,
    spheres: SphereArrays,
    params: LawParams,
    starts: FloatArray,
    ends: FloatArray,
    distances: FloatArray,
    sphere_moves: FloatArray,
    frames: TrialFrames,
) -> tuple[float, float, bool]:
    """How a trial joint velocity ``step`` (n,) keeps the discrete damper over one period
    (`_damped_step`), at the middle and the end of the step: the least slack over the pairs
    that could be in their zone (>= 0: every bound kept), the least distance of a static
    sphere's pair above its floor ``d_hard``, and whether a static sphere's bound falls short.
    ``starts``, ``ends`` (k, 3) and ``distances`` (k, s) are the capsules at q,
    ``sphere_moves`` (s,) how far each sphere moves in one period; ``frames`` is scratch."""
    n_spheres = spheres.centers.shape[0]
    n_bodies = chain.body_links.shape[0]
    center = frames.center
    slack = np.inf
    static_slack = np.inf
    static_short = False
    for part in (0.5, 1.0):  # the middle of the step as well: a fast turn can pass through
        for i in range(q.shape[0]):
            frames.q[i] = q[i] + (part * params.period) * step[i]
        joint_poses_into(chain, frames.q, frames.rotations, frames.origins, frames.axes)
        body_segments_into(chain, frames.rotations, frames.origins, frames.starts, frames.ends)
        for b in range(n_bodies):
            start, end = frames.starts[b], frames.ends[b]
            moved = max(_distance(start, starts[b]), _distance(end, ends[b]))
            for j in range(n_spheres):
                d_safe = spheres.safety_radii[j] + chain.body_radii[b]
                inside = distances[b, j] < d_safe
                reach_j = distances[b, j] - moved - part * sphere_moves[j]
                if not inside and reach_j >= d_safe:
                    continue  # cannot be in its zone at this point of the step
                for r in range(3):
                    center[r] = (
                        spheres.centers[j, r] + (part * params.period) * spheres.velocities[j, r]
                    )
                d = segment_distance(start, end, center)[1]
                if inside or d < d_safe:
                    d_stop, d_hard, give, h, gamma = _pair_band(
                        chain, spheres, params, b, j, distances[b, j]
                    )
                    allowed = (1.0 - part * gamma) * h if h > 0.0 else h
                    short = d - d_stop - allowed + give
                    slack = min(slack, short)
                    if sphere_moves[j] == 0.0:
                        static_slack = min(static_slack, d - d_hard)
                        if short < 0.0:
                            static_short = True
    return slack, static_slack, static_short


class PairsInZone(NamedTuple):
    """The capsule-sphere distances of one cycle (eq 1-2) and the pairs the law acts on
    (`_pairs_in_zone`): k capsules, s spheres, the first ``n_acting`` rows of the pair arrays.

    Fields:
        body, sphere: shape (k s,), int64: each acting pair's capsule and sphere.
        t, d: shape (k s,): its closest point's parameter on the capsule's segment, in [0, 1],
            and its distance to the sphere's zone centre (length).
        n_acting: how many pairs the law acts on (inside their zone, at the look-ahead centre;
            none where the method does not avoid, one with `CLOSEST_PAIR`).
        n_in_zone: pairs inside their zone at the true centres, whatever the method does.
        distances: shape (k, s), each capsule's segment to each true centre.
        zone_centers: shape (s, 3), the centres the zones are taken about (``lookahead`` ahead).
        link_clearance: shape (n,), per link the least d - r - r_capsule (inf if none).
        closest_sphere: shape (n,), int64, the sphere that sets it (-1 if none).
    """

    body: IntArray
    sphere: IntArray
    t: FloatArray
    d: FloatArray
    n_acting: int
    n_in_zone: int
    distances: FloatArray
    zone_centers: FloatArray
    link_clearance: FloatArray
    closest_sphere: IntArray


@njit(cache=True)
def _pairs_in_zone(
    chain: ChainArrays,
    starts: FloatArray,
    ends: FloatArray,
    spheres: SphereArrays,
    params: LawParams,
) -> PairsInZone:
    """Distances of every capsule (segments ``starts``/``ends``, shape (k, 3)) to every sphere
    (eq 1-2), the links' clearances, and the pairs in a safety zone (`PairsInZone`)."""
    n = chain.joint_types.shape[0]
    n_spheres = spheres.centers.shape[0]
    n_bodies = chain.body_links.shape[0]
    link_clearance = np.full(n, np.inf)
    closest_sphere = np.full(n, -1, dtype=np.int64)
    pairs = n_bodies * n_spheres
    pair_body = np.empty(pairs, dtype=np.int64)
    pair_sphere = np.empty(pairs, dtype=np.int64)
    pair_t = np.empty(pairs)
    pair_d = np.empty(pairs)
    n_active = 0
    n_in_zone = 0
    distances = np.empty((n_bodies, n_spheres))
    zone_centers = spheres.centers + params.lookahead * spheres.velocities
    for b in range(n_bodies):
        link = chain.body_links[b]
        radius = chain.body_radii[b]
        for j in range(n_spheres):
            t, d = segment_distance(starts[b], ends[b], spheres.centers[j])
            distances[b, j] = d
            if d < spheres.safety_radii[j] + radius:
                n_in_zone += 1
            clearance = d - spheres.radii[j] - radius
            if clearance < link_clearance[link]:
                link_clearance[link] = clearance
                closest_sphere[link] = j
            if params.lookahead > 0.0:
                t, d = segment_distance(starts[b], ends[b], zone_centers[j])
            if 0.0 < d < spheres.safety_radii[j] + radius:
                pair_body[n_active] = b
                pair_sphere[n_active] = j
                pair_t[n_active] = t
                pair_d[n_active] = d
                n_active += 1
    if not params.avoid:
        n_active = 0
    elif params.pair_weighting == CLOSEST_PAIR and n_active > 1:
        best, least = 0, np.inf
        for k in range(n_active):
            clearance = pair_d[k] - spheres.radii[pair_sphere[k]] - chain.body_radii[pair_body[k]]
            if clearance < least:
                best, least = k, clearance
        pair_body[0], pair_sphere[0] = pair_body[best], pair_sphere[best]
        pair_t[0], pair_d[0] = pair_t[best], pair_d[best]
        n_active = 1
    return PairsInZone(
        pair_body,
        pair_sphere,
        pair_t,
        pair_d,
        n_active,
        n_in_zone,
        distances,
        zone_centers,
        link_clearance,
        closest_sphere,
    )


@njit(cache=True)
def _pair_rows(
    chain: ChainArrays,
    origins: FloatArray,
    axes: FloatArray,
    starts: FloatArray,
    ends: FloatArray,
    spheres: SphereArrays,
    params: LawParams,
    pairs: PairsInZone,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Each acting pair's J_d (eq 12, the distance's gradient in the law's metric u), its
    velocity damper's floor on J_d u and its escape target alpha v0 (eq 13-14, plus the sphere's
    approach speed with feed-forward): shapes (p, n), (p,), (p,), p = ``pairs.n_acting``."""
    n = chain.joint_types.shape[0]
    scales = params.joint_scales
    count = pairs.n_acting
    gradients = np.zeros((count, n))
    floors = np.zeros(count)
    targets = np.zeros(count)
    point = np.empty((2, 3))  # the pair's closest point x0 and its normal n0
    x0, n0 = point[0], point[1]
    for k in range(count):
        b = pairs.body[k]
        j = pairs.sphere[k]
        for r in range(3):
            x0[r] = starts[b, r] + pairs.t[k] * (ends[b, r] - starts[b, r])
            n0[r] = (x0[r] - pairs.zone_centers[j, r]) / pairs.d[k]
        link = chain.body_links[b]
        distance_gradient(chain.joint_types, origins, axes, link, x0, n0, gradients[k])
        for i in range(n):
            gradients[k, i] *= scales[i]
        d_safe = spheres.safety_radii[j] + chain.body_radii[b]
        contact = spheres.radii[j] + chain.body_radii[b]
        approach = _dot(n0, spheres.velocities[j])  # > 0: the sphere closes in
        floors[k] = approach + damper_floor(pairs.d[k], contact, d_safe, params.escape_speed)
        targets[k] = escape_gain(pairs.d[k], d_safe) * params.escape_speed
        if params.feedforward:
            targets[k] += max(0.0, approach)
    return gradients, floors, targets


@njit(cache=True)
def _blend(
    chain: ChainArrays,
    spheres: SphereArrays,
    params: LawParams,
    pairs: PairsInZone,
    gradients: FloatArray,
    u_path: FloatArray,
) -> tuple[FloatArray, float]:
    """Each acting pair's weight (eq 19) times its priority (eq 17), shape (p,), and the blend
    Lambda (their sum; with the directional blend each counts in proportion to the rate, up to
    v0, at which the path's joint velocity ``u_path`` (n,) alone would close the pair)."""
    count = pairs.n_acting
    depth_sum = 0.0
    for k in range(count):
        depth_sum += (
            spheres.safety_radii[pairs.sphere[k]] + chain.body_radii[pairs.body[k]] - pairs.d[k]
        )
    weighted_priority = np.zeros(count)
    total_priority = 0.0
    for k in range(count):
        radius = chain.body_radii[pairs.body[k]]
        d_safe = spheres.safety_radii[pairs.sphere[k]] + radius
        d_full = full_priority_radius(spheres, pairs.sphere[k], params) + radius
        weight = (d_safe - pairs.d[k]) / depth_sum
        weighted_priority[k] = weight * priority(pairs.d[k], d_full, d_safe)
        if params.directional_blend:
            closing = -_dot(gradients[k], u_path) / params.escape_speed
            total_priority += weighted_priority[k] * min(1.0, max(0.0, closing))
        else:
            total_priority += weighted_priority[k]
    return weighted_priority, total_priority


@njit(cache=True)
def _add_deviations(
    P: FloatArray,
    params: LawParams,
    gradients: FloatArray,
    targets: FloatArray,
    weighted_priority: FloatArray,
    qd_ref: FloatArray,
    qd: FloatArray,
) -> None:
    """Add every acting pair's additional deviation velocity (eq 20) to ``qd`` (n,) in place:
    w lambda (J_d N)^+ (target - J_d qd_ref), a^+ damped (`RELATIVE_DAMPING`); or the clearance
    gradient's projection with `GRADIENT`. Shapes: P (n, n), gradients (p, n), the rest (p,)."""
    n = qd.shape[0]
    gain = params.nullspace_gain if params.literal_gain else 1.0
    row = np.zeros(n)
    for k in range(gradients.shape[0]):
        _project_row(gradients[k], P, gain, row)
        eps = params.eps_a
        if eps > 0.0:
            eps = max(eps, RELATIVE_DAMPING * np.sqrt(_dot(gradients[k], gradients[k])))
        norm_sq = _dot(row, row) + eps * eps
        if params.pair_weighting == GRADIENT:
            _add_scaled(qd, params.gradient_gain * targets[k], row)
        elif weighted_priority[k] > 0.0 and norm_sq > 0.0:
            residual = targets[k] - _dot(gradients[k], qd_ref)
            _add_scaled(qd, weighted_priority[k] * residual / norm_sq, row)


@njit(cache=True)
def _add_secondary(
    chain: ChainArrays,
    q: FloatArray,
    J: FloatArray,
    P: FloatArray,
    params: LawParams,
    bias: FloatArray,
    qd: FloatArray,
) -> tuple[IntArray, FloatArray, FloatArray]:
    """Add the null-space motions to ``qd`` (n,, in the law's metric) in place: the secondary
    velocity ``bias`` (n,), the gradient projection's criteria (`add_criteria`) and the push off
    the joints near a position limit (`_limit_rows`). Returns those joints, shape (c,), and
    their limit dampers' gradients (c, n) and floors (c,), for the safety filter."""
    n = q.shape[0]
    scales = params.joint_scales
    for i in range(n):
        if bias[i] != 0.0:
            for r in range(n):
                qd[r] += P[r, i] * (bias[i] / scales[i])
    if params.manipulability_gain > 0.0 or params.centering_gain > 0.0:
        add_criteria(
            chain,
            q,
            J,
            P,
            scales,
            params.manipulability_gain,
            params.centering_gain,
            params.sigma0,
            qd,
        )
    limited, limit_rows, limit_gradients, limit_targets, limit_floors = _limit_rows(
        chain, q, P, params, scales
    )
    for k in range(limit_rows.shape[0]):
        damping = LIMIT_PUSH_DAMPING * LIMIT_PUSH_DAMPING * scales[limited[k]] ** 2
        coefficient = limit_targets[k] / (_dot(limit_rows[k], limit_rows[k]) + damping)
        _add_scaled(qd, coefficient, limit_rows[k])
    return limited, limit_gradients, limit_floors


@njit(cache=True)
def _safeguards(
    chain: ChainArrays,
    q: FloatArray,
    qd: FloatArray,
    J: FloatArray,
    spheres: SphereArrays,
    params: LawParams,
    law_state: FloatArray,
    starts: FloatArray,
    ends: FloatArray,
    distances: FloatArray,
    gradients: FloatArray,
    floors: FloatArray,
    self_dampers: tuple[FloatArray, FloatArray],
    limited: IntArray,
    limit_gradients: FloatArray,
    limit_floors: FloatArray,
) -> tuple[FloatArray, float, int, int]:
    """From the law's velocity ``qd`` (n,, in its metric) to the joint velocity commanded: the
    safety filter (every pair's, self pair's and limit's damper and the joint box solved together,
    `_filter`), back to joint units, the one-period check on the true kinematics
    (`_damped_step`, with the capsules' segments (k, 3) and their distances (k, s) to the
    spheres) and the speed and position limits' scaling (`limit_step`). Returns the velocity,
    the limits' scale, the joint and the kind of limit that set it last."""
    n = q.shape[0]
    scales = params.joint_scales
    limit_scale, limiting_joint, limit_kind = 1.0, -1, NO_LIMIT
    low, high, by_accel = joint_box(chain, q, params, law_state[PREVIOUS_VELOCITY:])
    if params.filter_sweeps > 0:
        qd, limiting_joint, limit_kind, limit_scale = _filter(
            chain,
            qd,
            J,
            params,
            scales,
            gradients,
            floors,
            self_dampers,
            limited,
            limit_gradients,
            limit_floors,
            low,
            high,
            by_accel,
        )
    for i in range(n):
        qd[i] *= scales[i]
    if params.discrete_damper:
        qd = _damped_step(chain, q, qd, spheres, params, starts, ends, distances, low, high)
    scale, joint, kind = limit_step(chain, q, qd, params.period)
    if scale < 1.0:
        qd *= scale
        limit_scale *= scale
        limiting_joint, limit_kind = joint, kind
    return qd, limit_scale, limiting_joint, limit_kind


# long: its docstring is the kernel's contract (9 arguments, 9 results); the body is the phases
@njit(cache=True)
def joint_velocity(
    chain: ChainArrays,
    q: FloatArray,
    xd_ee: FloatArray,
    spheres: SphereArrays,
    params: LawParams,
    law_state: FloatArray,
    bias: FloatArray,
    waypoint: FloatArray,
    self_dampers: tuple[FloatArray, FloatArray],
) -> tuple[FloatArray, FloatArray, IntArray, float, int, bool, float, int, int]:
    """Joint velocity for one control cycle.

    Args:
        chain: the chain's arrays (n joints, k collision capsules, task dimension m).
        q: joint positions, shape (n,).
        xd_ee: commanded tip velocity on the path, shape (m,) (length/s; rad/s for orientation
            rows).
        spheres: the obstacles at this instant.
        params: the method's configuration.
        law_state: state kept between calls, shape (4 + n,), from `initial_law_state`: the
            axis the tip circulates about round the zones it is in (see `_slide`), whether it is
            going round (`_deviate_tip`), and the last cycle's joint velocity (the acceleration
            limits' reference); updated in place.
        bias: a secondary joint velocity, shape (n,) (zeros for none): its part in the null
            space (in the law's metric) is added before the safety filter, so it moves the
            arm without moving the tip and never against a damper or limit (the planner's
            recovery from a stall, `sidestep.planning.recovery`).
        waypoint: the waypoint the tip is going to, shape (3,) (NaN if none): no safety zone
            holds the tip off it (`_deviate_tip`).
        self_dampers: the self-collision pairs inside their zones as velocity dampers for the
            safety filter (`sidestep.control.self_avoidance`): each pair's gap gradient in joint
            units, shape (r, n) (length per rad or per length), and its damper's floor on the
            gap's rate, shape (r,) (length/s; `damper_floor`); `no_self_dampers` for none.
            Soft rows like the obstacle pairs'; used only where the method avoids
            (``params.avoid``) and filters (``params.filter_sweeps`` > 0).

    Returns:
        qd: joint velocity, shape (n,) (rad/s or length/s).
        link_clearance: per link, min over its capsules and the spheres of d - r - r_capsule,
            shape (n,) (inf if none).
        closest_sphere: per link, index of that sphere, shape (n,) (-1 if none).
        total_priority: Lambda = sum w lambda over active pairs, in [0, 1].
        n_in_zone: number of (capsule, sphere) pairs inside their safety zone (whether or not
            the method avoids them).
        tip_in_zone: the tip is inside a safety zone (and deviation is on).
        limit_scale: the factor the motion was slowed by for the joint limits (1: not slowed):
            the primary motion's share kept where a joint's limit band slowed the path, times the
            scale of the whole velocity where it would pass a speed or position limit.
        limiting_joint: the joint whose limit set it last (-1 if none).
        limit_kind: `NO_LIMIT`, `POSITION_LIMIT`, `VELOCITY_LIMIT` or `ACCELERATION_LIMIT`.
    """
    n = q.shape[0]
    rotations, origins, axes = joint_poses(chain, q)
    starts, ends = body_segments(chain, rotations, origins)
    scales = params.joint_scales
    J = scaled_tip_jacobian(chain, origins, axes, scales)
    J_pinv, P = pinv_and_projector(J, params.sigma0, params.eps_j)
    pairs = _pairs_in_zone(chain, starts, ends, spheres, params)
    gradients, floors, targets = _pair_rows(
        chain, origins, axes, starts, ends, spheres, params, pairs
    )
    u_path = _matvec(J_pinv, xd_ee)
    weighted_priority, total_priority = _blend(chain, spheres, params, pairs, gradients, u_path)

    # Primary task, slowed by (1 - Lambda), plus the tip's deviation.
    xd_cmd = (1.0 - total_priority) * xd_ee if params.blend_primary else xd_ee.copy()
    tip_in_zone = False
    if params.avoid and params.ee_deviation:
        tip_in_zone = _deviate_tip(
            chain, origins[n], J, xd_cmd, pairs.zone_centers, spheres, params, law_state, waypoint
        )
    qd_primary = _matvec(J_pinv, xd_cmd)
    if params.sigma0 > 0.0:
        add_unfolding(chain, q, J, P, xd_cmd, scales, qd_primary)
    qd_ref = qd_primary if params.compensate_actual else u_path
    qd = qd_primary.copy()
    _add_deviations(P, params, gradients, targets, weighted_priority, qd_ref, qd)

    limited, limit_gradients, limit_floors = _add_secondary(chain, q, J, P, params, bias, qd)
    qd, limit_scale, limiting_joint, limit_kind = _safeguards(
        chain,
        q,
        qd,
        J,
        spheres,
        params,
        law_state,
        starts,
        ends,
        pairs.distances,
        gradients,
        floors,
        self_dampers,
        limited,
        limit_gradients,
        limit_floors,
    )
    law_state[PREVIOUS_VELOCITY:] = qd
    return (
        qd,
        pairs.link_clearance,
        pairs.closest_sphere,
        total_priority,
        pairs.n_in_zone,
        tip_in_zone,
        limit_scale,
        limiting_joint,
        limit_kind,
    )


@njit(cache=True)
def joint_velocity_from_tuples(
    chain: tuple,  # type: ignore[type-arg]
    q: FloatArray,
    xd_ee: FloatArray,
    spheres: tuple,  # type: ignore[type-arg]
    params: tuple,  # type: ignore[type-arg]
    law_state: FloatArray,
    bias: FloatArray,
    waypoint: FloatArray,
    self_dampers: tuple[FloatArray, FloatArray],
) -> tuple[FloatArray, FloatArray, IntArray, float, int, bool, float, int, int]:
    """`joint_velocity` with its three named tuples passed as plain tuples (the same fields in
    the same order), for callers in Python: numba types plain tuples in its fast dispatch path
    and named ones in Python, which costs about 7 us per call with a chain's 13 arrays."""
    return joint_velocity(
        ChainArrays(*chain),
        q,
        xd_ee,
        SphereArrays(*spheres),
        LawParams(*params),
        law_state,
        bias,
        waypoint,
        self_dampers,
    )
