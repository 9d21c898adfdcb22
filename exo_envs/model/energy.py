"""Energy criterion (seed 000, section 4 and appendix)."""

from __future__ import annotations

import numpy as np


def impulse_work(impulse, before, after):
    """Work W of one impulsive torque of magnitude I on a joint whose velocity jumps from
    ``before`` (a) to ``after`` (b): eqs. (34)-(38) in the appendix's form, eq. (51)/(55):
    ``|I (a + b) / 2|`` if a b >= 0, ``|(I / 2) (a^2 + b^2) / (b - a)|`` if a b < 0."""
    I, a, b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (impulse, before, after)))
    same_sign = a * b >= 0
    safe = np.where(same_sign, 1.0, b - a)
    return np.where(same_sign, np.abs(I * (a + b) / 2), np.abs(I / 2 * (a**2 + b**2) / safe))


def single_support_work(t, ankle_torque, ankle_velocity) -> float:
    """W_ss of eq. (31): integral of |Gamma_5 dtheta_5/dt| over the step (trapezoid rule)."""
    return float(np.trapezoid(np.abs(np.asarray(ankle_torque) * np.asarray(ankle_velocity)), t))
