"""Which capsule pairs of a chain can collide with each other (docs/self-collision.md).

The arm's own capsules (`Chain.bodies`, and `Chain.base_bodies` fixed to the base) are checked
against each other in pairs, as MoveIt's setup assistant chooses them:

* never two capsules of one link (fixed joints are folded, so a link's capsules include those
  of the links fixed to it), nor of two links joined by a joint (adjacent indices; the base
  counts as link -1, joined to link 0);
* never a pair an SRDF's ``<disable_collisions link1= link2=>`` names (by URDF link,
  `sidestep.robots.srdf`);
* never a pair that does not come close over `SAMPLES` configurations drawn uniformly within the
  joint limits (a seeded generator, `SEED`, so the result is the same on every run): closer than
  `NEVER_CLOSE` safety margins in none of them; nor one in collision in at least `ALWAYS` of
  them (two capsules that overlap wherever the arm is, as fitted envelopes of neighbouring
  links can).

A joint without finite limits is drawn over one turn (revolute) or the chain's reach
(prismatic). The pairs are computed once per chain, margins and SRDF (`self_collision`).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from numba import njit

from sidestep.arrays import FloatArray, IntArray
from sidestep.frozen import KeepsArraysReadOnly
from sidestep.geometry.self_pairs import SelfFields, pair_gaps
from sidestep.robots.chain import PRISMATIC, Chain, ChainArrays

#: Configurations drawn to find the pairs that never come close (MoveIt's default density).
SAMPLES = 10_000

#: The generator's seed for those draws.
SEED = 0

#: A pair stays checked if it comes closer than this many safety margins in some draw: the
#: proxies' reach (`sidestep.geometry.proxies.REACH`), where the law starts seeing a pair.
NEVER_CLOSE = 2.0

#: A pair in collision in at least this share of the draws is always in collision: not checked.
ALWAYS = 0.95

#: Default self-collision safety margin (from surface to surface), as a share of the chain's
#: reach (`Chain.reach`): 0.026 m on the Panda.
SAFETY_SHARE = 0.02

#: Default full-priority margin, as a share of the reach (0.0066 m on the Panda).
FULL_PRIORITY_SHARE = 0.005


@dataclass(frozen=True, eq=False)
class SelfCollision(KeepsArraysReadOnly):
    """The capsule pairs of a chain that are checked against each other, and their zones.

    Capsule index ``b < k`` is ``chain.collision``'s b-th capsule; ``k + j`` is
    ``chain.base_bodies``' j-th (fixed in the world frame).

    Attributes:
        pairs: shape (P, 2), int64, the checked pairs (lower index first).
        names: per capsule, its label in messages: the URDF link, or ``link i`` (1-based).
        links: shape (k + B,), int64, the link carrying each capsule (-1: the base).
        base_starts, base_ends: shape (B, 3), the base capsules' world segments; base_radii: (B,).
        safety_margin, full_priority_margin: the pairs' zones, from surface to surface (length).
        size: the arm's size (`Chain.reach`), the escape rows' damping scale
            (`sidestep.control.self_avoidance`).
        candidates: how many pairs were left after the adjacency and SRDF rules.
        samples: how many configurations decided the rest (`SAMPLES`).
    """

    pairs: IntArray
    names: tuple[str, ...]
    links: IntArray
    base_starts: FloatArray
    base_ends: FloatArray
    base_radii: FloatArray
    safety_margin: float
    full_priority_margin: float
    size: float
    candidates: int
    samples: int

    @property
    def fields(self) -> SelfFields:
        """The form the kernels take: pairs, base starts, ends and radii, the two margins, the
        size."""
        return (
            self.pairs,
            self.base_starts,
            self.base_ends,
            self.base_radii,
            self.safety_margin,
            self.full_priority_margin,
            self.size,
        )

    def pair_label(self, pair: int) -> str:
        """``"A and B"``: the two capsules of pair ``pair``, by link."""
        a, b = self.pairs[pair]
        return f"{self.names[a]} and {self.names[b]}"


def no_self_fields() -> SelfFields:
    """`SelfCollision.fields` with no pairs (self-collision off), read-only as a
    `SelfCollision`'s arrays are (numba would compile the loop again for writable ones)."""
    arrays = (
        np.empty((0, 2), dtype=np.int64),
        np.empty((0, 3)),
        np.empty((0, 3)),
        np.empty(0),
    )
    for array in arrays:
        array.setflags(write=False)
    return (*arrays, 1.0, 0.5, 1.0)


@njit(cache=True)
def _sampled(
    chain: ChainArrays, draws: FloatArray, fields: SelfFields
) -> tuple[FloatArray, IntArray]:
    """Over the configurations ``draws`` (shape (N, n)): each pair of ``fields`` (as
    `SelfCollision.fields`) its least clearance, shape (P,), and in how many draws it
    collides, (P,)."""
    pairs = fields[0]
    least = np.full(pairs.shape[0], np.inf)
    hits = np.zeros(pairs.shape[0], dtype=np.int64)
    for i in range(draws.shape[0]):
        clearance = pair_gaps(chain, draws[i], fields)
        for k in range(pairs.shape[0]):
            least[k] = min(least[k], clearance[k])
            if clearance[k] < 0.0:
                hits[k] += 1
    return least, hits


def sampling_box(chain: Chain) -> tuple[FloatArray, FloatArray]:
    """The box the configurations are drawn from: the joint limits, one turn about 0 for a
    revolute joint without them, +- the reach for a prismatic one; each shape (n,)."""
    span = np.where(chain.joint_types == PRISMATIC, chain.reach, np.pi)
    lower = np.where(np.isfinite(chain.lower), chain.lower, -span)
    upper = np.where(np.isfinite(chain.upper), chain.upper, span)
    return lower, upper


def candidate_pairs(
    links: IntArray, names: tuple[str, ...], disabled: set[frozenset[str]]
) -> IntArray:
    """The pairs (a < b) of capsules on links neither equal nor adjacent, and not named
    together in ``disabled`` (pairs of URDF link names), shape (P, 2)."""
    out = [
        (a, b)
        for a in range(len(links))
        for b in range(a + 1, len(links))
        if abs(int(links[a]) - int(links[b])) > 1
        and frozenset((names[a], names[b])) not in disabled
    ]
    return np.array(out, dtype=np.int64).reshape(-1, 2)


def _names(chain: Chain, links: IntArray) -> tuple[str, ...]:
    if chain.body_names:
        return chain.body_names
    return tuple("base" if link < 0 else f"link {link + 1}" for link in links)


#: Per chain (dropped with it): its `SelfCollision` per margins and SRDF pairs.
_CACHE: weakref.WeakKeyDictionary[Chain, dict[tuple[object, ...], SelfCollision]] = (
    weakref.WeakKeyDictionary()
)


def self_collision(
    chain: Chain,
    safety_margin: float | None = None,
    full_priority_margin: float | None = None,
    disabled: tuple[tuple[str, str], ...] = (),
) -> SelfCollision:
    """The chain's checked self-collision pairs (see the module docstring), computed once per
    chain and arguments.

    Args:
        chain: the robot.
        safety_margin, full_priority_margin: the pairs' zones from surface to surface (length
            unit); None: `SAFETY_SHARE`, `FULL_PRIORITY_SHARE` of the reach.
        disabled: pairs of URDF link names never checked (an SRDF's ``disable_collisions``).
    """
    safety = SAFETY_SHARE * chain.reach if safety_margin is None else float(safety_margin)
    full = (
        FULL_PRIORITY_SHARE * chain.reach
        if full_priority_margin is None
        else float(full_priority_margin)
    )
    if not 0.0 <= full < safety:
        raise ValueError("self-collision margins need 0 <= full_priority_margin < safety_margin")
    key = (safety, full, tuple(sorted(tuple(sorted(pair)) for pair in disabled)))
    cached = _CACHE.setdefault(chain, {})
    if key not in cached:
        cached[key] = _compute(chain, safety, full, {frozenset(pair) for pair in disabled})
    return cached[key]


def _compute(
    chain: Chain, safety: float, full: float, disabled: set[frozenset[str]]
) -> SelfCollision:
    base = chain.base_bodies
    bodies = chain.collision
    base_starts = np.empty((0, 3)) if base is None else np.asarray(base.starts, float)
    base_ends = np.empty((0, 3)) if base is None else np.asarray(base.ends, float)
    base_radii = np.empty(0) if base is None else np.asarray(base.radii, float)
    links = np.concatenate([bodies.links, np.full(len(base_radii), -1, dtype=np.int64)])
    names = _names(chain, links)
    candidates = candidate_pairs(links, names, disabled)
    lower, upper = sampling_box(chain)
    draws = np.random.default_rng(SEED).uniform(lower, upper, size=(SAMPLES, chain.n_joints))
    fields = (
        candidates,
        np.ascontiguousarray(base_starts),
        np.ascontiguousarray(base_ends),
        np.ascontiguousarray(base_radii),
        safety,
        full,
        chain.reach,
    )
    least, hits = _sampled(chain.arrays(), np.ascontiguousarray(draws), fields)
    keep = (least < NEVER_CLOSE * safety) & (hits < ALWAYS * SAMPLES)
    pairs = np.ascontiguousarray(candidates[keep])
    for array in (pairs, links, base_starts, base_ends, base_radii):
        array.setflags(write=False)
    return SelfCollision(
        pairs,
        names,
        links,
        base_starts,
        base_ends,
        base_radii,
        safety,
        full,
        chain.reach,
        len(candidates),
        SAMPLES,
    )
