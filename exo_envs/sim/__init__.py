"""Engines of the single support, all behind one protocol
(:class:`~exo_envs.sim.engine.SingleSupportEngine`): Aoustin & Formalskii 2017's ``ExactEngine`` (the BVP's
dynamics, compiled) and ``BipedWorld`` (the same URDF in PyBullet); Aoustin 2015's
``AssistEngine`` and ``AssistWorld`` (:mod:`exo_envs.sim.assist`,
:mod:`exo_envs.sim.assist_world`). Each returns a :class:`SingleSupportResult`.

BrakeWalk-v0's torque-level single support: :mod:`exo_envs.sim.torque` (plain),
:mod:`exo_envs.sim.torque_compiled` with :mod:`exo_envs.sim.brakes` (compiled) and
:mod:`exo_envs.sim.brake_world` (PyBullet)."""

from .engine import BatchedEngine, SingleSupportEngine
from .exact import ExactEngine, single_supports
from .result import SingleSupportResult


def __getattr__(name):
    if name == "BipedWorld":  # PyBullet (the 'pybullet' extra) only when asked for
        from .world import BipedWorld

        return BipedWorld
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "BatchedEngine",
    "BipedWorld",
    "ExactEngine",
    "SingleSupportEngine",
    "SingleSupportResult",
    "single_supports",
]
