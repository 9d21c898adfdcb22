"""Physical parameters of the biped with the wearable walking-assist device (Aoustin 2015,
section 2.1 and Table 1), its coordinates (section 2.2) and joint variables (section 4).

Readings of [A15]'s text (the project's design notes list them):

- Table 1's seat row names its inertia ``I^T = 0.3``: read as the seat's own central moment.
  Every moment of Table 1 is read as central (the paper does not say "about the joint" as
  Aoustin & Formalskii 2017 does).
- The foot's centre of mass (s_px, s_py) is read as s_px ahead of the ankle and s_py above
  the sole; the ankle is l_p = 0.072 m ahead of the heel and H_p = 0.064 m above the sole;
  the toe is L_p - l_p ahead of the ankle.
- **The loops do not close with Table 1's device legs and a straight human leg**: the device
  leg reaches l_1 + l_2 = 0.7565 m from its seat joint (l_3 = 0.1 m below the hip) to the
  shoe, which is 0.807 m away when the leg is straight. The device's upper and lower legs
  are read ``device_leg_scale`` times longer (their centres of mass scaled alike), the scale
  chosen so that a straight leg bends the device knee by ``device_knee_flexion`` (15 deg,
  scale 1.076): :func:`device_leg_scale`. ``baselines.assist`` shows what it moves.
- The joint list repeats theta_4..theta_6 as theta_10..theta_12; by symmetry with
  theta_7..theta_9 (ankle, knee, hip of the stance device leg) the swing device leg's are
  theta_10 = q102 - q5 (hip), theta_11 = q11 - q101 (knee), theta_12 = q7 - q11 (ankle).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..parameters import GRAVITY

COORDINATES = ("q1", "q2", "q3", "q4", "q5", "q6", "q7", "q8", "q91", "q92", "q101", "q102", "q11", "x", "y")
"""The generalised vector x of section 2.2 (15): q1, q2 stance shin and thigh, q3, q4 swing
thigh and shin, q5 trunk and seat, q6, q7 stance and swing feet, q8 stance device lower
leg, q91/q92 lower/upper halves of the stance device upper leg (the cut), q101/q102 the
swing side's, q11 swing device lower leg; (x, y) the hip."""
(Q1, Q2, Q3, Q4, Q5, Q6, Q7, Q8, Q91, Q92, Q101, Q102, Q11, X_HIP, Y_HIP) = range(15)
N_COORDINATES = 15
ANGLES = slice(0, 13)

JOINT_NAMES = (
    "stance ankle",
    "stance knee",
    "stance hip",
    "swing hip",
    "swing knee",
    "swing ankle",
    "device stance ankle",
    "device stance knee",
    "device stance hip",
    "device swing hip",
    "device swing knee",
    "device swing ankle",
)
"""theta_1..theta_12 of section 4 (1-6 the human's, 7-12 the device's)."""

# theta_i = sum_k (sign, coordinate) (section 4, with the swing device joints read by symmetry)
_THETA = (
    ((1, Q1), (-1, Q6)),
    ((1, Q2), (-1, Q1)),
    ((1, Q5), (-1, Q2)),
    ((1, Q3), (-1, Q5)),
    ((1, Q4), (-1, Q3)),
    ((1, Q7), (-1, Q4)),
    ((1, Q8), (-1, Q6)),
    ((1, Q91), (-1, Q8)),
    ((1, Q5), (-1, Q92)),
    ((1, Q102), (-1, Q5)),
    ((1, Q11), (-1, Q101)),
    ((1, Q7), (-1, Q11)),
)
D = np.zeros((N_COORDINATES, 12))
for _i, _terms in enumerate(_THETA):
    for _sign, _k in _terms:
        D[_k, _i] = _sign
"""The virtual-work map of eqs. (5)-(6): delta theta = D^T delta x, generalised force D Gamma."""

HUMAN_JOINTS = tuple(range(6))
DEVICE_JOINTS = tuple(range(6, 12))

_RELABEL = [Q4, Q3, Q2, Q1, Q5, Q7, Q6, Q11, Q101, Q102, Q91, Q92, Q8, X_HIP, Y_HIP]


def relabel_legs(x: np.ndarray) -> np.ndarray:
    """Swap stance and swing roles after an impact (an involution; positions or rates)."""
    return np.asarray(x)[..., _RELABEL]


def joint_variables(x: np.ndarray) -> np.ndarray:
    """theta_1..theta_12 (or their rates) of section 4."""
    return np.asarray(x)[..., :N_COORDINATES] @ D


@dataclass(frozen=True)
class Segment:
    """One row of Table 1: mass (kg), length (m), central moment (kg m^2), centre of mass
    distance (m) from the joint the paper measures it from."""

    mass: float
    length: float
    inertia: float
    com: float


@dataclass(frozen=True)
class Foot:
    """Foot and shoe of Table 1 (one rigid body): sole length L_p, ankle l_p ahead of the
    heel and H_p above the sole, centre of mass s_px ahead of the ankle, s_py above the sole."""

    mass: float = 0.678
    sole_length: float = 0.207  # L_p
    heel: float = 0.072  # l_p
    ankle_height: float = 0.064  # H_p
    inertia: float = 0.012
    com_forward: float = 0.0135  # s_px
    com_height: float = 0.0321  # s_py

    @property
    def toe(self) -> float:
        return self.sole_length - self.heel


@dataclass(frozen=True)
class AssistParameters:
    """Table 1 of Aoustin 2015 and the device-leg reading (module docstring)."""

    foot: Foot = Foot()
    shin: Segment = Segment(4.6, 0.497, 0.0521, 0.324)  # s_s from the knee
    thigh: Segment = Segment(8.6, 0.41, 0.7414, 0.18)  # s_t from the hip
    trunk: Segment = Segment(17.5, 0.625, 11.3, 0.386)  # s_T from the hip, head included
    seat: Segment = Segment(2.0, 0.1, 0.3, 0.05)  # l_3 hip to seat joint, s_3 from the seat joint
    upper_leg: Segment = Segment(3.0, 0.392, 0.04, 0.1127)  # s_1 from the seat joint
    lower_leg: Segment = Segment(2.0, 0.3645, 0.02, 0.169)  # s_2 from the device knee
    device_knee_flexion: float = float(np.deg2rad(15.0))
    gravity: float = GRAVITY

    @property
    def leg_length(self) -> float:
        return self.shin.length + self.thigh.length

    @property
    def total_mass(self) -> float:
        legs = 2 * (self.foot.mass + self.shin.mass + self.thigh.mass + self.upper_leg.mass + self.lower_leg.mass)
        return legs + self.trunk.mass + self.seat.mass

    def device_legs(self) -> tuple[Segment, Segment]:
        """The device's upper and lower legs as read (``device_leg_scale`` applied)."""
        k = device_leg_scale(self)
        return tuple(
            dataclasses.replace(s, length=k * s.length, com=k * s.com) for s in (self.upper_leg, self.lower_leg)
        )

    def replace(self, **changes) -> "AssistParameters":
        return dataclasses.replace(self, **changes)


def device_leg_scale(p: AssistParameters) -> float:
    """The factor on Table 1's device leg lengths with which a straight human leg, the seat
    joint l_3 below the hip on the leg's line, bends the device knee by
    ``p.device_knee_flexion``: law of cosines on (k l_1, k l_2, l_s + l_t - l_3)."""
    l1, l2 = p.upper_leg.length, p.lower_leg.length
    reach = p.leg_length - p.seat.length
    return float(reach / np.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * np.cos(p.device_knee_flexion)))
