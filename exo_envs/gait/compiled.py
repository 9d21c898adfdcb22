"""The single-support dynamics (seed 000, eqs. 11-18, 31) and the BVP's fixed-step
Dormand-Prince 8 integrator, compiled with numba: the fast twin of
:class:`exo_envs.gait.SingleSupport` and :func:`exo_envs.gait.integrate.integrate`.

The state is ``(q1..q5, dq1..dq5, W_ss)``: W_ss (eq. 31) is integrated with the motion. The
KKT system of ``SingleSupport.solve`` is reduced by hand (see :func:`_rate`); ``tests/gait``
check rate and flow against the plain twin (1e-12; the biped alone's unstable stance knee
amplifies round-off to about 1e-9 rad over a step).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from exo_envs.model.chain import PlanarChain
from exo_envs.model.parameters import BipedModel

from .integrate import TABLEAU

_STAGES = len(TABLEAU[1])
_NS = 11  # q1..q5, dq1..dq5, W_ss

# the flat parameter vector P: chain coefficients, lengths, the step period, the tableau
_P_C, _P_B, _P_J = 0, 25, 30
_P_M, _P_G, _P_LS, _P_LT, _P_LY, _P_HEEL, _P_TOE, _P_T, _P_LOCKED = range(35, 44)
_P_A, _P_BW, _P_CT = 44, 44 + _STAGES**2, 44 + _STAGES**2 + _STAGES
P_SIZE = _P_CT + _STAGES
"""Length of :func:`parameters`' vector (a caller may append its own entries)."""


def parameters(model: BipedModel, step_period: float) -> np.ndarray:
    """The flat parameter vector P of the compiled dynamics for ``model`` and period T."""
    chain = PlanarChain.from_model(model)
    P = np.zeros(P_SIZE)
    P[_P_C:_P_C + 25] = chain.C.ravel()
    P[_P_B:_P_B + 5] = chain.b
    P[_P_J:_P_J + 5] = chain.inertias
    P[_P_M:_P_LOCKED + 1] = [chain.total_mass, model.gravity, model.shin.length, model.thigh.length,
                             model.foot.ankle_height, model.foot.heel, model.foot.toe, step_period,
                             float(model.has_exoskeleton)]
    A, b, c = TABLEAU
    P[_P_A:_P_BW], P[_P_BW:_P_CT], P[_P_CT:] = A.ravel(), b, c
    return P


@nb.njit(cache=True)
def _solve(K, r, n):
    """Gaussian elimination with partial pivoting (on the real parts), in place (r becomes
    the solution)."""
    for col in range(n):
        piv, best = col, abs(K[col, col].real)
        for i in range(col + 1, n):
            v = abs(K[i, col].real)
            if v > best:
                piv, best = i, v
        if not best > 1e-300:
            return False
        if piv != col:
            for j in range(col, n):
                K[col, j], K[piv, j] = K[piv, j], K[col, j]
            r[col], r[piv] = r[piv], r[col]
        inv = 1.0 / K[col, col]
        for i in range(col + 1, n):
            f = K[i, col] * inv
            if f != 0.0:
                for j in range(col + 1, n):
                    K[i, j] -= f * K[col, j]
                r[i] -= f * r[col]
    for i in range(n - 1, -1, -1):
        acc = r[i]
        for j in range(i + 1, n):
            acc -= K[i, j] * r[j]
        r[i] = acc / K[i, i]
    return True


@nb.njit(cache=True)
def _rate(t, s, P, K, rhs, ds, aux):
    """ds/dt of (q, dq, W_ss) and aux = (r1x, r1y, Gamma_1, Gamma_5): eqs. (12), (13)/(14),
    (15)-(18), (31). Returns False if the dynamics are singular.

    The KKT system of :meth:`exo_envs.gait.SingleSupport.solve` reduced by hand: the hip
    acceleration follows from (12), the reaction r1 from the hip rows of (18), and with the
    brake (14) the stance-knee rows are summed (Gamma_1 drops out, qdd1 = qdd2), leaving a
    5x5 (4x4 braked) system in the angular accelerations."""
    locked = P[_P_LOCKED] > 0.5
    ls, lt, ly, M, g = P[_P_LS], P[_P_LT], P[_P_LY], P[_P_M], P[_P_G]
    # K is the (10, 10) workspace: the reduced matrix in K[:5, :5] (K[5:9, 5:9] braked), the
    # trigonometric terms and lever arms in its other blocks (no allocation per call)
    c, sn, w2, Tx, Ty = K[5, :5], K[6, :5], K[7, :5], K[8, :5], K[9, :5]
    Rx, Ry = K[:5, 5], K[:5, 6]
    for i in range(5):
        c[i], sn[i], w2[i] = np.cos(s[i]), np.sin(s[i]), s[5 + i] * s[5 + i]
    u = min(max(t / P[_P_T], 0.0), 1.0)
    lx = -P[_P_HEEL] + (3 * u * u - 2 * u * u * u) * (P[_P_TOE] + P[_P_HEEL])  # eqs. (15), (16)
    # hip acceleration a = d + T qdd (12); reaction r = r0 + R qdd (hip rows of 18)
    dx = ls * sn[0] * w2[0] + lt * sn[1] * w2[1]
    dy = -(ls * c[0] * w2[0] + lt * c[1] * w2[1])
    hx, hy = 0.0, M * g
    for i in range(5):
        hx += P[_P_B + i] * sn[i] * w2[i]
        hy -= P[_P_B + i] * c[i] * w2[i]
    for j in range(5):
        Tx[j] = Ty[j] = 0.0
    Tx[0], Tx[1], Ty[0], Ty[1] = -ls * c[0], -lt * c[1], -ls * sn[0], -lt * sn[1]
    for j in range(5):
        Rx[j] = M * Tx[j] - P[_P_B + j] * c[j]
        Ry[j] = M * Ty[j] - P[_P_B + j] * sn[j]
    rx0, ry0 = M * dx + hx, M * dy + hy
    # generalised forces of r1 with the COP ankle torque (17) on the rows q1 and q2
    gx0, gx1 = ls * c[0] + ly, lt * c[1]
    gy0, gy1 = ls * sn[0] + lx, lt * sn[1]
    f = rhs
    for i in range(5):
        b = P[_P_B + i]
        hi = -g * b * sn[i]
        for j in range(5):
            Cij = P[_P_C + 5 * i + j]
            K[i, j] = Cij * (c[i] * c[j] + sn[i] * sn[j]) - b * c[i] * Tx[j] - b * sn[i] * Ty[j]
            hi += Cij * (sn[i] * c[j] - c[i] * sn[j]) * w2[j]
        K[i, i] += P[_P_J + i]
        f[i] = -hi + b * c[i] * dx + b * sn[i] * dy
    for j in range(5):
        K[0, j] -= gx0 * Rx[j] + gy0 * Ry[j]
        K[1, j] -= gx1 * Rx[j] + gy1 * Ry[j]
    f[0] += gx0 * rx0 + gy0 * ry0
    f[1] += gx1 * rx0 + gy1 * ry0
    qdd = ds[5:10]
    brake = 0.0
    if locked:  # unknowns (qdd1 = qdd2, qdd3, qdd4, qdd5); rows q1 + q2, q3, q4, q5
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
        if not _solve(L, y, 4):
            return False
        qdd[0] = qdd[1] = y[0]
        qdd[2], qdd[3], qdd[4] = y[1], y[2], y[3]
        brake = f[0]  # row q1 of (18): K0 qdd + Gamma_1 = f0 (D_1 = (-1, 1, 0, ...))
        for j in range(5):
            brake -= K[0, j] * qdd[j]
    else:
        if not _solve(K, f, 5):
            return False
        for j in range(5):
            qdd[j] = f[j]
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
def _rk_step(t, s, h, k0, P, K, rhs, k, sj, aux, out):
    """One Dormand-Prince 8 step of size h from (t, s), its first stage k0 = rate(t, s)
    given. Returns False on a singular KKT matrix."""
    for m in range(_NS):
        k[0, m] = k0[m]
    for j in range(1, _STAGES):
        for m in range(_NS):
            acc = 0.0
            for l in range(j):
                acc += P[_P_A + _STAGES * j + l] * k[l, m]
            sj[m] = s[m] + h * acc
        if not _rate(t + P[_P_CT + j] * h, sj, P, K, rhs, k[j], aux):
            return False
    for m in range(_NS):
        acc = 0.0
        for j in range(_STAGES):
            acc += P[_P_BW + j] * k[j, m]
        out[m] = s[m] + h * acc
    return True


@nb.njit(cache=True)
def rate(t, s, P):
    """ds/dt of (q, dq, W_ss) and (r1x, r1y, Gamma_1, Gamma_5), allocating (for tests)."""
    ds, aux = np.empty(_NS), np.empty(4)
    ok = _rate(t, s, P, np.empty((10, 10)), np.empty(10), ds, aux)
    if not ok:
        ds[:] = np.nan
    return ds, aux


@nb.njit(cache=True)
def flow(s0, P, h, steps):
    """``steps`` fixed steps of size h from s0 (q, dq, W_ss): the compiled twin of
    :func:`exo_envs.gait.integrate.integrate`; NaN if the dynamics turn singular. A complex
    s0 gives complex-step derivatives of q and dq (not of W_ss, whose integrand is |.|)."""
    dt = s0.dtype  # real, or complex for complex-step derivatives (the dynamics are analytic)
    K, rhs = np.empty((10, 10), dtype=dt), np.empty(10, dtype=dt)
    k, sj, aux = np.empty((_STAGES, _NS), dtype=dt), np.empty(_NS, dtype=dt), np.empty(4, dtype=dt)
    s, out, k0 = s0.copy(), np.empty(_NS, dtype=dt), np.empty(_NS, dtype=dt)
    for i in range(steps):
        if not (_rate(i * h, s, P, K, rhs, k0, aux) and _rk_step(i * h, s, h, k0, P, K, rhs, k, sj, aux, out)):
            s[:] = np.nan
            break
        s[:] = out
    return s




@nb.njit(cache=True, parallel=True)
def flow_batch(S0, P, h, steps):
    """:func:`flow` for every row of S0, in parallel."""
    out = np.empty_like(S0)
    for e in nb.prange(S0.shape[0]):
        out[e] = flow(S0[e], P, h, steps)
    return out
