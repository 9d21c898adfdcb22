"""The exact engine: the ballistic single support (seed 000, eqs. 11-18) integrated with the
BVP's own dynamics and integrator, compiled.

It solves the same KKT system as :class:`exo_envs.gait.SingleSupport` (eq. 18 with the
stance-foot constraint (12) and the brake (14) or Gamma_1 = 0 (13)) at every stage of the
same fixed-step Dormand-Prince 8 scheme (:mod:`exo_envs.gait.integrate`, step
``T / n_steps(T)``), so its flow is the solver's to round-off; ``tests/sim`` checks the compiled
rate and flow against that plain twin. W_ss (eq. 31) is integrated as an eleventh state.

Events, decided at the integration nodes and located exactly (regula falsi on single
Runge-Kutta sub-steps from the last node, so the event state lies on the flow):

- touchdown: after 0.3 T with the swing ankle ahead of the stance ankle, the swing knee
  reaching full extension (theta4 = 0, the end of the designed swing, as in x(T)) with the
  sole within ``ground_tolerance`` of the ground; or, for a foot that lands with its knee
  bent, the sole's first downward crossing once it is ``ground_tolerance`` deep (the rule
  of :mod:`exo_envs.sim.world`);
- fall: hip below ``FALL_HIP_HEIGHT`` leg lengths above the sole, or trunk past
  ``FALL_TRUNK_ANGLE``;
- blow-up: a singular KKT matrix, a non-finite state or a joint rate above
  ``BLOWUP_RATE``.

Along the step it records, on the nodes and at the Hermite midpoints between them, what
the a-posteriori checks need: the lowest vertical reaction, the friction the reaction
needs, the deepest swing sole below the ground before touchdown, knee hyperextension.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from exo_envs.gait.integrate import MAX_STEP, TABLEAU, n_steps
from exo_envs.model.chain import PlanarChain
from exo_envs.model.parameters import BipedModel

from .result import (BLOWUP_RATE, FALL_HIP_HEIGHT, FALL_TRUNK_ANGLE, TOUCHDOWN_AFTER, SingleSupportResult)

_STAGES = len(TABLEAU[1])
_NS = 11  # q1..q5, dq1..dq5, W_ss
EVENTS = ("timeout", "touchdown", "fall", "blowup")
REASONS = ("", "", "hip too low or trunk past the fall angle", "singular dynamics, state not finite or joint rate too high")

# parameter vector of the kernel
_P_C, _P_B, _P_J = 0, 25, 30
(_P_M, _P_G, _P_LS, _P_LT, _P_LY, _P_HEEL, _P_TOE, _P_T, _P_LOCKED, _P_TOL, _P_HIPMIN, _P_TRUNK,
 _P_RATE, _P_AFTER) = range(35, 49)
_P_A, _P_BW, _P_CT = 49, 49 + _STAGES**2, 49 + _STAGES**2 + _STAGES  # the Runge-Kutta tableau
_P_SIZE = _P_CT + _STAGES
# statistics returned by the kernel
_S_EVENT, _S_ROWS, _S_SCUFF, _S_MIN_RY, _S_FRICTION, _S_HYPER = range(6)


def kernel_parameters(model: BipedModel, step_period: float, ground_tolerance: float) -> np.ndarray:
    """The flat parameter vector of the compiled kernel."""
    chain = PlanarChain.from_model(model)
    P = np.zeros(_P_SIZE)
    P[_P_C:_P_C + 25] = chain.C.ravel()
    P[_P_B:_P_B + 5] = chain.b
    P[_P_J:_P_J + 5] = chain.inertias
    P[[_P_M, _P_G, _P_LS, _P_LT, _P_LY, _P_HEEL, _P_TOE, _P_T, _P_LOCKED, _P_TOL, _P_HIPMIN, _P_TRUNK,
       _P_RATE, _P_AFTER]] = [
        chain.total_mass, model.gravity, model.shin.length, model.thigh.length, model.foot.ankle_height,
        model.foot.heel, model.foot.toe, step_period, float(model.has_exoskeleton), ground_tolerance,
        FALL_HIP_HEIGHT * model.leg_length + model.foot.ankle_height, FALL_TRUNK_ANGLE, BLOWUP_RATE,
        TOUCHDOWN_AFTER]
    A, b, c = TABLEAU
    P[_P_A:_P_BW], P[_P_BW:_P_CT], P[_P_CT:] = A.ravel(), b, c
    return P


@nb.njit(cache=True)
def _solve(K, r, n):
    """Gaussian elimination with partial pivoting, in place (r becomes the solution)."""
    for col in range(n):
        piv, best = col, abs(K[col, col])
        for i in range(col + 1, n):
            v = abs(K[i, col])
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
def _geometry(s, P):
    """Hip height, swing ankle abscissa (stance ankle at 0) and swing sole height."""
    ls, lt, ly = P[_P_LS], P[_P_LT], P[_P_LY]
    hip_x = -ls * np.sin(s[0]) - lt * np.sin(s[1])
    hip_y = ly + ls * np.cos(s[0]) + lt * np.cos(s[1])
    ankle_x = hip_x + lt * np.sin(s[2]) + ls * np.sin(s[3])
    sole = hip_y - lt * np.cos(s[2]) - ls * np.cos(s[3]) - ly
    return hip_y, ankle_x, sole


@nb.njit(cache=True)
def _event_value(s, P, mode):
    """The function whose zero is the event: theta4 (mode 0) or the swing sole (mode 1)."""
    if mode == 0:
        return s[2] - s[3]
    return _geometry(s, P)[2]


@nb.njit(cache=True)
def _locate(t, s, k0, h, mode, P, K, rhs, k, sj, aux, out, out_rate):
    """The event inside the step (t, t + h] from node s (value > 0 there, <= 0 at t + h):
    regula falsi (Illinois) on the sub-step size. ``out`` gets the state at the event,
    ``out_rate`` its rate; returns the sub-step size."""
    a, fa = 0.0, _event_value(s, P, mode)
    b = h
    _rk_step(t, s, b, k0, P, K, rhs, k, sj, aux, out)
    fb = _event_value(out, P, mode)
    side = 0
    for _ in range(60):
        if fb == 0.0 or b - a < 1e-14:
            break
        tau = b - fb * (b - a) / (fb - fa)
        if not (a < tau < b):
            tau = 0.5 * (a + b)
        _rk_step(t, s, tau, k0, P, K, rhs, k, sj, aux, out)
        ft = _event_value(out, P, mode)
        if ft > 0:
            a, fa = tau, ft
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = tau, ft
            if side == 1:
                fa *= 0.5
            side = 1
    _rk_step(t, s, b, k0, P, K, rhs, k, sj, aux, out)
    _rate(t + b, out, P, K, rhs, out_rate, aux)
    return b


@nb.njit(cache=True)
def single_support_kernel(s0, P, h, n_max, times, states, auxes, stats):
    """Integrate one single support from s0 = (q, dq) until an event or ``n_max`` steps.

    Fills ``times`` (n_max + 2), ``states`` (n_max + 2, 11) and ``auxes`` (n_max + 2, 4) up
    to row ``stats[_S_ROWS]`` (the event's), and ``stats`` (event code, rows, scuff depth,
    min r1y, max |r1x| / r1y, knee hyperextension)."""
    K = np.empty((10, 10))
    rhs = np.empty(10)
    k = np.empty((_STAGES, _NS))
    sj = np.empty(_NS)
    rates = np.empty((2, _NS))
    k0 = np.empty(_NS)
    T, tol = P[_P_T], P[_P_TOL]
    locked = P[_P_LOCKED] > 0.5
    for m in range(10):
        states[0, m] = s0[m]
    states[0, 10] = 0.0
    times[0] = 0.0
    event, rows, scuff, dip = 0, n_max, 0.0, -1
    if not _rate(0.0, states[0], P, K, rhs, rates[0], auxes[0]):
        event, rows = 3, 0
    else:
        for i in range(n_max):
            cur, nxt = i % 2, (i + 1) % 2
            t = i * h
            ok = _rk_step(t, states[i], h, rates[cur], P, K, rhs, k, sj, auxes[i + 1], states[i + 1])
            ok = ok and _rate(t + h, states[i + 1], P, K, rhs, rates[nxt], auxes[i + 1])
            finite = ok
            for m in range(_NS):
                v = states[i + 1, m]
                if not np.isfinite(v) or (5 <= m < 10 and abs(v) > P[_P_RATE]):
                    finite = False
            if not finite:
                event, rows = 3, i
                break
            times[i + 1] = t + h
            s1 = states[i + 1]
            hip_y, ahead_x, sole = _geometry(s1, P)
            if hip_y < P[_P_HIPMIN] or abs(s1[4]) > P[_P_TRUNK]:
                event, rows = 2, i + 1
                break
            # the swing sole at the Hermite midpoint of the step, for the clearance check
            for m in range(5):
                sj[m] = 0.5 * (states[i, m] + s1[m]) + h / 8 * (states[i, 5 + m] - s1[5 + m])
            sole_mid = _geometry(sj, P)[2]
            ahead = ahead_x > 0.0
            if not ahead or t + h <= P[_P_AFTER] * T:
                if ahead_x <= 0.0:
                    scuff = max(scuff, -sole, -sole_mid)
                continue
            scuff = max(scuff, -sole, -sole_mid)
            if sole < 0 and dip < 0:
                dip = i + 1  # first downward crossing of the ground
            if sole < -tol:  # a real landing: touchdown at the first crossing
                j = dip - 1
                _rate(times[j], states[j], P, K, rhs, k0, auxes[dip])
                tau = _locate(times[j], states[j], k0, h, 1, P, K, rhs, k, sj, auxes[dip], states[dip], rates[nxt])
                times[dip] = times[j] + tau
                event, rows = 1, dip
                break
            if s1[2] - s1[3] <= 0 and abs(sole) < tol:  # swing knee fully extended (theta4 = 0), sole at the ground
                if states[i, 2] - states[i, 3] > 0:
                    tau = _locate(t, states[i], rates[cur], h, 0, P, K, rhs, k, sj, auxes[i + 1], states[i + 1],
                                  rates[nxt])
                    times[i + 1] = t + tau
                event, rows = 1, i + 1
                break
    # checks on the recorded trajectory, up to the event
    min_ry, fric, hyper = np.inf, 0.0, 0.0
    for i in range(rows + 1 if event != 3 else rows):
        ry = auxes[i, 1]
        min_ry = min(min_ry, ry)
        if ry > 0:
            fric = max(fric, abs(auxes[i, 0]) / ry)
        if i > 0:
            hyper = max(hyper, -(states[i, 2] - states[i, 3]))
            if not locked:
                hyper = max(hyper, -(states[i, 1] - states[i, 0]))
    stats[_S_EVENT], stats[_S_ROWS], stats[_S_SCUFF] = event, rows, scuff
    stats[_S_MIN_RY], stats[_S_FRICTION], stats[_S_HYPER] = min_ry, fric, hyper


@nb.njit(cache=True, parallel=True)
def single_support_batch(S0, P, h, n_max, times, states, auxes, stats):
    """:func:`single_support_kernel` for every row of S0, in parallel."""
    for e in nb.prange(S0.shape[0]):
        single_support_kernel(S0[e], P, h, n_max, times[e], states[e], auxes[e], stats[e])


@nb.njit(cache=True)
def rate(t, s, P):
    """The compiled ds/dt of (q, dq, W_ss) and (r1x, r1y, Gamma_1, Gamma_5) (for tests)."""
    ds, aux = np.empty(_NS), np.empty(4)
    ok = _rate(t, s, P, np.empty((10, 10)), np.empty(10), ds, aux)
    if not ok:
        ds[:] = np.nan
    return ds, aux


@nb.njit(cache=True)
def flow(s0, P, h, steps):
    """``steps`` fixed steps of size h from s0 (q, dq, W_ss): the compiled twin of
    :func:`exo_envs.gait.integrate.integrate` (for tests)."""
    K, rhs = np.empty((10, 10)), np.empty(10)
    k, sj, aux = np.empty((_STAGES, _NS)), np.empty(_NS), np.empty(4)
    s, out, k0 = s0.copy(), np.empty(_NS), np.empty(_NS)
    for i in range(steps):
        _rate(i * h, s, P, K, rhs, k0, aux)
        _rk_step(i * h, s, h, k0, P, K, rhs, k, sj, aux, out)
        s[:] = out
    return s


class ExactEngine:
    """Single supports of one model and step period on the compiled kernel; batched."""

    def __init__(self, model: BipedModel, step_period: float, max_duration: float, ground_tolerance: float = 1e-2):
        self.model = model
        self.step_period = float(step_period)
        self.h = step_period / n_steps(step_period, MAX_STEP)  # the BVP's grid
        self.n_max = int(np.ceil(max_duration / self.h - 1e-9))
        self.P = kernel_parameters(model, step_period, ground_tolerance)

    def _buffers(self, n):
        return (np.zeros((n, self.n_max + 2)), np.zeros((n, self.n_max + 2, _NS)),
                np.zeros((n, self.n_max + 2, 4)), np.zeros((n, 6)))

    def single_support(self, x: np.ndarray, xdot: np.ndarray, record: bool = True) -> SingleSupportResult:
        """From paper state (x, xdot), leg 1 the stance leg with its foot at rest on the
        ground, to the event."""
        return self.single_support_batch(x[None], xdot[None], record)[0]

    def single_support_batch(self, X: np.ndarray, XD: np.ndarray, record: bool = True) -> list[SingleSupportResult]:
        X, XD = np.asarray(X, float), np.asarray(XD, float)
        S0 = np.ascontiguousarray(np.concatenate([X[:, :5], XD[:, :5]], axis=1))
        times, states, auxes, stats = self._buffers(len(X))
        if len(X) == 1:
            single_support_kernel(S0[0], self.P, self.h, self.n_max, times[0], states[0], auxes[0], stats[0])
        else:
            single_support_batch(S0, self.P, self.h, self.n_max, times, states, auxes, stats)
        return [self._result(X[e], times[e], states[e], auxes[e], stats[e], record) for e in range(len(X))]

    def _result(self, x0, times, states, auxes, stats, record) -> SingleSupportResult:
        m = self.model
        event, rows = int(stats[_S_EVENT]), int(stats[_S_ROWS])
        if event == 3:  # blow-up: the last good state, zero velocity
            rows = max(rows, 0)
        s = states[rows]
        ls, lt, ly = m.shin.length, m.thigh.length, m.foot.ankle_height
        stance_x = x0[5] + ls * np.sin(x0[0]) + lt * np.sin(x0[1])  # the stance ankle's abscissa
        sl = slice(0, rows + 1)
        q, w = states[sl, :5], states[sl, 5:10]
        hip = np.stack([stance_x - ls * np.sin(q[:, 0]) - lt * np.sin(q[:, 1]),
                        ly + ls * np.cos(q[:, 0]) + lt * np.cos(q[:, 1])], -1)
        hip_rate = np.stack([-ls * np.cos(q[:, 0]) * w[:, 0] - lt * np.cos(q[:, 1]) * w[:, 1],
                             -ls * np.sin(q[:, 0]) * w[:, 0] - lt * np.sin(q[:, 1]) * w[:, 1]], -1)
        x_hist, xd_hist = np.hstack([q, hip]), np.hstack([w, hip_rate])
        x, xd = x_hist[-1], (xd_hist[-1] if event != 3 else np.zeros(7))
        swing_ankle_x = x[5] + lt * np.sin(s[2]) + ls * np.sin(s[3])
        trace = {}
        if record:
            trace = {"t": times[sl].copy(), "x": x_hist, "xdot": xd_hist, "reaction": auxes[sl, :2].copy(),
                     "ankle_torque": auxes[sl, 3].copy(), "brake_torque": auxes[sl, 2].copy()}
        return SingleSupportResult(
            event=EVENTS[event], duration=float(times[rows]), x=x, xdot=xd, W_ss=float(s[10]),
            step_length=float(swing_ankle_x - stance_x), scuff_depth=float(stats[_S_SCUFF]),
            min_vertical_reaction=float(stats[_S_MIN_RY]), max_friction_ratio=float(stats[_S_FRICTION]),
            knee_hyperextension=float(stats[_S_HYPER]), reason=REASONS[event], trace=trace)

