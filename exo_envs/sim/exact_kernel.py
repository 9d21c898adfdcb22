"""The compiled kernel of :class:`exo_envs.sim.ExactEngine` (its module docstring: the events
and what a step records): one ballistic single support (:func:`single_support_kernel`) and
N in parallel (:func:`single_support_batch`), each from (q1..q5, dq1..dq5) to its event."""

from __future__ import annotations

from enum import IntEnum

import numba as nb
import numpy as np

from exo_envs.gait.compiled import P_SIZE, STAGES, STATE_SIZE, Param, parameters, rate_into, rk_step
from exo_envs.model.parameters import BipedModel

from .result import BLOWUP_RATE, FALL_HIP_HEIGHT, FALL_TRUNK_ANGLE, TOUCHDOWN_AFTER

EVENTS = ("timeout", "touchdown", "fall", "blowup")
REASONS = (
    "",
    "",
    "hip too low or trunk past the fall angle",
    "singular dynamics, state not finite or joint rate too high",
)
# the event limits, appended to the dynamics' parameter vector
_P_TOL, _P_HIPMIN, _P_TRUNK, _P_RATE, _P_AFTER = range(P_SIZE, P_SIZE + 5)


# statistics returned by the kernel
class Stat(IntEnum):
    """The entries of a single support's ``stats`` row (what the a-posteriori checks need)."""

    EVENT = 0  # index into EVENTS
    ROWS = 1  # the recorded rows up to the event's
    SCUFF = 2  # m: the deepest swing sole under the ground before touchdown
    MIN_RY = 3  # N: the least vertical reaction
    FRICTION = 4  # the largest |r_x| / r_y where r_y > 0
    HYPER = 5  # rad: the largest knee hyperextension
    SIZE = 6


def kernel_parameters(model: BipedModel, step_period: float, ground_tolerance: float) -> np.ndarray:
    """The compiled dynamics' parameters (:func:`exo_envs.gait.compiled.parameters`) and the
    event limits."""
    return np.concatenate(
        [
            parameters(model, step_period),
            [
                ground_tolerance,
                FALL_HIP_HEIGHT * model.leg_length + model.foot.ankle_height,
                FALL_TRUNK_ANGLE,
                BLOWUP_RATE,
                TOUCHDOWN_AFTER,
            ],
        ]
    )


@nb.njit(cache=True)
def stance_geometry(s, P):
    """Hip height, swing ankle abscissa (stance ankle at 0) and swing sole height."""
    ls, lt, ly = P[Param.LS], P[Param.LT], P[Param.LY]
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
    return stance_geometry(s, P)[2]


@nb.njit(cache=True)
def _locate(t, s, k0, h, mode, P, K, rhs, k, sj, aux, out, out_rate):
    """The event inside the step (t, t + h] from node s (value > 0 there, <= 0 at t + h):
    regula falsi (Illinois) on the sub-step size. ``out`` gets the state at the event,
    ``out_rate`` its rate; returns the sub-step size."""
    a, fa = 0.0, _event_value(s, P, mode)
    b = h
    rk_step(t, s, b, k0, P, K, rhs, k, sj, aux, out)
    fb = _event_value(out, P, mode)
    side = 0
    for _ in range(60):
        if fb == 0.0 or b - a < 1e-14:
            break
        tau = b - fb * (b - a) / (fb - fa)
        if not (a < tau < b):
            tau = 0.5 * (a + b)
        rk_step(t, s, tau, k0, P, K, rhs, k, sj, aux, out)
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
    rk_step(t, s, b, k0, P, K, rhs, k, sj, aux, out)
    rate_into(t + b, out, P, K, rhs, out_rate, aux)
    return b


@nb.njit(cache=True)
def _within_rates(s, P):
    """Every entry of the state finite and every joint rate within the blow-up limit."""
    for m in range(STATE_SIZE):
        v = s[m]
        if not np.isfinite(v) or (5 <= m < 10 and abs(v) > P[_P_RATE]):
            return False
    return True


@nb.njit(cache=True)
def _record_stats(states, auxes, rows, event, scuff, locked, stats):
    """The checks on the recorded trajectory up to the event, into ``stats``: the event,
    rows, scuff depth, the least r1y, the largest |r1x| / r1y, the knees' hyperextension."""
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
    stats[Stat.EVENT], stats[Stat.ROWS], stats[Stat.SCUFF] = event, rows, scuff
    stats[Stat.MIN_RY], stats[Stat.FRICTION], stats[Stat.HYPER] = min_ry, fric, hyper


@nb.njit(cache=True)
def single_support_kernel(s0, P, h, n_max, times, states, auxes, stats):
    """Integrate one single support from s0 = (q, dq) until an event or ``n_max`` steps.

    Fills ``times`` (n_max + 2), ``states`` (n_max + 2, 11) and ``auxes`` (n_max + 2, 4) up
    to row ``stats[Stat.ROWS]`` (the event's), and ``stats`` (event code, rows, scuff depth,
    min r1y, max |r1x| / r1y, knee hyperextension)."""
    K = np.empty((10, 10))
    rhs = np.empty(10)
    k = np.empty((STAGES, STATE_SIZE))
    sj = np.empty(STATE_SIZE)
    rates = np.empty((2, STATE_SIZE))
    k0 = np.empty(STATE_SIZE)
    T, tol = P[Param.T], P[_P_TOL]
    locked = P[Param.LOCKED] > 0.5
    for m in range(10):
        states[0, m] = s0[m]
    states[0, 10] = 0.0
    times[0] = 0.0
    event, rows, scuff, dip = 0, n_max, 0.0, -1
    last_sole = stance_geometry(states[0], P)[2]
    if not rate_into(0.0, states[0], P, K, rhs, rates[0], auxes[0]):
        event, rows = 3, 0
    else:
        for i in range(n_max):
            cur, nxt = i % 2, (i + 1) % 2
            t = i * h
            ok = rk_step(t, states[i], h, rates[cur], P, K, rhs, k, sj, auxes[i + 1], states[i + 1])
            ok = ok and rate_into(t + h, states[i + 1], P, K, rhs, rates[nxt], auxes[i + 1])
            if not (ok and _within_rates(states[i + 1], P)):
                event, rows = 3, i
                break
            times[i + 1] = t + h
            s1 = states[i + 1]
            hip_y, ahead_x, sole = stance_geometry(s1, P)
            prev_sole, last_sole = last_sole, sole
            if hip_y < P[_P_HIPMIN] or abs(s1[4]) > P[_P_TRUNK]:
                event, rows = 2, i + 1
                break
            # the swing sole at the Hermite midpoint of the step, for the clearance check
            for m in range(5):
                sj[m] = 0.5 * (states[i, m] + s1[m]) + h / 8 * (states[i, 5 + m] - s1[5 + m])
            sole_mid = stance_geometry(sj, P)[2]
            ahead, early = ahead_x > 0.0, t + h <= P[_P_AFTER] * T
            if not (ahead and early):  # the swing foot behind, or looking for touchdown
                scuff = max(scuff, -sole, -sole_mid)
            if not ahead or early:
                continue
            if sole < 0 and dip < 0:
                dip = i + 1  # first downward crossing of the ground
            if sole < -tol:  # a real landing: touchdown at the first crossing
                j = dip - 1
                rate_into(times[j], states[j], P, K, rhs, k0, auxes[dip])
                tau = _locate(times[j], states[j], k0, h, 1, P, K, rhs, k, sj, auxes[dip], states[dip], rates[nxt])
                times[dip] = times[j] + tau
                event, rows = 1, dip
                break
            # the swing knee fully extended (theta4 = 0) with the sole at the ground, at this node or
            # the last (theta4 can reach 0 at a node by round-off's side only after it)
            if s1[2] - s1[3] <= 0 and min(abs(sole), abs(prev_sole)) < tol:
                event, rows = 1, i + 1
                if states[i, 2] - states[i, 3] > 0:
                    tau = _locate(
                        t, states[i], rates[cur], h, 0, P, K, rhs, k, sj, auxes[i + 1], states[i + 1], rates[nxt]
                    )
                    times[i + 1] = t + tau
                    if times[i + 1] <= t:  # extended at the grid point itself: that row is the event's
                        rows = i
                break
    _record_stats(states, auxes, rows, event, scuff, locked, stats)


@nb.njit(cache=True, parallel=True)
def single_support_batch(S0, P, h, n_max, times, states, auxes, stats):
    """:func:`single_support_kernel` for every row of S0 with its row of parameters P, in
    parallel."""
    for e in nb.prange(S0.shape[0]):
        single_support_kernel(S0[e], P[e], h, n_max, times[e], states[e], auxes[e], stats[e])
