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


def _actuated_sub_phase(A, J, xdot, joint_impulses, braked, brake_joint, ankle_column, cop_x, foot):
    """A sub-phase with joint impulses I_1..4, the brake at ``brake_joint`` if ``braked``
    and the stance foot's reaction with its ankle impulse by the COP rule at ``cop_x``."""
    I = np.asarray(joint_impulses, float).copy()
    cols, rows = [cop_reaction_columns(J, ankle_column, cop_x, foot)], [J]
    if braked:
        I[brake_joint] = 0.0
        cols.append(D[:, [brake_joint]])
        rows.append(D[:, [brake_joint]].T)
    x_after, lam = impulsive_jump(A, xdot, D[:, :4] @ I, np.hstack(cols), np.vstack(rows))
    r = lam[:2]
    if braked:
        I[brake_joint] = lam[2]
    ankle = np.zeros(2)
    ankle[ankle_column - 4] = cop_x * r[1] + foot.ankle_height * r[0]
    return x_after, np.concatenate([I, ankle]), r


def sub_phase_1(A, J1, xdot_b, joint_impulses, braked: bool, foot: FootGeometry):
    """Eqs. (21)-(24): impulses I^-_1..4 (I^-_1 is the brake's if ``braked``), stance ankle by
    (22). Returns xdot^-, I^- (6), I_r1^- (2)."""
    return _actuated_sub_phase(A, J1, xdot_b, joint_impulses, braked, 0, 4, foot.toe, foot)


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
    """Eqs. (28)-(29): impulses I^+_1..4 (I^+_4 is the brake's if ``braked``), front ankle by
    (29). Returns xdot^a, I^+ (6), I_r2^+ (2)."""
    return _actuated_sub_phase(A, J2, xdot_plus, joint_impulses, braked, 3, 5, -foot.heel, foot)
