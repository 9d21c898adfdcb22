"""Seed 002's trajectory baseline: the analytic ZMP gait generator, the task-prioritised
IK and their tracking in PyBullet. ``python -m baselines.zmp --help``."""

from .generator import ZMPGait
from .ik import PrioritisedIK

__all__ = ["PrioritisedIK", "ZMPGait"]
