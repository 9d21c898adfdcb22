"""Forward impulsive jumps of the instantaneous double support (seed 000, eqs. 21-29).

Every sub-phase has the form ``A (xdot+ - xdot-) = g + U lam`` with ``C xdot+ = 0``: ``g``
the generalised impulse of the given joint impulses, ``U`` the columns of the unknown
impulses (ground reaction with the COP rule substituted, brakes) and ``C`` the velocity
constraints (foot at rest, knee braked). :func:`impulsive_jump` solves it; the three
functions below build the sub-phases. The reference solver (``baselines.ballistic``)
solves the same equations as an affine set; ``tests`` check that both agree.
"""

from __future__ import annotations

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


def sub_phase_1(A, J1, J2, xdot_b, joint_impulses, braked: bool, foot: FootGeometry):
    """Eqs. (21)-(24): impulses I^-_1..4 (I^-_1 unknown if ``braked``), stance ankle by (22).
    Returns xdot^-, I^- (6), I_r1^- (2)."""
    I = np.asarray(joint_impulses, float).copy()
    cols = [cop_reaction_columns(J1, 4, foot.toe, foot)]
    rows = [J1]
    if braked:
        I[0] = 0.0
        cols.append(D[:, [0]])
        rows.append(D[:, [0]].T)
    xm, lam = impulsive_jump(A, xdot_b, D[:, :4] @ I, np.hstack(cols), np.vstack(rows))
    r = lam[:2]
    if braked:
        I[0] = lam[2]
    return xm, np.concatenate([I, [foot.toe * r[1] + foot.ankle_height * r[0], 0.0]]), r


def passive_impact(A, J2, xdot_minus, braked: bool):
    """Eqs. (25)-(27): inelastic impact of leg 2, its knee braked with the exoskeleton.
    Returns xdot^+, I_r2 (2), the brake impulse I_4."""
    cols, rows = [J2.T], [J2]
    if braked:
        cols.append(D[:, [3]])
        rows.append(D[:, [3]].T)
    xp, lam = impulsive_jump(A, xdot_minus, np.zeros(A.shape[0]), np.hstack(cols), np.vstack(rows))
    return xp, lam[:2], (lam[2] if braked else 0.0)


def sub_phase_3(A, J2, xdot_plus, joint_impulses, braked: bool, foot: FootGeometry):
    """Eqs. (28)-(29): impulses I^+_1..4 (I^+_4 unknown if ``braked``), front ankle by (29).
    Returns xdot^a, I^+ (6), I_r2^+ (2)."""
    I = np.asarray(joint_impulses, float).copy()
    cols = [cop_reaction_columns(J2, 5, -foot.heel, foot)]
    rows = [J2]
    if braked:
        I[3] = 0.0
        cols.append(D[:, [3]])
        rows.append(D[:, [3]].T)
    xa, lam = impulsive_jump(A, xdot_plus, D[:, :4] @ I, np.hstack(cols), np.vstack(rows))
    r = lam[:2]
    if braked:
        I[3] = lam[2]
    return xa, np.concatenate([I, [0.0, -foot.heel * r[1] + foot.ankle_height * r[0]]]), r
