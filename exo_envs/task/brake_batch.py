"""One control step of BrakeWalk-v0 for N envs in one compiled, parallel kernel: the torque-level
single support (:mod:`exo_envs.sim.torque_compiled`) over ``substeps`` RK4 steps with the
torques held, the brake-lock knees, the swing foot's touchdown as the paper's passive impact
(eqs. 25-26), the relabelling of the legs, the human's energy and the graded violations; then
the reward (:func:`exo_envs.task.reward.compose_rewards`) as arrays over the envs.

The brakes (:mod:`exo_envs.sim.brakes`) hold up to ``brake_torque`` and slip beyond; they never
add energy (``tests/envs/test_brake_walk.py``). At the impact a locked knee holds by an
impulsive torque, as in the paper.

The plain twins: of the dynamics, :class:`exo_envs.sim.torque.TorqueDynamics`; of the whole control
step, :class:`exo_envs.task.brake_reference.ReferenceBrakeBatch` (``tests/task/test_brake_reference.py``).
"""

from __future__ import annotations

from enum import IntEnum

import numba as nb
import numpy as np

from exo_envs.gait.compiled import Param, parameters
from exo_envs.model.parameters import BipedModel
from exo_envs.sim.brakes import WORKSPACE, engage, hold_or_slip, hold_stopped
from exo_envs.sim.exact_kernel import stance_geometry
from exo_envs.sim.result import BLOWUP_RATE, FALL_HIP_HEIGHT, FALL_TRUNK_ANGLE, TOUCHDOWN_AFTER
from exo_envs.sim.torque_compiled import AUX_SIZE, STATE_SIZE, rk4_into, velocity_jump_into
from exo_envs.sim.torque_compiled import WORKSPACE as DYNAMICS_WORKSPACE

_DEG = 180.0 / np.pi
PENALTY_TERMS = (
    "foot_takeoff",
    "foot_slip",
    "ankle_beyond_sole",
    "knee_hyperextension",
    "brake_slip",
    "swing_scuff",
    "impact",
)
"""The graded violations of a control step (each the worst over its physics steps), in units
of: 1 % of the body's weight pulling on the ground (r_1y < 0); 1 % of it beyond the friction
cone; 10 N m of ankle torque asked beyond what the sole transmits (the centre of pressure at
its edge, eq. 17: the foot would tip); 1 deg of a knee
hyperextended; 1 rad/s of a brake slipping; 1 mm of the swing sole under the ground before
touchdown (beyond ``clearance_tolerance``); at an impact, 1 cm/s of the trailing foot driven
into the ground, plus 1 N s of the new stance foot pulling on it (eqs. 43's signs)."""
EVENTS = ("", "fall", "blowup")
"""``info["event"]`` codes: none, a fall (hip low or trunk past the fall angle), a blow-up."""


class Q(IntEnum):
    """The layout of the kernel's task parameters (appended to the dynamics' P)."""

    DT = 0  # physics step, s
    SUBSTEPS = 1  # physics steps per control step
    BRAKE = 2  # brake torque limit, N m
    MU = 3  # friction coefficient (inf: none)
    CLEARANCE = 4  # m the swing sole may dip
    HIP_MIN = 5  # m
    TRUNK_MAX = 6  # rad
    RATE_MAX = 7  # rad/s
    AFTER = 8  # touchdown looked for after this time in the step, s
    SPEED = 9  # the gait's speed L / T, m/s
    WEIGHT = 10  # M g, N
    SIZE = 11


class Out(IntEnum):
    """Where each result starts in a row of the kernel's output."""

    ENERGY = 0  # the human's over the control step, J
    PROGRESS = 1  # the hip's advance, m
    EVENT = 2  # index into EVENTS
    TOUCHDOWNS = 3  # touchdowns in the control step
    STEP_ENERGY = 4  # the human's energy of the gait step that ended here (last touchdown), J
    STEP_LENGTH = 5  # its step length, m
    STEP_DURATION = 6  # its duration, s
    BRAKE_TORQUE = 7  # the brakes' torques at the control step's end (2), N m
    PENALTIES = 9  # PENALTY_TERMS
    SIZE = 9 + len(PENALTY_TERMS)


def task_parameters(model: BipedModel, step_length: float, step_period: float, config) -> np.ndarray:
    """The dynamics' parameters (:func:`exo_envs.gait.compiled.parameters`) and the task's (:class:`Q`)."""
    q = np.zeros(Q.SIZE)
    q[Q.DT] = 1.0 / (config.control_hz * config.substeps)
    q[Q.SUBSTEPS] = config.substeps
    q[Q.BRAKE] = config.brake_torque
    q[Q.MU] = np.inf if config.friction_coefficient is None else config.friction_coefficient
    q[Q.CLEARANCE] = config.clearance_tolerance
    q[Q.HIP_MIN] = FALL_HIP_HEIGHT * model.leg_length + model.foot.ankle_height
    q[Q.TRUNK_MAX], q[Q.RATE_MAX] = FALL_TRUNK_ANGLE, BLOWUP_RATE
    q[Q.AFTER] = TOUCHDOWN_AFTER * step_period
    q[Q.SPEED] = step_length / step_period
    q[Q.WEIGHT] = model.total_mass * model.gravity
    return np.concatenate([parameters(model, step_period), q])


@nb.njit(cache=True)
def _landing(s, sole, clearance):
    """<= 0 when the swing foot lands: its sole deeper than ``clearance``, or within
    ``clearance`` of the ground with the swing knee fully extended (theta_4 <= 0, the end of the
    designed swing, as in x(T): the ballistic gaits skim the ground, DESIGN.md)."""
    return min(sole + clearance, max(sole - clearance, s[2] - s[3]))


@nb.njit(cache=True)
def _landing_after(s, tau, gamma, slide, h0, h1, P, ws, k, tmp, xdd, aux, out, clearance):
    """:func:`_landing` after an RK4 step of size tau from s (the state into ``out``)."""
    rk4_into(s, tau, gamma, slide, h0, h1, P, ws, k, tmp, xdd, aux, out)
    return _landing(out, stance_geometry(out, P)[2], clearance)


@nb.njit(cache=True)
def _foot_checks(aux, gamma, P, pen):
    """The stance foot's graded violations at the reaction aux[:2]: pulling, out of the
    friction cone, an ankle torque asked beyond the one the sole transmits (aux[4])."""
    T0 = P.shape[0] - Q.SIZE
    rx, ry, weight = aux[0], aux[1], P[T0 + Q.WEIGHT]
    pen[0] = max(pen[0], -ry / (0.01 * weight))
    if ry > 0:
        pen[1] = max(pen[1], (abs(rx) - P[T0 + Q.MU] * ry) / (0.01 * weight))
    pen[2] = max(pen[2], abs(gamma[4] - aux[4]) / 10.0)


@nb.njit(cache=True)
def _touchdown_time(s, s1, sole, gamma, slide, h0, h1, P, ws, k, tmp, xdd, aux, dt, clearance):
    """The instant within the physics step (0, dt] at which the swing foot lands
    (:func:`_landing`), by the secant method (Illinois) on the step size."""
    lo, f_lo = 0.0, _landing(s, stance_geometry(s, P)[2], clearance)
    hi, f_hi = dt, _landing(s1, sole, clearance)
    if f_lo <= 0:  # a foot already landing lands at once
        return 0.0
    for _ in range(40):
        tau = hi - f_hi * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
        if not lo < tau < hi:
            tau = 0.5 * (lo + hi)
        f = _landing_after(s, tau, gamma, slide, h0, h1, P, ws, k, tmp, xdd, aux, s1, clearance)
        if f == 0.0 or hi - lo < 1e-12:
            return tau if f <= 0 else hi
        if f > 0:
            lo, f_lo = tau, f
        else:
            hi, f_hi = tau, f
    return hi


@nb.njit(cache=True)
def _finite(s, rate_max):
    """Every entry of s finite and every rate within the blow-up limit."""
    for m in range(STATE_SIZE):
        if not np.isfinite(s[m]) or (5 <= m < 10 and abs(s[m]) > rate_max):
            return False
    return True


@nb.njit(cache=True)
def control_step(s, env, mode, sigma, cmd, gamma, P, ws, k, tmp, xdd, aux, s1, out):
    """One control step of one env, in place. ``s`` (11) the state on its stance foot;
    ``env`` = (stance ankle abscissa, time in the step, physical stance leg, energy of the step
    so far); ``mode`` (2) each brake free 0, holding 1 or slipping 2, ``sigma`` (2) the sign of a
    slipping brake's torque, ``cmd`` (2) the brakes' commands (stance knee, swing knee),
    ``gamma`` (5) the human's torques. ``out``: :class:`Out`."""
    T0 = P.shape[0] - Q.SIZE
    dt, brake, clearance = P[T0 + Q.DT], P[T0 + Q.BRAKE], P[T0 + Q.CLEARANCE]
    ls, lt = P[Param.LS], P[Param.LT]
    for m in range(Out.SIZE):
        out[m] = 0.0
    pen = out[Out.PENALTIES :]
    hip0 = env[0] - ls * np.sin(s[0]) - lt * np.sin(s[1])
    slide = ws[DYNAMICS_WORKSPACE + 4 : DYNAMICS_WORKSPACE + 6]
    for _ in range(int(P[T0 + Q.SUBSTEPS])):
        engage(s, mode, sigma, cmd, P, ws, xdd)
        if not hold_or_slip(s, mode, sigma, gamma, slide, brake, P, ws, xdd, aux):
            out[Out.EVENT] = 2
            return
        for kk in range(2):
            out[Out.BRAKE_TORQUE + kk] = aux[2 + kk] if mode[kk] == 1 else slide[kk]
        _foot_checks(aux, gamma, P, pen)
        h0, h1 = int(mode[0] == 1), int(mode[1] == 1)
        s[10] = 0.0
        if not (rk4_into(s, dt, gamma, slide, h0, h1, P, ws, k, tmp, xdd, aux, s1) and _finite(s1, P[T0 + Q.RATE_MAX])):
            out[Out.EVENT] = 2
            return
        hip_y, ahead, sole = stance_geometry(s1, P)
        if _landing(s1, sole, clearance) <= 0 and ahead > 0 and env[1] + dt > P[T0 + Q.AFTER]:
            tau = _touchdown_time(s, s1, sole, gamma, slide, h0, h1, P, ws, k, tmp, xdd, aux, dt, clearance)
            rk4_into(s, tau, gamma, slide, h0, h1, P, ws, k, tmp, xdd, aux, s1)
            env[1] += tau
            out[Out.ENERGY] += s1[10]
            env[3] += s1[10]
            _impact(s1, env, mode, sigma, cmd, P, ws, xdd, out, pen)
            for m in range(STATE_SIZE):
                s[m] = s1[m]
            # the rest of the physics step on the new stance foot
            h0, h1 = int(mode[0] == 1), int(mode[1] == 1)
            for kk in range(2):
                slide[kk] = sigma[kk] * brake if mode[kk] == 2 else 0.0
            s[10] = 0.0
            if not rk4_into(s, dt - tau, gamma, slide, h0, h1, P, ws, k, tmp, xdd, aux, s1):
                out[Out.EVENT] = 2
                return
            env[1] = dt - tau
            hip_y, ahead, sole = stance_geometry(s1, P)
        else:
            env[1] += dt
            if sole < 0:
                pen[5] = max(pen[5], 1000.0 * (-sole - clearance))
        out[Out.ENERGY] += s1[10]
        env[3] += s1[10]
        pen[4] = max(pen[4], hold_stopped(s1, mode, sigma, P, ws, xdd))
        for m in range(STATE_SIZE):
            s[m] = s1[m]
        pen[3] = max(pen[3], -(s[1] - s[0]) * _DEG, -(s[2] - s[3]) * _DEG)
        if hip_y < P[T0 + Q.HIP_MIN] or abs(s[4]) > P[T0 + Q.TRUNK_MAX]:
            out[Out.EVENT] = 1
            break
    out[Out.PROGRESS] = env[0] - ls * np.sin(s[0]) - lt * np.sin(s[1]) - hip0


@nb.njit(cache=True)
def _impact(s, env, mode, sigma, cmd, P, ws, xd, out, pen):
    """The passive impact at the swing foot's touchdown (eqs. 25-26, the locked knees held),
    then the legs relabelled (q1 <-> q4, q2 <-> q3) onto the new stance foot."""
    ls, lt = P[Param.LS], P[Param.LT]
    imp = ws[DYNAMICS_WORKSPACE : DYNAMICS_WORKSPACE + 4]
    lock0, lock1 = int(cmd[0] != 0), int(cmd[1] != 0)
    if not velocity_jump_into(s, 2, lock0, lock1, P, ws, xd, imp):
        out[Out.EVENT] = 2
        return
    # the trailing (old stance) ankle's vertical rate after the impact: J_r1 xdot^+
    trailing = ls * np.sin(s[0]) * xd[0] + lt * np.sin(s[1]) * xd[1] + xd[6]
    pen[6] = max(pen[6], 100.0 * max(0.0, -trailing) + max(0.0, -imp[1]))
    step_length = lt * np.sin(s[2]) + ls * np.sin(s[3]) - ls * np.sin(s[0]) - lt * np.sin(s[1])
    q = (s[3], s[2], s[1], s[0], s[4])
    dq = (xd[3], xd[2], xd[1], xd[0], xd[4])
    for i in range(5):
        s[i], s[5 + i] = q[i], dq[i]
    env[0] += step_length
    env[2] = 1.0 - env[2]
    out[Out.TOUCHDOWNS] += 1
    out[Out.STEP_ENERGY] = env[3]
    out[Out.STEP_LENGTH] = step_length
    out[Out.STEP_DURATION] = env[1]
    env[3] = 0.0
    m0, m1, g0, g1, c0 = mode[0], mode[1], sigma[0], sigma[1], cmd[0]
    mode[0], mode[1] = (1 if m1 != 0 else 0), (1 if m0 != 0 else 0)  # a locked knee is at rest after the impact
    sigma[0], sigma[1] = g1, g0
    cmd[0], cmd[1] = cmd[1], c0


@nb.njit(cache=True, parallel=True)
def control_step_batch(S, ENV, MODE, SIGMA, CMD, GAMMA, P, WS, K, TMP, XDD, AUX, S1, OUT):
    """:func:`control_step` of every env (row), in parallel."""
    for e in nb.prange(S.shape[0]):
        control_step(S[e], ENV[e], MODE[e], SIGMA[e], CMD[e], GAMMA[e], P, WS[e], K[e], TMP[e], XDD[e], AUX[e],
                     S1[e], OUT[e])  # fmt: skip


class BrakeBatch:
    """The arrays of N envs and the compiled control step over them."""

    def __init__(self, P: np.ndarray, n: int):
        self.P = P
        self.n = n
        self.S = np.zeros((n, STATE_SIZE))
        self.ENV = np.zeros((n, 4))  # stance ankle x, time in step, physical stance leg, step energy
        self.MODE = np.zeros((n, 2), np.int64)
        self.SIGMA = np.zeros((n, 2))
        self.CMD = np.zeros((n, 2), np.int64)
        self._ws = np.zeros((n, WORKSPACE))
        self._k = np.zeros((n, 4, STATE_SIZE))
        self._tmp, self._s1 = np.zeros((n, STATE_SIZE)), np.zeros((n, STATE_SIZE))
        self._xdd, self._aux = np.zeros((n, 7)), np.zeros((n, AUX_SIZE))
        self.OUT = np.zeros((n, Out.SIZE))
        self.W = np.zeros(n)  # the human's energy of each env's last walked gait step, J

    def run(self, rows, gamma: np.ndarray, commands: np.ndarray) -> np.ndarray:
        """One control step of ``rows`` (a slice or index array) with the human's torques
        (rows, 5) and the brakes' commands (rows, 2); their :class:`Out` rows."""
        sel = rows
        S, ENV, MODE, SIGMA = self.S[sel], self.ENV[sel], self.MODE[sel], self.SIGMA[sel]
        CMD = np.array(commands, np.int64)  # a copy: the kernel swaps it at touchdowns
        OUT = self.OUT[sel]
        work = self._ws[sel], self._k[sel], self._tmp[sel], self._xdd[sel], self._aux[sel], self._s1[sel]
        control_step_batch(S, ENV, MODE, SIGMA, CMD, np.ascontiguousarray(gamma, float), self.P, *work, OUT)
        self.S[sel], self.ENV[sel], self.MODE[sel], self.SIGMA[sel], self.OUT[sel] = S, ENV, MODE, SIGMA, OUT
        self.CMD[sel] = CMD
        self.W[sel] = np.where(OUT[:, Out.TOUCHDOWNS] > 0, OUT[:, Out.STEP_ENERGY], self.W[sel])
        return OUT
