"""URDF of Soliman et al.'s lumped human + exoskeleton (x forward, y left, z up): a floating
``pelvis`` (the upper body) and per leg ``<side>_hip_fe`` (about y) -> ``<side>_hip_aa``
(about x) -> ``<side>_knee_fe`` (y) -> ``<side>_ankle_dpf`` (y) -> a box foot with a
``<side>_sole`` frame under the ankle. Flexion of hip and knee, dorsiflexion of the ankle
are positive about +y for the hip and ankle and -y for the knee (a bent knee is positive).
Only the feet have collision shapes; the pelvis, thighs and shanks have visual shapes only
(PyBullet's camera draws them; Pinocchio and the physics ignore them)."""

from __future__ import annotations

from .parameters import Exo3DParameters, Segment

_LIMITS = {"hip_fe": (-0.8, 1.6), "hip_aa": (-0.5, 0.5), "knee_fe": (0.0, 2.0), "ankle_dpf": (-0.7, 0.7)}
"""Joint ranges (rad), human-like (the paper's ROM comes from the human joint limits)."""
EFFORT = {"hip_fe": 300.0, "hip_aa": 300.0, "knee_fe": 300.0, "ankle_dpf": 200.0}
"""Motor torque limits (N m)."""
VELOCITY = 6.0
"""Motor velocity limit (rad/s)."""


def _inertial(seg: Segment, xyz: str) -> str:
    ixx, iyy, izz = seg.inertia
    return (
        f'<inertial><origin xyz="{xyz}"/><mass value="{seg.mass:.9g}"/>'
        f'<inertia ixx="{ixx:.9g}" iyy="{iyy:.9g}" izz="{izz:.9g}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def _tiny() -> str:
    return (
        '<inertial><mass value="0.01"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


_COLOURS = {"left": "0.12 0.47 0.71 1", "right": "1.0 0.5 0.05 1", "pelvis": "0.3 0.3 0.3 1"}
"""Visual colours (rgba): the left leg blue, the right orange, as in the planar figures."""


def _visual_rod(length: float, side: str, radius: float = 0.04) -> str:
    """A cylinder from the link's joint down its -z axis."""
    return (
        f'<visual><origin xyz="0 0 {-length / 2:.9g}"/><geometry><cylinder radius="{radius}" length="{length:.9g}"/>'
        f'</geometry><material name="{side}"><color rgba="{_COLOURS[side]}"/></material></visual>'
    )


def exo3d_urdf(p: Exo3DParameters) -> str:
    s = p.segments
    up = s["upper_body"]
    parts = [
        '<?xml version="1.0"?><robot name="exo_gym_exo3d">',
        f'<link name="pelvis">{_inertial(up, f"0 0 {up.com}")}<visual><origin xyz="0 0 {up.com}"/>'
        f'<geometry><box size="0.2 {p.hip_width + 0.1:.9g} {2 * up.com:.9g}"/></geometry>'
        f'<material name="pelvis"><color rgba="{_COLOURS["pelvis"]}"/></material></visual></link>',
    ]
    for side, sign in (("left", 1), ("right", -1)):
        th, sh, ft = s["thigh"], s["shank"], s["foot"]
        fx = p.foot_length / 2 - p.heel  # box centre ahead of the ankle
        box = (
            f'<origin xyz="{fx:.9g} 0 {-p.ankle_height + 0.02:.9g}"/>'
            f'<geometry><box size="{p.foot_length} {p.foot_width} 0.04"/></geometry>'
        )

        def joint(name, parent, child, xyz, axis):
            lo, hi = _LIMITS[name]
            return (
                f'<joint name="{side}_{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
                f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>'
                f'<limit lower="{lo}" upper="{hi}" effort="{EFFORT[name]}" velocity="{VELOCITY}"/></joint>'
            )

        parts += [
            f'<link name="{side}_hip_link">{_tiny()}</link>',
            joint("hip_fe", "pelvis", f"{side}_hip_link", f"0 {sign * p.hip_width / 2:.9g} 0", "0 -1 0"),
            f'<link name="{side}_thigh">{_inertial(th, f"0 0 {-th.com:.9g}")}{_visual_rod(th.length, side)}</link>',
            joint("hip_aa", f"{side}_hip_link", f"{side}_thigh", "0 0 0", f"{sign} 0 0"),
            f'<link name="{side}_shank">{_inertial(sh, f"0 0 {-sh.com:.9g}")}'
            f"{_visual_rod(sh.length, side, 0.03)}</link>",
            joint("knee_fe", f"{side}_thigh", f"{side}_shank", f"0 0 {-th.length:.9g}", "0 1 0"),
            f'<link name="{side}_foot">{_inertial(ft, f"{fx:.9g} 0 {-p.ankle_height / 2:.9g}")}'
            f"<visual>{box}</visual><collision>{box}</collision></link>",
            joint("ankle_dpf", f"{side}_shank", f"{side}_foot", f"0 0 {-sh.length:.9g}", "0 -1 0"),
            f'<link name="{side}_sole"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" '
            f'iyz="0"/></inertial></link>',
            f'<joint name="{side}_sole_fixed" type="fixed"><parent link="{side}_foot"/><child link="{side}_sole"/>'
            f'<origin xyz="0 0 {-p.ankle_height:.9g}"/></joint>',
        ]
    parts.append("</robot>")
    return "\n".join(parts)
