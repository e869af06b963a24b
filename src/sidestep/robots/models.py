"""Built-in chains: the paper's planar arm and sliding (rail) manipulator, and real 7-axis arms."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from importlib import resources

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.robots.chain import PRISMATIC, REVOLUTE, Chain
from sidestep.robots.urdf import CollisionModel, Rail, load_urdf

#: Revolute link length of the paper's sliding manipulator, mm (METHOD.md section 7: inferred from
#: its initial configuration and position; the real lengths are not published).
SLIDING_LINK_LENGTH_MM = 65.1


def _translation(x: float, y: float = 0.0, z: float = 0.0) -> FloatArray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _check_lengths(link_lengths: Sequence[float]) -> list[float]:
    lengths = [float(v) for v in link_lengths]
    if not lengths:
        raise ValueError("link_lengths must not be empty")
    if any(not np.isfinite(v) or v <= 0 for v in lengths):
        raise ValueError("link_lengths must all be positive")
    return lengths


def planar(link_lengths: Sequence[float], link_radius: float = 0.0) -> Chain:
    """Planar arm: n revolute joints about +z, links along x in the x-y plane.

    Angles are relative (joint i is measured from link i - 1). Task: the tip's (x, y).

    Args:
        link_lengths: n positive lengths.
        link_radius: radius of every link's envelope, same unit as the lengths.
    """
    lengths = _check_lengths(link_lengths)
    n = len(lengths)
    offsets = [0.0, *lengths[:-1]]
    return Chain(
        name=f"planar-{n}R",
        joint_types=np.full(n, REVOLUTE),
        joint_axes=np.tile([0.0, 0.0, 1.0], (n, 1)),
        T_parent_joint=np.stack([_translation(x) for x in offsets]),
        T_last_tip=_translation(lengths[-1]),
        link_radii=np.full(n, float(link_radius)),
        task_rows=np.array([0, 1]),
        joint_names=tuple(f"joint{i + 1}" for i in range(n)),
    )


def sliding(
    link_lengths: Sequence[float] = (SLIDING_LINK_LENGTH_MM,) * 6, link_radius: float = 0.0
) -> Chain:
    """The paper's sliding manipulator: a prismatic rail along +x, then revolute joints about +y.

    q[0] is the rail position (length unit), q[1:] the revolute angles (rad, relative). At q = 0 the
    links lie along +x; the first revolute joint sits on the carriage, so the first link (the
    carriage, from the moved rail frame to the first revolute joint) has zero length. Task: the
    tip's (x, y, z).

    Args:
        link_lengths: lengths of the revolute links (default: six of 65.1 mm).
        link_radius: radius of every link's envelope, same unit as the lengths (mm by default).
    """
    lengths = _check_lengths(link_lengths)
    n = len(lengths) + 1
    offsets = [0.0, 0.0, *lengths[:-1]]
    return Chain(
        name=f"sliding-P{n - 1}R",
        joint_types=np.array([PRISMATIC] + [REVOLUTE] * (n - 1)),
        joint_axes=np.array([[1.0, 0.0, 0.0]] + [[0.0, 1.0, 0.0]] * (n - 1)),
        T_parent_joint=np.stack([_translation(x) for x in offsets]),
        T_last_tip=_translation(lengths[-1]),
        link_radii=np.full(n, float(link_radius)),
        task_rows=np.array([0, 1, 2]),
        joint_names=("rail", *(f"joint{i + 1}" for i in range(1, n))),
    )


BUILTIN_ARMS = {
    "panda": ("panda.urdf", "panda_link0", "panda_link8"),
    "iiwa14": ("iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee"),
}
"""The arms shipped as URDF files in ``sidestep/robots/data``, by name: (file, base link, tip
link), the tip being the flange. `builtin_arm` loads one; `panda` and `iiwa14` name them."""


#: Published joint acceleration limits of the built-in arms, rad/s², joint 1 first (a rail, when
#: there is one, gets inf: unknown). Panda: Franka Emika, "Robot and interface specifications"
#: (libfranka documentation, frankaemika.github.io/docs/control_parameters.html, "Limits for
#: Panda": q̈_max; libfranka's ``kMaxJointAcceleration``). KUKA publishes no joint acceleration
#: figure for the LBR iiwa 14 R820 (its data sheet gives speeds only), so it has none (inf).
BUILTIN_ACCELERATION_LIMITS: dict[str, tuple[float, ...] | None] = {
    "panda": (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0),
    "iiwa14": None,
}


def builtin_arm(
    name: str,
    rail: Rail | None = None,
    collision: CollisionModel = "urdf",
    link_radius: float = 0.06,
) -> Chain:
    """A built-in arm (`BUILTIN_ARMS`: ``"panda"``, ``"iiwa14"``), base to flange, in metres.

    Kinematics and limits are the manufacturers' published values (acceleration limits:
    `BUILTIN_ACCELERATION_LIMITS`); collision capsules are approximate envelopes of the links (see
    the URDF files' headers).

    Args:
        name: a key of `BUILTIN_ARMS`.
        rail: mount the base on a linear axis (a prismatic joint first in q).
        collision: ``"urdf"`` (the files' capsules) or ``"segments"`` (joint-to-joint segments of
            ``link_radius``, the paper's envelope).
        link_radius: radius of the default segments, m.
    """
    if name not in BUILTIN_ARMS:
        raise ValueError(f"unknown arm {name!r} (known: {', '.join(BUILTIN_ARMS)})")
    return _load_builtin(name, rail, collision, float(link_radius))


@functools.lru_cache(maxsize=32)
def _load_builtin(
    name: str, rail: Rail | None, collision: CollisionModel, link_radius: float
) -> Chain:
    """`builtin_arm`'s chain, parsed once per process and argument set: a `Chain` is frozen and
    its arrays read-only, so one can be shared (a bench of many Panda scenarios would parse the
    same URDF once per scenario)."""
    filename, base_link, tip_link = BUILTIN_ARMS[name]
    with resources.as_file(resources.files("sidestep.robots") / "data" / filename) as path:
        chain = load_urdf(path, base_link, tip_link, link_radius, collision, rail)
    published = BUILTIN_ACCELERATION_LIMITS[name]
    if published is None:
        return chain
    accel = np.array(published, dtype=float)
    if rail is not None:
        accel = np.concatenate([[np.inf], accel])
    return dataclasses.replace(chain, acceleration_limits=accel)


def panda(
    rail: Rail | None = None, collision: CollisionModel = "urdf", link_radius: float = 0.06
) -> Chain:
    """Franka Emika Panda, base (``panda_link0``) to flange (``panda_link8``), 7 joints, metres;
    ``link_radius`` (m) is the radius of the joint-to-joint segments with
    ``collision="segments"``; see `builtin_arm`."""
    return builtin_arm("panda", rail, collision, link_radius)


def iiwa14(
    rail: Rail | None = None, collision: CollisionModel = "urdf", link_radius: float = 0.06
) -> Chain:
    """KUKA LBR iiwa 14 R820, base (``iiwa_link_0``) to flange (``iiwa_link_ee``), 7 joints,
    metres; ``link_radius`` (m) as for `panda`; see `builtin_arm`."""
    return builtin_arm("iiwa14", rail, collision, link_radius)
