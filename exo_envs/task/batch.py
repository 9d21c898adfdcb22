"""The whole gait step of ImpulsiveWalk-v0 for N envs in one compiled, parallel kernel:
the double support (eqs. 21-29; velocity actions solved for their impulses), the energy
(33, 41), the margins of the checks (43, 44), the single support on the exact engine
(:func:`exo_envs.sim.exact.single_support_kernel`), its end state, and an engine's noise and
drift after it; then the graded violations, the task's terms and the reward, as arrays over
the envs (:func:`exo_envs.task.reward.compose_rewards`).

The plain reference twin is :class:`exo_envs.task.BallisticStep` with
:class:`exo_envs.sim.ExactEngine` (``tests/task`` compare the two); the single env and the
vector env both step through :class:`GaitStepBatch`, so they are bit-identical.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numba as nb
import numpy as np

from exo_envs.gait.compiled import Param
from exo_envs.model.compiled_double_support import (
    ANKLE_CODES,
    DS,
    RELABEL,
    chain_into,
    double_support_into,
    impulses_for_start_into,
    joint_works_into,
    margins_into,
    stance_foot_at_rest,
)
from exo_envs.model.coordinates import relabel_legs
from exo_envs.model.impulses import (
    COP_MARGIN_NAMES,
    KNEE_MARGIN_NAMES,
    MARGIN_NAMES,
    MARGIN_TOLERANCE,
    friction_required,
)
from exo_envs.sim.exact import (
    EVENTS,
    REASONS,
    S_EVENT,
    S_FRICTION,
    S_HYPER,
    S_MIN_RY,
    S_ROWS,
    S_SCUFF,
    ExactEngine,
    single_support_kernel,
)

from .ballistic_step import TARGET_TERMS
from .reward import compose_rewards, dead_band, graded_violation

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
    event, rows = int(stats[S_EVENT]), int(stats[S_ROWS])
    # the stance ankle of the new stance leg (leg 2 before relabelling)
    stance_x = x[5] + lt * np.sin(x[2]) + ls * np.sin(x[3])
    xn, xdn = out[Out.X : Out.X + 7], out[Out.XD : Out.XD + 7]
    _stance_state(states[rows, :5], states[rows, 5:10], stance_x, ls, lt, ly, xn, xdn)
    if event == 3:
        xdn[:] = 0.0
    out[Out.EVENT], out[Out.DURATION], out[Out.W_SS] = event, times[rows], states[rows, 10]
    out[Out.STEP_LENGTH] = xn[5] + lt * np.sin(xn[2]) + ls * np.sin(xn[3]) - stance_x
    out[Out.TOUCHDOWN_HEIGHT] = xn[6] - lt * np.cos(xn[2]) - ls * np.cos(xn[3]) - ly
    out[Out.MIN_RY], out[Out.SCUFF] = stats[S_MIN_RY], stats[S_SCUFF]
    out[Out.FRICTION], out[Out.HYPER] = stats[S_FRICTION], stats[S_HYPER]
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


REACTIONS = ("I_r1^-", "I_r2", "I_r2^+")


@dataclass
class BatchOutcome:
    """One gait step of N envs, as arrays over the envs (the fields of
    :class:`exo_envs.task.StepOutcome`, the reward and its terms)."""

    out: np.ndarray  # (n, Out.SIZE), the kernel's rows
    check_names: tuple
    checks: np.ndarray  # (n, checks) margins, >= 0 holds
    penalties: dict  # name -> (n,) graded violations and target terms
    friction: dict  # name -> (n,) the friction coefficient each reaction needs
    admissible: np.ndarray
    touchdown: np.ndarray
    reward: np.ndarray
    terms: dict  # the reward's terms, name -> (n,)
    terminated: np.ndarray

    def column(self, start, size=None) -> np.ndarray:
        return self.out[:, start] if size is None else self.out[:, start : start + size]

    @property
    def x(self) -> np.ndarray:
        return self.column(Out.X, 7)

    @property
    def xdot(self) -> np.ndarray:
        return self.column(Out.XD, 7)

    @property
    def W(self) -> np.ndarray:
        return self.column(Out.W_DS) + self.column(Out.W_SS)

    @property
    def event(self) -> np.ndarray:
        return self.column(Out.EVENT).astype(int)

    def arrays(self) -> dict:
        """The step's info entries as arrays over the envs (Gymnasium's vector convention
        without the masks: every env has every entry)."""
        ds = Out.DOUBLE_SUPPORT
        return {
            "W_ss": self.column(Out.W_SS),
            "W_ds": self.column(Out.W_DS),
            "W": self.W,
            "W_device": self.column(Out.W_DEVICE),
            "penalties": self.penalties,
            "checks": dict(zip(self.check_names, self.checks.T)),
            "admissible": self.admissible,
            "friction_required": self.friction,
            "knee_hyperextension": self.column(Out.HYPER),
            "projection_distance": np.zeros(len(self.out)),
            "projection_feasible": np.ones(len(self.out), bool),
            "event": np.asarray(EVENTS)[self.event],
            "reason": np.asarray(REASONS)[self.event],
            "step_duration": self.column(Out.DURATION),
            "step_length": self.column(Out.STEP_LENGTH),
            "impulses_minus": self.column(ds + DS.IM, 6),
            "impulses_plus": self.column(ds + DS.IP, 6),
            "reaction_impulses": {
                name: self.column(ds + start, 2) for name, start in zip(REACTIONS, (DS.R1, DS.R2, DS.R2P))
            },
            **self.terms,
        }

    def info(self, i: int) -> dict:
        """Env i's info entries, as the single env gives them (floats, dicts of floats)."""
        ds, row, event = Out.DOUBLE_SUPPORT, self.out[i], int(self.out[i, Out.EVENT])
        return {
            "W_ss": float(row[Out.W_SS]),
            "W_ds": float(row[Out.W_DS]),
            "W": float(row[Out.W_DS] + row[Out.W_SS]),
            "W_device": float(row[Out.W_DEVICE]),
            "penalties": {k: float(v[i]) for k, v in self.penalties.items()},
            "checks": {k: float(v) for k, v in zip(self.check_names, self.checks[i])},
            "admissible": bool(self.admissible[i]),
            "friction_required": {k: float(v[i]) for k, v in self.friction.items()},
            "knee_hyperextension": float(row[Out.HYPER]),
            "projection_distance": 0.0,
            "projection_feasible": True,
            "event": EVENTS[event],
            "reason": REASONS[event],
            "step_duration": float(row[Out.DURATION]),
            "step_length": float(row[Out.STEP_LENGTH]),
            "impulses_minus": row[ds + DS.IM : ds + DS.IM + 6].copy(),
            "impulses_plus": row[ds + DS.IP : ds + DS.IP + 6].copy(),
            "reaction_impulses": {
                name: row[ds + s : ds + s + 2].copy() for name, s in zip(REACTIONS, (DS.R1, DS.R2, DS.R2P))
            },
            **{k: float(v[i]) for k, v in self.terms.items()},
        }


class GaitStepBatch:
    """The compiled gait step of one env config (:class:`exo_envs.task.BallisticStep`) for N
    envs, each with its own model (its engine's parameters) under model randomisation."""

    def __init__(self, step, engine: ExactEngine, config, num_envs: int):
        c = config
        self.step, self.engine, self.num_envs = step, engine, int(num_envs)
        braked = step.braked
        self.flags = np.zeros(Flag.SIZE, np.int64)
        self.flags[Flag.BRAKED] = int(braked)
        self.flags[Flag.ANKLE] = ANKLE_CODES[step.ankle_impulses]
        self.flags[Flag.VELOCITY] = int(step.action_mode == "velocity")
        self.flags[Flag.KNEE_CONSTRAINTS] = int(not braked)
        self.flags[Flag.NOISE] = int(c.step_noise_scale > 0)
        self.scales = np.array([step.impulse_scale, step.velocity_scale, float(c.step_noise_scale)])
        self.joints = np.asarray(step.action_joints, np.int64)
        self.unknowns = np.asarray(step.impulse_unknowns, np.int64)
        self.S = np.ascontiguousarray(step.start_rate_basis, float)
        self.masks = np.array([*step.human_masks, *step.device_masks], float)
        self.n_margins = len(step.margin_names)
        self.check_names = step.margin_names + ("r1y > 0 (single support)", "swing sole over the ground")
        self.clearance_tolerance = step.clearance_tolerance
        self.friction_coefficient = step.friction_coefficient
        self.tolerances = (float(c.step_length_tolerance), float(c.step_period_tolerance))
        self.step_period = step.step_period
        n = self.num_envs
        self.h, self.n_max = engine.h, engine.n_max
        self.buffers = engine.buffers(n)
        self.out = np.zeros((n, Out.SIZE))
        # the rows of each env's model: the engine's parameters, the gait's start rates, L
        self.P = np.tile(engine.P, (n, 1))
        self.start = np.tile(step.nominal.start_rates, (n, 1))
        self.step_length = np.full(n, step.step_length)

    def set_model(self, i: int, step, engine: ExactEngine) -> None:
        """Row i's model (model randomisation: the episode's drawn gait step and engine)."""
        if (engine.h, engine.n_max) != (self.h, self.n_max):
            raise ValueError("one batch needs one integration grid (h, n_max)")
        self.P[i], self.start[i], self.step_length[i] = engine.P, step.nominal.start_rates, step.step_length

    def run(self, X, XD, actions, Z, drift, steps_walked, weights, rows=None) -> BatchOutcome:
        """The gait step of the envs ``rows`` (all if None) from (X, XD) with checked actions,
        noise normals Z (n, 5) and drifts (n, 10) or None; ``steps_walked`` counts this step.
        Raises ``ValueError`` if a velocity action asks for start rates no impulses reach."""
        sel = slice(None) if rows is None else rows
        P, start = self.P[sel], self.start[sel]
        n = len(X)
        out, bufs = self.out[:n], tuple(b[:n] for b in self.buffers)  # a subset: the leading rows
        D = np.zeros((n, 0)) if drift is None else drift
        args = (self.S, self.joints, self.unknowns, self.flags, self.scales)
        if n == 1:
            gait_step_kernel(
                X[0], XD[0], actions[0], P[0], start[0], *args, Z[0], D[0], self.masks, self.h, self.n_max,
                tuple(b[0] for b in bufs), out[0],
            )  # fmt: skip
        else:
            gait_step_batch(X, XD, actions, P, start, *args, Z, D, self.masks, self.h, self.n_max, bufs, out)
        bad = out[:, Out.RESIDUAL] > 1e-6
        if np.any(bad):
            raise ValueError(
                f"no impulses reach the asked start rates in env(s) {np.where(bad)[0].tolist()} "
                f"(residual {out[bad, Out.RESIDUAL].max():.2e})"
            )
        return self._outcome(out, self.step_length[sel], steps_walked, weights)

    def trace(self, i: int, x0: np.ndarray) -> dict:
        """Row i's recorded single support in paper coordinates (the engine's trace), from the
        pre-impact state x0 it started from (before relabelling)."""
        return self.engine.result(relabel_legs(x0), *(b[i] for b in self.buffers), True).trace

    def _outcome(self, out, step_length, steps_walked, weights) -> BatchOutcome:
        m = self.n_margins
        event = out[:, Out.EVENT].astype(int)
        touchdown = event == 1
        margins = np.concatenate(
            [
                out[:, Out.MARGINS : Out.MARGINS + m],
                out[:, [Out.MIN_RY]],
                self.clearance_tolerance - out[:, [Out.SCUFF]],
            ],
            axis=1,
        )
        scales = np.r_[np.ones(m), 1e-3, 1e4]
        graded = graded_violation(margins, scales)
        penalties = dict(zip(self.check_names, graded.T))
        ds = Out.DOUBLE_SUPPORT
        reactions = [out[:, ds + s : ds + s + 2] for s in (DS.R1, DS.R2, DS.R2P)]
        friction = {name: friction_required(r) for name, r in zip(REACTIONS, reactions)}
        friction["single support"] = out[:, Out.FRICTION].copy()
        if self.friction_coefficient is not None:
            mu = self.friction_coefficient
            cone = sum(np.maximum(0.0, np.abs(r[:, 0]) - mu * r[:, 1]) for r in reactions)
            single = np.where(np.isfinite(out[:, Out.FRICTION]), out[:, Out.FRICTION] - mu, 0.0)
            penalties["friction_cone"] = cone + np.maximum(0.0, single)
        L_tol, T_tol = self.tolerances
        offsets = (  # BallisticStep.target's terms
            dead_band(out[:, Out.STEP_LENGTH], step_length, L_tol, 100.0),
            dead_band(out[:, Out.DURATION], self.step_period, T_tol, 100.0),
            1e4 * np.abs(out[:, Out.TOUCHDOWN_HEIGHT]),
        )
        target = {name: np.where(touchdown, v, 0.0) for name, v in zip(TARGET_TERMS, offsets)}
        admissible = touchdown & np.all(margins >= -MARGIN_TOLERANCE, axis=1)
        W = out[:, Out.W_DS] + out[:, Out.W_SS]
        reward, terms, terminated = compose_rewards(
            W,
            np.stack(list(penalties.values()), 1),
            np.stack(list(target.values()), 1),
            weights,
            ~touchdown,
            steps_walked,
        )
        return BatchOutcome(
            out, self.check_names, margins, {**penalties, **target}, friction, admissible, touchdown, reward, terms,
            terminated,
        )  # fmt: skip
