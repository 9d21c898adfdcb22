"""Anatomical joint ranges in the sagittal plane, and a gait's joint angles read as flexion
(positive) and extension (negative), so that a gait can be checked over the whole step, not
only at its ends.

Ranges (deg), the normal active ranges of motion of the American Academy of Orthopaedic
Surgeons (AAOS, *Joint Motion: Method of Measuring and Recording*, 1965; the reference values
of Soucie et al., *Haemophilia* 17, 2011, are within a few degrees of them for adults):

======  =================  ==================
joint   extension (< 0)    flexion (> 0)
======  =================  ==================
hip     30                 120
knee    5 (hyperextension) 135
ankle   50 (plantarflexion) 20 (dorsiflexion)
======  =================  ==================

The knee's 5 deg of hyperextension are the "few degrees" a straight knee may pass; beyond
that the knee bends backwards. The device joints of Aoustin 2015 are held to the same ranges,
worn in parallel with the human joints (a reading: the paper gives no device ranges).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ANATOMICAL_RANGES = {"hip": (-30.0, 120.0), "knee": (-5.0, 135.0), "ankle": (-50.0, 20.0)}
"""(least, largest) angle in deg of each joint kind, flexion (dorsiflexion) positive."""


@dataclass(frozen=True)
class RangeCheck:
    """One joint over a step: its least and largest angle (deg) against its range."""

    joint: str
    least: float
    largest: float
    low: float
    high: float

    @property
    def margin(self) -> float:
        """Degrees inside the range at the worst instant (< 0: outside)."""
        return min(self.least - self.low, self.high - self.largest)

    @property
    def ok(self) -> bool:
        return self.margin >= 0


def range_checks(angles: dict[str, np.ndarray], ranges: dict = ANATOMICAL_RANGES) -> dict[str, RangeCheck]:
    """Each joint's angles over a step (rad, flexion positive; named "<side> <kind>", the kind
    a key of ``ranges``) against its range."""
    out = {}
    for name, a in angles.items():
        low, high = ranges[name.split()[-1]]
        deg = np.rad2deg(np.asarray(a, float))
        out[name] = RangeCheck(name, float(deg.min()), float(deg.max()), low, high)
    return out


def biped_anatomical_angles(x: np.ndarray) -> dict[str, np.ndarray]:
    """Aoustin & Formalskii 2017's joints as flexion angles (rad) from paper coordinates (..., 7) (absolute
    angles from the upward vertical, counter-clockwise positive, the biped walking to +x):
    a knee flexes when the knee moves ahead of its thigh-shin line, a hip when its thigh
    swings ahead of the trunk; the stance ankle dorsiflexes when the shin tilts forward over
    the flat stance foot. The swing foot is massless and has no angle: no swing ankle."""
    q1, q2, q3, q4, q5 = (np.asarray(x)[..., i] for i in range(5))
    return {
        "stance knee": q2 - q1,
        "swing knee": q3 - q4,
        "stance hip": q2 - q5,
        "swing hip": q3 - q5,
        "stance ankle": -q1,
    }


def assist_anatomical_angles(x: np.ndarray) -> dict[str, np.ndarray]:
    """Aoustin 2015's twelve joints as flexion angles (rad) from its coordinates (..., 15), read
    as :func:`biped_anatomical_angles` reads Aoustin & Formalskii 2017's (the feet's angles q6, q7 from the
    horizontal, counter-clockwise: toes up), the device's on its own links (each device
    knee ahead when it flexes)."""
    from .assist.parameters import Q1, Q2, Q3, Q4, Q5, Q6, Q7, Q8, Q11, Q91, Q92, Q101, Q102

    q = np.asarray(x)
    return {
        "stance knee": q[..., Q2] - q[..., Q1],
        "swing knee": q[..., Q3] - q[..., Q4],
        "stance hip": q[..., Q2] - q[..., Q5],
        "swing hip": q[..., Q3] - q[..., Q5],
        "stance ankle": q[..., Q6] - q[..., Q1],
        "swing ankle": q[..., Q7] - q[..., Q4],
        "device stance knee": q[..., Q91] - q[..., Q8],
        "device swing knee": q[..., Q101] - q[..., Q11],
        "device stance hip": q[..., Q92] - q[..., Q5],
        "device swing hip": q[..., Q102] - q[..., Q5],
        "device stance ankle": q[..., Q6] - q[..., Q8],
        "device swing ankle": q[..., Q7] - q[..., Q11],
    }
