"""URDF of the assist device's equivalent tree (Aoustin 2015, section 2.2), generated from
:class:`AssistParameters`, for Pinocchio and PyBullet.

Tree: planar base (prismatic ``base_x``, ``base_z``: the hip) -> ``trunk_pitch`` about -y
(q5; the seat is rigid on the trunk, one link) -> per leg i: ``hip_i`` -> ``knee_i`` ->
``ankle_i`` (the foot and shoe) -> ``device_ankle_i`` (device lower leg) -> ``device_knee_i``
(the upper leg's lower half, to the cut); and from the trunk ``device_hip_i`` (the upper
leg's upper half, from the seat joint to the cut). Every revolute joint is about +y, so its
angle is the parent's absolute angle minus the child's (:data:`JOINT_ANGLES`). Massless
fixed frames: ``sole_i`` (under the ankle), ``cut_up_i`` and ``cut_low_i`` (the two sides of
the cut, which the loop constraints weld), ``head``.
"""

from __future__ import annotations

from ..parameters import combine
from ..urdf import MASSLESS_XML, inertial_xml, joint_xml, link_xml
from .parameters import Q1, Q2, Q3, Q4, Q5, Q6, Q7, Q8, Q11, Q91, Q92, Q101, Q102, X_HIP, Y_HIP, AssistParameters

LEGS = {
    1: dict(thigh=Q2, shin=Q1, foot=Q6, lower=Q8, low=Q91, up=Q92),
    2: dict(thigh=Q3, shin=Q4, foot=Q7, lower=Q11, low=Q101, up=Q102),
}

JOINT_ANGLES = {"base_x": ((1, X_HIP),), "base_z": ((1, Y_HIP),), "trunk_pitch": ((1, Q5),)}
for _i, _leg in LEGS.items():
    JOINT_ANGLES |= {
        f"hip_{_i}": ((1, Q5), (-1, _leg["thigh"])),
        f"knee_{_i}": ((1, _leg["thigh"]), (-1, _leg["shin"])),
        f"ankle_{_i}": ((1, _leg["shin"]), (-1, _leg["foot"])),
        f"device_ankle_{_i}": ((1, _leg["foot"]), (-1, _leg["lower"])),
        f"device_knee_{_i}": ((1, _leg["lower"]), (-1, _leg["low"])),
        f"device_hip_{_i}": ((1, Q5), (-1, _leg["up"])),
    }
"""Each URDF joint's value as a signed sum of paper coordinates."""


def assist_urdf(p: AssistParameters, carrier_mass: float = 0.0) -> str:
    """URDF text of the tree (hip at the ``trunk`` link's origin)."""
    upper, lower = p.device_legs()
    f = p.foot
    trunk = combine(
        "trunk",
        p.trunk.length,
        [(p.trunk.mass, p.trunk.com, p.trunk.inertia), (p.seat.mass, -(p.seat.length - p.seat.com), p.seat.inertia)],
    )
    carrier = inertial_xml(carrier_mass, 0.0, carrier_mass * 1e-3) if carrier_mass > 0 else MASSLESS_XML
    parts = [
        '<?xml version="1.0"?><robot name="exo_gym_assist">',
        link_xml("base", MASSLESS_XML),
        link_xml("carrier_x", carrier),
        joint_xml("base_x", "prismatic", "base", "carrier_x", axis="1 0 0"),
        link_xml("carrier_z", carrier),
        joint_xml("base_z", "prismatic", "carrier_x", "carrier_z", axis="0 0 1"),
        link_xml("trunk", inertial_xml(trunk.mass, trunk.com, trunk.inertia)),
        joint_xml("trunk_pitch", "revolute", "carrier_z", "trunk", axis="0 -1 0"),
        link_xml("head", MASSLESS_XML),
        joint_xml("head_fixed", "fixed", "trunk", "head", z=p.trunk.length),
    ]
    for i in LEGS:
        parts += [
            link_xml(f"thigh_{i}", inertial_xml(p.thigh.mass, -p.thigh.com, p.thigh.inertia)),
            joint_xml(f"hip_{i}", "revolute", "trunk", f"thigh_{i}"),
            link_xml(f"shin_{i}", inertial_xml(p.shin.mass, -p.shin.com, p.shin.inertia)),
            joint_xml(f"knee_{i}", "revolute", f"thigh_{i}", f"shin_{i}", z=-p.thigh.length),
            link_xml(f"foot_{i}", inertial_xml(f.mass, f.com_height - f.ankle_height, f.inertia, com_x=f.com_forward)),
            joint_xml(f"ankle_{i}", "revolute", f"shin_{i}", f"foot_{i}", z=-p.shin.length),
            link_xml(f"sole_{i}", MASSLESS_XML),
            joint_xml(f"sole_{i}_fixed", "fixed", f"foot_{i}", f"sole_{i}", z=-f.ankle_height),
            link_xml(f"device_lower_{i}", inertial_xml(lower.mass, lower.length - lower.com, lower.inertia)),
            joint_xml(f"device_ankle_{i}", "revolute", f"foot_{i}", f"device_lower_{i}"),
            link_xml(
                f"device_upper_low_{i}", inertial_xml(upper.mass / 2, upper.length - upper.com, upper.inertia / 2)
            ),
            joint_xml(f"device_knee_{i}", "revolute", f"device_lower_{i}", f"device_upper_low_{i}", z=lower.length),
            link_xml(f"cut_low_{i}", MASSLESS_XML),
            joint_xml(f"cut_low_{i}_fixed", "fixed", f"device_upper_low_{i}", f"cut_low_{i}", z=upper.length / 2),
            link_xml(f"device_upper_up_{i}", inertial_xml(upper.mass / 2, -upper.com, upper.inertia / 2)),
            joint_xml(f"device_hip_{i}", "revolute", "trunk", f"device_upper_up_{i}", z=-p.seat.length),
            link_xml(f"cut_up_{i}", MASSLESS_XML),
            joint_xml(f"cut_up_{i}_fixed", "fixed", f"device_upper_up_{i}", f"cut_up_{i}", z=-upper.length / 2),
        ]
    parts.append("</robot>")
    return "\n".join(parts)
