"""Which methods take obstacle shapes (boxes, planes) and point clouds, and the refusal of the
others."""

from __future__ import annotations

from sidestep.control.methods import METHODS, get_method
from sidestep.errors import ShapeUnsupportedError
from sidestep.geometry.obstacles import Obstacles


def takes_shapes(method: str) -> bool:
    """True for the methods of the velocity-law kernel (`Method.configure`), which see every
    shape through its proxies (`sidestep.geometry.proxies`); the peers (NEO, mink, pink) and the
    whole-path planners (``global``, ``gp-wadv+global``) take spheres only."""
    return get_method(method).configure is not None


def check_shapes(obstacles: Obstacles, method: str) -> None:
    """Refuse a method that cannot take the obstacles' shapes or point clouds.

    Raises:
        ShapeUnsupportedError: naming the method and the first shape (or cloud).
    """
    if (obstacles.shapes or obstacles.clouds) and not takes_shapes(method):
        kernel = ", ".join(name for name in METHODS if takes_shapes(name))
        raise ShapeUnsupportedError(method, obstacles.label(len(obstacles.spheres)), kernel)
