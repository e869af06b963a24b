"""Serial chains read from URDF files (parsed with yourdfpy, imported only when a URDF is loaded).

The chain runs from ``base_link`` down the tree to ``tip_link``. Fixed joints are folded into the
transforms around them; revolute, continuous and prismatic joints become the chain's joints, with
their position limits (continuous: none) and speed limits (``<limit velocity>``, none if absent or
0). Floating and planar joints, and mimic joints, are not supported.

Collision geometry: every link's ``<collision>`` spheres, cylinders, boxes and meshes become
capsules on the chain link whose frame carries it (a cylinder is read as the capsule that contains
it: its axis segment with its radius; a ``<capsule>`` element, which URDF itself does not define
but some tools write, is the same capsule; a box gets the capsule along its longest edge,
`sidestep.robots.capsule_fit.box_capsule`; a mesh gets the capsule fitted around its scaled
vertices, `sidestep.robots.urdf_meshes`). A chain link with none of these keeps the default
segment with ``link_radius``, and loading warns (`RobotModelWarning`, naming the URDF and the
link). Geometry on the base link (and links fixed to it) cannot move and is not modelled,
except on a `Rail`, whose carriage carries the base. Links fixed to a chain link off the base-tip
path (a hand past the tip, a sensor on a side branch) ride that link's frame, their shapes
included.
"""

from __future__ import annotations

import difflib
import io
import stat
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from sidestep.arrays import FloatArray
from sidestep.errors import RobotModelError, RobotModelWarning, brief, brief_repr
from sidestep.limits import MAX_URDF_BYTES
from sidestep.robots.capsule_fit import Capsule, box_capsule
from sidestep.robots.chain import PRISMATIC, REVOLUTE, Bodies, Chain, link_segments
from sidestep.robots.urdf_check import check_urdf
from sidestep.robots.urdf_meshes import mesh_capsule

if TYPE_CHECKING:
    import yourdfpy

CollisionModel = Literal["urdf", "segments"]

_MOVING = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC}

#: A collision capsule (start, end, radius) in the frame of the joint that carries it.
_Capsule = tuple[FloatArray, FloatArray, float]


@dataclass(frozen=True)
class Rail:
    """A linear axis the arm's base rides on: a prismatic joint placed first in q.

    Attributes:
        axis: direction of travel in the world frame, shape (3,) (normalised).
        travel: (lower, upper) limits of the carriage position, length unit.
        speed: speed limit of the carriage, length/s (inf for none).
    """

    axis: tuple[float, float, float]
    travel: tuple[float, float]
    speed: float = float("inf")

    def __post_init__(self) -> None:
        axis = np.asarray(self.axis, dtype=float)
        if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) == 0:
            raise RobotModelError("rail.axis", "must be a non-zero 3-vector")
        lower, upper = self.travel
        if not lower <= upper:
            raise RobotModelError("rail.travel", "must be [lower, upper] with lower <= upper")
        if not self.speed > 0:
            raise RobotModelError("rail.speed", "must be > 0")


def _parse(path: Path) -> yourdfpy.URDF:
    """The URDF at ``path``, with ``<capsule>`` elements read as cylinders (same capsule here)."""
    import yourdfpy
    from lxml import etree

    _check_file(path)
    try:
        tree = etree.parse(str(path))
    except (OSError, etree.XMLSyntaxError) as error:
        raise RobotModelError(
            "file", f"{path} is not valid XML ({brief(str(error), 200)})"
        ) from None
    check_urdf(tree.getroot(), str(path))
    for capsule in tree.getroot().iter("capsule"):
        capsule.tag = "cylinder"
    try:
        return yourdfpy.URDF.load(
            io.BytesIO(etree.tostring(tree)),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except (ValueError, KeyError, IndexError, AttributeError, TypeError) as error:
        what = brief(f"{type(error).__name__}: {error}", 200)
        raise RobotModelError("file", f"{path} is not a valid URDF (yourdfpy: {what})") from None


def _check_file(path: Path) -> None:
    """``path`` is a regular file of at most `MAX_URDF_BYTES` bytes."""
    try:
        info = path.stat()
    except OSError:
        raise RobotModelError("file", f"no such URDF file: {path}") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
        raise RobotModelError("file", f"{path} is {kind}, not a URDF file")
    if info.st_size > MAX_URDF_BYTES:
        raise RobotModelError("file", f"{path} is larger than {MAX_URDF_BYTES:,} bytes")


def _known_link(robot: yourdfpy.URDF, name: str, field: str) -> None:
    if name not in robot.link_map:
        close = difflib.get_close_matches(name, list(robot.link_map), n=1)
        hint = f" (did you mean {brief_repr(close[0])}?)" if close else ""
        raise RobotModelError(field, f"no link {brief_repr(name)} in the URDF{hint}")


def _joint_path(robot: yourdfpy.URDF, base_link: str, tip_link: str) -> list[Any]:
    """The joints from ``base_link`` down to ``tip_link``, in order."""
    _known_link(robot, base_link, "base_link")
    _known_link(robot, tip_link, "tip_link")
    parent_joint = {joint.child: joint for joint in robot.robot.joints}
    joints = []
    link = tip_link
    seen = {link}
    while link != base_link:
        joint = parent_joint.get(link)
        if joint is None:
            reason = (
                f"{brief_repr(base_link)} is below it: swap base_link and tip_link"
                if _is_above(parent_joint, tip_link, base_link)
                else f"{brief_repr(tip_link)} is not below {brief_repr(base_link)}: going up from "
                f"it reaches the "
                f"root {brief_repr(link)} (the two links are on different branches)"
            )
            raise RobotModelError("tip_link", reason)
        joints.append(joint)
        link = joint.parent
        if link in seen:
            raise RobotModelError("file", f"the joints form a loop through link {brief_repr(link)}")
        seen.add(link)
    if not joints:
        raise RobotModelError("tip_link", "must differ from base_link")
    return joints[::-1]


def _is_above(parent_joint: dict[str, Any], upper: str, lower: str) -> bool:
    """True if ``upper`` is an ancestor of ``lower`` (loops end the walk)."""
    link, seen = lower, set()
    while link in parent_joint and link not in seen:
        seen.add(link)
        link = parent_joint[link].parent
        if link == upper:
            return True
    return False


def _attach_fixed(robot: yourdfpy.URDF, frames: dict[str, tuple[int, FloatArray]]) -> None:
    """Add to ``frames`` every link rigidly fixed (by fixed joints) to a link already there: a
    hand past the tip, a sensor on a side branch; they ride the same chain frame."""
    children: dict[str, list[Any]] = {}
    for joint in robot.robot.joints:
        if joint.type == "fixed":
            children.setdefault(joint.parent, []).append(joint)
    pending = list(frames)
    while pending:
        link = pending.pop()
        index, T = frames[link]
        for joint in children.get(link, ()):
            if joint.child not in frames:
                frames[joint.child] = (index, T @ _origin(joint.origin))
                pending.append(joint.child)


def _limits(joint: Any) -> tuple[float, float, float]:
    """Position limits (lower, upper) and speed limit of a moving joint, as the URDF spec reads
    them: a continuous joint has no position limits, an absent lower or upper is 0, an absent or
    zero velocity is no speed limit."""
    limit = joint.limit
    if joint.type == "continuous" or limit is None:
        lower, upper = -np.inf, np.inf
    else:
        lower = 0.0 if limit.lower is None else float(limit.lower)
        upper = 0.0 if limit.upper is None else float(limit.upper)
    speed = float(limit.velocity) if limit is not None and limit.velocity else np.inf
    if np.isnan(lower) or np.isnan(upper) or lower > upper:
        raise RobotModelError("file", f"joint {brief_repr(joint.name)} has lower limit above upper")
    if not speed > 0:
        raise RobotModelError("file", f"joint {brief_repr(joint.name)} has a velocity limit <= 0")
    return lower, upper, speed


def _origin(T: np.ndarray | None) -> FloatArray:
    return np.eye(4) if T is None else np.asarray(T, dtype=float)


def _capsules(link: Any, T_frame_link: FloatArray, urdf: Path) -> list[_Capsule]:
    """The link's sphere, cylinder, box and mesh collision elements as (start, end, radius) in
    the frame that carries the link (``T_frame_link``: that frame to the link's own); ``urdf`` is
    the file, which mesh paths are found from."""
    out = []
    for k, collision in enumerate(link.collisions):
        T = T_frame_link @ _origin(collision.origin)
        geometry = collision.geometry
        if geometry.sphere is not None:
            center = T[:3, 3].copy()
            radius = float(geometry.sphere.radius)
            out.append((center, center, radius))
        elif geometry.cylinder is not None:
            half = 0.5 * float(geometry.cylinder.length) * T[:3, 2]
            radius = float(geometry.cylinder.radius)
            out.append((T[:3, 3] - half, T[:3, 3] + half, radius))
        elif geometry.box is not None:
            fit = box_capsule(np.asarray(geometry.box.size, dtype=float))
            radius = fit.radius
            out.append(_placed(fit, T))
        elif geometry.mesh is not None:
            where = f"link {brief_repr(link.name)} <collision> {k + 1}"
            scale = np.broadcast_to(1.0 if geometry.mesh.scale is None else geometry.mesh.scale, 3)
            sx, sy, sz = (float(v) for v in scale)
            fit = mesh_capsule(str(geometry.mesh.filename), (sx, sy, sz), urdf, where)
            radius = fit.radius
            out.append(_placed(fit, T))
        else:
            continue
        if not (np.isfinite(radius) and radius >= 0):
            raise RobotModelError(
                "file", f"link {brief_repr(link.name)} has a collision radius < 0"
            )
    return out


def _placed(capsule: Capsule, T: FloatArray) -> _Capsule:
    """``capsule``, given in a shape's frame, in the frame ``T`` (shape (4, 4)) places it in."""
    R, p = T[:3, :3], T[:3, 3]
    return (R @ capsule.start + p, R @ capsule.end + p, capsule.radius)


def _warn_bare_links(
    frames: dict[str, tuple[int, FloatArray]],
    capsules: list[list[_Capsule]],
    urdf: Path,
    link_radius: float,
) -> None:
    """A `RobotModelWarning` for each chain link that carries no collision shape: it is named by
    the URDF link its joint moves, and gets the default segment."""
    carried: dict[int, list[str]] = {}
    for name, (index, _) in frames.items():
        carried.setdefault(index, []).append(name)
    for index, shapes in enumerate(capsules):
        if shapes:
            continue
        names = carried[index]  # the link its joint moves first, then links fixed to it
        warnings.warn(
            f"{urdf}: link {brief_repr(names[0])} has no collision sphere, "
            f"cylinder, capsule, box or mesh: its default segment of radius "
            f"{link_radius:g} is used",
            RobotModelWarning,
            stacklevel=4,  # _warn_bare_links <- _urdf_capsules <- load_urdf <- its caller
        )


def load_urdf(
    path: str | Path,
    base_link: str,
    tip_link: str,
    link_radius: float = 0.0,
    collision: CollisionModel = "urdf",
    rail: Rail | None = None,
) -> Chain:
    """The serial chain of a URDF from ``base_link`` to ``tip_link`` (see the module docstring).

    Args:
        path: the URDF file (lengths in its unit, metres by the URDF convention).
        base_link, tip_link: link names; the tip is the origin of ``tip_link``.
        link_radius: radius of the default segment of a link without collision spheres,
            cylinders, boxes or meshes (all links with ``collision="segments"``).
        collision: ``"urdf"`` to use the file's collision elements, ``"segments"`` for the
            paper's segment envelope everywhere.
        rail: mount the base on a linear axis (a prismatic joint first in q).

    Raises:
        RobotModelError: naming the field (``file``, ``base_link``, ``tip_link``) and the problem
            (for a mesh: the URDF, the link, the mesh's URI and why it cannot be used).

    Warns:
        RobotModelWarning: for each chain link with no collision shape sidestep reads (with
            ``collision="urdf"``).
    """
    robot = _parse(Path(path))
    joints = _walk(_joint_path(robot, base_link, tip_link), base_link, tip_link)
    _attach_fixed(robot, joints.frames)
    if rail is not None:
        _mount_on_rail(joints, rail)
    chain_types = np.array(joints.types, dtype=np.int64)
    T_parent_joint = np.stack(joints.T_parents)
    n = len(joints.types)
    shapes = (
        _urdf_capsules(robot, joints.frames, n, Path(path), float(link_radius))
        if collision == "urdf"
        else _Shapes([[] for _ in range(n)], [[] for _ in range(n)], [], [])
    )
    defaults = link_segments(
        chain_types, T_parent_joint, joints.T_tip, np.full(n, float(link_radius))
    )
    bodies, names = _bodies(shapes, defaults, _moved_links(joints.frames, n))
    return Chain(
        name=robot.robot.name + ("-on-rail" if rail is not None else ""),
        joint_types=chain_types,
        joint_axes=np.array(joints.axes),
        T_parent_joint=T_parent_joint,
        T_last_tip=joints.T_tip,
        link_radii=np.full(n, float(link_radius)),
        task_rows=np.array([0, 1, 2]),
        joint_names=tuple(joints.names),
        lower=np.array(joints.lower, dtype=float),
        upper=np.array(joints.upper, dtype=float),
        velocity_limits=np.array(joints.speed, dtype=float),
        bodies=bodies,
        length_unit="m",
        base_bodies=_base_bodies(shapes.base),
        body_names=names + tuple(shapes.base_names),
    )


@dataclass
class _Joints:
    """The moving joints of a base-to-tip path, base first, as `Chain`'s fields want them.

    Attributes:
        types: `REVOLUTE` or `PRISMATIC` per joint.
        axes: each joint's axis in its own frame, shape (3,) each.
        T_parents: each joint's frame in the previous joint's (the base for the first),
            fixed joints before it folded in, shape (4, 4) each.
        names, lower, upper, speed: the URDF's joint names and limits (length unit or rad;
            length/s or rad/s).
        frames: link name -> (index of the moving joint whose frame carries it, -1 for the
            base; that frame to the link's, shape (4, 4)).
        T_tip: the tip link's frame in the last joint's, shape (4, 4).
    """

    frames: dict[str, tuple[int, FloatArray]]
    types: list[int] = field(default_factory=list)
    axes: list[FloatArray] = field(default_factory=list)
    T_parents: list[FloatArray] = field(default_factory=list)
    names: list[str] = field(default_factory=list)
    lower: list[float] = field(default_factory=list)
    upper: list[float] = field(default_factory=list)
    speed: list[float] = field(default_factory=list)
    T_tip: FloatArray = field(default_factory=lambda: np.eye(4))


def _walk(path_joints: list[Any], base_link: str, tip_link: str) -> _Joints:
    """The moving joints along ``path_joints`` (base to tip), fixed joints folded into the
    transforms around them; RobotModelError on a mimic, floating or planar joint, a zero axis
    or no moving joint at all."""
    joints = _Joints(frames={base_link: (-1, np.eye(4))})
    T_acc = np.eye(4)
    for joint in path_joints:
        T_acc = T_acc @ _origin(joint.origin)
        if joint.mimic is not None:
            raise RobotModelError(
                "file", f"joint {brief_repr(joint.name)} mimics another: not supported"
            )
        if joint.type == "fixed":
            joints.frames[joint.child] = (len(joints.types) - 1, T_acc.copy())
            continue
        if joint.type not in _MOVING:
            raise RobotModelError(
                "file",
                f"joint {brief_repr(joint.name)} has type {brief_repr(joint.type)}, not supported "
                "(revolute, continuous, prismatic, fixed)",
            )
        axis = np.asarray(joint.axis, dtype=float)
        if not np.linalg.norm(axis) > 0:
            raise RobotModelError("file", f"joint {brief_repr(joint.name)} has a zero axis")
        joints.types.append(_MOVING[joint.type])
        joints.axes.append(axis)
        joints.T_parents.append(T_acc)
        joints.names.append(joint.name)
        low, high, top = _limits(joint)
        joints.lower.append(low)
        joints.upper.append(high)
        joints.speed.append(top)
        joints.frames[joint.child] = (len(joints.types) - 1, np.eye(4))
        T_acc = np.eye(4)
    if not joints.types:
        raise RobotModelError(
            "tip_link", f"no movable joint between {brief_repr(base_link)} and it"
        )
    joints.T_tip = T_acc
    return joints


def _mount_on_rail(joints: _Joints, rail: Rail) -> None:
    """Put the rail's prismatic joint first in ``joints``; the base's links ride its carriage."""
    joints.types.insert(0, PRISMATIC)
    joints.axes.insert(0, np.asarray(rail.axis, dtype=float))
    joints.T_parents.insert(0, np.eye(4))
    joints.names.insert(0, "rail")
    joints.lower.insert(0, rail.travel[0])
    joints.upper.insert(0, rail.travel[1])
    joints.speed.insert(0, rail.speed)
    joints.frames = {name: (index + 1, T) for name, (index, T) in joints.frames.items()}


@dataclass
class _Shapes:
    """The capsules of a URDF's links: per moving joint those its frame carries (``own``,
    ``names``: each capsule's URDF link), and those fixed to the base (``base``, ``base_names``,
    in the base frame)."""

    own: list[list[_Capsule]]
    names: list[list[str]]
    base: list[_Capsule]
    base_names: list[str]


def _urdf_capsules(
    robot: yourdfpy.URDF,
    frames: dict[str, tuple[int, FloatArray]],
    n: int,
    urdf: Path,
    link_radius: float,
) -> _Shapes:
    """Per moving joint (``n`` of them), the capsules of every link its frame carries
    (`_capsules`), and the base's; warns for each joint that carries none (`_warn_bare_links`)."""
    shapes = _Shapes([[] for _ in range(n)], [[] for _ in range(n)], [], [])
    for name, (index, T) in frames.items():
        found = _capsules(robot.link_map[name], T, urdf)
        if index >= 0:
            shapes.own[index].extend(found)
            shapes.names[index].extend([name] * len(found))
        else:
            shapes.base.extend(found)
            shapes.base_names.extend([name] * len(found))
    _warn_bare_links(frames, shapes.own, urdf, link_radius)
    return shapes


def _moved_links(frames: dict[str, tuple[int, FloatArray]], n: int) -> list[str]:
    """Per moving joint, the URDF link it moves (the first link its frame carries)."""
    moved = [""] * n
    for name, (index, _) in reversed(frames.items()):
        if index >= 0:
            moved[index] = name
    return moved


def _bodies(shapes: _Shapes, defaults: Bodies, moved: list[str]) -> tuple[Bodies, tuple[str, ...]]:
    """The chain's collision bodies: each joint's capsules, or its default segment
    (``defaults``, one per joint) where it has none; and each one's URDF link (``moved``: the
    link each joint moves, a default segment's)."""
    links, starts, ends, radii, names = [], [], [], [], []
    for i, own in enumerate(shapes.own):
        default = (defaults.starts[i], defaults.ends[i], float(defaults.radii[i]))
        for (start, end, radius), name in zip(
            own or [default], shapes.names[i] or [moved[i]], strict=True
        ):
            links.append(i)
            starts.append(start)
            ends.append(end)
            radii.append(radius)
            names.append(name)
    bodies = Bodies(
        np.array(links, dtype=np.int64), np.array(starts), np.array(ends), np.array(radii)
    )
    return bodies, tuple(names)


def _base_bodies(base: list[_Capsule]) -> Bodies | None:
    """The base's capsules as `Bodies` on link -1 (None without any)."""
    if not base:
        return None
    return Bodies(
        np.full(len(base), -1, dtype=np.int64),
        np.array([start for start, _, _ in base]),
        np.array([end for _, end, _ in base]),
        np.array([radius for _, _, radius in base]),
    )
