"""Gait geometry (Aoustin & Formalskii 2017, sections 3.1 and 3.2): boundary configurations and COP law."""

from __future__ import annotations

import numpy as np

from .parameters import BipedModel

TRUNK_ANGLE = np.deg2rad(-3.0)
"""q5 at the boundary configurations: trunk slightly inclined forward (section 3.1)."""


def check_step(model: BipedModel, step_length: float, step_period: float) -> None:
    """Raise ``ValueError`` for a step the straight legs cannot make."""
    if not np.isfinite(step_length) or step_length <= 0:
        raise ValueError(f"step length must be > 0 m, got {step_length}")
    if step_length >= 2 * model.leg_length:
        raise ValueError(
            f"step length {step_length} m is unreachable: straight legs of "
            f"{model.leg_length} m reach at most {2 * model.leg_length} m"
        )
    if not np.isfinite(step_period) or step_period <= 0:
        raise ValueError(f"step period must be > 0 s, got {step_period}")


def leg_inclination(model: BipedModel, step_length: float) -> float:
    """Absolute angle alpha of the straight front leg; the rear leg is at -alpha."""
    return float(np.arcsin(step_length / (2 * model.leg_length)))


def boundary_configurations(
    model: BipedModel, step_length: float, trunk_angle: float = TRUNK_ANGLE
) -> tuple[np.ndarray, np.ndarray]:
    """x(0) and x(T) of section 3.1 (Fig. 3): straight legs, front leg = support at t = 0,
    legs swapped at T. The stance ankle is at (0, l_y), so the sole is on y = 0."""
    alpha = leg_inclination(model, step_length)
    ell, ly = model.leg_length, model.foot.ankle_height
    y = ly + ell * np.cos(alpha)
    x0 = np.array([alpha, alpha, -alpha, -alpha, trunk_angle, -ell * np.sin(alpha), y])
    xT = np.array([-alpha, -alpha, alpha, alpha, trunk_angle, ell * np.sin(alpha), y])
    return x0, xT


def cop_progression(s):
    """psi(s) of eq. (16) with psi(0)=0, psi(1)=1, psi'(0)=psi'(1)=0, psi(1/2)=1/2:
    3 s^2 - 2 s^3 (the quartic coefficient is 0; DESIGN.md errata)."""
    s = np.clip(s, 0.0, 1.0)
    return 3 * s**2 - 2 * s**3


def cop_abscissa(model: BipedModel, s):
    """l_x of eq. (15): the COP moves from the heel (-l_f) to L_f along the sole, s = t/T."""
    f = model.foot
    return -f.heel + cop_progression(s) * (f.toe + f.heel)


def ankle_torque(lx, ly, reaction):
    """Gamma_5 of eq. (17) (and eq. 10): moment of the ground reaction about the ankle."""
    return lx * reaction[..., 1] + ly * reaction[..., 0]
