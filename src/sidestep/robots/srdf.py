"""The link pairs an SRDF file says never to check for self-collision (MoveIt's
``<disable_collisions link1="..." link2="..." reason="..."/>``); everything else in it is not read.
"""

from __future__ import annotations

import stat
from pathlib import Path

from sidestep.errors import RobotModelError, brief, brief_repr
from sidestep.limits import MAX_URDF_BYTES


def read_disabled_pairs(path: Path, links: set[str]) -> tuple[tuple[str, str], ...]:
    """The ``disable_collisions`` pairs of the SRDF at ``path``, as (link1, link2) names.

    Args:
        path: the SRDF file (at most `MAX_URDF_BYTES` bytes).
        links: the URDF's link names: each pair must name two of them.

    Raises:
        RobotModelError: field ``srdf`` for a file that cannot be read or is not XML, or
            ``srdf.disable_collisions[i].link1`` (``link2``) for a missing attribute or a link
            the URDF does not have; the reason names the file.
    """
    from lxml import etree

    try:
        info = path.stat()
    except OSError:
        raise RobotModelError("srdf", f"no such SRDF file: {path}") from None
    if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_URDF_BYTES:
        raise RobotModelError(
            "srdf", f"{path} is not a regular file of at most {MAX_URDF_BYTES:,} bytes"
        )
    try:
        root = etree.parse(str(path), etree.XMLParser(resolve_entities=False)).getroot()
    except (OSError, etree.XMLSyntaxError) as error:
        raise RobotModelError(
            "srdf", f"{path} is not valid XML ({brief(str(error), 200)})"
        ) from None
    pairs = []
    for i, element in enumerate(root.iter("disable_collisions")):
        names = []
        for attribute in ("link1", "link2"):
            field = f"srdf.disable_collisions[{i}].{attribute}"
            name = element.get(attribute)
            if not name:
                raise RobotModelError(field, f"{path}: missing")
            if name not in links:
                raise RobotModelError(field, f"{path}: no link {brief_repr(name)} in the URDF")
            names.append(name)
        pairs.append((names[0], names[1]))
    return tuple(pairs)


def urdf_link_names(path: Path) -> set[str]:
    """The names of every ``<link>`` of a URDF already loaded (`sidestep.robots.load_urdf`)."""
    from lxml import etree

    root = etree.parse(str(path), etree.XMLParser(resolve_entities=False)).getroot()
    return {name for link in root.iter("link") if (name := link.get("name"))}
