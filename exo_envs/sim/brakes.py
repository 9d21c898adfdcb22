"""The brake-lock knees of BrakeWalk-v0, compiled: one brake per exoskeleton knee, commanded on
or off (the stance knee's, k = 0, holds theta_1; the swing knee's, k = 1, theta_4).

A brake commanded on holds its knee, its torque lambda from eq. (14), while |lambda| <= the
brake torque; beyond, it slips, its torque the brake torque against the knee's motion, until
the knee stops, and it holds again. Engaged on a moving knee it slips likewise, and it stops a
knee slower than :data:`STICK_RATE` at once (:func:`~exo_envs.sim.torque_compiled.velocity_jump_into`,
an inelastic jump). So it does no work while it holds and only dissipates while it slips.

Each brake's mode: 0 free, 1 holding, 2 slipping (``sigma`` the sign of its torque). The
functions use the caller's workspace ``ws`` past :data:`~exo_envs.sim.torque_compiled.WORKSPACE`
(:data:`WORKSPACE`: the jump's impulses, the slipping torques, the torques with them).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .torque_compiled import WORKSPACE as DYNAMICS_WORKSPACE
from .torque_compiled import solve_into, velocity_jump_into

STICK_RATE = 1e-3
"""rad/s: a brake engaged on a knee slower than this stops it at once."""
WORKSPACE = DYNAMICS_WORKSPACE + 11
"""Floats of a workspace for these functions and the dynamics'."""


@nb.njit(cache=True)
def knee_rate(s, k):
    """d theta_1/dt (k = 0) or d theta_4/dt (k = 1) of s (eq. 4)."""
    return s[6] - s[5] if k == 0 else s[7] - s[8]


@nb.njit(cache=True)
def stop_knees(s, P, held0, held1, ws, xd):
    """Bring the held knees to rest by the inelastic jump on the stance foot (dissipative)."""
    imp = ws[DYNAMICS_WORKSPACE : DYNAMICS_WORKSPACE + 4]
    if velocity_jump_into(s, 1, held0, held1, P, ws, xd, imp):
        for i in range(5):
            s[5 + i] = xd[i]


@nb.njit(cache=True)
def engage(s, mode, sigma, cmd, P, ws, xdd):
    """The brakes' modes at the start of a physics step: released if not commanded; a newly
    engaged brake holds a knee slower than :data:`STICK_RATE` (stopping it), else slips."""
    for kk in range(2):
        if cmd[kk] == 0:
            mode[kk] = 0
        elif mode[kk] == 0:
            rate = knee_rate(s, kk)
            if abs(rate) < STICK_RATE:
                mode[kk] = 1
                stop_knees(s, P, mode[0] == 1, mode[1] == 1, ws, xdd)
            else:
                mode[kk], sigma[kk] = 2, -np.sign(rate)


@nb.njit(cache=True)
def hold_or_slip(s, mode, sigma, gamma, slide, brake, P, ws, xdd, aux):
    """Eq. (2) at s with the holding brakes (aux: r1, their torques); a holding brake past
    ``brake`` slips, its torque ``brake`` in the sense it held. ``slide`` gets the slipping
    brakes' torques. Returns False if the dynamics are singular."""
    for _ in range(3):
        for kk in range(2):
            slide[kk] = sigma[kk] * brake if mode[kk] == 2 else 0.0
        if not solve_into(s, gamma_with(gamma, slide, ws), int(mode[0] == 1), int(mode[1] == 1), P, ws, xdd, aux):
            return False
        worst, which = brake, -1
        for kk in range(2):
            if mode[kk] == 1 and abs(aux[2 + kk]) > worst:
                worst, which = abs(aux[2 + kk]), kk
        if which < 0:
            return True
        mode[which], sigma[which] = 2, np.sign(aux[2 + which])
    return True


@nb.njit(cache=True)
def hold_stopped(s, mode, sigma, P, ws, xdd):
    """A slipping brake whose knee has stopped (its rate past zero) holds again. Returns the
    fastest slipping knee's rate before (rad/s, 0 if none slipped)."""
    slip = 0.0
    for kk in range(2):
        if mode[kk] == 2:
            slip = max(slip, abs(knee_rate(s, kk)))
            if sigma[kk] * knee_rate(s, kk) >= 0:
                mode[kk] = 1
                stop_knees(s, P, mode[0] == 1, mode[1] == 1, ws, xdd)
    return slip


@nb.njit(cache=True)
def gamma_with(gamma, slide, ws):
    """The human's torques with the slipping brakes' added on the knees (a view into ws)."""
    g = ws[DYNAMICS_WORKSPACE + 6 : DYNAMICS_WORKSPACE + 11]
    for i in range(5):
        g[i] = gamma[i]
    g[0] += slide[0]
    g[3] += slide[1]
    return g
