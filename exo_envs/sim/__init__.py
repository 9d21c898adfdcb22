"""Engines of the single support: ``exact`` (the BVP's dynamics, compiled) and ``pybullet``
(the same URDF in PyBullet). Both return a :class:`SingleSupportResult`."""

from .exact import ExactEngine
from .result import SingleSupportResult
from .world import BipedWorld

__all__ = ["BipedWorld", "ExactEngine", "SingleSupportResult"]
