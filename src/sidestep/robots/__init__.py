"""Kinematic chains: the frozen `Chain`, its kernels, the built-in models and URDF import."""

from sidestep.robots.chain import POSE_ROWS, PRISMATIC, REVOLUTE, Bodies, Chain, ChainArrays
from sidestep.robots.models import BUILTIN_ARMS, builtin_arm, iiwa14, panda, planar, sliding
from sidestep.robots.urdf import Rail, load_urdf

__all__ = [
    "BUILTIN_ARMS",
    "POSE_ROWS",
    "PRISMATIC",
    "REVOLUTE",
    "Bodies",
    "Chain",
    "ChainArrays",
    "Rail",
    "builtin_arm",
    "iiwa14",
    "load_urdf",
    "panda",
    "planar",
    "sliding",
]
