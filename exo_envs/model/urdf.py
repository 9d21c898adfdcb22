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


def _inertial(mass: float, com_z: float, inertia: float) -> str:
    # Planar motion only uses i_yy; the other two moments are set equal to keep the
    # body physically valid for PyBullet.
    return (
        f'<inertial><origin xyz="0 0 {com_z:.12g}"/><mass value="{mass:.12g}"/>'
        f'<inertia ixx="{inertia:.12g}" iyy="{inertia:.12g}" izz="{inertia:.12g}" '
        'ixy="0" ixz="0" iyz="0"/></inertial>'
    )


_MASSLESS = _inertial(0.0, 0.0, 0.0)  # explicit: PyBullet gives a link without <inertial> 1 kg


def _link(name: str, inertial: str = "") -> str:
    return f'<link name="{name}">{inertial}</link>'


def _joint(name: str, kind: str, parent: str, child: str, z: float = 0.0, axis: str = "0 1 0") -> str:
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
        _link(f"thigh_{i}", _inertial(thigh.mass, -thigh.com, thigh.inertia)),
        _joint(f"hip_{i}", "revolute", "trunk", f"thigh_{i}"),
        _link(f"shin_{i}", _inertial(shin.mass, -shin.com, shin.inertia)),
        _joint(f"knee_{i}", "revolute", f"thigh_{i}", f"shin_{i}", z=-thigh.length),
        _link(f"ankle_{i}", _MASSLESS),
        _joint(f"ankle_{i}_fixed", "fixed", f"shin_{i}", f"ankle_{i}", z=-shin.length),
    ]


def biped_urdf(model: BipedModel, carrier_mass: float = 0.0) -> str:
    """URDF text of the combined biped (hip at the origin of the ``trunk`` link)."""
    carrier = _inertial(carrier_mass, 0.0, carrier_mass * 1e-3) if carrier_mass > 0 else _MASSLESS
    parts = [
        f'<?xml version="1.0"?><robot name="exo_gym_biped_{model.device}">',
        _link("base", _MASSLESS),
        _link("carrier_x", carrier),
        _joint("base_x", "prismatic", "base", "carrier_x", axis="1 0 0"),
        _link("carrier_z", carrier),
        _joint("base_z", "prismatic", "carrier_x", "carrier_z", axis="0 0 1"),
        _link("trunk", _inertial(model.trunk.mass, model.trunk.com, model.trunk.inertia)),
        _joint("trunk_pitch", "revolute", "carrier_z", "trunk", axis="0 -1 0"),
        *_leg(1, model.thigh, model.shin),
        *_leg(2, model.thigh, model.shin),
        "</robot>",
    ]
    return "\n".join(parts)
