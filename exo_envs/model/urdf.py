"""URDF of the combined planar biped, generated from :class:`BipedModel`.

Tree: ``base`` (fixed) -> prismatic ``base_x`` (x_hip) -> prismatic ``base_z`` (y_hip) ->
revolute ``trunk_pitch`` about -y (the trunk angle q5) -> per leg ``hip_<i>`` and
``knee_<i>`` revolute about +y (their angles are theta2/theta3 and theta1/theta4 of eq. 4)
-> a massless fixed ``ankle_<i>`` link at the end of the shin. Feet have no joints
(DESIGN.md: a massless link would make the mass matrix singular). The sagittal plane is
x-z; the paper's y axis is the URDF's z axis.

``carrier_mass`` is the mass of the two links of the planar base; Pinocchio takes 0,
PyBullet needs a small positive value on every moving link.
"""

from __future__ import annotations

from .parameters import BipedModel, RigidLink

_JOINT_LIMIT = 3.0  # rad; wide, no limit is meant to be active


def inertial_xml(mass: float, com_z: float, inertia: float, com_x: float = 0.0) -> str:
    """A URDF <inertial>: planar motion only uses i_yy; the other two moments are set equal
    to keep the body physically valid for PyBullet."""
    return (
        f'<inertial><origin xyz="{com_x:.12g} 0 {com_z:.12g}"/><mass value="{mass:.12g}"/>'
        f'<inertia ixx="{inertia:.12g}" iyy="{inertia:.12g}" izz="{inertia:.12g}" '
        'ixy="0" ixz="0" iyz="0"/></inertial>'
    )


MASSLESS_XML = inertial_xml(0.0, 0.0, 0.0)  # explicit: PyBullet gives a link without <inertial> 1 kg


def link_xml(name: str, inertial: str = "") -> str:
    return f'<link name="{name}">{inertial}</link>'


def joint_xml(name: str, kind: str, parent: str, child: str, z: float = 0.0, axis: str = "0 1 0") -> str:
    limit = (
        f'<limit lower="{-_JOINT_LIMIT}" upper="{_JOINT_LIMIT}" effort="0" velocity="100"/>'
        if kind == "revolute"
        else '<limit lower="-1000" upper="1000" effort="0" velocity="100"/>'
        if kind == "prismatic"
        else ""
    )
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 {z:.12g}"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def _leg(i: int, thigh: RigidLink, shin: RigidLink) -> list[str]:
    return [
        link_xml(f"thigh_{i}", inertial_xml(thigh.mass, -thigh.com, thigh.inertia)),
        joint_xml(f"hip_{i}", "revolute", "trunk", f"thigh_{i}"),
        link_xml(f"shin_{i}", inertial_xml(shin.mass, -shin.com, shin.inertia)),
        joint_xml(f"knee_{i}", "revolute", f"thigh_{i}", f"shin_{i}", z=-thigh.length),
        link_xml(f"ankle_{i}", MASSLESS_XML),
        joint_xml(f"ankle_{i}_fixed", "fixed", f"shin_{i}", f"ankle_{i}", z=-shin.length),
    ]


def biped_urdf(model: BipedModel, carrier_mass: float = 0.0) -> str:
    """URDF text of the combined biped (hip at the origin of the ``trunk`` link)."""
    carrier = inertial_xml(carrier_mass, 0.0, carrier_mass * 1e-3) if carrier_mass > 0 else MASSLESS_XML
    parts = [
        f'<?xml version="1.0"?><robot name="exo_gym_biped_{model.device}">',
        link_xml("base", MASSLESS_XML),
        link_xml("carrier_x", carrier),
        joint_xml("base_x", "prismatic", "base", "carrier_x", axis="1 0 0"),
        link_xml("carrier_z", carrier),
        joint_xml("base_z", "prismatic", "carrier_x", "carrier_z", axis="0 0 1"),
        link_xml("trunk", inertial_xml(model.trunk.mass, model.trunk.com, model.trunk.inertia)),
        joint_xml("trunk_pitch", "revolute", "carrier_z", "trunk", axis="0 -1 0"),
        *_leg(1, model.thigh, model.shin),
        *_leg(2, model.thigh, model.shin),
        "</robot>",
    ]
    return "\n".join(parts)
