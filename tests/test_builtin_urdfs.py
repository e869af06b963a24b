"""The built-in URDFs (sidestep/robots/data) against datasheets and independent published copies.

Both files are written from the manufacturers' published parameters. Pinocchio loads them and an
independent copy of each robot, and the flange pose, the flange Jacobian and every joint frame must
agree to 1e-9 at 1,000 random configurations within the joint limits:

- Panda: ``panda.urdf`` of the ``example-robot-data`` wheel (Franka's franka_description, through
  xacro; the hand and fingers are locked away, ``panda_link8`` is the flange in both files).
- iiwa 14: ``lbr_iiwa_14_r820.urdf`` of the ``rtb-data`` wheel (ROS-Industrial's description; its
  ``tool0`` is the flange, 0.126 m along z of ``link_7`` with no rotation, as our
  ``iiwa_link_ee``). That copy puts the A2 axis 0.43624 mm off the A1 axis in x and the A4
  joint back by the same amount, which KUKA's dimensions do not have: the test checks those two
  offsets are exactly as published and removes them from the reference before comparing.

The collision envelopes are checked without Pinocchio: cylinders and spheres only, and each moving
link's envelope covers the segment from its joint's origin to the next joint's (or the flange).
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib import metadata, resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

N_CONFIGS = 1000
TOL = 1e-9
Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Robot:
    """One built-in URDF, its datasheet limits and the published copy it is checked against."""

    file: str
    joints: tuple[str, ...]  # our movable joints, base to tip
    flange: str
    lower: tuple[float, ...]  # datasheet position limits, rad
    upper: tuple[float, ...]
    velocity: tuple[float, ...]  # datasheet maximum joint speeds, rad/s
    ref_dist: str  # the PyPI distribution holding the reference copy
    ref_suffix: str  # the reference file's path inside it (its end)
    ref_joints: tuple[str, ...]  # the reference's names for our joints, in order
    ref_flange: str
    # the reference's limits differ from the datasheet's by up to this much (rad, rad/s), and are
    # never wider (0: identical)
    ref_limit_tol: float = 0.0
    # reference joint placements that differ from the datasheet: name -> (published, datasheet)
    ref_placement_fixes: dict[str, tuple[Vec3, Vec3]] = field(default_factory=dict)
    seed: int = 0


ROBOTS = {
    "panda": Robot(
        file="panda.urdf",
        joints=tuple(f"panda_joint{i}" for i in range(1, 8)),
        flange="panda_link8",
        lower=(-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973),
        upper=(2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973),
        velocity=(2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61),
        ref_dist="example-robot-data",
        ref_suffix="robots/panda_description/urdf/panda.urdf",
        ref_joints=tuple(f"panda_joint{i}" for i in range(1, 8)),
        ref_flange="panda_link8",
        seed=1,
    ),
    "iiwa14": Robot(
        file="iiwa14.urdf",
        joints=tuple(f"iiwa_joint_{i}" for i in range(1, 8)),
        flange="iiwa_link_ee",
        lower=tuple(-math.radians(d) for d in (170, 120, 170, 120, 170, 120, 175)),
        upper=tuple(math.radians(d) for d in (170, 120, 170, 120, 170, 120, 175)),
        velocity=tuple(math.radians(d) for d in (85, 85, 100, 75, 130, 135, 135)),
        ref_dist="rtb-data",
        ref_suffix="kuka_lbr_iiwa/urdf/lbr_iiwa_14_r820.urdf",
        ref_joints=tuple(f"joint_a{i}" for i in range(1, 8)),
        ref_flange="tool0",
        # rtb-data writes the limits to 4 decimals, 1e-4 to 3e-4 inside the exact datasheet values
        ref_limit_tol=5e-4,
        ref_placement_fixes={
            "joint_a2": ((-0.00043624, 0.0, 0.36), (0.0, 0.0, 0.36)),
            "joint_a4": ((0.00043624, 0.0, 0.42), (0.0, 0.0, 0.42)),
        },
        seed=2,
    ),
}
ROBOT_IDS = list(ROBOTS)


def _builtin(robot: Robot) -> Traversable:
    return resources.files("sidestep.robots") / "data" / robot.file


def _reference_urdf(robot: Robot) -> Path:
    """The reference copy inside its installed distribution; skips when it is not installed."""
    try:
        files = metadata.distribution(robot.ref_dist).files or []
    except metadata.PackageNotFoundError:
        pytest.skip(f"reference package {robot.ref_dist!r} is not installed")
    found = [f for f in files if str(f).endswith(robot.ref_suffix)]
    assert len(found) == 1, f"{robot.ref_dist} holds {len(found)} files ending {robot.ref_suffix}"
    return Path(str(found[0].locate()))


@pytest.fixture(scope="module")
def pin() -> Any:
    return pytest.importorskip("pinocchio")


def _ours(pin: Any, robot: Robot) -> Any:
    with resources.as_file(_builtin(robot)) as path:
        model = pin.buildModelFromUrdf(str(path))
    assert list(model.names)[1:] == list(robot.joints)
    assert model.nq == model.nv == len(robot.joints)
    return model


def _reference(pin: Any, robot: Robot) -> Any:
    """The reference model: datasheet fixes applied, every joint but the arm's locked at zero."""
    model = pin.buildModelFromUrdf(str(_reference_urdf(robot)))
    for name, (published, datasheet) in robot.ref_placement_fixes.items():
        placement = model.jointPlacements[model.getJointId(name)]
        # if the reference changes, revisit the fix rather than apply it blindly
        np.testing.assert_allclose(placement.translation, published, rtol=0, atol=1e-12)
        np.testing.assert_allclose(placement.rotation, np.eye(3), rtol=0, atol=1e-12)
        model.jointPlacements[model.getJointId(name)] = pin.SE3(np.eye(3), np.array(datasheet))
    locked = [j for j in range(1, model.njoints) if model.names[j] not in robot.ref_joints]
    if locked:
        model = pin.buildReducedModel(model, locked, pin.neutral(model))
    assert list(model.names)[1:] == list(robot.ref_joints)
    assert model.nq == model.nv == len(robot.joints)
    return model


def _kinematics(pin: Any, model: Any, flange: str, Q: np.ndarray) -> dict[str, np.ndarray]:
    """Flange pose, flange Jacobian (world-aligned) and every joint frame at each row of Q."""
    data = model.createData()
    fid = model.getFrameId(flange)
    assert fid < len(model.frames), flange
    n = len(Q)
    out = {
        "flange position": np.empty((n, 3)),
        "flange rotation": np.empty((n, 3, 3)),
        "flange jacobian": np.empty((n, 6, model.nv)),
        "joint frames": np.empty((n, model.njoints - 1, 4, 4)),
    }
    for k, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        out["flange position"][k] = data.oMf[fid].translation
        out["flange rotation"][k] = data.oMf[fid].rotation
        out["flange jacobian"][k] = pin.computeFrameJacobian(
            model, data, q, fid, pin.LOCAL_WORLD_ALIGNED
        )
        out["joint frames"][k] = [data.oMi[j].homogeneous for j in range(1, model.njoints)]
    return out


@pytest.mark.parametrize("name", ROBOT_IDS)
def test_kinematics_match_reference(pin: Any, name: str) -> None:
    robot = ROBOTS[name]
    ours, ref = _ours(pin, robot), _reference(pin, robot)
    rng = np.random.default_rng(robot.seed)
    Q = rng.uniform(ours.lowerPositionLimit, ours.upperPositionLimit, (N_CONFIGS, ours.nq))
    mine = _kinematics(pin, ours, robot.flange, Q)
    theirs = _kinematics(pin, ref, robot.ref_flange, Q)
    # the flange does move: a wrong frame would not pass by coincidence
    assert np.ptp(mine["flange position"], axis=0).min() > 0.5
    for quantity, value in mine.items():
        error = np.abs(value - theirs[quantity]).max()
        assert error <= TOL, f"{name} {quantity}: max difference {error:.3g}"


@pytest.mark.parametrize("name", ROBOT_IDS)
def test_limits_match_datasheet_and_reference(pin: Any, name: str) -> None:
    robot = ROBOTS[name]
    ours, ref = _ours(pin, robot), _reference(pin, robot)
    for ours_values, datasheet in [
        (ours.lowerPositionLimit, robot.lower),
        (ours.upperPositionLimit, robot.upper),
        (ours.velocityLimit, robot.velocity),
    ]:
        np.testing.assert_allclose(ours_values, datasheet, rtol=0, atol=1e-12)
    # the reference agrees where it has limits, and is never wider than the datasheet
    slack = robot.ref_limit_tol + 1e-12
    np.testing.assert_allclose(ref.lowerPositionLimit, robot.lower, rtol=0, atol=slack)
    np.testing.assert_allclose(ref.upperPositionLimit, robot.upper, rtol=0, atol=slack)
    np.testing.assert_allclose(ref.velocityLimit, robot.velocity, rtol=0, atol=slack)
    assert np.all(ref.lowerPositionLimit >= np.array(robot.lower) - 1e-12)
    assert np.all(ref.upperPositionLimit <= np.array(robot.upper) + 1e-12)
    assert np.all(ref.velocityLimit <= np.array(robot.velocity) + 1e-12)
    has_effort = ref.effortLimit > 0  # rtb-data's iiwa writes effort="0"
    np.testing.assert_allclose(
        ours.effortLimit[has_effort], ref.effortLimit[has_effort], rtol=0, atol=1e-12
    )


@pytest.mark.parametrize("name", ROBOT_IDS)
def test_loads_with_yourdfpy(name: str) -> None:
    yourdfpy = pytest.importorskip("yourdfpy")
    robot = ROBOTS[name]
    with resources.as_file(_builtin(robot)) as path:
        urdf = yourdfpy.URDF.load(
            str(path),
            load_meshes=False,
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        )
    assert tuple(urdf.actuated_joint_names) == robot.joints


# --- collision envelopes (no Pinocchio) -------------------------------------------------------


def _floats(text: str | None, default: str) -> np.ndarray:
    return np.array([float(t) for t in (text or default).split()])


def _rpy(rpy: np.ndarray) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _origin(element: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    origin = element.find("origin")
    attrib = origin.attrib if origin is not None else {}
    return _floats(attrib.get("xyz"), "0 0 0"), _rpy(_floats(attrib.get("rpy"), "0 0 0"))


def _link(joint: ET.Element, tag: str) -> str:
    element = joint.find(tag)
    assert element is not None, f"joint {joint.get('name')} has no {tag}"
    return element.attrib["link"]


def _capsules(link: ET.Element) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """A link's collision shapes as (end, end, radius) in its frame (a cylinder read as the capsule
    on its axis segment; a sphere as a capsule of zero length)."""
    capsules = []
    for collision in link.findall("collision"):
        xyz, R = _origin(collision)
        geometry = collision.find("geometry")
        assert geometry is not None, f"{link.get('name')}: collision without geometry"
        (shape,) = list(geometry)
        radius = float(shape.attrib["radius"])
        assert 0.04 <= radius <= 0.15, f"{link.get('name')}: radius {radius}"
        if shape.tag == "sphere":
            capsules.append((xyz, xyz, radius))
        else:
            assert shape.tag == "cylinder", f"{link.get('name')}: {shape.tag}"
            half = R[:, 2] * float(shape.attrib["length"]) / 2
            capsules.append((xyz - half, xyz + half, radius))
    return capsules


def _inside(points: np.ndarray, capsules: list[tuple[np.ndarray, np.ndarray, float]]) -> np.ndarray:
    inside = np.zeros(len(points), dtype=bool)
    for a, b, radius in capsules:
        ab = b - a
        t = np.clip((points - a) @ ab / max(ab @ ab, 1e-300), 0.0, 1.0)
        inside |= np.linalg.norm(points - (a + t[:, None] * ab), axis=1) <= radius
    return inside


@pytest.mark.parametrize("name", ROBOT_IDS)
def test_collision_envelopes_cover_the_links(name: str) -> None:
    robot = ROBOTS[name]
    root = ET.fromstring(_builtin(robot).read_text())
    links = {link.attrib["name"]: link for link in root.findall("link")}
    joints = root.findall("joint")  # base to tip
    assert [j.attrib["name"] for j in joints if j.attrib["type"] != "fixed"] == list(robot.joints)
    assert all(link.find("visual") is None for link in links.values())
    for joint, next_joint in itertools.pairwise(joints):
        link = _link(joint, "child")
        assert _link(next_joint, "parent") == link, "joints out of chain order"
        capsules = _capsules(links[link])
        assert capsules, f"{link} has no collision shapes"
        # the segment to the next joint's origin (the flange for the last link), in this frame
        end, _ = _origin(next_joint)
        points = np.linspace(0.0, 1.0, 50)[:, None] * end
        assert _inside(points, capsules).all(), f"{link}: envelope misses its segment to {end}"
