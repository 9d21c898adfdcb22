"""The exact engine: the ballistic single support (Aoustin & Formalskii 2017, eqs. 11-18) integrated with the
BVP's own dynamics and integrator (:mod:`exo_envs.gait.compiled`, the compiled twin of
:class:`exo_envs.gait.SingleSupport` on the same fixed-step Dormand-Prince 8 grid, step
``T / n_steps(T)``), so its flow is the solver's to round-off. W_ss (eq. 31) is integrated
with the motion.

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

from exo_envs.gait.compiled import P_SIZE, STAGES, STATE_SIZE, Param, parameters, rate_into, rk_step
from exo_envs.gait.integrate import ballistic_step, n_steps
from exo_envs.model.geometry import joint_positions, stance_state
from exo_envs.model.parameters import BipedModel

from .result import BLOWUP_RATE, FALL_HIP_HEIGHT, FALL_TRUNK_ANGLE, TOUCHDOWN_AFTER, SingleSupportResult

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
S_EVENT, S_ROWS, S_SCUFF, S_MIN_RY, S_FRICTION, S_HYPER = range(6)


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
    stats[S_EVENT], stats[S_ROWS], stats[S_SCUFF] = event, rows, scuff
    stats[S_MIN_RY], stats[S_FRICTION], stats[S_HYPER] = min_ry, fric, hyper


@nb.njit(cache=True)
def single_support_kernel(s0, P, h, n_max, times, states, auxes, stats):
    """Integrate one single support from s0 = (q, dq) until an event or ``n_max`` steps.

    Fills ``times`` (n_max + 2), ``states`` (n_max + 2, 11) and ``auxes`` (n_max + 2, 4) up
    to row ``stats[S_ROWS]`` (the event's), and ``stats`` (event code, rows, scuff depth,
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


class ExactEngine:
    """Single supports of one model and step period on the compiled kernel; batched."""

    def __init__(self, model: BipedModel, step_period: float, max_duration: float, ground_tolerance: float = 1e-2):
        self.model = model
        self.step_period = float(step_period)
        self.h = step_period / n_steps(step_period, ballistic_step(model.has_exoskeleton))  # the BVP's grid
        self.n_max = int(np.ceil(max_duration / self.h - 1e-9))
        self.P = kernel_parameters(model, step_period, ground_tolerance)

    def buffers(self, n):
        """The kernel's outputs for n single supports: times, states, auxes, stats."""
        return (
            np.zeros((n, self.n_max + 2)),
            np.zeros((n, self.n_max + 2, STATE_SIZE)),
            np.zeros((n, self.n_max + 2, 4)),
            np.zeros((n, 6)),
        )

    def single_support(
        self, x: np.ndarray, xdot: np.ndarray, stance_leg: int = 1, record: bool = True
    ) -> SingleSupportResult:
        """From paper state (x, xdot), leg 1 the stance leg with its foot at rest on the
        ground, to the event (the engine protocol's call; the planar model's legs are alike,
        so ``stance_leg`` changes nothing)."""
        return self.single_support_batch(x[None], xdot[None], record)[0]

    def close(self) -> None:
        """Nothing to free (the protocol's call)."""

    def single_support_batch(self, X: np.ndarray, XD: np.ndarray, record: bool = True) -> list[SingleSupportResult]:
        """:meth:`single_support` of each row of (X, XD), in one parallel batch."""
        return single_supports([self] * len(X), X, XD, record)

    def result(self, x0, times, states, auxes, stats, record) -> SingleSupportResult:
        """The single support the kernel recorded in (times, states, auxes, stats) from the
        paper state x0 (stance leg 1), in paper coordinates; its trace if ``record``."""
        event, rows = int(stats[S_EVENT]), int(stats[S_ROWS])  # blow-up: rows = the last good state
        stance_x = joint_positions(self.model, x0)["ankle_1"][0]
        sl = slice(0, rows + 1)
        x_hist, xd_hist = stance_state(self.model, states[sl, :5], states[sl, 5:10], stance_x)
        x, xd = x_hist[-1], (xd_hist[-1] if event != 3 else np.zeros(7))
        swing_ankle_x = joint_positions(self.model, x)["ankle_2"][0]
        trace = {}
        if record:
            trace = {
                "t": times[sl].copy(),
                "x": x_hist,
                "xdot": xd_hist,
                "reaction": auxes[sl, :2].copy(),
                "ankle_torque": auxes[sl, 3].copy(),
                "brake_torque": auxes[sl, 2].copy(),
            }
        return SingleSupportResult(
            event=EVENTS[event],
            duration=float(times[rows]),
            x=x,
            xdot=xd,
            W_ss=float(states[rows, 10]),
            step_length=float(swing_ankle_x - stance_x),
            scuff_depth=float(stats[S_SCUFF]),
            min_vertical_reaction=float(stats[S_MIN_RY]),
            max_friction_ratio=float(stats[S_FRICTION]),
            knee_hyperextension=float(stats[S_HYPER]),
            reason=REASONS[event],
            trace=trace,
        )


def single_supports(engines: list[ExactEngine], X: np.ndarray, XD: np.ndarray, record: bool = True):
    """The single support of each row of (X, XD) on its own engine (each its own model, as
    under model randomisation), in one parallel batch of the kernel: the engines must share
    the integration grid (step period and time limit)."""
    grids = {(e.h, e.n_max) for e in engines}
    if len(grids) != 1:
        raise ValueError(f"one batch needs one integration grid (h, n_max), got {sorted(grids)}")
    (h, n_max), first = grids.pop(), engines[0]
    X, XD = np.asarray(X, float), np.asarray(XD, float)
    S0 = np.ascontiguousarray(np.concatenate([X[:, :5], XD[:, :5]], axis=1))
    times, states, auxes, stats = first.buffers(len(X))
    if len(X) == 1:
        single_support_kernel(S0[0], first.P, h, n_max, times[0], states[0], auxes[0], stats[0])
    else:
        P = np.ascontiguousarray(np.stack([e.P for e in engines]))
        single_support_batch(S0, P, h, n_max, times, states, auxes, stats)
    return [e.result(X[i], times[i], states[i], auxes[i], stats[i], record) for i, e in enumerate(engines)]
