"""What one simulated single support produces, whichever engine ran it, and the limits
that end it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

FALL_HIP_HEIGHT = 0.55
"""A fall: the hip below this many leg lengths above the sole."""
FALL_TRUNK_ANGLE = np.deg2rad(60.0)
"""A fall: the trunk further than this from the vertical (rad)."""
BLOWUP_RATE = 200.0
"""A blow-up: a joint or hip rate above this (rad/s or m/s)."""
TOUCHDOWN_AFTER = 0.3
"""Touchdown is looked for after this fraction of the step period."""


@dataclass
class SingleSupportResult:
    """One single support (paper coordinates, stance = leg 1)."""

    event: str  # "touchdown", "fall", "timeout" or "blowup"
    duration: float
    x: np.ndarray  # state at the event
    xdot: np.ndarray
    W_ss: float  # eq. (31), J
    step_length: float  # swing ankle ahead of the stance ankle at the event, m
    scuff_depth: float  # deepest swing sole below ground before touchdown, m (>= 0)
    min_vertical_reaction: float  # N
    max_friction_ratio: float  # max |r_x| / r_y
    knee_hyperextension: float  # max hyperextension of a free knee, rad (>= 0)
    reason: str = ""
    trace: dict = field(default_factory=dict, repr=False)  # t, x, xdot, reaction, ankle_torque, brake_torque
