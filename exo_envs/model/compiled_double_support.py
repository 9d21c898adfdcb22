"""The instantaneous double support of Aoustin & Formalskii 2017 (eqs. 21-29, 33, 41, 43, 44), compiled with
numba for one env at a time, so that a batch of envs runs it inside one parallel kernel
(:mod:`exo_envs.task.batch`). The plain twins, which ``tests/model`` compare these with:

- :func:`chain_into`: :meth:`exo_envs.model.chain.PlanarChain.terms` (A and J_r1, J_r2);
- :func:`double_support_into`: :func:`exo_envs.model.impulses.double_support`;
- :func:`impulses_for_start_into`: the velocity action's solve,
  :meth:`exo_envs.task.BallisticStep.impulses_for_start` without ``project_impulses``;
- :func:`joint_works_into`: :func:`exo_envs.model.energy.impulse_work` over the joints;
- :func:`margins_into`: :func:`exo_envs.model.impulses.impulse_margins` and
  :func:`~exo_envs.model.impulses.cop_margins`.

The layout of the double support's results (one float row per env) is :class:`DS`.
"""

from __future__ import annotations

from enum import IntEnum

import numba as nb
import numpy as np

from .coordinates import D

ANKLE_CODES = {"cop": 0, "sole": 1, "free": 2}
"""Integer codes of the ankle readings (:data:`exo_envs.model.impulses.ANKLE_IMPULSES`)."""
RELABEL = np.array([3, 2, 1, 0, 4, 5, 6])
"""Index form of :func:`exo_envs.model.coordinates.relabel_legs`."""


class DS(IntEnum):
    """Where each result of :func:`double_support_into` starts in its output row."""

    XM = 0  # xdot^- (7)
    XP = 7  # xdot^+ (7)
    XA = 14  # xdot^a (7)
    IM = 21  # I^- (6), N m s
    IP = 27  # I^+ (6)
    R1 = 33  # I_r1^- (2), N s
    R2 = 35  # I_r2 (2)
    R2P = 37  # I_r2^+ (2)
    IK = 39  # I_4 of eq. (25)
    SIZE = 40


@nb.njit(cache=True)
def chain_into(q, C, b, inertias, total_mass, ls, lt, A, J1, J2):
    """A(x) of eq. (2) and the ankle Jacobians J_r1, J_r2 at the link angles q (5), from the
    chain's coefficients (:class:`exo_envs.model.chain.PlanarChain`), into A (7, 7), J1, J2 (2, 7)."""
    c, s = np.cos(q[:5]), np.sin(q[:5])
    A[:] = 0.0
    for i in range(5):
        for j in range(5):
            A[i, j] = C[i, j] * (c[i] * c[j] + s[i] * s[j])
        A[i, i] += inertias[i]
        A[i, 5] = A[5, i] = -b[i] * c[i]
        A[i, 6] = A[6, i] = -b[i] * s[i]
    A[5, 5] = A[6, 6] = total_mass
    J1[:] = 0.0
    J2[:] = 0.0
    for J, shin, thigh in ((J1, 0, 1), (J2, 3, 2)):
        J[0, shin], J[1, shin] = ls * c[shin], ls * s[shin]
        J[0, thigh], J[1, thigh] = lt * c[thigh], lt * s[thigh]
        J[0, 5] = J[1, 6] = 1.0


@nb.njit(cache=True)
def stance_foot_at_rest(J1, xdot):
    """Set xdot's hip rates so that the stance ankle is at rest, J_r1 xdot = 0 (eq. 12; J_r1's
    hip block is the identity)."""
    for r in range(2):
        acc = 0.0
        for j in range(5):
            acc += J1[r, j] * xdot[j]
        xdot[5 + r] = -acc


@nb.njit(cache=True)
def _kkt(A, U, Crows):
    """The matrix [[A, -U], [C, 0]] of an impulsive jump (:func:`_jump`)."""
    k = U.shape[1]
    K = np.zeros((7 + k, 7 + k))
    K[:7, :7] = A
    K[:7, 7:] = -U
    K[7:, :7] = Crows
    return K


@nb.njit(cache=True)
def _reaction_columns(J, ankle_column, cop_x, ly, cop, brake_joint, braked):
    """U and C of a sub-phase's unknown impulses: the reaction (with the COP rule's ankle
    impulse if ``cop``) and the brake (eqs. 21-24, 28-29)."""
    k = 2 + (1 if braked else 0)
    U, Crows = np.zeros((7, k)), np.zeros((k, 7))
    for i in range(7):
        U[i, 0], U[i, 1] = J[0, i], J[1, i]
        Crows[0, i], Crows[1, i] = J[0, i], J[1, i]
        if cop:
            U[i, 0] += D[i, ankle_column] * ly
            U[i, 1] += D[i, ankle_column] * cop_x
        if braked:
            U[i, 2] = Crows[2, i] = D[i, brake_joint]
    return U, Crows


@nb.njit(cache=True)
def _jump(A, xdot_before, g, U, Crows, xdot_after, lam):
    """xdot+ and lam of ``A (xdot+ - xdot-) = g + U lam``, ``C xdot+ = 0`` (the twin of
    :func:`exo_envs.model.impulses.impulsive_jump`)."""
    r = np.zeros(7 + U.shape[1])
    r[:7] = A @ xdot_before + g
    sol = np.linalg.solve(_kkt(A, U, Crows), r)
    xdot_after[:] = sol[:7]
    lam[:] = sol[7:]


@nb.njit(cache=True)
def _sub_phase(
    A, J, xdot, joint_impulses, braked, brake_joint, ankle_column, cop_x, ly, ankle, cop, x_after, impulses, r
):
    """A sub-phase with joint impulses I_1..4 (eqs. 21-24 or 28-29; the twin of
    :func:`exo_envs.model.impulses._actuated_sub_phase`): into x_after, impulses (6), r (2)."""
    U, Crows = _reaction_columns(J, ankle_column, cop_x, ly, cop, brake_joint, braked)
    I = joint_impulses.copy()
    if braked:
        I[brake_joint] = 0.0
    g = np.zeros(7)
    for i in range(7):
        for j in range(4):
            g[i] += D[i, j] * I[j]
        if not cop:
            g[i] += D[i, ankle_column] * ankle
    lam = np.empty(U.shape[1])
    _jump(A, xdot, g, U, Crows, x_after, lam)
    r[0], r[1] = lam[0], lam[1]
    if braked:
        I[brake_joint] = lam[2]
    impulses[:4] = I
    impulses[4] = impulses[5] = 0.0
    impulses[ankle_column] = cop_x * r[1] + ly * r[0] if cop else ankle


@nb.njit(cache=True)
def double_support_into(A, J1, J2, xdot_b, I_minus, I_plus, braked, heel, toe, ly, cop, I5, I6, out):
    """Sub-phase 1 (eqs. 21-24), the passive impact (25-27) and sub-phase 3 (28-29) from the
    pre-impact velocity xdot_b with the joint impulses I_1..4 of each sub-phase, the ankle
    impulses by the COP rule (22)/(29) if ``cop``, else I5^-, I6^+; into ``out`` (:class:`DS`)."""
    xm, xp, xa = out[DS.XM : DS.XM + 7], out[DS.XP : DS.XP + 7], out[DS.XA : DS.XA + 7]
    _sub_phase(
        A, J1, xdot_b, I_minus, braked, 0, 4, toe, ly, I5, cop, xm, out[DS.IM : DS.IM + 6], out[DS.R1 : DS.R1 + 2]
    )
    U, Crows = _reaction_columns(J2, 5, 0.0, 0.0, False, 3, braked)  # the impact: no COP rule
    lam = np.empty(U.shape[1])
    _jump(A, xm, np.zeros(7), U, Crows, xp, lam)
    out[DS.R2], out[DS.R2 + 1] = lam[0], lam[1]
    out[DS.IK] = lam[2] if braked else 0.0
    _sub_phase(
        A, J2, xp, I_plus, braked, 3, 5, -heel, ly, I6, cop, xa, out[DS.IP : DS.IP + 6], out[DS.R2P : DS.R2P + 2]
    )


# the unknowns u of eqs. (21)-(29) (exo_envs.model.double_support's layout) that actions name
_IM, _IP, _I5, _I6 = 7, 23, 29, 30


@nb.njit(cache=True)
def impulses_for_start_into(
    A, J1, J2, xdot_b, xdot_after, braked, heel, toe, ly, cop, unknowns, target, I_minus, I_plus
):
    """Of the impulses of eqs. (21)-(29) that take xdot_b to the next start xdot_after
    (pre-relabelling labels), those whose action impulses (``unknowns``, in the layout of
    :mod:`exo_envs.model.double_support`) are nearest ``target``: I^-_1..4, I^+_1..4 into
    I_minus, I_plus. Returns (I5^-, I6^+, the residual of (28) at the solution).

    Reduced by hand (the plain twin, :meth:`exo_envs.task.BallisticStep.impulses_for_start`,
    takes the SVD of all 31 unknowns): the sub-phase-1 impulses z (I^-_1..4 but the brake's,
    and I5^- unless the COP rule gives it) fix xdot^+ affinely through (21)-(27); (28) then
    asks A (xdot^a - xdot^+) to lie in the span of its unknowns' columns B3, one linear
    condition on z under the COP rule (B3 is 7 x 6) and none without (7 x 7). The least
    squares in z under that condition is a KKT system of at most 6 unknowns."""
    free = [j for j in range(4) if not (braked and j == 0)]
    nz = len(free) + (0 if cop else 1)
    # sub-phase 1 (21)-(24) and the impact (25)-(27), affine in z: columns 0 (z = 0), 1.. (z_k)
    U1, C1 = _reaction_columns(J1, 4, toe, ly, cop, 0, braked)
    K1 = _kkt(A, U1, C1)
    R1 = np.zeros((K1.shape[0], 1 + nz))
    R1[:7, 0] = A @ xdot_b
    for k in range(len(free)):
        R1[:7, 1 + k] = D[:, free[k]]
    if not cop:
        R1[:7, nz] = D[:, 4]
    XM = np.ascontiguousarray(np.linalg.solve(K1, R1)[:7])
    U2, C2 = _reaction_columns(J2, 5, 0.0, 0.0, False, 3, braked)
    K2 = _kkt(A, U2, C2)
    R2 = np.zeros((K2.shape[0], 1 + nz))
    R2[:7] = A @ XM
    XP = np.ascontiguousarray(np.linalg.solve(K2, R2)[:7])
    # (28): A (xdot^a - xdot^+) = B3 w, w = (I^+_1..4, [I6^+,] I_r2^+)
    m3 = 6 if cop else 7
    B3 = np.zeros((7, m3))
    B3[:, :4] = D[:, :4]
    if cop:
        B3[:, 4] = J2[0] + D[:, 5] * ly
        B3[:, 5] = J2[1] - D[:, 5] * heel
    else:
        B3[:, 4] = D[:, 5]
        B3[:, 5], B3[:, 6] = J2[0], J2[1]
    R = -(A @ XP)
    R[:, 0] += A @ xdot_after
    B3t = np.ascontiguousarray(B3.T)
    W = np.linalg.solve(B3t @ B3, B3t @ R)  # least squares: exact where (28) holds
    # the action impulses y = y0 + Y z
    n_a = len(unknowns)
    Y, t = np.zeros((n_a, nz)), np.empty(n_a)
    for a in range(n_a):
        idx = unknowns[a]
        if _IM <= idx < _IM + 4 or idx == _I5:
            k = nz - 1 if idx == _I5 else free.index(idx - _IM)
            Y[a, k], t[a] = 1.0, target[a]
        else:
            row = idx - _IP if idx < _IP + 4 else 4
            t[a] = target[a] - W[row, 0]
            Y[a] = W[row, 1:]
    n_c = 1 if cop else 0
    KKT = np.zeros((nz + n_c, nz + n_c))
    rhs = np.zeros(nz + n_c)
    Yt = np.ascontiguousarray(Y.T)
    KKT[:nz, :nz] = Yt @ Y
    rhs[:nz] = Yt @ t
    if cop:  # the condition: A (xdot^a - xdot^+) orthogonal to the left null vector of B3
        normal = np.ascontiguousarray(np.linalg.svd(B3)[0][:, 6])
        c = normal @ R
        KKT[:nz, nz] = KKT[nz, :nz] = c[1:]
        rhs[nz] = -c[0]
    z = np.linalg.solve(KKT, rhs)[:nz]
    for k in range(len(free)):
        I_minus[free[k]] = z[k]
    w = W[:, 0] + np.ascontiguousarray(W[:, 1:]) @ z
    r = R[:, 0] + np.ascontiguousarray(R[:, 1:]) @ z
    I_plus[:] = w[:4]
    if braked:
        I_minus[0] = 0.0  # the brake's: the forward sub-phase gives it
    residual = np.abs(B3 @ w - r).max()
    return (0.0 if cop else z[nz - 1]), (0.0 if cop else w[4]), residual


@nb.njit(cache=True)
def joint_impulse_work(I, a, b):
    """Eq. (55): |I (a + b) / 2| if a b >= 0, else |(I / 2) (a^2 + b^2) / (b - a)|."""
    if a * b >= 0:
        return abs(I * (a + b) / 2)
    return abs(I / 2 * (a * a + b * b) / (b - a))


@nb.njit(cache=True)
def joint_works_into(xdot_b, ds, works):
    """W_i^- and W_i^+ of eqs. (34)-(38) for the six joints, into works (2, 6), of the
    double support ``ds`` (:class:`DS`) from xdot_b."""
    for i in range(6):
        tb = tm = tp = ta = 0.0
        for j in range(7):
            tb += xdot_b[j] * D[j, i]
            tm += ds[DS.XM + j] * D[j, i]
            tp += ds[DS.XP + j] * D[j, i]
            ta += ds[DS.XA + j] * D[j, i]
        works[0, i] = joint_impulse_work(ds[DS.IM + i], tb, tm)
        works[1, i] = joint_impulse_work(ds[DS.IP + i], tp, ta)


@nb.njit(cache=True)
def margins_into(J1, J2, ds, knee_constraints, sole, heel, toe, ly, margins):
    """The margins of (43), of (44) if ``knee_constraints`` and of the soles' centres of
    pressure if ``sole`` (>= 0 holds), in that order, into ``margins``; returns their count."""
    xm, xp = ds[DS.XM : DS.XM + 7], ds[DS.XP : DS.XP + 7]
    v2 = v1 = 0.0
    for j in range(7):
        v2 += xm[j] * J2[1, j]
        v1 += xp[j] * J1[1, j]
    margins[0], margins[1], margins[2] = ds[DS.R1 + 1], -v2, ds[DS.R2 + 1]
    margins[3], margins[4] = v1, ds[DS.R2P + 1]
    n = 5
    if knee_constraints:
        for vel in (xm, xp):
            for col in (0, 3):
                acc = 0.0
                for j in range(7):
                    acc += vel[j] * D[j, col]
                margins[n] = acc
                n += 1
    if sole:
        for side in range(2):
            I, r0 = (ds[DS.IM + 4], DS.R1 + 0) if side == 0 else (ds[DS.IP + 5], DS.R2P + 0)
            moment = I - ly * ds[r0]
            margins[n] = moment + heel * ds[r0 + 1]
            margins[n + 1] = toe * ds[r0 + 1] - moment
            n += 2
    return n
