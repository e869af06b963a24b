"""The joint speed and acceleration limits a trajectory is timed within.

The chain's own limits come first; a joint without one takes the value given on the command line
(``--max-velocity`` / ``--max-acceleration``): one number per joint, values by joint name or by
kind (``rail=100,revolute=5``), or one number for all joints when they are all of one kind (all
revolute, rad/s, or all prismatic, length/s), so a rail in mm/s never silently gets a value meant
in rad/s. There is no default: a joint left without a limit is an error that says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sidestep.arrays import FloatArray
from sidestep.errors import ScenarioError
from sidestep.robots.chain import Chain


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


#: Limits given on the command line: one value per joint (shape (n,)), one for every joint
#: (shape (1,)), or by joint name or kind (``{"rail": 100.0, "revolute": 5.0}``).
GivenLimits = FloatArray | dict[str, float]

KINDS = ("revolute", "prismatic")


def _number(text: str, option: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ScenarioError("<command line>", option, f"{text!r} is not a number") from None
    if not (np.isfinite(value) and value > 0):
        raise ScenarioError("<command line>", option, f"{text!r} must be a finite number > 0")
    return value


def parse_limits(text: str, option: str) -> GivenLimits:
    """``V`` or ``V,V,...`` (numbers) or ``NAME=V,...`` (joint names or ``revolute`` /
    ``prismatic``), every value a finite number > 0.

    Raises:
        ScenarioError: a value that is not, or a mix of the two forms (named by ``option``).
    """
    items = [item.strip() for item in text.split(",")]
    named = [item for item in items if "=" in item]
    if not named:
        return np.array([_number(item, option) for item in items])
    if len(named) != len(items):
        raise ScenarioError("<command line>", option, f"{text!r} mixes NAME=V and plain values")
    pairs = [item.split("=", 1) for item in items]
    return {key.strip(): _number(value, option) for key, value in pairs}


def _given_values(chain: Chain, given: GivenLimits, option: str) -> FloatArray:
    """``given`` as shape (n,) (nan where it says nothing)."""
    n = chain.n_joints
    if isinstance(given, dict):
        unknown = set(given) - set(chain.joint_names) - set(KINDS)
        if unknown:
            raise ScenarioError(
                "<command line>",
                option,
                f"{', '.join(sorted(unknown))}: not a joint ({', '.join(chain.joint_names)}) "
                "nor a kind (revolute, prismatic)",
            )
        kinds = [KINDS[int(k)] for k in chain.joint_types]
        return np.array(
            [
                given.get(name, given.get(kind, np.nan))
                for name, kind in zip(chain.joint_names, kinds, strict=True)
            ]
        )
    if len(given) == n:
        return np.asarray(given, float)
    if len(given) == 1:
        if len(set(chain.joint_types.tolist())) > 1:
            raise ScenarioError(
                "<command line>",
                option,
                "one value for revolute and prismatic joints mixes units: give "
                "revolute=V,prismatic=V, or one value per joint",
            )
        return np.full(n, float(given[0]))
    raise ScenarioError("<command line>", option, f"needs 1 or {n} values, got {len(given)}")


def _filled(
    chain: Chain, own: FloatArray, given: GivenLimits | None, option: str
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """``own`` with its infinite entries taken from ``given``; which entries were taken."""
    missing = ~np.isfinite(own)
    values = (
        np.full(chain.n_joints, np.nan) if given is None else _given_values(chain, given, option)
    )
    taken = missing & np.isfinite(values)
    out: FloatArray = np.where(taken, values, own)
    still = [name for name, value in zip(chain.joint_names, out, strict=True) if np.isinf(value)]
    if still:
        squared = "²" if "accel" in option else ""
        raise ScenarioError(
            "<command line>",
            option,
            f"the robot {chain.name!r} has no such limit for {', '.join(still)}: give one "
            f"(e.g. {option} revolute=V,prismatic=V; rad/s{squared}, length/s{squared})",
        )
    return out, taken


def resolve_limits(
    chain: Chain,
    velocity: GivenLimits | None = None,
    acceleration: GivenLimits | None = None,
    velocity_cap: FloatArray | None = None,
) -> JointLimits:
    """The chain's limits, its missing ones filled from ``velocity`` / ``acceleration``.

    Args:
        velocity, acceleration: see `GivenLimits` and the module; None: none given.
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
