"""Kinematic chains: the frozen `Chain`, its kernels and the built-in models."""

from sidestep.robots.chain import PRISMATIC, REVOLUTE, Chain, ChainArrays
from sidestep.robots.models import planar, sliding

__all__ = ["PRISMATIC", "REVOLUTE", "Chain", "ChainArrays", "planar", "sliding"]
