"""Aoustin 2015: the planar biped with feet in a wearable walking-assist device (a seat, device
upper and lower legs closing two kinematic loops through the human legs, shoes)."""

from .parameters import (
    COORDINATES,
    DEVICE_JOINTS,
    HUMAN_JOINTS,
    JOINT_NAMES,
    AssistParameters,
    D,
    Foot,
    Segment,
    device_leg_scale,
    joint_variables,
    relabel_legs,
)
from .tree import AssistTree, close_device_leg

__all__ = [
    "COORDINATES",
    "D",
    "DEVICE_JOINTS",
    "HUMAN_JOINTS",
    "JOINT_NAMES",
    "AssistParameters",
    "AssistTree",
    "Foot",
    "Segment",
    "close_device_leg",
    "device_leg_scale",
    "joint_variables",
    "relabel_legs",
]
