"""URDF import (`sidestep.robots.load_urdf`) against Pinocchio, and its handling of bad input.

Pinocchio reads the same files independently (urdfdom's parser, its own kinematics). For the
built-in Panda and iiwa 14, and for a fixture with fixed joints before, between and after the
moving ones, a continuous and a prismatic joint and a side branch (``data/urdf/folded.urdf``):

* at `N_CONFIGS` random configurations within the joint limits, every joint frame and axis, the
  tip pose, the tip Jacobian (position task and full pose) and the Jacobians of three random
  points on the collision capsules agree with Pinocchio's to `TOL`, and the tip does move;
* at 5 of them, the collision capsules agree with Pinocchio's collision model: its spheres,
  cylinders and boxes (as the capsule along a box's longest side) matched to ours by link and
  position (midpoint, direction, length, radius), and a link without any (every link, with
  ``collision="segments"``) keeps the default segment from its joint to the next;
* shapes of links fixed to a chain link off the base-to-tip path (a side branch, a hand past the
  tip) ride that link, where Pinocchio puts them too (`test_shapes_of_links_fixed_off_the_path`);
* the position and speed limits are Pinocchio's (no position limit for a continuous joint, none
  given is no speed limit).

Then the fixture's folded joints and limits, the rail, ``<capsule>`` and ``<box>`` elements (every
corner of a box at any size, origin and q inside its link's capsule), and bad input
through `load_urdf`, `load_scenario` and the command line. Meshes: tests/test_urdf_meshes.py.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import warnings
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment
from scipy.spatial.transform import Rotation

from sidestep.cli import EXIT_BAD_INPUT, main
from sidestep.errors import RobotModelError, ScenarioError
from sidestep.planning.sweep import capsule_segments
from sidestep.robots import POSE_ROWS, PRISMATIC, REVOLUTE, Chain, Rail, iiwa14, load_urdf, panda
from sidestep.robots.kinematics import body_segments, joint_poses, point_jacobian, tip_jacobian
from sidestep.robots.urdf import CollisionModel
from sidestep.scenario import load_scenario
from test_capsule_fit import box_corners, distance_to_segment

TOL = 1e-9
N_CONFIGS = 1000
FOLDED = Path(__file__).parent / "data" / "urdf" / "folded.urdf"
BUILTIN = Path(str(resources.files("sidestep.robots") / "data"))


@dataclass(frozen=True)
class Arm:
    """A chain of a URDF file: the file, its base and tip links, the default segments' radius."""

    path: Path
    base: str
    tip: str
    link_radius: float = 0.0
    seed: int = 0
    collision: CollisionModel = "urdf"


ARMS = {
    "panda": Arm(BUILTIN / "panda.urdf", "panda_link0", "panda_link8", seed=11),
    "iiwa14": Arm(BUILTIN / "iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee", seed=12),
    # the whole main branch: fixed joints before the first moving joint and after the last
    "folded": Arm(FOLDED, "world", "tool_tip", 0.01, seed=13),
    # a base that is not the root, and a tip reached through one fixed joint
    "folded-from-upper": Arm(FOLDED, "upper", "flange", 0.02, seed=14),
}
ARM_IDS = list(ARMS)
#: The capsule comparison's arms: those, and the fixture with every link's default segment.
CAPSULE_ARMS = ARMS | {"folded-segments": Arm(FOLDED, "world", "tool_tip", 0.01, 15, "segments")}


@pytest.fixture(scope="module")
def pin() -> Any:
    return pytest.importorskip("pinocchio")


def _chain(arm: Arm) -> Chain:
    return load_urdf(arm.path, arm.base, arm.tip, arm.link_radius, arm.collision)


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _configs(chain: Chain, rng: np.random.Generator, count: int) -> np.ndarray:
    """Uniform within the joint limits; a joint without limits over [-2 pi, 2 pi]."""
    assert chain.lower is not None and chain.upper is not None
    lower = np.where(np.isfinite(chain.lower), chain.lower, -2 * np.pi)
    upper = np.where(np.isfinite(chain.upper), chain.upper, 2 * np.pi)
    return rng.uniform(lower, upper, (count, chain.n_joints))


class Reference:
    """Pinocchio's model of the same URDF, in the chain's base frame and joint order.

    Joints are matched by name (Pinocchio orders a tree depth-first, and its model holds joints
    off the chain); a continuous joint is (cos, sin) in Pinocchio's q.
    """

    def __init__(self, pin: Any, arm: Arm, chain: Chain) -> None:
        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(arm.path))
        self.data = self.model.createData()
        names = list(self.model.names)
        self.ids = [names.index(name) for name in chain.joint_names]
        self.cols = [self.model.joints[i].idx_v for i in self.ids]
        self.base = self.model.getFrameId(arm.base, pin.BODY)
        self.tip = self.model.getFrameId(arm.tip, pin.BODY)
        assert max(self.base, self.tip) < len(self.model.frames)
        self.base_inv = pin.SE3.Identity()

    def set(self, q: np.ndarray) -> None:
        pin, model = self.pin, self.model
        x = pin.neutral(model)
        for i, value in zip(self.ids, q, strict=True):
            joint = model.joints[i]
            if joint.nq == 2:
                x[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
            else:
                x[joint.idx_q] = value
        pin.computeJointJacobians(model, self.data, x)  # and the joint placements
        pin.updateFramePlacements(model, self.data)
        self.base_inv = self.data.oMf[self.base].inverse()

    def joint_pose(self, k: int) -> Any:
        """Pose of the chain's joint k after its motion (its child link's frame)."""
        return self.base_inv * self.data.oMi[self.ids[k]]

    def tip_pose(self) -> Any:
        return self.base_inv * self.data.oMf[self.tip]

    def _in_base(self, J: np.ndarray) -> np.ndarray:
        R = self.base_inv.rotation
        return np.vstack([R @ J[:3], R @ J[3:]])[:, self.cols]

    def tip_jacobian(self) -> np.ndarray:
        pin = self.pin
        J = pin.getFrameJacobian(self.model, self.data, self.tip, pin.LOCAL_WORLD_ALIGNED)
        return self._in_base(J)

    def point_jacobian(self, k: int, point: np.ndarray) -> np.ndarray:
        """Jacobian of a point (base frame) fixed to link k: v_p = v_o + w x (p - o)."""
        pin = self.pin
        J = pin.getJointJacobian(self.model, self.data, self.ids[k], pin.LOCAL_WORLD_ALIGNED)
        J = self._in_base(J)
        return J[:3] - _skew(point - self.joint_pose(k).translation) @ J[3:]


def kinematics_errors(pin: Any, name: str, count: int = N_CONFIGS) -> dict[str, float]:
    """Largest difference to Pinocchio of each quantity over ``count`` random configurations."""
    arm = ARMS[name]
    chain = _chain(arm)
    arrays, pose_arrays = chain.arrays(), chain.with_task(POSE_ROWS).arrays()
    ref = Reference(pin, arm, chain)
    rng = np.random.default_rng(arm.seed)
    Q = _configs(chain, rng, count)
    n, k = chain.n_joints, len(chain.collision.links)
    keys = ["joint rotations", "joint origins", "joint axes", "tip rotation", "tip position"]
    keys += ["tip jacobian (position)", "tip jacobian (pose)", "point jacobians"]
    errors = dict.fromkeys(keys, 0.0)
    tips = np.empty((count, 3))

    def record(key: str, ours: np.ndarray, theirs: np.ndarray) -> None:
        assert np.shape(ours) == np.shape(theirs), key
        errors[key] = max(errors[key], float(np.abs(ours - theirs).max()))

    for row, q in enumerate(Q):
        rotations, origins, axes = joint_poses(arrays, q)
        ref.set(q)
        frames = [ref.joint_pose(i) for i in range(n)]
        record("joint rotations", rotations[:n], np.array([M.rotation for M in frames]))
        record("joint origins", origins[:n], np.array([M.translation for M in frames]))
        # Pinocchio's angular columns are the world joint axes (prismatic: the linear ones)
        J_tip = ref.tip_jacobian()
        their_axes = np.where((chain.joint_types == PRISMATIC)[:, None], J_tip[:3].T, J_tip[3:].T)
        record("joint axes", axes, their_axes)
        tip = ref.tip_pose()
        record("tip rotation", rotations[n], tip.rotation)
        record("tip position", origins[n], tip.translation)
        tips[row] = origins[n]
        record("tip jacobian (position)", tip_jacobian(arrays, origins, axes), J_tip[:3])
        record("tip jacobian (pose)", tip_jacobian(pose_arrays, origins, axes), J_tip)
        # three random points on (or in) random capsules: on the axis segment, off by a radius
        starts, ends = body_segments(arrays, rotations, origins)
        for b in rng.integers(0, k, 3):
            link = int(chain.collision.links[b])
            offset = rng.normal(size=3)
            offset *= chain.collision.radii[b] / np.linalg.norm(offset)
            point = starts[b] + rng.uniform() * (ends[b] - starts[b]) + offset
            ours = point_jacobian(chain.joint_types, origins, axes, link, point)
            record("point jacobians", ours, ref.point_jacobian(link, point))
    # the tip does move: matching frames are not a coincidence of a frozen arm
    assert np.ptp(tips, axis=0).max() > 0.2
    return errors


@pytest.mark.parametrize("name", ARM_IDS)
def test_kinematics_match_pinocchio(pin: Any, name: str) -> None:
    _assert_within_tolerance(kinematics_errors(pin, name), f"{name}: kinematics")


def _assert_within_tolerance(errors: dict[str, float], what: str) -> None:
    bad = {key: value for key, value in errors.items() if not value <= TOL}
    assert not bad, f"{what}: max differences to Pinocchio above {TOL}: {bad}"


def test_builtin_models_are_the_urdf_files() -> None:
    for built_in, name in [(panda(), "panda"), (iiwa14(), "iiwa14")]:
        loaded = _chain(ARMS[name])
        assert built_in.joint_names == loaded.joint_names
        for field in ("joint_types", "joint_axes", "T_parent_joint", "T_last_tip", "lower"):
            np.testing.assert_array_equal(getattr(built_in, field), getattr(loaded, field))
        np.testing.assert_array_equal(built_in.collision.starts, loaded.collision.starts)


@pytest.mark.parametrize("name", ARM_IDS)
def test_limits_match_pinocchio(pin: Any, name: str) -> None:
    """Position limits as Pinocchio reads them (none for a continuous joint); speed limits too,
    where Pinocchio's 0 (none given) is no limit (inf)."""
    arm = ARMS[name]
    chain = _chain(arm)
    ref = Reference(pin, arm, chain)
    model = ref.model
    for k, i in enumerate(ref.ids):
        joint = model.joints[i]
        if joint.nq == 2:
            assert (chain.lower[k], chain.upper[k]) == (-np.inf, np.inf)
        else:
            assert chain.lower[k] == model.lowerPositionLimit[joint.idx_q]
            assert chain.upper[k] == model.upperPositionLimit[joint.idx_q]
        velocity = model.velocityLimit[joint.idx_v]
        assert chain.velocity_limits[k] == (velocity if velocity > 0 else np.inf)


# --- collision capsules -----------------------------------------------------------------------

Capsule = tuple[int, np.ndarray, np.ndarray, float]  # link, one end, the other, radius


def _ends_error(a: Capsule, b: Capsule) -> float:
    """Largest distance between the two capsules' ends (either way round), and radii."""
    straight = max(np.abs(a[1] - b[1]).max(), np.abs(a[2] - b[2]).max())
    crossed = max(np.abs(a[1] - b[2]).max(), np.abs(a[2] - b[1]).max())
    return float(max(min(straight, crossed), abs(a[3] - b[3])))


def _match(ours: list[Capsule], theirs: list[Capsule]) -> list[tuple[Capsule, Capsule]]:
    """Pairs ours and theirs one to one, link by link, closest ends first (an optimal
    assignment: no order is assumed); the counts on each link must agree."""
    pairs = []
    for link in sorted({c[0] for c in ours} | {c[0] for c in theirs}):
        a = [c for c in ours if c[0] == link]
        b = [c for c in theirs if c[0] == link]
        assert len(a) == len(b), f"link {link}: {len(a)} capsules, reference {len(b)}"
        cost = np.array([[_ends_error(x, y) for y in b] for x in a])
        rows, cols = linear_sum_assignment(cost)
        pairs += [(a[r], b[c]) for r, c in zip(rows, cols, strict=True)]
    return pairs


def _pin_capsules(
    ref: Reference, geom: Any, geom_data: Any, link_of: dict[int, int]
) -> list[Capsule]:
    """Pinocchio's spheres, cylinders and boxes, in the base frame, on the chain's link whose
    joint carries them (the others cannot move relative to the base, or are off the chain),
    including links fixed to a chain link off the base-tip path (a side branch, or past the tip).
    A coal box (half sides h) is the capsule along its longest side through its centre, that
    side's whole length, of radius |h| over the other two sides."""
    out = []
    for obj, placement in zip(geom.geometryObjects, geom_data.oMg, strict=True):
        kind = type(obj.geometry).__name__
        if obj.parentJoint not in link_of or kind not in ("Sphere", "Cylinder", "Box"):
            continue
        M = ref.base_inv * placement
        if kind == "Box":
            sides = np.asarray(obj.geometry.halfSide, dtype=float)
            axis = int(np.argmax(sides))
            half, direction = sides[axis], M.rotation[:, axis]
            radius = float(np.linalg.norm(np.delete(sides, axis)))
        else:
            half = obj.geometry.halfLength if kind == "Cylinder" else 0.0
            direction, radius = M.rotation[:, 2], float(obj.geometry.radius)
        a, b = M.translation - half * direction, M.translation + half * direction
        out.append((link_of[obj.parentJoint], a, b, radius))
    return out


def capsule_errors(pin: Any, name: str, count: int = 5) -> dict[str, float]:
    arm = CAPSULE_ARMS[name]
    chain = _chain(arm)
    ref = Reference(pin, arm, chain)
    geom = pin.buildGeomFromUrdf(ref.model, str(arm.path), pin.GeometryType.COLLISION)
    geom_data = pin.GeometryData(geom)
    link_of = {joint: k for k, joint in enumerate(ref.ids)}
    n, bodies = chain.n_joints, chain.collision
    errors = dict.fromkeys(["midpoint", "direction", "length", "radius", "default segment"], 0.0)
    for q in _configs(chain, np.random.default_rng(arm.seed), count):
        ref.set(q)
        pin.updateGeometryPlacements(ref.model, ref.data, geom, geom_data)
        starts, ends = capsule_segments(chain, q)
        ours = [
            (int(link), s, e, float(r))
            for link, s, e, r in zip(bodies.links, starts, ends, bodies.radii, strict=True)
        ]
        theirs = _pin_capsules(ref, geom, geom_data, link_of) if arm.collision == "urdf" else []
        # a link that carries no sphere, cylinder or box has one default segment: from its joint to
        # where the next joint sits before its own motion (the tip for the last link)
        bare = sorted(set(range(n)) - {c[0] for c in theirs})
        for k in bare:
            T = ref.joint_pose(k)
            if k + 1 < n:
                assert ref.model.parents[ref.ids[k + 1]] == ref.ids[k]
                end = (T * ref.model.jointPlacements[ref.ids[k + 1]]).translation
            else:
                end = ref.tip_pose().translation
            theirs.append((k, T.translation, end, arm.link_radius))
        for a, b in _match(ours, theirs):
            length = np.linalg.norm(a[2] - a[1]), np.linalg.norm(b[2] - b[1])
            direction = [
                (c[2] - c[1]) / max(ell, 1e-300) for c, ell in zip((a, b), length, strict=True)
            ]
            values = {
                "midpoint": np.abs((a[1] + a[2]) / 2 - (b[1] + b[2]) / 2).max(),
                "direction": min(np.abs(direction[0] - s * direction[1]).max() for s in (1, -1))
                if min(length) > 1e-6
                else 0.0,
                "length": abs(length[0] - length[1]),
                "radius": abs(a[3] - b[3]),
            }
            if a[0] in bare:
                values = {"default segment": _ends_error(a, b)}
            for key, value in values.items():
                errors[key] = max(errors[key], float(value))
    return errors


@pytest.mark.parametrize("name", list(CAPSULE_ARMS))
def test_capsules_match_pinocchio_collision_model(pin: Any, name: str) -> None:
    _assert_within_tolerance(capsule_errors(pin, name), f"{name}: capsules (collision model)")


@pytest.mark.parametrize(
    ("base", "tip", "link", "link_name"),
    [("world", "tool_tip", 0, "side_arm"), ("world", "hand", 3, "flange")],
    ids=["side-branch", "past-the-tip"],
)
def test_shapes_of_links_fixed_off_the_path(
    pin: Any, base: str, tip: str, link: int, link_name: str
) -> None:
    arm = Arm(FOLDED, base, tip)
    chain = _chain(arm)
    ref = Reference(pin, arm, chain)
    geom = pin.buildGeomFromUrdf(ref.model, str(arm.path), pin.GeometryType.COLLISION)
    geom_data = pin.GeometryData(geom)
    q = np.zeros(chain.n_joints)
    ref.set(q)
    pin.updateGeometryPlacements(ref.model, ref.data, geom, geom_data)
    link_of = {joint: k for k, joint in enumerate(ref.ids)}
    frame = ref.model.getFrameId(link_name, pin.BODY)
    (obj,) = [o for o in geom.geometryObjects if o.parentFrame == frame]
    assert link_of[obj.parentJoint] == link, "Pinocchio: the shape moves with this link"
    theirs = [c for c in _pin_capsules(ref, geom, geom_data, link_of) if c[0] == link]
    starts, ends = capsule_segments(chain, q)
    bodies = chain.collision
    ours = [
        (link, s, e, r)
        for k, s, e, r in zip(bodies.links, starts, ends, bodies.radii, strict=True)
        if k == link
    ]
    assert max(_ends_error(a, b) for a, b in _match(ours, theirs)) <= TOL


# --- the fixture: fixed joints folded, limits ---------------------------------------------------


def test_fixture_chain_folds_fixed_joints() -> None:
    """Only the moving joints of the main branch, in order; fixed joints leave no trace in q,
    and a link reached through fixed joints rides the moving joint before them."""
    chain = _chain(ARMS["folded"])
    assert chain.joint_names == ("shoulder", "elbow", "slide", "wrist")
    assert chain.joint_types.tolist() == [REVOLUTE, REVOLUTE, PRISMATIC, REVOLUTE]
    np.testing.assert_allclose(chain.joint_axes[1], [0.0, 0.6, 0.8], rtol=0, atol=1e-15)
    # upper + upper_ext + side_arm | fore's box | slider's cylinder and box + mid_b | hand + flange
    assert chain.collision.links.tolist() == [0, 0, 0, 0, 1, 2, 2, 2, 3, 3]
    sub = _chain(ARMS["folded-from-upper"])
    assert sub.joint_names == ("elbow", "slide", "wrist")
    # the same joints from another base: the same fixed transforms between them
    np.testing.assert_array_equal(sub.T_parent_joint, chain.T_parent_joint[1:])
    # tool_fix folded into the tip after flange_fix
    assert not np.allclose(sub.T_last_tip, chain.T_last_tip)


def test_fixture_limits(tmp_path: Path) -> None:
    chain = _chain(ARMS["folded"])
    np.testing.assert_array_equal(chain.lower, [-2.5, -np.inf, -0.1, -1.0])
    np.testing.assert_array_equal(chain.upper, [2.0, np.inf, 0.3, 1.0])
    # slide's velocity="0" is no limit
    np.testing.assert_array_equal(chain.velocity_limits, [1.5, 2.5, np.inf, 3.0])
    # a <limit> without velocity: no limit either (urdfdom, and so Pinocchio, reject this file)
    text = FOLDED.read_text().replace('velocity="3.0" ', "")
    assert text.count("velocity=") == FOLDED.read_text().count("velocity=") - 1
    path = tmp_path / "no-velocity.urdf"
    path.write_text(text)
    no_velocity = load_urdf(path, "world", "tool_tip")
    np.testing.assert_array_equal(no_velocity.velocity_limits, [1.5, 2.5, np.inf, np.inf])
    # a continuous joint ignores position limits, even when given
    text = FOLDED.read_text().replace(
        '<limit effort="5" velocity="2.5"/>',
        '<limit lower="-1" upper="1" effort="5" velocity="2.5"/>',
    )
    path.write_text(text)
    assert load_urdf(path, "world", "tool_tip").lower[1] == -np.inf


# --- rail -------------------------------------------------------------------------------------


@pytest.mark.parametrize("axis", [(1.0, 0.0, 0.0), (1.0, -2.0, 2.0)])
def test_rail_carries_the_whole_arm(pin: Any, axis: tuple[float, float, float]) -> None:
    arm, on_rail = panda(), panda(rail=Rail(axis, (-1.0, 1.0), 0.5))
    unit = np.asarray(axis) / np.linalg.norm(axis)
    n = arm.n_joints
    assert on_rail.n_joints == n + 1
    assert on_rail.joint_names[0].startswith("rail")
    assert on_rail.joint_names[1:] == arm.joint_names
    assert on_rail.joint_types.tolist() == [PRISMATIC, *arm.joint_types.tolist()]
    assert (on_rail.lower[0], on_rail.upper[0], on_rail.velocity_limits[0]) == (-1.0, 1.0, 0.5)
    np.testing.assert_array_equal(on_rail.lower[1:], arm.lower)
    np.testing.assert_array_equal(on_rail.upper[1:], arm.upper)
    np.testing.assert_array_equal(on_rail.velocity_limits[1:], arm.velocity_limits)

    # the base link's collision shapes ride the carriage (link 0): Pinocchio's fixed placements
    # of the base's shapes, shifted along the rail
    path = ARMS["panda"].path
    model = pin.buildModelFromUrdf(str(path))
    geom = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.COLLISION)
    base_shapes = []
    for obj in geom.geometryObjects:
        if obj.parentJoint == 0:
            M, half = obj.placement, obj.geometry.halfLength
            ends = M.translation - half * M.rotation[:, 2], M.translation + half * M.rotation[:, 2]
            base_shapes.append((0, *ends, float(obj.geometry.radius)))
    assert base_shapes, "the Panda's base link has collision shapes"

    rng = np.random.default_rng(5)
    for q_arm, s in zip(_configs(arm, rng, 50), rng.uniform(-1.0, 1.0, 50), strict=True):
        q = np.concatenate([[s], q_arm])
        R0, o0, a0 = joint_poses(arm.arrays(), q_arm)
        R1, o1, a1 = joint_poses(on_rail.arrays(), q)
        np.testing.assert_allclose(o1[0], s * unit, rtol=0, atol=1e-15)
        np.testing.assert_allclose(a1[0], unit, rtol=0, atol=1e-15)
        # every frame and the tip: translated by exactly s * axis, not rotated
        np.testing.assert_allclose(o1[1:], o0 + s * unit, rtol=0, atol=1e-12)
        np.testing.assert_allclose(R1[1:], R0, rtol=0, atol=1e-15)
        np.testing.assert_allclose(a1[1:], a0, rtol=0, atol=1e-15)
        # the rail's column of the tip Jacobian is the axis; the arm's columns are unchanged
        J0, J1 = tip_jacobian(arm.arrays(), o0, a0), tip_jacobian(on_rail.arrays(), o1, a1)
        np.testing.assert_allclose(J1, np.column_stack([unit, J0]), rtol=0, atol=1e-12)
        # capsules: the base's on the carriage, the arm's one link further on, all shifted
        s0, e0 = capsule_segments(arm, q_arm)
        s1, e1 = capsule_segments(on_rail, q)
        ours = list(zip(on_rail.collision.links, s1, e1, on_rail.collision.radii, strict=True))
        theirs = [(link, a + s * unit, b + s * unit, r) for link, a, b, r in base_shapes]
        theirs += [
            (link + 1, a + s * unit, b + s * unit, r)
            for link, a, b, r in zip(arm.collision.links, s0, e0, arm.collision.radii, strict=True)
        ]
        pairs = _match(ours, theirs)
        assert max(_ends_error(a, b) for a, b in pairs) <= 1e-12


# --- capsule elements ---------------------------------------------------------------------------


def test_capsule_element_is_the_cylinder_capsule(tmp_path: Path) -> None:
    shape = '<{tag} radius="0.045" length="0.3"/>'
    template = FOLDED.read_text().replace(
        '<cylinder radius="0.035" length="0.08"/>', shape.format(tag="{tag}")
    )
    assert template != FOLDED.read_text()
    chains = {}
    for tag in ("cylinder", "capsule"):
        path = tmp_path / f"{tag}.urdf"
        path.write_text(template.replace("{tag}", tag))
        chains[tag] = load_urdf(path, "world", "tool_tip")
    cylinder, capsule = chains["cylinder"].collision, chains["capsule"].collision
    for field in ("links", "starts", "ends", "radii"):
        np.testing.assert_array_equal(getattr(capsule, field), getattr(cylinder, field))
    # hand's shape: on the last link, along z about (0, 0, 0.04), radius 0.045
    (b,) = np.flatnonzero(np.isclose(capsule.radii, 0.045))
    assert capsule.links[b] == 3
    np.testing.assert_allclose(capsule.starts[b], [0.0, 0.0, 0.04 - 0.15], rtol=0, atol=1e-15)
    np.testing.assert_allclose(capsule.ends[b], [0.0, 0.0, 0.04 + 0.15], rtol=0, atol=1e-15)


# --- box elements ---------------------------------------------------------------------------------


def _box_arm(path: Path, boxes: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> Path:
    """Two revolute joints (z, then y), link k carrying ``boxes[k]`` = (size, xyz, rpy)."""

    def numbers(v: np.ndarray) -> str:
        return " ".join(repr(float(x)) for x in v)  # every digit: the file is the test's box

    links = [
        f'<link name="l{k + 1}"><collision><origin xyz="{numbers(xyz)}" rpy="{numbers(rpy)}"/>'
        f'<geometry><box size="{numbers(size)}"/></geometry></collision></link>'
        for k, (size, xyz, rpy) in enumerate(boxes)
    ]
    limit = '<limit lower="-3" upper="3" velocity="1" effort="1"/>'
    path.write_text(
        f'<robot name="boxes"><link name="l0"/>{"".join(links)}<link name="tip"/>'
        '<joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>{limit}</joint>'
        '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
        f'<origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 1 0"/>{limit}</joint>'
        '<joint name="t" type="fixed"><parent link="l2"/><child link="tip"/>'
        '<origin xyz="0.2 0 0"/></joint></robot>',
        encoding="utf-8",
    )
    return path


_BOX = st.tuples(
    st.tuples(*[st.floats(1e-3, 1.0)] * 3).map(np.array),
    st.tuples(*[st.floats(-1.0, 1.0)] * 3).map(np.array),
    st.tuples(*[st.floats(-math.pi, math.pi)] * 3).map(np.array),
)


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(boxes=st.lists(_BOX, min_size=2, max_size=2), seed=st.integers(0, 2**32 - 1))
def test_a_box_is_inside_its_capsule_in_the_world(
    tmp_path: Path, boxes: list[tuple[np.ndarray, np.ndarray, np.ndarray]], seed: int
) -> None:
    """Each link's box corners, placed by the URDF's own origin (rpy about fixed x, y, z) and the
    link's frame at a random q: inside the link's one capsule, of radius > 0, no warning."""
    urdf = _box_arm(tmp_path / "boxes.urdf", boxes)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        chain = load_urdf(urdf, "l0", "tip")
    assert list(chain.collision.links) == [0, 1]
    q = _configs(chain, np.random.default_rng(seed), 1)[0]
    T_world_frames = chain.fk(q)
    starts, ends = capsule_segments(chain, q)
    for k, (size, xyz, rpy) in enumerate(boxes):
        corners = Rotation.from_euler("xyz", rpy).apply(box_corners(size)) + xyz
        in_world = corners @ T_world_frames[k, :3, :3].T + T_world_frames[k, :3, 3]
        radius = chain.collision.radii[k]
        assert radius > 0
        worst = max(distance_to_segment(p, starts[k], ends[k]) for p in in_world)
        assert worst <= radius + TOL


# --- bad input ----------------------------------------------------------------------------------


def _serial(*joints: str) -> str:
    """A serial URDF: links l0..lk, joint i from l{i-1} to l{i}, each given as
    ``type`` or ``type|extra XML``."""
    parts = ['<robot name="serial">', '<link name="l0"/>']
    for i, spec in enumerate(joints, start=1):
        kind, _, extra = spec.partition("|")
        parts += [
            f'<link name="l{i}"/>',
            f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            '<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
            f'<limit lower="-1" upper="1" velocity="1" effort="1"/>{extra}</joint>',
        ]
    return "\n".join([*parts, "</robot>"])


def _with_shape(text: str, shape: str, origin: str = "") -> str:
    """``text`` (a `_serial` URDF) with one collision element on link l1."""
    collision = f"<collision>{origin}<geometry>{shape}</geometry></collision>"
    return text.replace('<link name="l1"/>', f'<link name="l1">{collision}</link>')


CYLINDER = '<cylinder radius="0.05" length="0.3"/>'
PANDA_TEXT = (BUILTIN / "panda.urdf").read_text()
FOLDED_TEXT = FOLDED.read_text()
ZERO_RAIL = {"axis": [0.0, 0.0, 0.0], "travel": [-1.0, 1.0], "speed": 0.5}

# name: (URDF text (None: no file), base link, tip link, rail, field, words in the message)
BAD: dict[str, tuple[str | None, str, str, dict[str, Any] | None, str, str]] = {
    "missing file": (None, "l0", "l1", None, "file", "no such URDF file"),
    "not XML": ('<robot name="x"><link name="l0">', "l0", "l1", None, "file", "not valid XML"),
    "not a URDF": ('<robot><link name="l0"/></robot>', "l0", "l1", None, "file", "valid URDF"),
    "unknown base link": (
        PANDA_TEXT,
        "panda_link_0",
        "panda_link8",
        None,
        "base_link",
        "no link 'panda_link_0' in the URDF (did you mean 'panda_link0'?)",
    ),
    "unknown tip link": (
        PANDA_TEXT,
        "panda_link0",
        "panda_lnk8",
        None,
        "tip_link",
        "no link 'panda_lnk8' in the URDF (did you mean 'panda_link8'?)",
    ),
    "tip on another branch": (
        FOLDED_TEXT,
        "side_hand",
        "tool_tip",
        None,
        "tip_link",
        "different branches",
    ),
    "floating joint": (
        _serial("revolute", "floating", "revolute"),
        "l0",
        "l3",
        None,
        "file",
        "joint 'j2' has type 'floating', not supported",
    ),
    "planar joint": (
        _serial("revolute", "planar"),
        "l0",
        "l2",
        None,
        "file",
        "joint 'j2' has type 'planar', not supported",
    ),
    "mimic joint": (
        _serial("revolute", 'revolute|<mimic joint="j1" multiplier="2"/>'),
        "l0",
        "l2",
        None,
        "file",
        "joint 'j2' mimics another",
    ),
    "base is tip": (_serial("revolute"), "l1", "l1", None, "tip_link", "must differ"),
    "only fixed joints": (
        _serial("revolute", "fixed", "fixed"),
        "l1",
        "l3",
        None,
        "tip_link",
        "no movable joint",
    ),
    "zero joint axis": (
        _serial("revolute").replace('xyz="0 0 1"', 'xyz="0 0 0"'),
        "l0",
        "l1",
        None,
        "file",
        "joint 'j1' has a zero axis",
    ),
    "base below tip": (
        PANDA_TEXT,
        "panda_link8",
        "panda_link0",
        None,
        "tip_link",
        "'panda_link8' is below it: swap base_link and tip_link",
    ),
    "joints in a loop": (
        "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
        "<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
        "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint>"
        "<joint name='k' type='revolute'><parent link='b'/><child link='a'/>"
        "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>",
        "c",
        "b",
        None,
        "file",
        "the joints form a loop through link 'b'",
    ),
    "lower limit above upper": (
        _serial("revolute").replace('lower="-1" upper="1"', 'lower="1" upper="-1"'),
        "l0",
        "l1",
        None,
        "file",
        "joint 'j1' has lower limit above upper",
    ),
    "negative speed limit": (
        _serial("revolute").replace('velocity="1"', 'velocity="-2"'),
        "l0",
        "l1",
        None,
        "file",
        "joint 'j1' has a velocity limit <= 0",
    ),
    # a NaN length made the link invisible to every distance: a plan "reached" through a sphere
    "NaN cylinder length": (
        _with_shape(_serial("revolute", "revolute"), '<cylinder radius="0.05" length="nan"/>'),
        "l0",
        "l2",
        None,
        "file",
        "link 'l1' <collision> 1 <cylinder> length must be a finite number, got 'nan'",
    ),
    "NaN collision radius": (
        _with_shape(_serial("revolute"), '<sphere radius="NaN"/>'),
        "l0",
        "l1",
        None,
        "file",
        "link 'l1' <collision> 1 <sphere> radius must be a finite number, got 'NaN'",
    ),
    "negative cylinder length": (
        _with_shape(_serial("revolute"), '<cylinder radius="0.05" length="-0.3"/>'),
        "l0",
        "l1",
        None,
        "file",
        "<cylinder> length must be >= 0, got [-0.3]",
    ),
    "inf collision origin": (
        _with_shape(_serial("revolute"), CYLINDER, '<origin xyz="0 0 0" rpy="0 inf 0"/>'),
        "l0",
        "l1",
        None,
        "file",
        "link 'l1' <collision> 1 <origin> rpy must be 3 finite numbers, got '0 inf 0'",
    ),
    "NaN joint origin": (
        _serial("revolute", "revolute").replace('xyz="0 0 0.1"', 'xyz="0 nan 0.1"', 1),
        "l0",
        "l2",
        None,
        "file",
        "joint 'j1' <origin> xyz must be 3 finite numbers, got '0 nan 0.1'",
    ),
    "huge joint origin": (
        _serial("revolute").replace('xyz="0 0 0.1"', 'xyz="0 0 1e300"', 1),
        "l0",
        "l1",
        None,
        "file",
        "joint 'j1' <origin> xyz must be at most 1e+09 in size",
    ),
    "NaN joint axis": (  # was reported as "a zero axis"
        _serial("revolute").replace('<axis xyz="0 0 1"/>', '<axis xyz="nan 0 1"/>'),
        "l0",
        "l1",
        None,
        "file",
        "joint 'j1' <axis> xyz must be 3 finite numbers, got 'nan 0 1'",
    ),
    "axis of two numbers": (
        _serial("revolute").replace('<axis xyz="0 0 1"/>', '<axis xyz="0 1"/>'),
        "l0",
        "l1",
        None,
        "file",
        "joint 'j1' <axis> xyz must be 3 finite numbers, got '0 1'",
    ),
    "NaN joint limit": (
        _serial("revolute").replace('upper="1"', 'upper="nan"'),
        "l0",
        "l1",
        None,
        "file",
        "joint 'j1' <limit> upper must be a finite number, got 'nan'",
    ),
    "empty geometry": (  # was an IndexError traceback from yourdfpy
        _with_shape(_serial("revolute"), ""),
        "l0",
        "l1",
        None,
        "file",
        "link 'l1' <collision> 1 has no shape in <geometry>",
    ),
    "cylinder without radius": (  # was "not a valid URDF ('radius')"
        _with_shape(_serial("revolute"), '<cylinder length="0.3"/>'),
        "l0",
        "l1",
        None,
        "file",
        "link 'l1' <collision> 1 <cylinder> has no radius",
    ),
    "joint without parent": (  # was "'NoneType' object has no attribute 'get'"
        _serial("revolute").replace('<parent link="l0"/>', ""),
        "l0",
        "l1",
        None,
        "file",
        """joint 'j1' needs <parent link="..."/>""",
    ),
    "joint to an undefined link": (  # found by tests/fuzz: a KeyError traceback
        _serial("revolute", "revolute").replace('<link name="l1"/>', ""),
        "l0",
        "l2",
        None,
        "file",
        "joint 'j1' has child link 'l1', which the file does not define",
    ),
    "two links of one name": (
        _serial("revolute").replace('<link name="l1"/>', '<link name="l1"/><link name="l1"/>'),
        "l0",
        "l1",
        None,
        "file",
        "link 'l1' is defined twice",
    ),
    "two joints of one name": (
        _serial("revolute", "revolute").replace('name="j2"', 'name="j1"'),
        "l0",
        "l2",
        None,
        "file",
        "joint 'j1' is defined twice",
    ),
    "zero rail axis": (
        PANDA_TEXT,
        "panda_link0",
        "panda_link8",
        ZERO_RAIL,
        "rail.axis",
        "non-zero",
    ),
}


def _write_urdf(folder: Path, text: str | None) -> Path:
    path = folder / "arm.urdf"
    if text is not None:
        path.write_text(text, encoding="utf-8")
    return path


def _scenario(folder: Path, robot: dict[str, Any], q0: list[float]) -> Path:
    data = {
        "name": "urdf-input",
        "robot": robot,
        "q0": q0,
        "path": {"waypoints": [[0.3, 0.2, 0.4]], "step": 0.01, "speed": 0.1, "tolerance": 0.002},
        "obstacles": [{"center": [5.0, 5.0, 5.0], "radius": 0.1}],
        "avoidance": {"safety_radius": 0.2, "full_priority_radius": 0.1, "escape_speed": 0.1},
        "max_steps": 10,
    }
    path = folder / "scenario.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def _urdf_robot(base: str, tip: str, rail: dict[str, Any] | None = None) -> dict[str, Any]:
    robot: dict[str, Any] = {"type": "urdf", "file": "arm.urdf", "base_link": base}
    robot["tip_link"] = tip
    if rail is not None:
        robot["rail"] = rail
    return robot


def test_valid_urdf_scenario_loads(tmp_path: Path) -> None:
    """The scenario the bad cases start from is valid: they fail for their own reason."""
    shutil.copy(FOLDED, tmp_path / "arm.urdf")
    rail = {"axis": [0.0, 1.0, 0.0], "travel": [-1.0, 1.0], "speed": 0.5}
    path = _scenario(tmp_path, _urdf_robot("world", "tool_tip", rail), [0.0] * 5)
    assert load_scenario(str(path)).problem.chain.joint_names[1:3] == ("shoulder", "elbow")


@pytest.mark.parametrize("case", list(BAD))
def test_bad_urdf_through_load_urdf(case: str, tmp_path: Path) -> None:
    text, base, tip, rail, field, words = BAD[case]
    path = _write_urdf(tmp_path, text)
    with pytest.raises(RobotModelError) as info:
        load_urdf(path, base, tip, rail=None if rail is None else Rail(**rail))
    assert info.value.field == field
    assert words in info.value.reason
    if text is None or case == "not XML":
        assert str(path) in info.value.reason


@pytest.mark.parametrize("case", list(BAD))
def test_bad_urdf_through_the_cli(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text, base, tip, rail, field, words = BAD[case]
    urdf = _write_urdf(tmp_path, text)
    path = _scenario(tmp_path, _urdf_robot(base, tip, rail), [0.0] * 7)
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    assert info.value.field == f"robot.{field}"
    out = tmp_path / "out"
    code = main(["run", str(path), "--no-figures", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert err.count("\n") == 1, err
    assert f"{path}: robot.{field}: " in err, err
    assert words in err, err
    if text is None:
        assert str(urdf) in err, err
    assert "Traceback" not in err
    assert not out.exists()


def test_q0_outside_the_limits(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    shutil.copy(FOLDED, tmp_path / "arm.urdf")
    path = _scenario(tmp_path, _urdf_robot("world", "tool_tip"), [0.0, 0.0, 0.5, 0.0])
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    assert info.value.field == "q0[2]"
    assert "0.5 is outside the limits of slide [-0.1, 0.3]" in info.value.reason
    assert main(["run", str(path), "--no-figures", "-o", str(tmp_path / "out")]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert f"{path}: q0[2]: 0.5 is outside the limits of slide" in err, err
    assert "Traceback" not in err


def test_console_script_bad_urdf_has_no_traceback(tmp_path: Path) -> None:
    text, base, tip, rail, field, words = BAD["mimic joint"]
    _write_urdf(tmp_path, text)
    path = _scenario(tmp_path, _urdf_robot(base, tip, rail), [0.0, 0.0])
    result = subprocess.run(
        [sys.executable, "-m", "sidestep.cli", "run", str(path), "--no-figures", "-o", "out"],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert result.returncode == EXIT_BAD_INPUT
    assert result.stderr.startswith(f"sidestep: error: {path}: robot.{field}: {words}")
    assert result.stderr.count("\n") == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_revolute_limit_without_lower_and_upper_is_zero_as_the_spec_says(tmp_path: Path) -> None:
    """URDF: lower and upper default to 0 (urdfdom and Pinocchio read them so too)."""
    text = _serial("revolute", "revolute").replace('lower="-1" upper="1" ', "", 1)
    chain = load_urdf(_write_urdf(tmp_path, text), "l0", "l2")
    assert (chain.lower[0], chain.upper[0]) == (0.0, 0.0)
    assert (chain.lower[1], chain.upper[1]) == (-1.0, 1.0)


def test_a_package_uri_is_reported_as_given(tmp_path: Path) -> None:
    """``package://`` is not resolved, and the message quotes it whole (a path would fold the
    ``//`` into ``/`` and name a file that was never given)."""
    robot = _urdf_robot("l0", "l1") | {"file": "package://my_robot/urdf/arm.urdf"}
    path = _scenario(tmp_path, robot, [0.0])
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    assert info.value.field == "robot.file"
    assert "'package://my_robot/urdf/arm.urdf': package:// locations are not resolved" in str(
        info.value
    )


@pytest.mark.parametrize("kind", ["folder", "fifo"])
def test_a_urdf_that_is_not_a_regular_file(kind: str, tmp_path: Path) -> None:
    urdf = tmp_path / "arm.urdf"
    if kind == "folder":
        urdf.mkdir()
    else:
        os.mkfifo(urdf)
    with pytest.raises(RobotModelError) as info:
        load_urdf(urdf, "l0", "l1")
    assert info.value.field == "file"
    expected = "is a folder" if kind == "folder" else "is not a regular file"
    assert f"{urdf} {expected}, not a URDF file" in info.value.reason
