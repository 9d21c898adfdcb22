"""Energy criterion (Aoustin & Formalskii 2017, section 4 and appendix)."""

from __future__ import annotations

import numba as nb
import numpy as np


def impulse_work(impulse, before, after):
    """Work W of one impulsive torque of magnitude I on a joint whose velocity jumps from
    ``before`` (a) to ``after`` (b): eqs. (34)-(38) in the appendix's form, eq. (51)/(55):
    ``|I (a + b) / 2|`` if a b >= 0, ``|(I / 2) (a^2 + b^2) / (b - a)|`` if a b < 0."""
    I, a, b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (impulse, before, after)))
    same_sign = a * b >= 0
    safe = np.where(same_sign, 1.0, b - a)
    return np.where(same_sign, np.abs(I * (a + b) / 2), np.abs(I / 2 * (a**2 + b**2) / safe))


def weighted_impulse_work(u, D, theta_before, theta_after, layout, weights) -> tuple[float, np.ndarray]:
    """sum_i w1_i W_i^- + w3_i W_i^+ of one unknown vector u of a double support and its
    gradient d/du, compiled: W_i^- of the impulse on joint i in sub-phase 1, its rate going
    from ``theta_before`` to those of xdot^- (eqs. 34-38 of Aoustin & Formalskii 2017; 15-18 of Aoustin 2015), W_i^+
    from those of xdot^+ to ``theta_after``. ``layout``: (joint i's impulse index in u
    in sub-phase 1, or -1; where xdot^- starts; the same for sub-phase 3 and xdot^+);
    ``weights``: (w1, w3), e.g. :func:`human_joint_masks`. The twin of
    :func:`impulse_work` summed with the weights; at a kink the gradient is one side's (at a
    zero work, e.g. a passive joint's zero impulse, the mean of both sides': 0)."""
    gradient = np.zeros(len(u))
    w1, w3 = (np.asarray(w, dtype=float) for w in weights)
    u = np.asarray(u, dtype=float)
    W = _weighted_impulse_work(
        u, D, theta_before, theta_after, layout[0], layout[1], w1, layout[2], layout[3], w3, gradient
    )
    return W, gradient


@nb.njit(cache=True)
def _impulse_work_slopes(I, a, b):
    """(W, dW/dI, dW/da, dW/db) of :func:`impulse_work` for scalars."""
    if a * b >= 0:
        g = I * (a + b) / 2
        s = np.sign(g)
        return abs(g), s * (a + b) / 2, s * I / 2, s * I / 2
    d = b - a
    r = a * a + b * b
    g = I / 2 * r / d
    s = np.sign(g)
    return abs(g), s * r / (2 * d), s * I / 2 * (2 * a * d + r) / d**2, s * I / 2 * (2 * b * d - r) / d**2


@nb.njit(cache=True)
def _weighted_impulse_work(u, D, theta_before, theta_after, index1, start1, w1, index3, start3, w3, gradient):
    W = 0.0
    n_coordinates, n_joints = D.shape
    for phase in range(2):
        index, start, w = (index1, start1, w1) if phase == 0 else (index3, start3, w3)
        for i in range(n_joints):
            if w[i] == 0.0:
                continue
            k = index[i]
            impulse = u[k] if k >= 0 else 0.0
            theta = 0.0
            for j in range(n_coordinates):
                theta += u[start + j] * D[j, i]
            a, b = (theta_before[i], theta) if phase == 0 else (theta, theta_after[i])
            work, dI, da, db = _impulse_work_slopes(impulse, a, b)
            W += w[i] * work
            if k >= 0:
                gradient[k] += w[i] * dI
            slope = db if phase == 0 else da
            for j in range(n_coordinates):
                gradient[start + j] += w[i] * slope * D[j, i]
    return W


def single_support_work(t, ankle_torque, ankle_velocity) -> float:
    """W_ss of eq. (31): integral of |Gamma_5 dtheta_5/dt| over the step (trapezoid rule)."""
    return float(np.trapezoid(np.abs(np.asarray(ankle_torque) * np.asarray(ankle_velocity)), t))


def split_work(works_minus, works_plus, masks):
    """W_ds of eqs. (33)/(41): the works W_i^-, W_i^+ (..., 6) of the joints in ``masks``
    (sub-phase 1, sub-phase 3), e.g. :func:`human_joint_masks` or :func:`device_joint_masks`."""
    return (works_minus * masks[0]).sum(-1) + (works_plus * masks[1]).sum(-1)


JOINT_GROUPS = {"knee": (0, 3), "hip": (1, 2), "ankle": (4, 5)}
"""Joint indices (0-based theta_1..theta_6) of each kind of joint."""

_ACTED_SUB1 = np.array([1, 1, 1, 1, 1, 0], bool)  # I^- = (I1..I5, 0), eq. (19)
_ACTED_SUB3 = np.array([1, 1, 1, 1, 0, 1], bool)  # I^+ = (I1..I4, 0, I6), eq. (20)


def acted_joints(braked: bool) -> tuple[np.ndarray, np.ndarray]:
    """Joints with a non-brake impulse in sub-phases 1 and 3."""
    sub1, sub3 = _ACTED_SUB1.copy(), _ACTED_SUB3.copy()
    if braked:
        sub1[0] = sub3[3] = False  # stance knee before impact, new stance knee after
    return sub1, sub3


def human_joint_masks(device: str, assisted: tuple[str, ...] = ()) -> tuple[np.ndarray, np.ndarray]:
    """Masks over theta_1..6 of the impulses the human pays for in sub-phases 1 and 3:
    all alone (eq. 33); without the brake impulses with the exoskeleton (eq. 41); without
    the device's joints for the actuated device."""
    sub1, sub3 = acted_joints(device != "none")
    for group in assisted:
        if group not in JOINT_GROUPS:
            raise ValueError(f"unknown joint {group!r}; valid: {', '.join(JOINT_GROUPS)}")
        for j in JOINT_GROUPS[group]:
            sub1[j] = sub3[j] = False
    return sub1, sub3


def device_joint_masks(braked: bool, human_masks) -> tuple[np.ndarray, np.ndarray]:
    """Joints the actuated device pays for: acted on, not by the human, not a brake."""
    acted1, acted3 = acted_joints(braked)
    return acted1 & ~human_masks[0], acted3 & ~human_masks[1]
