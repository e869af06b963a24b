"""The joint speed and acceleration limits a trajectory is timed within.

The chain's own limits come first; a joint without one takes the value given on the command line
(``--max-velocity`` / ``--max-acceleration``): one number per joint, or one number for every
joint that lacks a limit when those joints are all of one kind (all revolute, rad/s, or all
prismatic, length/s), so a rail in mm/s never silently gets a value meant in rad/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sidestep.errors import ScenarioError
from sidestep.robots.chain import PRISMATIC, Chain, FloatArray


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Per-joint limits, each shape (n,), finite and > 0.

    Attributes:
        velocity: rad/s (revolute) or length/s (prismatic).
        acceleration: rad/s² or length/s².
        sources: per joint, where its two limits came from (the chain, a flag, the actuator).
    """

    velocity: FloatArray
    acceleration: FloatArray
    sources: tuple[str, ...]


def parse_values(text: str, option: str) -> FloatArray:
    """Comma-separated positive numbers, shape (k,).

    Raises:
        ScenarioError: a value that is not a finite number > 0 (named by ``option``).
    """
    try:
        values = np.array([float(item) for item in text.split(",")])
    except ValueError:
        raise ScenarioError(
            "<command line>", option, f"{text!r} is not a list of numbers"
        ) from None
    if not np.all(np.isfinite(values) & (values > 0)):
        raise ScenarioError("<command line>", option, f"{text!r}: every value must be > 0")
    return values


def _filled(
    chain: Chain, own: FloatArray, given: FloatArray | None, option: str
) -> tuple[FloatArray, list[bool]]:
    """``own`` with its infinite entries taken from ``given``; which entries were taken."""
    n = chain.n_joints
    missing = ~np.isfinite(own)
    out = np.array(own, dtype=float)
    if given is not None and len(given) == n:
        out[missing] = given[missing]
    elif given is not None and len(given) == 1:
        kinds = {int(k) for k in chain.joint_types[missing]}
        if len(kinds) > 1:
            raise ScenarioError(
                "<command line>",
                option,
                "one value for revolute and prismatic joints mixes units: give one per joint ("
                + ", ".join(chain.joint_names)
                + ")",
            )
        out[missing] = given[0]
    elif given is not None:
        raise ScenarioError("<command line>", option, f"needs 1 or {n} values, got {len(given)}")
    still = [name for name, value in zip(chain.joint_names, out, strict=True) if np.isinf(value)]
    if still:
        units = ["length/s" if t == PRISMATIC else "rad/s" for t in chain.joint_types]
        raise ScenarioError(
            "<command line>",
            option,
            f"the robot {chain.name!r} has no such limit for {', '.join(still)}: give one "
            f"(units per joint: {', '.join(units)}{'²' if 'accel' in option else ''})",
        )
    return out, list(missing & (given is not None))


def resolve_limits(
    chain: Chain,
    velocity: FloatArray | None = None,
    acceleration: FloatArray | None = None,
    velocity_cap: FloatArray | None = None,
) -> JointLimits:
    """The chain's limits, its missing ones filled from ``velocity`` / ``acceleration``.

    Args:
        velocity, acceleration: shape (n,) or (1,) (see the module), or None.
        velocity_cap: shape (n,), the fastest the actuators can move each joint (a servo's
            rated speed through its gearing), or None; every joint's speed limit is at most
            this, and a joint without one takes it.

    Raises:
        ScenarioError: a joint still without a limit, or values of the wrong count or units.
    """
    own_v = np.asarray(chain.velocity_limits, float)
    capped = np.zeros(chain.n_joints, bool)
    if velocity_cap is not None:
        capped = np.asarray(velocity_cap) < own_v
        own_v = np.minimum(own_v, velocity_cap)
    v, v_given = _filled(chain, own_v, velocity, "--max-velocity")
    a, a_given = _filled(chain, chain.acceleration_limits, acceleration, "--max-acceleration")
    sources = tuple(
        f"velocity: {'flag' if vg else 'actuator' if cap else 'chain'}, "
        f"acceleration: {'flag' if ag else 'chain'}"
        for vg, cap, ag in zip(v_given, capped, a_given, strict=True)
    )
    return JointLimits(v, a, sources)
