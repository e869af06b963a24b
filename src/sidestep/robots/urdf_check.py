"""A URDF's XML checked before yourdfpy reads it, so that every fault is named in URDF terms.

yourdfpy reads ``nan`` and ``inf`` as numbers and passes them on (a cylinder of NaN length is a
capsule no distance can see), stops on an empty ``<geometry/>`` with an IndexError, on a shape
without its radius with a KeyError, and keeps the last of two links of one name. `check_urdf`
refuses all of these with the element that is wrong: the link or joint by name, the element and
its attribute, and what was found there.

Checked: unique link and joint names; every joint's name, type, parent and child (links the
file defines); every
``<origin>`` (joints, collisions, visuals) and ``<axis>``: 3 finite numbers; joint limits finite;
every collision and visual ``<geometry>`` holding one shape whose sizes are finite and >= 0. All
lengths are at most `sidestep.limits.MAX_MAGNITUDE`.
"""

from __future__ import annotations

import math
from typing import Any

from sidestep.errors import RobotModelError, brief, brief_repr
from sidestep.limits import MAX_MAGNITUDE

#: The shapes of a ``<geometry>`` and their size attributes: (name, count of numbers, required).
_SHAPES: dict[str, tuple[tuple[str, int, bool], ...]] = {
    "sphere": (("radius", 1, True),),
    "cylinder": (("radius", 1, True), ("length", 1, True)),
    "box": (("size", 3, True),),
    "mesh": (("scale", 3, False),),
}


def check_urdf(root: Any, path: str) -> None:
    """Check the parsed URDF ``root`` (an lxml element) of the file ``path``.

    Raises:
        RobotModelError: field ``file``, the reason naming the file, the link or joint, the
            element and the attribute.
    """
    if root.tag != "robot":
        _fail(path, "the document", f"is <{brief(str(root.tag), 40)}>, not <robot>")
    links = _unique(root, "link", path)
    _unique(root, "joint", path)
    for link in root.iterfind("link"):
        where = f"link {brief_repr(link.get('name'))}"
        for kind in ("collision", "visual"):
            for k, element in enumerate(link.iterfind(kind)):
                _element(element, f"{where} <{kind}> {k + 1}", path)
    for joint in root.iterfind("joint"):
        where = f"joint {brief_repr(joint.get('name'))}"
        if not joint.get("type"):
            _fail(path, where, "has no type")
        for end in ("parent", "child"):
            child = joint.find(end)
            if child is None or not child.get("link"):
                _fail(path, where, f'needs <{end} link="..."/>')
            if child.get("link") not in links:
                name = brief_repr(child.get("link"))
                _fail(path, where, f"has {end} link {name}, which the file does not define")
        _numbers(joint.find("origin"), ("xyz", "rpy"), where, path)
        _numbers(joint.find("axis"), ("xyz",), where, path)
        limit = joint.find("limit")
        if limit is not None:
            for name in ("lower", "upper", "velocity", "effort"):
                _number_list(limit, name, 1, f"{where} <limit>", path, bound=math.inf)


def _fail(path: str, where: str, reason: str) -> None:
    raise RobotModelError("file", f"{path}: {where} {reason}")


def _unique(root: Any, kind: str, path: str) -> set[str]:
    """The names of the ``kind`` elements, each checked present and unique."""
    seen: set[str] = set()
    for element in root.iterfind(kind):
        name = element.get("name")
        if not name:
            _fail(path, f"a <{kind}>", "has no name")
        if name in seen:
            _fail(path, f"{kind} {brief_repr(name)}", "is defined twice (names must be unique)")
        seen.add(name)
    return seen


def _element(element: Any, where: str, path: str) -> None:
    """A ``<collision>`` or ``<visual>``: its origin and its one shape."""
    _numbers(element.find("origin"), ("xyz", "rpy"), where, path)
    geometry = element.find("geometry")
    shapes = [] if geometry is None else [s for s in geometry if isinstance(s.tag, str)]
    if not shapes:
        _fail(path, where, "has no shape in <geometry> (sphere, cylinder, box or mesh)")
    shape = shapes[0]
    tag = "cylinder" if shape.tag == "capsule" else shape.tag
    for name, count, required in _SHAPES.get(tag, ()):
        if required and shape.get(name) is None:
            _fail(path, where, f"<{shape.tag}> has no {name}")
        values = _number_list(shape, name, count, f"{where} <{shape.tag}>", path)
        if any(v < 0 for v in values):
            _fail(path, f"{where} <{shape.tag}>", f"{name} must be >= 0, got {values}")


def _numbers(element: Any, attributes: tuple[str, ...], where: str, path: str) -> None:
    if element is not None:
        for name in attributes:
            _number_list(element, name, 3, f"{where} <{element.tag}>", path)


def _number_list(
    element: Any, name: str, count: int, where: str, path: str, bound: float = MAX_MAGNITUDE
) -> list[float]:
    """The attribute ``name`` of ``element`` as ``count`` finite numbers within ``bound`` (an
    absent attribute: none)."""
    text = element.get(name)
    if text is None:
        return []
    parts = text.split()
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        what = "a finite number" if count == 1 else f"{count} finite numbers"
        _fail(path, where, f"{name} must be {what}, got {brief_repr(text)}")
    if any(abs(v) > bound for v in values):
        _fail(path, where, f"{name} must be at most {bound:g} in size, got {brief_repr(text)}")
    return values
