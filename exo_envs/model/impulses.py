"""Forward impulsive jumps of the instantaneous double support (Aoustin & Formalskii 2017, eqs. 21-29).

Every sub-phase has the form ``A (xdot+ - xdot-) = g + U lam`` with ``C xdot+ = 0``: ``g``
the generalised impulse of the given joint impulses, ``U`` the columns of the unknown
impulses (ground reaction with the COP rule substituted, brakes) and ``C`` the velocity
constraints (foot at rest, knee braked). :func:`impulsive_jump` solves it; the three
functions below build the sub-phases. The reference solver (``baselines.ballistic``)
solves the same equations as an affine set; ``tests`` check that both agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .coordinates import D
from .parameters import FootGeometry


def impulsive_jump(A, xdot_before, g, U, C):
    """xdot+ and the unknown impulses lam of ``A (xdot+ - xdot-) = g + U lam``, ``C xdot+ = 0``."""
    n, k = A.shape[0], U.shape[1]
    K = np.zeros((n + k, n + k))
    K[:n, :n], K[:n, n:], K[n:, :n] = A, -U, C
    sol = np.linalg.solve(K, np.concatenate([A @ xdot_before + g, np.zeros(k)]))
    return sol[:n], sol[n:]


def cop_reaction_columns(J, ankle_column, cop_x, foot: FootGeometry):
    """Columns of an impulsive ground reaction at a foot whose ankle impulse follows the
    COP rule I_ankle = cop_x I_ry + l_y I_rx (eqs. 22, 29): J^T + D_ankle (l_y, cop_x)."""
    return J.T + np.outer(D[:, ankle_column], [foot.ankle_height, cop_x])


def _actuated_sub_phase(A, J, xdot, joint_impulses, braked, brake_joint, ankle_column, cop_x, foot, ankle_impulse=None):
    """A sub-phase with joint impulses I_1..4, the brake at ``brake_joint`` if ``braked``
    and the stance foot's reaction with its ankle impulse by the COP rule at ``cop_x``, or
    the given ``ankle_impulse`` (ankle readings "sole", "free")."""
    I = np.asarray(joint_impulses, float).copy()
    g = np.zeros(A.shape[0])
    if ankle_impulse is None:
        cols = [cop_reaction_columns(J, ankle_column, cop_x, foot)]
    else:
        cols, g = [J.T], D[:, ankle_column] * float(ankle_impulse)
    rows = [J]
    if braked:
        I[brake_joint] = 0.0
        cols.append(D[:, [brake_joint]])
        rows.append(D[:, [brake_joint]].T)
    x_after, lam = impulsive_jump(A, xdot, D[:, :4] @ I + g, np.hstack(cols), np.vstack(rows))
    r = lam[:2]
    if braked:
        I[brake_joint] = lam[2]
    ankle = np.zeros(2)
    ankle[ankle_column - 4] = cop_x * r[1] + foot.ankle_height * r[0] if ankle_impulse is None else ankle_impulse
    return x_after, np.concatenate([I, ankle]), r


def sub_phase_1(A, J1, xdot_b, joint_impulses, braked: bool, foot: FootGeometry, ankle_impulse=None):
    """Eqs. (21)-(24): impulses I^-_1..4 (I^-_1 is the brake's if ``braked``), stance ankle by
    (22) or ``ankle_impulse`` I5^-. Returns xdot^-, I^- (6), I_r1^- (2)."""
    return _actuated_sub_phase(A, J1, xdot_b, joint_impulses, braked, 0, 4, foot.toe, foot, ankle_impulse)


def passive_impact(A, J2, xdot_minus, braked: bool):
    """Eqs. (25)-(27): inelastic impact of leg 2, its knee braked with the exoskeleton.
    Returns xdot^+, I_r2 (2), the brake impulse I_4."""
    cols, rows = [J2.T], [J2]
    if braked:
        cols.append(D[:, [3]])
        rows.append(D[:, [3]].T)
    xp, lam = impulsive_jump(A, xdot_minus, np.zeros(A.shape[0]), np.hstack(cols), np.vstack(rows))
    return xp, lam[:2], (lam[2] if braked else 0.0)


def sub_phase_3(A, J2, xdot_plus, joint_impulses, braked: bool, foot: FootGeometry, ankle_impulse=None):
    """Eqs. (28)-(29): impulses I^+_1..4 (I^+_4 is the brake's if ``braked``), front ankle by
    (29) or ``ankle_impulse`` I6^+. Returns xdot^a, I^+ (6), I_r2^+ (2)."""
    return _actuated_sub_phase(A, J2, xdot_plus, joint_impulses, braked, 3, 5, -foot.heel, foot, ankle_impulse)


@dataclass(frozen=True)
class DoubleSupport:
    """The three sub-phases of one instantaneous double support (eqs. 21-29)."""

    xdot_minus: np.ndarray  # after sub-phase 1
    xdot_plus: np.ndarray  # after the impact
    xdot_a: np.ndarray  # after sub-phase 3: the next single support starts here
    impulses_minus: np.ndarray  # I^- (6), N m s
    impulses_plus: np.ndarray  # I^+ (6)
    impact_brake: float  # I_4 of eq. (25)
    reaction_minus: np.ndarray  # I_r1^- (2), N s
    reaction_impact: np.ndarray  # I_r2
    reaction_plus: np.ndarray  # I_r2^+
    J1: np.ndarray
    J2: np.ndarray


def double_support(
    A, J1, J2, xdot_b, I_minus_1to4, I_plus_1to4, braked: bool, foot: FootGeometry, ankle_impulses=None
) -> DoubleSupport:
    """Sub-phase 1 (eqs. 21-24), the impact (25-27) and sub-phase 3 (28-29) in turn, from
    the pre-impact velocity ``xdot_b`` with the joint impulses I_1..4 of each sub-phase;
    the ankle impulses by the COP rule (22)/(29), or given as ``ankle_impulses`` (I5^-, I6^+)."""
    I5, I6 = (None, None) if ankle_impulses is None else ankle_impulses
    xm, Im, Ir1 = sub_phase_1(A, J1, xdot_b, I_minus_1to4, braked, foot, I5)
    xp, Ir2, I4 = passive_impact(A, J2, xm, braked)
    xa, Ip, Ir2p = sub_phase_3(A, J2, xp, I_plus_1to4, braked, foot, I6)
    return DoubleSupport(xm, xp, xa, Im, Ip, float(I4), Ir1, Ir2, Ir2p, J1, J2)


NEGLIGIBLE_IMPULSE = 1e-8
"""N s: a reaction impulse below this is zero (its direction is round-off)."""


def friction_required(reaction):
    """|I_x| / I_y of an impulsive ground reaction (..., 2): the friction coefficient it needs (0
    if it vanishes, infinite if it pulls). Batched; a float for one reaction."""
    r = np.asarray(reaction, float)
    rx, ry = r[..., 0], r[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(ry > NEGLIGIBLE_IMPULSE, np.abs(rx) / ry, np.inf)
    v = np.where(np.hypot(rx, ry) < NEGLIGIBLE_IMPULSE, 0.0, ratio)
    return float(v) if v.ndim == 0 else v


def cone_excess(reaction, friction_coefficient: float) -> float:
    """How far an impulsive ground reaction (I_x, I_y) lies outside the friction cone
    |I_x| <= mu I_y, in N s: ``max(0, |I_x| - mu I_y)``; finite and graded also for a reaction
    that pulls on the ground (I_y < 0), where :func:`friction_required` is infinite."""
    return max(0.0, float(abs(reaction[0]) - friction_coefficient * reaction[1]))


def reaction_frictions(reaction_minus, reaction_impact, reaction_plus) -> dict[str, float]:
    """:func:`friction_required` of the three impulsive reactions of a double support."""
    return {
        "I_r1^-": friction_required(reaction_minus),
        "I_r2": friction_required(reaction_impact),
        "I_r2^+": friction_required(reaction_plus),
    }


MARGIN_TOLERANCE = 1e-8
"""A margin of (43)/(44) holds when >= -MARGIN_TOLERANCE: optima sit on these boundaries, and
the velocity mode's solve for the impulses of given start rates leaves round-off of up to
2.4e-9 there on an AVX2 CPU (the biped alone, V_1y)."""
MARGIN_NAMES = ("I_r1y^- >= 0", "V_2y^- <= 0", "I_r2y >= 0", "V_1y >= 0", "I_r2y^+ >= 0")
"""The conditions (43), in the order of :func:`impulse_margins`."""
KNEE_MARGIN_NAMES = ("dtheta1^- >= 0", "dtheta4^- >= 0", "dtheta1^+ >= 0", "dtheta4^+ >= 0")
"""The conditions (44) (the biped alone: no knee hyperextends through the double support)."""


ANKLE_IMPULSES = ("cop", "sole", "free")
"""Readings of the ankle impulses I5^-, I6^+: ``"cop"`` fixes each by the centre of pressure
at one point, eqs. (22) (toe, hind foot) and (29) (heel, front foot), the paper's; ``"sole"``
lets each reaction's centre of pressure lie anywhere under the sole; ``"free"``: no
foot-moment condition (a flat foot with a free reaction moment, as in Aoustin 2015)."""
COP_MARGIN_NAMES = ("COP of I_r1^- >= -l_f", "COP of I_r1^- <= L_f", "COP of I_r2^+ >= -l_f", "COP of I_r2^+ <= L_f")
"""The conditions of ``"sole"``, in the order of :func:`cop_margins`."""


def cop_margins(ankle_minus, reaction_minus, ankle_plus, reaction_plus, foot: FootGeometry) -> np.ndarray:
    """The centre of pressure of an impulsive reaction with ankle impulse I lies at
    (I - l_y I_x) / I_y (eq. 22/29 solved for it); inside the sole [-l_f, L_f] iff these are
    >= 0 (I_y >= 0 by (43)). Batched over leading axes."""
    out = []
    for I, r in ((ankle_minus, reaction_minus), (ankle_plus, reaction_plus)):
        moment = I - foot.ankle_height * r[..., 0]
        out += [moment + foot.heel * r[..., 1], foot.toe * r[..., 1] - moment]
    return np.stack(out, axis=-1)


def impulse_margins(
    J1, J2, xdot_minus, xdot_plus, reaction_minus, reaction_impact, reaction_plus, knee_constraints: bool
) -> np.ndarray:
    """Left-hand sides of (43), and of (44) with ``knee_constraints``, that hold when >= 0
    (batched over leading axes): positive vertical reaction impulses, the landing foot
    moving down before the impact and the rear foot up after it, knees not hyperextending."""
    c = [
        reaction_minus[..., 1],
        -(xdot_minus @ J2[1]),
        reaction_impact[..., 1],
        xdot_plus @ J1[1],
        reaction_plus[..., 1],
    ]
    if knee_constraints:
        c += [xdot_minus @ D[:, 0], xdot_minus @ D[:, 3], xdot_plus @ D[:, 0], xdot_plus @ D[:, 3]]
    return np.stack(c, axis=-1)
