"""Engines of the single support, all behind one protocol
(:class:`~exo_envs.sim.engine.SingleSupportEngine`): seed 000's ``ExactEngine`` (the BVP's
dynamics, compiled) and ``BipedWorld`` (the same URDF in PyBullet); seed 001's
``AssistEngine`` and ``AssistWorld`` (:mod:`exo_envs.sim.assist`,
:mod:`exo_envs.sim.assist_world`). Each returns a :class:`SingleSupportResult`."""

from .engine import BatchedEngine, SingleSupportEngine
from .exact import ExactEngine
from .result import SingleSupportResult
from .world import BipedWorld

__all__ = ["BatchedEngine", "BipedWorld", "ExactEngine", "SingleSupportEngine", "SingleSupportResult"]
