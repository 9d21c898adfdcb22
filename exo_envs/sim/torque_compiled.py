"""The torque-level single support of :mod:`exo_envs.sim.torque`, compiled with numba: eqs. (2),
(12), (14) with joint torques and brakes, a fixed-step RK4 step that integrates the human's
energy |Gamma_i dtheta_i/dt| (the integrand of eqs. 31-32) with the motion, and the velocity
jumps of (25)-(26). ``tests/sim/test_torque.py`` compares them with the plain twin.

Every function works in a caller's workspace ``ws`` (:data:`WORKSPACE` floats), so that a batch
kernel allocates nothing per step. ``P`` is :func:`exo_envs.gait.compiled.parameters`' vector.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from exo_envs.gait.compiled import Param
from exo_envs.model.compiled_double_support import chain_into
from exo_envs.model.linear_equations import solve_pivoted

STATE_SIZE = 11
"""q1..q5, dq1..dq5 and the human's energy since the state's start, J."""
WORKSPACE = 242
"""Floats of a workspace: :func:`blocks`' arrays, then the torques with the brakes' (5) and a
stage's aux (5)."""
AUX_SIZE = 5
"""The dynamics' by-products: r1x, r1y (N), the holding brakes' torques lambda_0, lambda_1 and the
ankle torque the sole transmits, Gamma_5 (N m)."""
# the rows of D (eq. 7) in each brake's knee: theta_1 = q2 - q1, theta_4 = q3 - q4
_KNEE_PLUS = (1, 2)
_KNEE_MINUS = (0, 3)


@nb.njit(cache=True)
def blocks(ws):
    """The workspace's arrays: A (7, 7), J_r1, J_r2 (2, 7), h (7), Jdot_r1 xdot (2), the KKT
    matrix (11, 11) and right side (11), x and xdot (7)."""
    return (
        ws[0:49].reshape((7, 7)),
        ws[49:63].reshape((2, 7)),
        ws[63:77].reshape((2, 7)),
        ws[77:84],
        ws[84:86],
        ws[86:207].reshape((11, 11)),
        ws[207:218],
        ws[218:225],
        ws[225:232],
    )


@nb.njit(cache=True)
def full_state_into(s, P, x, xd):
    """x, xdot (7 each) of s = (q, dq), the stance ankle at rest at (0, l_y) (eq. 12)."""
    ls, lt = P[Param.LS], P[Param.LT]
    c0, c1, s0, s1 = np.cos(s[0]), np.cos(s[1]), np.sin(s[0]), np.sin(s[1])
    for i in range(5):
        x[i], xd[i] = s[i], s[5 + i]
    x[5], x[6] = -ls * s0 - lt * s1, P[Param.LY] + ls * c0 + lt * c1
    xd[5] = -ls * c0 * s[5] - lt * c1 * s[6]
    xd[6] = -ls * s0 * s[5] - lt * s1 * s[6]


@nb.njit(cache=True)
def terms_into(x, xd, P, A, J1, J2, h, drift):
    """A, J_r1, J_r2, h of eq. (2) and Jdot_r1 xdot of eq. (3): the twin of
    :meth:`exo_envs.model.chain.PlanarChain.terms`."""
    C = P[Param.C : Param.C + 25].reshape((5, 5))
    b = P[Param.B : Param.B + 5]
    M, g, ls, lt = P[Param.M], P[Param.G], P[Param.LS], P[Param.LT]
    chain_into(x, C, b, P[Param.J : Param.J + 5], M, ls, lt, A, J1, J2)
    h[5], h[6] = 0.0, M * g
    for i in range(5):
        si, ci, acc = np.sin(x[i]), np.cos(x[i]), 0.0
        for j in range(5):
            acc += C[i, j] * (si * np.cos(x[j]) - ci * np.sin(x[j])) * xd[j] * xd[j]
        w = xd[i] * xd[i]
        h[i] = acc - g * b[i] * si
        h[5] += b[i] * si * w
        h[6] -= b[i] * ci * w
    w0, w1 = xd[0] * xd[0], xd[1] * xd[1]
    drift[0] = -(ls * np.sin(x[0]) * w0 + lt * np.sin(x[1]) * w1)
    drift[1] = ls * np.cos(x[0]) * w0 + lt * np.cos(x[1]) * w1


@nb.njit(cache=True)
def _constrained_solve(A, J, held0, held1, lever_x, lever_y, K, r):
    """Solve [[A, -J^T, -D_k], [J, 0, 0], [D_k^T, 0, 0]] u = r in place (the caller sets r's
    first 9 + held entries); D_k the columns of D for the held knees (k = 0, 1). ``lever_x``,
    ``lever_y``: the ankle torque l_y r_x + l_x r_y (eq. 17) added to the reaction's columns in
    row q1 (0, 0: none). Returns the size of the system, 0 if it is singular."""
    n = 9 + held0 + held1
    for i in range(n):
        for j in range(n):
            K[i, j] = 0.0
    for i in range(7):
        for j in range(7):
            K[i, j] = A[i, j]
        K[i, 7], K[i, 8] = -J[0, i], -J[1, i]
        K[7, i], K[8, i] = J[0, i], J[1, i]
    K[0, 7] -= lever_x
    K[0, 8] -= lever_y
    row = 9
    for k in range(2):
        if (held0, held1)[k]:
            plus, minus = _KNEE_PLUS[k], _KNEE_MINUS[k]
            K[plus, row], K[minus, row] = -1.0, 1.0
            K[row, plus], K[row, minus] = 1.0, -1.0
            row += 1
    return n if solve_pivoted(K, r, n) else 0


@nb.njit(cache=True)
def _kkt_into(s, gamma, ankle, held0, held1, lever, P, ws):
    """The KKT solve of :func:`solve_into` with the ankle torque ``ankle`` given, or (``lever`` set
    to the centre of pressure's l_x) the COP law (17) at that point. Returns the system's size."""
    A, J1, J2, h, drift, K, r, x, xd = blocks(ws)
    full_state_into(s, P, x, xd)
    terms_into(x, xd, P, A, J1, J2, h, drift)
    # D Gamma of eq. (7): Gamma_1 (q1 -, q2 +), Gamma_2 (q2 -, q5 +), Gamma_3 (q3 -, q5 +),
    # Gamma_4 (q3 +, q4 -), Gamma_5 (q1 +)
    r[0] = -gamma[0] + ankle - h[0]
    r[1] = gamma[0] - gamma[1] - h[1]
    r[2] = -gamma[2] + gamma[3] - h[2]
    r[3] = -gamma[3] - h[3]
    r[4] = gamma[1] + gamma[2] - h[4]
    r[5], r[6] = -h[5], -h[6]
    r[7], r[8] = -drift[0], -drift[1]
    r[9] = r[10] = 0.0
    if np.isnan(lever):
        return _constrained_solve(A, J1, held0, held1, 0.0, 0.0, K, r)
    return _constrained_solve(A, J1, held0, held1, P[Param.LY], lever, K, r)


@nb.njit(cache=True)
def solve_into(s, gamma, held0, held1, P, ws, xdd, aux):
    """xddot (7) at s = (q, dq) under the joint torques ``gamma`` (Gamma_1..Gamma_5, N m; a
    sliding brake's torque included), the brakes ``held0``, ``held1`` (0 or 1) holding their
    knees; aux (:data:`AUX_SIZE`). The flat stance foot transmits an ankle torque only while the
    centre of pressure stays under its sole, l_x in [-l_f, L_f] (eq. 17): a larger Gamma_5 is
    cut to the sole's edge, where the foot would start to tip. Returns False if singular."""
    r = blocks(ws)[6]
    if _kkt_into(s, gamma, gamma[4], held0, held1, np.nan, P, ws) == 0:
        return False
    ankle = gamma[4]
    rx, ry = r[7], r[8]
    if ry > 0:
        cop = (ankle - P[Param.LY] * rx) / ry
        edge = min(max(cop, -P[Param.HEEL]), P[Param.TOE])
        if edge != cop:
            if _kkt_into(s, gamma, 0.0, held0, held1, edge, P, ws) == 0:
                return False
            ankle = edge * r[8] + P[Param.LY] * r[7]
    for i in range(7):
        xdd[i] = r[i]
    aux[0], aux[1] = r[7], r[8]
    aux[2] = r[9] if held0 else 0.0
    aux[3] = (r[10] if held0 else r[9]) if held1 else 0.0
    aux[4] = ankle
    return True


@nb.njit(cache=True)
def rate_into(s, gamma, slide, held0, held1, P, ws, xdd, ds, aux):
    """ds/dt of (q, dq, E) and aux (:func:`solve_into`): the joint torques ``gamma`` of the
    human, ``slide`` (2) the sliding brakes' torques on the knees; dE/dt = sum_i |Gamma_i
    dtheta_i/dt| over the human's torques (eqs. 31-32: the joints are not regenerative)."""
    g = ws[232:237]
    for i in range(5):
        g[i] = gamma[i]
    g[0] += slide[0]
    g[3] += slide[1]
    if not solve_into(s, g, held0, held1, P, ws, xdd, aux):
        return False
    for i in range(5):
        ds[i] = s[5 + i]
        ds[5 + i] = xdd[i]
    dq = s[5:10]
    theta = (dq[1] - dq[0], dq[4] - dq[1], dq[4] - dq[2], dq[2] - dq[3], dq[0])  # eq. (4)
    power = abs(aux[4] * theta[4])  # the ankle torque the sole transmits
    for i in range(4):
        power += abs(gamma[i] * theta[i])
    ds[10] = power
    return True


@nb.njit(cache=True)
def rk4_into(s, dt, gamma, slide, held0, held1, P, ws, k, tmp, xdd, aux, out):
    """One RK4 step of size dt from s (11) into ``out``, the torques and brakes held over the
    step; aux from its first stage. Returns False if the dynamics turn singular."""
    stage_aux = ws[237:242]
    c = (0.0, 0.5, 0.5, 1.0)
    for j in range(4):
        if j == 0:
            for m in range(STATE_SIZE):
                tmp[m] = s[m]
        else:
            for m in range(STATE_SIZE):
                tmp[m] = s[m] + c[j] * dt * k[j - 1, m]
        if not rate_into(tmp, gamma, slide, held0, held1, P, ws, xdd, k[j], aux if j == 0 else stage_aux):
            return False
    for m in range(STATE_SIZE):
        out[m] = s[m] + dt / 6.0 * (k[0, m] + 2.0 * k[1, m] + 2.0 * k[2, m] + k[3, m])
    return True


@nb.njit(cache=True)
def velocity_jump_into(s, foot, lock0, lock1, P, ws, xd_after, impulses):
    """xdot after the inelastic jump that brings the ankle of leg ``foot`` (1 or 2) and the
    ``locked`` knees to rest (eqs. 25-26 for foot 2), from s = (q, dq) on stance foot 1;
    impulses = (I_rx, I_ry, I_0, I_1). Returns False if singular."""
    A, J1, J2, h, drift, K, r, x, xd = blocks(ws)
    full_state_into(s, P, x, xd)
    terms_into(x, xd, P, A, J1, J2, h, drift)
    for i in range(7):
        acc = 0.0
        for j in range(7):
            acc += A[i, j] * xd[j]
        r[i] = acc
    r[7] = r[8] = r[9] = r[10] = 0.0
    if _constrained_solve(A, J1 if foot == 1 else J2, lock0, lock1, 0.0, 0.0, K, r) == 0:
        return False
    for i in range(7):
        xd_after[i] = r[i]
    impulses[0], impulses[1] = r[7], r[8]
    impulses[2] = r[9] if lock0 else 0.0
    impulses[3] = (r[10] if lock0 else r[9]) if lock1 else 0.0
    return True


@nb.njit(cache=True, parallel=True)
def solve_batch(S, G, held0, held1, P):
    """:func:`solve_into`'s xddot (N, 7) for every row of the states S (N, >= 10) and torques G
    (N, 5), in parallel; NaN rows where the dynamics are singular."""
    out = np.empty((S.shape[0], 7))
    for e in nb.prange(S.shape[0]):
        ws, aux = np.empty(WORKSPACE), np.empty(AUX_SIZE)
        if not solve_into(S[e], G[e], held0, held1, P, ws, out[e], aux):
            out[e] = np.nan
    return out
