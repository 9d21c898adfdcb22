"""The compiled kernel of :class:`exo_envs.task.batch.GaitStepBatch`: the whole gait step of
ImpulsiveWalk-v0 for one env (:func:`gait_step_kernel`) and for N in parallel
(:func:`gait_step_batch`): the double support (eqs. 21-29; velocity actions solved for their
impulses), the energy (33, 41), the margins of the checks (43, 44), the single support on the
exact engine (:func:`exo_envs.sim.exact_kernel.single_support_kernel`), its end state, and an engine's
noise and drift after it, into one row of :class:`Out` per env.
"""

from __future__ import annotations

from enum import IntEnum

import numba as nb
import numpy as np

from exo_envs.gait.compiled import Param
from exo_envs.model.compiled_double_support import (
    DS,
    RELABEL,
    chain_into,
    double_support_into,
    impulses_for_start_into,
    joint_works_into,
    margins_into,
    stance_foot_at_rest,
)
from exo_envs.model.impulses import (
    COP_MARGIN_NAMES,
    KNEE_MARGIN_NAMES,
    MARGIN_NAMES,
)
from exo_envs.sim.exact_kernel import (
    Stat,
    single_support_kernel,
)

MAX_MARGINS = len(MARGIN_NAMES) + len(KNEE_MARGIN_NAMES) + len(COP_MARGIN_NAMES)


class Out(IntEnum):
    """Where each result starts in a row of the kernel's output."""

    X = 0  # the next pre-impact state x (7), after the engine's noise and drift
    XD = 7  # its xdot (7)
    W_SS = 14  # eq. (31), J
    W_DS = 15  # the human's, eq. (33) / (41)
    W_DEVICE = 16  # the actuated device's
    EVENT = 17  # index into EVENTS
    DURATION = 18  # s
    STEP_LENGTH = 19  # m
    TOUCHDOWN_HEIGHT = 20  # the swing sole at the event, m
    MIN_RY = 21  # the least r1y of the single support, N
    SCUFF = 22  # the deepest swing sole, m
    FRICTION = 23  # max |r1x| / r1y of the single support
    HYPER = 24  # knee hyperextension, rad
    RESIDUAL = 25  # velocity actions: max|E u0 - f| of their solve
    MARGINS = 26  # the double support's margins (MAX_MARGINS)
    DOUBLE_SUPPORT = 26 + MAX_MARGINS  # the double support (exo_envs.model.compiled_double_support.DS)
    SIZE = 26 + MAX_MARGINS + DS.SIZE


class Flag(IntEnum):
    """The integer settings shared by a batch."""

    BRAKED = 0
    ANKLE = 1  # ANKLE_CODES
    VELOCITY = 2  # 1: velocity actions
    KNEE_CONSTRAINTS = 3  # (44) checked
    NOISE = 4  # 1: the engine's noise after each single support
    SIZE = 5


@nb.njit(cache=True)
def _stance_state(q, dq, stance_x, ls, lt, ly, x, xd):
    """x, xdot from the angles and rates, the stance ankle at rest at (stance_x, l_y) (eq. 12;
    the twin of :func:`exo_envs.model.geometry.stance_state`)."""
    c0, c1, s0, s1 = np.cos(q[0]), np.cos(q[1]), np.sin(q[0]), np.sin(q[1])
    for m in range(5):
        x[m], xd[m] = q[m], dq[m]
    x[5], x[6] = stance_x - ls * s0 - lt * s1, ly + ls * c0 + lt * c1
    xd[5], xd[6] = -ls * c0 * dq[0] - lt * c1 * dq[1], -ls * s0 * dq[0] - lt * s1 * dq[1]


@nb.njit(cache=True)
def _chain(x, P, A, J1, J2):
    chain_into(
        x,
        P[Param.C : Param.C + 25].reshape(5, 5),
        P[Param.B : Param.B + 5],
        P[Param.J : Param.J + 5],
        P[Param.M],
        P[Param.LS],
        P[Param.LT],
        A,
        J1,
        J2,
    )


@nb.njit(cache=True)
def gait_step_kernel(x, xd, a, P, start, S, joints, unknowns, flags, scales, z, drift, masks, h, n_max, buf, out):
    """One gait step of one env from the pre-impact state (x, xd) with the checked action a:
    into ``out`` (:class:`Out`); ``buf`` = (times, states, auxes, stats) of the single
    support. ``drift``: angle and rate offsets (10) added after it, or empty."""
    times, states, auxes, stats = buf
    braked, cop = flags[Flag.BRAKED] == 1, flags[Flag.ANKLE] == 0
    ls, lt, ly, heel, toe = P[Param.LS], P[Param.LT], P[Param.LY], P[Param.HEEL], P[Param.TOE]
    A, J1, J2 = np.empty((7, 7)), np.empty((2, 7)), np.empty((2, 7))
    _chain(x, P, A, J1, J2)
    I_minus, I_plus = np.zeros(4), np.zeros(4)
    I5 = I6 = 0.0
    n_joints = len(joints)
    if flags[Flag.VELOCITY] == 1:  # the next start's rates S (u_nominal + velocity_scale a_u)
        nb_ = S.shape[1]
        xr = x[RELABEL]
        xa_next = np.zeros(7)
        for m in range(5):
            acc = 0.0
            for j in range(nb_):
                acc += S[m, j] * (start[j] + scales[1] * a[j])
            xa_next[m] = acc
        Ar, J1r, J2r = np.empty((7, 7)), np.empty((2, 7)), np.empty((2, 7))
        _chain(xr, P, Ar, J1r, J2r)
        stance_foot_at_rest(J1r, xa_next)
        I5, I6, out[Out.RESIDUAL] = impulses_for_start_into(
            A, J1, J2, xd, xa_next[RELABEL], braked, heel, toe, ly, cop, unknowns, a[nb_:] * scales[0], I_minus, I_plus
        )
    else:
        out[Out.RESIDUAL] = 0.0
        for k in range(n_joints):
            if joints[k] < 4:
                I_minus[joints[k]] = a[k] * scales[0]
            else:
                I_plus[joints[k] - 4] = a[k] * scales[0]
        if not cop:
            I5, I6 = a[n_joints] * scales[0], a[n_joints + 1] * scales[0]
    ds = out[Out.DOUBLE_SUPPORT : Out.DOUBLE_SUPPORT + DS.SIZE]
    double_support_into(A, J1, J2, xd, I_minus, I_plus, braked, heel, toe, ly, cop, I5, I6, ds)
    works = np.empty((2, 6))
    joint_works_into(xd, ds, works)
    w_h = w_d = 0.0
    for i in range(6):
        w_h += works[0, i] * masks[0, i] + works[1, i] * masks[1, i]
        w_d += works[0, i] * masks[2, i] + works[1, i] * masks[3, i]
    out[Out.W_DS], out[Out.W_DEVICE] = w_h, w_d
    margins_into(
        J1, J2, ds, flags[Flag.KNEE_CONSTRAINTS] == 1, flags[Flag.ANKLE] == 1, heel, toe, ly, out[Out.MARGINS :]
    )
    # the single support from the relabelled state (the front leg is the new stance leg)
    s0 = np.empty(10)
    for m in range(5):
        s0[m], s0[5 + m] = x[RELABEL[m]], ds[DS.XA + RELABEL[m]]
    single_support_kernel(s0, P, h, n_max, times, states, auxes, stats)
    event, rows = int(stats[Stat.EVENT]), int(stats[Stat.ROWS])
    # the stance ankle of the new stance leg (leg 2 before relabelling)
    stance_x = x[5] + lt * np.sin(x[2]) + ls * np.sin(x[3])
    xn, xdn = out[Out.X : Out.X + 7], out[Out.XD : Out.XD + 7]
    _stance_state(states[rows, :5], states[rows, 5:10], stance_x, ls, lt, ly, xn, xdn)
    if event == 3:
        xdn[:] = 0.0
    out[Out.EVENT], out[Out.DURATION], out[Out.W_SS] = event, times[rows], states[rows, 10]
    out[Out.STEP_LENGTH] = xn[5] + lt * np.sin(xn[2]) + ls * np.sin(xn[3]) - stance_x
    out[Out.TOUCHDOWN_HEIGHT] = xn[6] - lt * np.cos(xn[2]) - ls * np.cos(xn[3]) - ly
    out[Out.MIN_RY], out[Out.SCUFF] = stats[Stat.MIN_RY], stats[Stat.SCUFF]
    out[Out.FRICTION], out[Out.HYPER] = stats[Stat.FRICTION], stats[Stat.HYPER]
    # an engine's noise and drift after the single support (domain randomisation)
    if flags[Flag.NOISE] == 1:
        for m in range(5):
            xdn[m] *= 1 + scales[2] * z[m]
        _chain(xn, P, A, J1, J2)
        stance_foot_at_rest(J1, xdn)
    if len(drift) == 10:
        q = np.empty(5)
        old, new, rates = np.empty(7), np.empty(7), np.empty(7)
        for m in range(5):
            q[m] = xn[m] + drift[m]
        _stance_state(xn[:5], xdn[:5], 0.0, ls, lt, ly, old, rates)
        _stance_state(q, xdn[:5], 0.0, ls, lt, ly, new, rates)
        for m in range(5):
            xn[m] = q[m]
            xdn[m] += drift[5 + m]
        xn[5] += new[5] - old[5]
        xn[6] += new[6] - old[6]
        _chain(xn, P, A, J1, J2)
        stance_foot_at_rest(J1, xdn)


@nb.njit(cache=True, parallel=True)
def gait_step_batch(X, XD, ACT, P, START, S, joints, unknowns, flags, scales, Z, DRIFT, masks, h, n_max, bufs, OUT):
    """:func:`gait_step_kernel` for every row, in parallel (DRIFT: (n, 10), or (n, 0))."""
    times, states, auxes, stats = bufs
    for e in nb.prange(X.shape[0]):
        gait_step_kernel(
            X[e],
            XD[e],
            ACT[e],
            P[e],
            START[e],
            S,
            joints,
            unknowns,
            flags,
            scales,
            Z[e],
            DRIFT[e],
            masks,
            h,
            n_max,
            (times[e], states[e], auxes[e], stats[e]),
            OUT[e],
        )
