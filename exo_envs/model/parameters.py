"""Physical parameters of the biped, the exoskeleton and the payload (Aoustin & Formalskii 2017, Table 1).

Everything is a frozen dataclass. :func:`build_model` combines the human links with the
exoskeleton links they are strapped to (summed mass, combined centre of mass, combined
central inertia by the parallel-axis theorem) and the payload into the five rigid links of
the planar chain that every other layer uses.

Inertia readings (see DESIGN.md, errata): Table 1 says that the moments of the trunk and
thighs are about the hip and those of the shins about the knee. ``"text"`` takes that
literally where it is physically possible (human trunk and thigh) and reads every other
value as central; ``"centroidal"`` reads every value as central.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

GRAVITY = 9.81
"""Gravitational acceleration (m/s^2)."""

DEVICES = ("none", "passive", "actuated")
INERTIA_READINGS = ("text", "centroidal")


@dataclass(frozen=True)
class LinkParameters:
    """One link of Table 1: mass (kg), length (m), inertia moment (kg m^2), centre of mass
    distance from the proximal joint (m): the knee for a shin, the hip for a thigh or the
    trunk. ``inertia_about`` says whether ``inertia`` is about that joint or central."""

    mass: float
    length: float
    inertia: float
    com: float
    inertia_about: str = "com"  # "com" or "joint"

    def central_inertia(self) -> float:
        """Moment about the link's own centre of mass (parallel-axis theorem)."""
        if self.inertia_about == "joint":
            return self.inertia - self.mass * self.com**2
        return self.inertia


@dataclass(frozen=True)
class SegmentSet:
    """Shin, thigh and trunk of one mechanism (the human or the exoskeleton)."""

    shin: LinkParameters
    thigh: LinkParameters
    trunk: LinkParameters


def human_parameters(inertia_reading: str = "text") -> SegmentSet:
    """Human links of Table 1 (75 kg, 1.75 m)."""
    _check_reading(inertia_reading)
    about = "joint" if inertia_reading == "text" else "com"
    return SegmentSet(
        shin=LinkParameters(mass=4.6, length=0.55, inertia=0.0521, com=0.324),
        thigh=LinkParameters(mass=8.6, length=0.45, inertia=0.75, com=0.18, inertia_about=about),
        trunk=LinkParameters(mass=48.6, length=0.75, inertia=11.3, com=0.386, inertia_about=about),
    )


def exoskeleton_parameters(mass_scale: float = 1.0) -> SegmentSet:
    """Exoskeleton links of Table 1 (14 kg in all; their moments can only be central), masses
    and moments times ``mass_scale``."""
    k = float(mass_scale)
    return SegmentSet(
        shin=LinkParameters(mass=1.0 * k, length=0.55, inertia=0.0260 * k, com=0.27),
        thigh=LinkParameters(mass=2.0 * k, length=0.45, inertia=0.0354 * k, com=0.225),
        trunk=LinkParameters(mass=8.0 * k, length=0.75, inertia=0.3817 * k, com=0.375),
    )


@dataclass(frozen=True)
class Payload:
    """Point mass carried on the trunk axis, ``offset`` metres above the hip (Fig. 1b)."""

    mass: float = 40.0
    offset: float = 0.1


@dataclass(frozen=True)
class FootGeometry:
    """Massless flat foot (section 3.2): heel at ``-heel`` and final COP at ``+toe`` along
    the sole from the ankle's projection; the ankle is ``ankle_height`` above the sole."""

    heel: float = 0.04  # l_f
    toe: float = 0.07  # L_f
    ankle_height: float = 0.07  # l_y


@dataclass(frozen=True)
class RigidLink:
    """A rigid link of the combined planar chain."""

    name: str
    mass: float
    length: float
    com: float  # distance from the proximal joint along the link (m)
    inertia: float  # central moment of inertia (kg m^2)


def combine(name: str, length: float, parts: list[tuple[float, float, float]]) -> RigidLink:
    """Rigidly strapped bodies on one axis, each ``(mass, com distance, central inertia)``,
    as one link: summed mass, combined centre of mass, parallel-axis central inertia."""
    mass = sum(m for m, _, _ in parts)
    com = sum(m * s for m, s, _ in parts) / mass
    inertia = sum(j + m * (s - com) ** 2 for m, s, j in parts)
    return RigidLink(name=name, mass=mass, length=length, com=com, inertia=inertia)


@dataclass(frozen=True)
class BipedModel:
    """The combined planar chain: links by role (shin, thigh, trunk incl. payload).

    ``device`` is ``"none"`` (biped alone), ``"passive"`` (strapped into the exoskeleton,
    stance knee braked) or ``"actuated"`` (same masses as ``"passive"``; the device may add
    impulses). Both legs are identical, so one shin and one thigh describe both.
    """

    device: str
    shin: RigidLink
    thigh: RigidLink
    trunk: RigidLink
    payload: Payload
    foot: FootGeometry
    inertia_reading: str
    gravity: float = GRAVITY
    human: SegmentSet = field(repr=False, default=None)  # type: ignore[assignment]
    exoskeleton: SegmentSet | None = field(repr=False, default=None)

    @property
    def has_exoskeleton(self) -> bool:
        return self.device != "none"

    @property
    def leg_length(self) -> float:
        return self.shin.length + self.thigh.length

    @property
    def total_mass(self) -> float:
        return 2 * self.shin.mass + 2 * self.thigh.mass + self.trunk.mass

    def replace(self, **changes) -> "BipedModel":
        return dataclasses.replace(self, **changes)


def build_model(
    device: str = "none",
    payload_mass: float = 40.0,
    payload_offset: float = 0.1,
    inertia_reading: str = "text",
    foot: FootGeometry | None = None,
    human: SegmentSet | None = None,
    exoskeleton_mass_scale: float = 1.0,
    link_mass_scale: float = 1.0,
) -> BipedModel:
    """The combined model for ``device`` (one of :data:`DEVICES`); ``human`` replaces the
    human links of Table 1 (for sensitivity studies); ``exoskeleton_mass_scale`` multiplies
    the exoskeleton links' masses and moments (a lighter or heavier device of the same shape;
    design studies); ``link_mass_scale`` every link's, the human's and the exoskeleton's,
    not the payload (a model error of a few percent)."""
    if device not in DEVICES:
        raise ValueError(f"unknown device {device!r}; valid: {', '.join(DEVICES)}")
    _check_reading(inertia_reading)
    if payload_mass < 0:
        raise ValueError(f"payload_mass must be >= 0, got {payload_mass}")
    for name, scale in (("exoskeleton_mass_scale", exoskeleton_mass_scale), ("link_mass_scale", link_mass_scale)):
        if not 0 < scale < float("inf"):
            raise ValueError(f"{name} must be > 0, got {scale}")
    human = human or human_parameters(inertia_reading)
    if link_mass_scale != 1.0:
        human = SegmentSet(
            *(
                dataclasses.replace(p, mass=p.mass * link_mass_scale, inertia=p.inertia * link_mass_scale)
                for p in (human.shin, human.thigh, human.trunk)
            )
        )
    exo = exoskeleton_parameters(exoskeleton_mass_scale * link_mass_scale) if device != "none" else None

    def link(role: str, extra: list[tuple[float, float, float]] = ()) -> RigidLink:
        parts = [getattr(human, role)] + ([getattr(exo, role)] if exo else [])
        tuples = [(p.mass, p.com, p.central_inertia()) for p in parts] + list(extra)
        return combine(role, getattr(human, role).length, tuples)

    payload = Payload(mass=payload_mass, offset=payload_offset)
    trunk_extra = [(payload_mass, payload_offset, 0.0)] if payload_mass > 0 else []
    return BipedModel(
        device=device,
        shin=link("shin"),
        thigh=link("thigh"),
        trunk=link("trunk", trunk_extra),
        payload=payload,
        foot=foot or FootGeometry(),
        inertia_reading=inertia_reading,
        human=human,
        exoskeleton=exo,
    )


def _check_reading(reading: str) -> None:
    if reading not in INERTIA_READINGS:
        raise ValueError(f"unknown inertia reading {reading!r}; valid: {', '.join(INERTIA_READINGS)}")
