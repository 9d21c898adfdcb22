"""The single-support dynamics (Aoustin & Formalskii 2017, eqs. 11-18, 31) and the BVP's fixed-step
Dormand-Prince 8 integrator, compiled with numba: the fast twin of
:class:`exo_envs.gait.SingleSupport` and :func:`exo_envs.gait.integrate.integrate`.

The state is ``(q1..q5, dq1..dq5, W_ss)``: W_ss (eq. 31) is integrated with the motion. The
KKT system of ``SingleSupport.solve`` is reduced by hand (see :func:`rate_into`); ``tests/gait``
check rate and flow against the plain twin (1e-12; the biped alone's unstable stance knee
amplifies round-off to about 1e-9 rad over a step).
"""

from __future__ import annotations

from enum import IntEnum

import numba as nb
import numpy as np

from exo_envs.model.chain import PlanarChain
from exo_envs.model.linear_equations import solve_pivoted
from exo_envs.model.parameters import BipedModel

from .integrate import TABLEAU

STAGES = len(TABLEAU[1])
"""Stages of the integrator's tableau (DOP853)."""
STATE_SIZE = 11
"""The compiled state: q1..q5, dq1..dq5, W_ss."""


class Param(IntEnum):
    """Layout of the flat parameter vector P of the compiled dynamics (:func:`parameters`):
    where each block or scalar starts."""

    C = 0  # the chain's coefficient matrix C (5 x 5, row-major)
    B = 25  # the chain's b (5)
    J = 30  # the links' inertias (5)
    M = 35  # total mass, kg
    G = 36  # gravity, m/s^2
    LS = 37  # shin length l_s
    LT = 38  # thigh length l_t
    LY = 39  # ankle height l_y
    HEEL = 40  # l_f
    TOE = 41  # L_f
    T = 42  # step period T
    LOCKED = 43  # 1.0 if the stance knee is braked
    A = 44  # the tableau's A (STAGES x STAGES)
    BW = 44 + STAGES**2  # its weights b (STAGES)
    CT = 44 + STAGES**2 + STAGES  # its nodes c (STAGES)


P_SIZE = Param.CT + STAGES
"""Length of :func:`parameters`' vector (a caller may append its own entries)."""


def parameters(model: BipedModel, step_period: float) -> np.ndarray:
    """The flat parameter vector P of the compiled dynamics for ``model`` and period T."""
    chain = PlanarChain.from_model(model)
    P = np.zeros(P_SIZE)
    P[Param.C : Param.C + 25] = chain.C.ravel()
    P[Param.B : Param.B + 5] = chain.b
    P[Param.J : Param.J + 5] = chain.inertias
    P[Param.M : Param.LOCKED + 1] = [
        chain.total_mass,
        model.gravity,
        model.shin.length,
        model.thigh.length,
        model.foot.ankle_height,
        model.foot.heel,
        model.foot.toe,
        step_period,
        float(model.has_exoskeleton),
    ]
    A, b, c = TABLEAU
    P[Param.A : Param.BW], P[Param.BW : Param.CT], P[Param.CT :] = A.ravel(), b, c
    return P


@nb.njit(cache=True)
def _braked_accelerations(K, f, qdd):
    """The reduced system of :func:`rate_into` with the stance knee braked (eq. 14): unknowns
    (qdd1 = qdd2, qdd3, qdd4, qdd5), rows q1 + q2, q3, q4, q5 of K[:5, :5] qdd = f, solved in
    the workspace K[5:9, 5:9]; then the brake torque Gamma_1 from row q1 of (18) (K0 qdd +
    Gamma_1 = f0, D_1 = (-1, 1, 0, ...)). Returns (solvable, Gamma_1)."""
    L = K[5:9, 5:9]
    y = f[5:9]
    y[0] = f[0] + f[1]
    L[0, 0] = K[0, 0] + K[0, 1] + K[1, 0] + K[1, 1]
    for j in range(2, 5):
        L[0, j - 1] = K[0, j] + K[1, j]
    for i in range(2, 5):
        y[i - 1] = f[i]
        L[i - 1, 0] = K[i, 0] + K[i, 1]
        for j in range(2, 5):
            L[i - 1, j - 1] = K[i, j]
    if not solve_pivoted(L, y, 4):
        return False, 0.0
    qdd[0] = qdd[1] = y[0]
    qdd[2], qdd[3], qdd[4] = y[1], y[2], y[3]
    brake = f[0]
    for j in range(5):
        brake -= K[0, j] * qdd[j]
    return True, brake


@nb.njit(cache=True)
def rate_into(t, s, P, K, rhs, ds, aux):
    """ds/dt of (q, dq, W_ss) and aux = (r1x, r1y, Gamma_1, Gamma_5): eqs. (12), (13)/(14),
    (15)-(18), (31). Returns False if the dynamics are singular.

    The KKT system of :meth:`exo_envs.gait.SingleSupport.solve` reduced by hand: the hip
    acceleration follows from (12), the reaction r1 from the hip rows of (18), and with the
    brake (14) the stance-knee rows are summed (Gamma_1 drops out, qdd1 = qdd2), leaving a
    5x5 (4x4 braked) system in the angular accelerations."""
    locked = P[Param.LOCKED] > 0.5
    ls, lt, ly, M, g = P[Param.LS], P[Param.LT], P[Param.LY], P[Param.M], P[Param.G]
    # K is the (10, 10) workspace: the reduced matrix in K[:5, :5] (K[5:9, 5:9] braked), the
    # trigonometric terms and lever arms in its other blocks (no allocation per call)
    c, sn, w2, Tx, Ty = K[5, :5], K[6, :5], K[7, :5], K[8, :5], K[9, :5]
    Rx, Ry = K[:5, 5], K[:5, 6]
    for i in range(5):
        c[i], sn[i], w2[i] = np.cos(s[i]), np.sin(s[i]), s[5 + i] * s[5 + i]
    u = min(max(t / P[Param.T], 0.0), 1.0)
    lx = -P[Param.HEEL] + (3 * u * u - 2 * u * u * u) * (P[Param.TOE] + P[Param.HEEL])  # eqs. (15), (16)
    # hip acceleration a = d + T qdd (12); reaction r = r0 + R qdd (hip rows of 18)
    dx = ls * sn[0] * w2[0] + lt * sn[1] * w2[1]
    dy = -(ls * c[0] * w2[0] + lt * c[1] * w2[1])
    hx, hy = 0.0, M * g
    for i in range(5):
        hx += P[Param.B + i] * sn[i] * w2[i]
        hy -= P[Param.B + i] * c[i] * w2[i]
    for j in range(5):
        Tx[j] = Ty[j] = 0.0
    Tx[0], Tx[1], Ty[0], Ty[1] = -ls * c[0], -lt * c[1], -ls * sn[0], -lt * sn[1]
    for j in range(5):
        Rx[j] = M * Tx[j] - P[Param.B + j] * c[j]
        Ry[j] = M * Ty[j] - P[Param.B + j] * sn[j]
    rx0, ry0 = M * dx + hx, M * dy + hy
    # generalised forces of r1 with the COP ankle torque (17) on the rows q1 and q2
    gx0, gx1 = ls * c[0] + ly, lt * c[1]
    gy0, gy1 = ls * sn[0] + lx, lt * sn[1]
    f = rhs
    for i in range(5):
        b = P[Param.B + i]
        hi = -g * b * sn[i]
        for j in range(5):
            Cij = P[Param.C + 5 * i + j]
            K[i, j] = Cij * (c[i] * c[j] + sn[i] * sn[j]) - b * c[i] * Tx[j] - b * sn[i] * Ty[j]
            hi += Cij * (sn[i] * c[j] - c[i] * sn[j]) * w2[j]
        K[i, i] += P[Param.J + i]
        f[i] = -hi + b * c[i] * dx + b * sn[i] * dy
    for j in range(5):
        K[0, j] -= gx0 * Rx[j] + gy0 * Ry[j]
        K[1, j] -= gx1 * Rx[j] + gy1 * Ry[j]
    f[0] += gx0 * rx0 + gy0 * ry0
    f[1] += gx1 * rx0 + gy1 * ry0
    qdd = ds[5:10]
    if locked:
        ok, brake = _braked_accelerations(K, f, qdd)
    else:
        ok, brake = solve_pivoted(K, f, 5), 0.0
        for j in range(5):
            qdd[j] = f[j]
    if not ok:
        return False
    rx, ry = rx0, ry0
    for j in range(5):
        rx += Rx[j] * qdd[j]
        ry += Ry[j] * qdd[j]
    for i in range(5):
        ds[i] = s[5 + i]
    aux[0], aux[1], aux[2] = rx, ry, brake
    aux[3] = lx * ry + ly * rx
    ds[10] = abs(aux[3] * s[5])  # eq. (31): |Gamma_5 dtheta5/dt|, theta5 = q1
    return True


@nb.njit(cache=True)
def rk_step(t, s, h, k0, P, K, rhs, k, sj, aux, out):
    """One Dormand-Prince 8 step of size h from (t, s), its first stage k0 = rate_into(t, s)
    given. Returns False on a singular KKT matrix."""
    for m in range(STATE_SIZE):
        k[0, m] = k0[m]
    for j in range(1, STAGES):
        for m in range(STATE_SIZE):
            acc = 0.0
            for l in range(j):
                acc += P[Param.A + STAGES * j + l] * k[l, m]
            sj[m] = s[m] + h * acc
        if not rate_into(t + P[Param.CT + j] * h, sj, P, K, rhs, k[j], aux):
            return False
    for m in range(STATE_SIZE):
        acc = 0.0
        for j in range(STAGES):
            acc += P[Param.BW + j] * k[j, m]
        out[m] = s[m] + h * acc
    return True


@nb.njit(cache=True)
def rate(t, s, P):
    """ds/dt of (q, dq, W_ss) and (r1x, r1y, Gamma_1, Gamma_5), allocating (for tests)."""
    ds, aux = np.empty(STATE_SIZE), np.empty(4)
    ok = rate_into(t, s, P, np.empty((10, 10)), np.empty(10), ds, aux)
    if not ok:
        ds[:] = np.nan
    return ds, aux


@nb.njit(cache=True)
def flow_record(s0, P, h, steps):
    """The states (steps + 1, 11) at the step points of ``steps`` fixed steps of size h from
    s0 (q, dq, W_ss): the compiled twin of :func:`exo_envs.gait.integrate.integrate` with
    ``record``; NaN from where the dynamics turn singular. A complex s0 gives complex-step
    derivatives of q and dq (not of W_ss, whose integrand is |.|)."""
    dt = s0.dtype  # real, or complex for complex-step derivatives (the dynamics are analytic)
    K, rhs = np.empty((10, 10), dtype=dt), np.empty(10, dtype=dt)
    k, sj, aux = np.empty((STAGES, STATE_SIZE), dtype=dt), np.empty(STATE_SIZE, dtype=dt), np.empty(4, dtype=dt)
    states, k0 = np.full((steps + 1, STATE_SIZE), np.nan, dtype=dt), np.empty(STATE_SIZE, dtype=dt)
    states[0] = s0
    for i in range(steps):
        s = states[i]
        if not (
            rate_into(i * h, s, P, K, rhs, k0, aux) and rk_step(i * h, s, h, k0, P, K, rhs, k, sj, aux, states[i + 1])
        ):
            states[i + 1 :] = np.nan
            break
    return states


@nb.njit(cache=True)
def flow(s0, P, h, steps):
    """The state at the end of :func:`flow_record`: the twin of
    :func:`exo_envs.gait.integrate.integrate`; NaN if the dynamics turn singular."""
    return flow_record(s0, P, h, steps)[steps].copy()


@nb.njit(cache=True, parallel=True)
def flow_batch(S0, P, h, steps):
    """:func:`flow` for every row of S0, in parallel."""
    out = np.empty_like(S0)
    for e in nb.prange(S0.shape[0]):
        out[e] = flow(S0[e], P, h, steps)
    return out
